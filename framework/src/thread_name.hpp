// Names the calling thread as `top -H`, `ps -L` and debuggers show it (at most 15 characters;
// longer names are cut). A no-op where the platform has no thread names.
#pragma once

#include <string>

#if defined(__linux__)
#include <pthread.h>
#endif

namespace cmpflow::detail {

inline void name_this_thread(std::string name) noexcept {
#if defined(__linux__)
  if (name.size() > 15) name.resize(15);
  pthread_setname_np(pthread_self(), name.c_str());
#else
  (void)name;
#endif
}

}  // namespace cmpflow::detail
