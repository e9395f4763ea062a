#include "cmpflow/value.hpp"

#include <cxxabi.h>

#include <cstdlib>

namespace cmpflow {

const std::string& Value::type_name() const {
  static const std::string kEmpty = "<empty>";
  return type_ == nullptr ? kEmpty : type_->name;
}

std::string Value::demangle(const char* mangled) {
  int status = 0;
  char* s = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string out = (status == 0 && s != nullptr) ? s : mangled;
  std::free(s);
  return out;
}

void Value::check_cpp_type(const TypeInfo& type, const char* cpp_name) {
  if (type.cpp_name != cpp_name) {
    throw Error("cannot make a value of type '" + type.name + "' (C++ " +
                demangle(type.cpp_name.c_str()) + ") from C++ " + demangle(cpp_name));
  }
}

}  // namespace cmpflow
