// A complete cmpflow plugin: one node type that greets. Build it as plugins/hello/ with
//   cmpflow_add_plugin(hello SOURCES hello.cpp)
// then: cmpflow inspect hello.Greet; cmpflow run hello.yaml
#include <cmpflow/plugin.hpp>

namespace hello {

struct Options {  // the node's settings: each default is written once, here
  int times = 1;
  std::string style = "plain";
};

class Greet : public cmpflow::Node {
 public:
  // The contract: what the node takes and gives, readable without the body.
  static cmpflow::Contract contract() {
    return cmpflow::Contract("hello.Greet", "Greets someone, a given number of times")
        .optional_input("name", "String", cmpflow::Port::kValue, "who (default: world)")
        .output("greeting", "String", cmpflow::Port::kValue, "the greeting")
        .param("times", &Options::times, 1, 10, "how many times to say hello")
        .param("style", &Options::style, {"plain", "loud"}, "how to say it");
  }

  void process(cmpflow::Context& ctx) override {
    const Options opt = ctx.options<Options>();
    const std::string who = ctx.has_input("name") ? ctx.in<std::string>("name") : "world";
    std::string text;
    for (int i = 0; i < opt.times; ++i) text += "hello " + who + "! ";
    if (opt.style == "loud") {
      for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    ctx.log(text);
    ctx.out<std::string>("greeting", text);
  }
};

}  // namespace hello

CMPFLOW_PLUGIN("hello", "1.0.0", registrar) { registrar.add_node<hello::Greet>(); }
