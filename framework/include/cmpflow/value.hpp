// Values: immutable, type-erased, shared handles with a registered type name. Large payloads
// (datasets, models) are small handle structs naming a file, never copies of the data.
#pragma once

#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <typeinfo>

#include "cmpflow/error.hpp"

namespace cmpflow {

class OutArchive;
class InArchive;

// What the framework knows about a value type. Registered once by the plugin that owns the type.
struct TypeInfo {
  std::string name;      // the name ports use, e.g. "Trajectory"
  std::string doc;       // one line
  std::string cpp_name;  // typeid(T).name(): compared as a string, safe across shared libraries
  std::string owner;     // plugin that registered it (filled by the registry)
  // Optional serializer. Without it, outputs of this type are never cached.
  std::function<void(const void* object, OutArchive& archive)> save;
  std::function<std::shared_ptr<const void>(InArchive& archive)> load;

  bool serializable() const { return static_cast<bool>(save) && static_cast<bool>(load); }
};

class Value {
 public:
  Value() = default;

  // Wraps `object` as a value of the registered type `type` (whose C++ type must be T).
  template <class T>
  static Value make(T object, const TypeInfo& type) {
    check_cpp_type(type, typeid(T).name());
    return Value(std::make_shared<const T>(std::move(object)), &type);
  }
  static Value from_shared(std::shared_ptr<const void> data, const TypeInfo& type) {
    return Value(std::move(data), &type);
  }

  bool empty() const { return data_ == nullptr; }
  const std::string& type_name() const;
  const TypeInfo* type() const { return type_; }
  const void* raw() const { return data_.get(); }

  // The held object; throws Error naming both types when T is not the held type.
  template <class T>
  const T& get() const {
    if (data_ == nullptr) throw Error("empty value read as " + demangle(typeid(T).name()));
    if (std::strcmp(type_->cpp_name.c_str(), typeid(T).name()) != 0) {
      throw Error("value of type '" + type_->name + "' read as C++ type " +
                  demangle(typeid(T).name()));
    }
    return *static_cast<const T*>(data_.get());
  }

  static std::string demangle(const char* mangled);

 private:
  Value(std::shared_ptr<const void> data, const TypeInfo* type)
      : data_(std::move(data)), type_(type) {}
  static void check_cpp_type(const TypeInfo& type, const char* cpp_name);

  std::shared_ptr<const void> data_;
  const TypeInfo* type_ = nullptr;
};

}  // namespace cmpflow
