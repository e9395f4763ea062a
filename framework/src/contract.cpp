#include "cmpflow/contract.hpp"

#include <algorithm>
#include <cmath>

#include "cmpflow/error.hpp"
#include "cmpflow/node.hpp"
#include "yaml_out.hpp"

namespace cmpflow {

const char* to_string(Port::Kind kind) { return kind == Port::kValue ? "value" : "stream"; }

const char* to_string(Param::Kind kind) {
  switch (kind) {
    case Param::kBool: return "bool";
    case Param::kInt: return "int";
    case Param::kFloat: return "float";
    case Param::kString: return "string";
    case Param::kChoice: return "choice";
    case Param::kFloatList: return "float list";
  }
  return "?";
}

std::string to_string(const ParamValue& value) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      std::string r = detail::format_g(d, 17);
      if (std::isfinite(d) && r.find_first_of(".eE") == std::string::npos) r += ".0";
      return r;
    }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(const std::vector<double>& v) const {
      std::string r = "[";
      for (std::size_t i = 0; i < v.size(); ++i) r += (i ? ", " : "") + (*this)(v[i]);
      return r + "]";
    }
  };
  return std::visit(V{}, value);
}

Contract& Contract::input(std::string name, std::string type, Port::Kind kind, std::string doc) {
  inputs_.push_back({std::move(name), std::move(type), kind, false, std::move(doc)});
  return *this;
}
Contract& Contract::optional_input(std::string name, std::string type, Port::Kind kind,
                                   std::string doc) {
  inputs_.push_back({std::move(name), std::move(type), kind, true, std::move(doc)});
  return *this;
}
Contract& Contract::output(std::string name, std::string type, Port::Kind kind, std::string doc) {
  outputs_.push_back({std::move(name), std::move(type), kind, false, std::move(doc)});
  return *this;
}

Contract& Contract::add_param(Param p) {
  params_.push_back(std::move(p));
  return *this;
}
Contract& Contract::param_bool(std::string name, bool def, std::string doc) {
  return add_param({std::move(name), Param::kBool, ParamValue(def), {}, {}, {}, {}, std::move(doc)});
}
Contract& Contract::param_int(std::string name, std::int64_t def, std::int64_t min,
                              std::int64_t max, std::string doc) {
  return add_param({std::move(name), Param::kInt, ParamValue(def), static_cast<double>(min),
                    static_cast<double>(max), {}, {}, std::move(doc)});
}
Contract& Contract::param_float(std::string name, double def, double min, double max,
                                std::string doc) {
  return add_param({std::move(name), Param::kFloat, ParamValue(def), min, max, {}, {}, std::move(doc)});
}
Contract& Contract::param_string(std::string name, std::string def, std::string doc) {
  return add_param(
      {std::move(name), Param::kString, ParamValue(std::move(def)), {}, {}, {}, {}, std::move(doc)});
}
Contract& Contract::param_choice(std::string name, std::string def,
                                 std::vector<std::string> choices, std::string doc) {
  return add_param({std::move(name), Param::kChoice, ParamValue(std::move(def)), {}, {},
                    std::move(choices), {}, std::move(doc)});
}
Contract& Contract::param_floats(std::string name, std::vector<double> def, std::string doc) {
  return add_param(
      {std::move(name), Param::kFloatList, ParamValue(std::move(def)), {}, {}, {}, {}, std::move(doc)});
}
Contract& Contract::param_required(std::string name, Param::Kind kind, std::string doc) {
  return add_param({std::move(name), kind, std::nullopt, {}, {}, {}, {}, std::move(doc)});
}

std::string output_file_problem(const std::string& path) {
  if (path.empty()) return "is empty";
  if (path.front() == '/') return "must be relative (a file in the node's artifacts)";
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string part = path.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") {
      return "may not have an empty, '.' or '..' component (it must stay in the node's artifacts)";
    }
    if (part.find('\0') != std::string::npos) return "may not hold a NUL byte";
    start = end + 1;
  }
  return "";
}

Contract& Contract::output_file() {
  if (params_.empty() || params_.back().kind != Param::kString) {
    throw std::logic_error("output_file() follows a string param");
  }
  params_.back().output_file = true;
  return *this;
}

Contract& Contract::required() {
  if (params_.empty()) throw std::logic_error("required() follows the param it makes required");
  params_.back().default_value.reset();
  return *this;
}

void Contract::set_options_type(std::type_index type, const char* name) {
  if (options_type_ && *options_type_ != type) {
    throw std::logic_error("contract " + type_ + " binds params to two options structs (" +
                           options_type_->name() + " and " + name + "): one node, one struct");
  }
  options_type_ = type;
}

void Contract::apply_options(void* options, std::type_index type,
                             const std::vector<std::pair<std::string, ParamValue>>& values) const {
  if (!options_type_) {
    throw Error("node reads an options struct, but its contract (" + type_ +
                ") binds no params to one");
  }
  if (*options_type_ != type) {
    throw Error(std::string("node reads options as ") + type.name() + " but its contract (" +
                type_ + ") binds them to " + options_type_->name());
  }
  for (const Binder& b : binders_) {
    const ParamValue* v = nullptr;
    for (const auto& [n, value] : values) {
      if (n == b.param) v = &value;
    }
    if (v == nullptr) throw Error("param '" + b.param + "' has no value (a required param)");
    try {
      b.assign(options, *v);
    } catch (const std::exception& e) {
      throw Error("param '" + b.param + "' = " + to_string(*v) + " does not fit its field (" +
                  e.what() + ")");
    }
  }
}

Contract& Contract::reentrant() {
  reentrant_ = true;
  return *this;
}
Contract& Contract::own_thread() {
  own_thread_ = true;
  return *this;
}
Contract& Contract::uncacheable() {
  cacheable_ = false;
  return *this;
}
Contract& Contract::depends_on_threads() {
  threads_matter_ = true;
  return *this;
}
Contract& Contract::data_parallel(std::function<bool(const Params&)> when) {
  data_parallel_ = true;
  data_parallel_when_ = std::move(when);
  return *this;
}
Contract& Contract::cost(double seconds) {
  if (!(seconds >= 0) || seconds > 1e9) {
    throw Error(type_ + ": cost(" + std::to_string(seconds) + "): expected seconds in [0, 1e9]");
  }
  cost_ = seconds;
  return *this;
}
Contract& Contract::version(int v) {
  version_ = v;
  return *this;
}

Contract& Contract::fingerprint(Fingerprint f) {
  fingerprint_ = std::move(f);
  return *this;
}

namespace {
template <class T>
const T* find_named(const std::vector<T>& v, const std::string& name) {
  for (const auto& x : v)
    if (x.name == name) return &x;
  return nullptr;
}
}  // namespace

const Port* Contract::find_input(const std::string& name) const { return find_named(inputs_, name); }
const Port* Contract::find_output(const std::string& name) const {
  return find_named(outputs_, name);
}
const Param* Contract::find_param(const std::string& name) const {
  return find_named(params_, name);
}
bool Contract::has_stream_input() const {
  for (const auto& p : inputs_)
    if (p.kind == Port::kStream) return true;
  return false;
}
bool Contract::has_stream_output() const {
  for (const auto& p : outputs_)
    if (p.kind == Port::kStream) return true;
  return false;
}

// ---- Params ----

Params::Params(const Contract* contract, std::vector<std::pair<std::string, ParamValue>> values)
    : contract_(contract), values_(std::move(values)) {}

const ParamValue& Params::get(const std::string& name) const {
  for (const auto& [n, v] : values_)
    if (n == name) return v;
  std::vector<std::string> names;
  for (const auto& [n, v] : values_) names.push_back(n);
  throw Error("node reads param '" + name + "', which its contract" +
              (contract_ ? " (" + contract_->type() + ")" : std::string()) + " does not declare" +
              did_you_mean(name, names));
}

namespace {
template <class T>
const T& typed(const ParamValue& v, const std::string& name, const char* want) {
  if (const T* p = std::get_if<T>(&v)) return *p;
  throw Error("param '" + name + "' read as " + want + " but holds " + to_string(v));
}
}  // namespace

bool Params::get_bool(const std::string& name) const {
  return typed<bool>(get(name), name, "bool");
}
std::int64_t Params::get_int(const std::string& name) const {
  return typed<std::int64_t>(get(name), name, "int");
}
double Params::get_float(const std::string& name) const {
  const ParamValue& v = get(name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return typed<double>(v, name, "float");
}
const std::string& Params::get_string(const std::string& name) const {
  return typed<std::string>(get(name), name, "string");
}
const std::vector<double>& Params::get_floats(const std::string& name) const {
  return typed<std::vector<double>>(get(name), name, "float list");
}

}  // namespace cmpflow
