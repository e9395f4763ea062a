// Plugins the loader must refuse (and one it must accept: OTHER_COMPILER). Each is compiled into its own directory with one of the
// macros below defined.
#include <cmpflow/plugin.hpp>

#if defined(CMPFLOW_TEST_BAD_ABI)
namespace {
void register_nothing(cmpflow::Registrar&) {}
}  // namespace
extern "C" __attribute__((visibility("default"))) const cmpflow::PluginDescriptor*
cmpflow_plugin_entry() {
  static const cmpflow::PluginDescriptor d{cmpflow::kAbiMajor + 1, 0, "future", "9.9",
                                           CMPFLOW_COMPILER_ID, &register_nothing};
  return &d;
}
#elif defined(CMPFLOW_TEST_OTHER_STDLIB)
// Built (it says) against libc++: objects of another standard library cannot cross to the framework.
namespace {
void register_nothing(cmpflow::Registrar&) {}
}  // namespace
extern "C" __attribute__((visibility("default"))) const cmpflow::PluginDescriptor*
cmpflow_plugin_entry() {
  static const cmpflow::PluginDescriptor d{cmpflow::kAbiMajor, cmpflow::kAbiMinor, "libcxx", "1.0",
                                           "clang-14/libc++-14000", &register_nothing};
  return &d;
}
#elif defined(CMPFLOW_TEST_NO_ENTRY)
extern "C" __attribute__((visibility("default"))) int not_a_plugin() { return 42; }
#elif defined(CMPFLOW_TEST_DUPLICATE)
namespace {
class Const : public cmpflow::Node {
 public:
  static cmpflow::Contract contract() {
    return cmpflow::Contract("test.Const", "the same name as the test plugin's");
  }
  void process(cmpflow::Context&) override {}
};
}  // namespace
CMPFLOW_PLUGIN("duplicate", "1.0.0", r) { r.add_node<Const>(); }
#elif defined(CMPFLOW_TEST_OTHER_COMPILER)
// Another compiler with the framework's standard library: accepted.
namespace {
class Other : public cmpflow::Node {
 public:
  static cmpflow::Contract contract() {
    return cmpflow::Contract("other.Node", "registered by a plugin of another compiler");
  }
  void process(cmpflow::Context&) override {}
};
void register_other(cmpflow::Registrar& r) { r.add_node<Other>(); }
}  // namespace
extern "C" __attribute__((visibility("default"))) const cmpflow::PluginDescriptor*
cmpflow_plugin_entry() {
  static const cmpflow::PluginDescriptor d{cmpflow::kAbiMajor, cmpflow::kAbiMinor, "othercc", "1.0",
                                           "othercc-3/" CMPFLOW_STDLIB_ID, &register_other};
  return &d;
}
#endif
