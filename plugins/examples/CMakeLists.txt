# plugins/examples: small domain-free nodes that show how plugins are written and that make a
# graph to try the framework with (cmpflow run graphs/examples/numbers.yaml).
cmpflow_add_plugin(examples SOURCES examples.cpp)
