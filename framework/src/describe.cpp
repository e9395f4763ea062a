#include "cmpflow/describe.hpp"

#include <sstream>

namespace cmpflow {

namespace {
std::string port_line(const Port& p) {
  return "  " + p.name + "  (" + to_string(p.kind) + " of " + p.type + (p.optional ? ", optional" : "") +
         ")  " + p.doc + "\n";
}

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (c == '\n') {
      o += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      o += ' ';
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string json_num(double x) { return to_string(ParamValue(x)); }

// A param's schema. Values may always be a "${arg}" string, resolved before checking.
std::string param_schema(const Param& p) {
  std::string t;
  const std::string arg_ref = "{\"type\": \"string\", \"pattern\": \"\\\\$\\\\{\"}";
  switch (p.kind) {
    case Param::kBool: t = "{\"type\": \"boolean\"}"; break;
    case Param::kInt:
    case Param::kFloat: {
      t = std::string("{\"type\": \"") + (p.kind == Param::kInt ? "integer" : "number") + "\"";
      if (p.min) t += ", \"minimum\": " + json_num(*p.min);
      if (p.max) t += ", \"maximum\": " + json_num(*p.max);
      t += "}";
      break;
    }
    case Param::kString: t = "{\"type\": \"string\"}"; break;
    case Param::kChoice: {
      t = "{\"enum\": [";
      for (std::size_t i = 0; i < p.choices.size(); ++i) t += (i ? ", " : "") + json_str(p.choices[i]);
      t += "]}";
      break;
    }
    case Param::kFloatList: {
      t = "{\"type\": \"array\", \"items\": {\"anyOf\": [{\"type\": \"number\"";
      if (p.min) t += ", \"minimum\": " + json_num(*p.min);
      if (p.max) t += ", \"maximum\": " + json_num(*p.max);
      t += "}, " + arg_ref + "]}";
      if (p.length) {
        t += ", \"minItems\": " + std::to_string(*p.length) + ", \"maxItems\": " +
             std::to_string(*p.length);
      }
      t += "}";
      break;
    }
  }
  std::string doc = p.doc;
  if (p.default_value) doc += " (default " + to_string(*p.default_value) + ")";
  return "{\"description\": " + json_str(doc) + ", \"anyOf\": [" + t + ", " + arg_ref + ", {\"type\": \"null\"}]}";
}
}  // namespace

std::string describe_registry(const Registry& registry) {
  std::ostringstream s;
  s << "Plugins:\n";
  for (const auto& p : registry.plugins()) {
    s << "  " << p->name << " " << p->version;
    if (!p->file.empty()) s << "  (" << p->file.string() << ")";
    s << "\n";
  }
  s << "\nNode types:\n";
  for (const auto& name : registry.node_type_names()) {
    const NodeType* t = registry.find_node(name);
    s << "  " << name << "  " << t->contract.doc() << "\n";
  }
  s << "\nValue types:\n";
  for (const auto& name : registry.type_names()) {
    const TypeInfo* t = registry.find_type(name);
    s << "  " << name << "  " << t->doc << (t->serializable() ? "" : "  [not cacheable]") << "  ("
      << t->owner << ")\n";
  }
  return s.str();
}

std::string describe_node_type(const NodeType& type) {
  const Contract& c = type.contract;
  std::ostringstream s;
  s << c.type() << "  " << c.doc() << "\n";
  s << "  plugin: " << (type.plugin ? type.plugin->name + " " + type.plugin->version : "?")
    << "   version: " << c.node_version() << "\n";
  if (type.plugin != nullptr && !type.plugin->file.empty()) {
    s << "  file: " << type.plugin->file.string() << "\n";
  }
  if (type.plugin != nullptr && !type.plugin->compiler.empty()) {
    s << "  compiler: " << type.plugin->compiler << "\n";
  }
  std::string traits;
  if (c.is_reentrant()) traits += " reentrant";
  if (c.needs_own_thread()) traits += " own-thread";
  if (!c.is_cacheable()) traits += " uncacheable";
  if (!traits.empty()) s << "  traits:" << traits << "\n";
  s << "\nInputs:\n";
  if (c.inputs().empty()) s << "  (none)\n";
  for (const auto& p : c.inputs()) s << port_line(p);
  s << "\nOutputs:\n";
  if (c.outputs().empty()) s << "  (none)\n";
  for (const auto& p : c.outputs()) s << port_line(p);
  s << "\nParams:\n";
  if (c.params().empty()) s << "  (none)\n";
  for (const auto& p : c.params()) {
    s << "  " << p.name << "  (" << to_string(p.kind);
    if (p.length) s << " of " << *p.length;
    if (p.default_value) {
      s << ", default " << to_string(*p.default_value);
    } else {
      s << ", required";
    }
    if (p.min || p.max) {
      auto num = [&](double x) {
        return p.kind == Param::kInt ? std::to_string(static_cast<long long>(x))
                                     : to_string(ParamValue(x));
      };
      s << ", range [" << (p.min ? num(*p.min) : "-inf") << ", " << (p.max ? num(*p.max) : "inf")
        << "]";
    }
    if (!p.choices.empty()) {
      s << ", one of";
      for (const auto& ch : p.choices) s << " " << ch;
    }
    s << ")  " << p.doc << "\n";
  }
  return s.str();
}

std::string to_dot(const ResolvedGraph& g) {
  std::ostringstream s;
  s << "digraph \"" << g.name << "\" {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n";
  for (const auto& n : g.nodes) {
    s << "  \"" << n.id << "\" [label=\"" << n.id << "\\n" << n.contract().type() << "\"];\n";
  }
  for (const auto& n : g.nodes) {
    for (const auto& in : n.inputs) {
      s << "  \"" << g.nodes[in.producer].id << "\" -> \"" << n.id << "\" [label=\""
        << in.out_port->name << " → " << in.port->name << "\""
        << (in.out_port->kind == Port::kStream ? ", style=bold" : "") << "];\n";
    }
  }
  s << "}\n";
  return s.str();
}

std::string graph_json_schema(const Registry& registry) {
  // A node's `threads:`: an integer, a "${arg}", or ~ (an overlay drops it).
  const std::string threads_schema =
      "{\"description\": \"threads the node may use, at most --threads (own_thread or "
      "depends_on_threads nodes only)\", \"anyOf\": [{\"type\": \"integer\", \"minimum\": 1, "
      "\"maximum\": " +
      std::to_string(kMaxNodeThreads) +
      "}, {\"type\": \"string\", \"pattern\": \"\\\\$\\\\{\"}, {\"type\": \"null\"}]}";
  const auto names = registry.node_type_names();
  std::string type_enum;
  for (std::size_t k = 0; k < names.size(); ++k) type_enum += (k ? ", " : "") + json_str(names[k]);
  std::ostringstream s;
  s << "{\n  \"$schema\": \"http://json-schema.org/draft-07/schema#\",\n"
    << "  \"title\": \"cmpflow graph file, format version " << kGraphFormatVersion << "\",\n"
    << "  \"type\": \"object\",\n  \"additionalProperties\": false,\n"
    << "  \"required\": [\"cmpflow\"],\n  \"properties\": {\n"
    << "    \"cmpflow\": {\"const\": " << kGraphFormatVersion << ", \"description\": \"format version\"},\n"
    << "    \"name\": {\"type\": \"string\", \"description\": \"names the run directory\"},\n"
    << "    \"doc\": {\"type\": \"string\"},\n"
    << "    \"seed\": {\"type\": \"integer\", \"minimum\": 0},\n"
    << "    \"extends\": {\"type\": \"string\", \"description\": \"a graph file this one overlays\"},\n"
    << "    \"include\": {\"type\": \"array\", \"items\": {\"type\": \"string\"}, "
       "\"description\": \"fragments (args and nodes) merged before this file's own\"},\n"
    << "    \"remove\": {\"type\": \"array\", \"items\": {\"type\": \"string\"}},\n"
    << "    \"args\": {\"type\": \"object\", \"additionalProperties\": {\"type\": [\"string\", \"number\", \"boolean\"]}},\n"
    << "    \"outputs\": {\"type\": \"object\", \"additionalProperties\": {\"$ref\": \"#/definitions/portRef\"}},\n"
    << "    \"nodes\": {\"type\": \"object\", \"additionalProperties\": {\"$ref\": \"#/definitions/node\"}}\n"
    << "  },\n  \"definitions\": {\n"
    << "    \"portRef\": {\"anyOf\": [{\"type\": \"string\", \"pattern\": \"^[^.]+\\\\.[^.]+$\"}, {\"type\": \"null\"}]},\n"
    << "    \"node\": {\n      \"type\": \"object\",\n"
    << "      \"properties\": {\"type\": {\"description\": \"the node type (omitted in an overlay "
       "node, which overrides the params of a node of the graph it extends)\", \"enum\": ["
    << type_enum << "]}, \"doc\": {\"type\": \"string\"}, "
       "\"params\": {\"type\": [\"object\", \"null\"]}, \"inputs\": {\"type\": [\"object\", \"null\"]}, "
       "\"threads\": "
    << threads_schema << "},\n"
    << "      \"additionalProperties\": false,\n      \"allOf\": [\n";
  for (std::size_t k = 0; k < names.size(); ++k) {
    const Contract& c = registry.find_node(names[k])->contract;
    s << "        {\"if\": {\"properties\": {\"type\": {\"const\": " << json_str(c.type())
      << "}}, \"required\": [\"type\"]}, \"then\": {\"description\": " << json_str(c.doc())
      << ", \"properties\": {\n          \"params\": {\"type\": [\"object\", \"null\"], "
         "\"additionalProperties\": false, \"properties\": {";
    for (std::size_t i = 0; i < c.params().size(); ++i) {
      s << (i ? ",\n" : "\n") << "            " << json_str(c.params()[i].name) << ": "
        << param_schema(c.params()[i]);
    }
    s << "}},\n          \"inputs\": {\"type\": [\"object\", \"null\"], \"additionalProperties\": "
         "false, \"properties\": {";
    for (std::size_t i = 0; i < c.inputs().size(); ++i) {
      const Port& p = c.inputs()[i];
      s << (i ? ", " : "") << json_str(p.name) << ": {\"description\": "
        << json_str(std::string(to_string(p.kind)) + " of " + p.type + ": " + p.doc)
        << ", \"allOf\": [{\"$ref\": \"#/definitions/portRef\"}]}";
    }
    s << "}}}}}" << (k + 1 < names.size() ? "," : "") << "\n";
  }
  s << "      ]\n    }\n  }\n}\n";
  return s.str();
}

}  // namespace cmpflow
