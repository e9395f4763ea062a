// Names the calling thread as `top -H`, `ps -L` and debuggers show it (at most 15 characters;
// longer names are cut). A no-op where the platform has no thread names. The executor names its
// threads `cmpflow-work<i>`, `cmpflow-own`, `cmpflow-flush`, `cmpflow-recv<rank>`; a plugin that
// starts threads of its own may name them the same way.
#pragma once

#include <string>

#if defined(__linux__)
#include <pthread.h>
#endif

namespace cmpflow {

inline void name_this_thread(std::string name) noexcept {
#if defined(__linux__)
  if (name.size() > 15) name.resize(15);
  pthread_setname_np(pthread_self(), name.c_str());
#else
  (void)name;
#endif
}

}  // namespace cmpflow
