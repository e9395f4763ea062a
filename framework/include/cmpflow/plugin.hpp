// Writing a plugin: one shared library, one exported entry that returns a versioned descriptor
// and registers node types and value types.
//
//   #include <cmpflow/plugin.hpp>
//   class Hello : public cmpflow::Node { ... static cmpflow::Contract contract(); ... };
//   CMPFLOW_PLUGIN("hello", "1.0.0", registrar) { registrar.add_node<Hello>(); }
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cmpflow/archive.hpp"
#include "cmpflow/node.hpp"
#include "cmpflow/value.hpp"

namespace cmpflow {

// Framework ABI: a plugin built against another major, or a newer minor, is refused.
inline constexpr std::uint32_t kAbiMajor = 1;
inline constexpr std::uint32_t kAbiMinor = 2;  // 1: Registrar::add_environment; 2: Context::communicator

#define CMPFLOW_STR2(x) #x
#define CMPFLOW_STR(x) CMPFLOW_STR2(x)
// What a plugin and the framework must share: the C++ standard library (std::string,
// std::function and std::shared_ptr cross between them), by name, release and — for libstdc++ —
// the std::string ABI. The compiler may differ: g++ and clang++ building against the same
// libstdc++ make compatible plugins (docs/plugins.md, "The compiler rule").
#if defined(_LIBCPP_VERSION)
#define CMPFLOW_STDLIB_ID "libc++-" CMPFLOW_STR(_LIBCPP_VERSION)
#elif defined(_GLIBCXX_RELEASE)
#define CMPFLOW_STDLIB_ID \
  "libstdc++-" CMPFLOW_STR(_GLIBCXX_RELEASE) "/cxx11abi-" CMPFLOW_STR(_GLIBCXX_USE_CXX11_ABI)
#else
#define CMPFLOW_STDLIB_ID "unknown"
#endif
// "<compiler>-<major>/<standard library>": the descriptor's `compiler`. The loader compares the
// part after the first '/' (the standard library) and records the whole.
#if defined(__clang__)
#define CMPFLOW_COMPILER_ID "clang-" CMPFLOW_STR(__clang_major__) "/" CMPFLOW_STDLIB_ID
#elif defined(__GNUC__)
#define CMPFLOW_COMPILER_ID "gcc-" CMPFLOW_STR(__GNUC__) "/" CMPFLOW_STDLIB_ID
#else
#define CMPFLOW_COMPILER_ID "unknown/" CMPFLOW_STDLIB_ID
#endif

using NodeFactory = std::function<std::unique_ptr<Node>()>;

// One fact about what a plugin's libraries run on (e.g. {"blas", "OpenBLAS 0.3.21 (pthread)"}),
// recorded in every run's manifest under environment: <plugin>:. A non-empty `warning` is also
// printed at the start of the run (e.g. "torch's BLAS is the reference BLAS: 50x slower").
struct EnvironmentFact {
  std::string key;
  std::string value;
  std::string warning;
};
// Called once per run (after the plugins are loaded), never concurrently with the plugin's nodes.
using EnvironmentProbe = std::function<std::vector<EnvironmentFact>()>;

// Handed to a plugin's entry to register what it provides.
class Registrar {
 public:
  virtual ~Registrar() = default;

  template <class N>
  void add_node() {
    add_node(N::contract(), [] { return std::unique_ptr<Node>(new N()); });
  }
  virtual void add_node(Contract contract, NodeFactory factory) = 0;

  // A value type without a serializer: its outputs are never cached.
  template <class T>
  void add_type(std::string name, std::string doc) {
    TypeInfo t;
    t.name = std::move(name);
    t.doc = std::move(doc);
    t.cpp_name = typeid(T).name();
    add_type(std::move(t));
  }
  // A cacheable value type: save(const T&, OutArchive&), T load(InArchive&).
  template <class T, class Save, class Load>
  void add_type(std::string name, std::string doc, Save save, Load load) {
    TypeInfo t;
    t.name = std::move(name);
    t.doc = std::move(doc);
    t.cpp_name = typeid(T).name();
    t.save = [save](const void* p, OutArchive& a) { save(*static_cast<const T*>(p), a); };
    t.load = [load](InArchive& a) -> std::shared_ptr<const void> {
      return std::make_shared<const T>(load(a));
    };
    add_type(std::move(t));
  }
  virtual void add_type(TypeInfo type) = 0;

  // What this plugin's libraries run on, for the manifest (see EnvironmentFact).
  virtual void add_environment(EnvironmentProbe probe) = 0;
};

struct PluginDescriptor {
  std::uint32_t abi_major;
  std::uint32_t abi_minor;
  const char* name;
  const char* version;
  const char* compiler;
  void (*register_all)(Registrar&);
};

inline constexpr const char* kPluginEntrySymbol = "cmpflow_plugin_entry";

}  // namespace cmpflow

#define CMPFLOW_PLUGIN(NAME, VERSION, REGISTRAR)                                          \
  static void cmpflow_register_all_(::cmpflow::Registrar& REGISTRAR);                     \
  extern "C" __attribute__((visibility("default"))) const ::cmpflow::PluginDescriptor*    \
  cmpflow_plugin_entry() {                                                                \
    static const ::cmpflow::PluginDescriptor d{::cmpflow::kAbiMajor, ::cmpflow::kAbiMinor, \
                                               NAME, VERSION, CMPFLOW_COMPILER_ID,         \
                                               &cmpflow_register_all_};                    \
    return &d;                                                                             \
  }                                                                                        \
  static void cmpflow_register_all_(::cmpflow::Registrar& REGISTRAR)
