// Node contracts: everything the framework knows about a node type without instantiating it —
// its name, doc, ports (value or stream, typed, optional or required) and params (typed, with
// defaults, ranges or choices, and docs). Graphs are checked, `inspect` is printed and the JSON
// Schema is generated from contracts alone.
//
// A node's settings are declared once: each param is bound to a field of the node's options
// struct, whose default member initialiser is the param's default, and the node reads the typed
// struct (ctx.options<Opts>()) instead of looking params up by name:
//
//   struct FitOptions {
//     int kernels = 15;
//     Space space = Space::kPosition;
//     std::array<double, 3> start{0.4, 0.3, 0.1};   // a list of exactly 3 numbers
//   };
//   Contract("primitives.FitWeights", "Fit RBF weights to trajectories")
//       .input("trajectory", "Trajectory", cmpflow::Port::kStream, "a demonstration")
//       .param("kernels", &FitOptions::kernels, 2, 200, "RBF kernels per dimension")
//       .param("space", &FitOptions::space, {{"position", Space::kPosition},
//                                            {"force", Space::kForce}}, "which weights")
//       .param("start", &FitOptions::start, "start point (m)")
//       .param("depth", field(&Opts::grasp, &Grasp::depth), 0.0, 0.1, "a nested field (m)");
//
//   void open(Context& ctx) override { opt_ = ctx.options<FitOptions>(); }
//
//   static cmpflow::Contract contract() {
//     return cmpflow::Contract("primitives.FitWeights", "Fit RBF weights to trajectories")
//         .input("trajectory", "Trajectory", cmpflow::Port::kStream, "a demonstration")
//         .output("weights", "Weights", cmpflow::Port::kStream, "its weights")
//         .param_int("kernels", 15, 2, 200, "RBF kernels per dimension")
//         .param_choice("space", "position", {"position", "force"}, "which weights")
//         .reentrant();
//   }
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <typeindex>
#include <utility>
#include <variant>
#include <vector>

namespace cmpflow {

class Params;

struct Port {
  enum Kind { kValue, kStream };
  std::string name;
  std::string type;  // a registered value type name
  Kind kind = kValue;
  bool optional = false;
  std::string doc;
};
const char* to_string(Port::Kind kind);

// A parameter value. Lists are lists of numbers (a camera pose, a set of sizes).
using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;
std::string to_string(const ParamValue& value);

struct Param {
  enum Kind { kBool, kInt, kFloat, kString, kChoice, kFloatList };
  std::string name;
  Kind kind = kString;
  std::optional<ParamValue> default_value;  // none: the param is required
  std::optional<double> min, max;           // for kInt, kFloat (and each element of kFloatList)
  std::vector<std::string> choices;         // for kChoice
  std::optional<std::size_t> length;        // for kFloatList: exactly this many numbers
  std::string doc;
  bool output_file = false;  // kString: a file the node writes, a relative path in its artifacts
};

// What is wrong with `path` as a file a node writes in its artifacts ("" if nothing): it must be
// relative, without "." or ".." components or empty ones, so it cannot leave the node's folder.
std::string output_file_problem(const std::string& path);
const char* to_string(Param::Kind kind);

// A field of an options struct O, possibly nested: `&O::x`, or field(&O::grasp, &Grasp::depth).
template <class O, class F>
struct FieldRef {
  std::function<F&(O&)> get;
};
template <class O, class F>
FieldRef<O, F> field(F O::*member) {
  return {[member](O& o) -> F& { return o.*member; }};
}
template <class O, class M, class F>
FieldRef<O, F> field(M O::*outer, F M::*inner) {
  return {[outer, inner](O& o) -> F& { return (o.*outer).*inner; }};
}

namespace detail {
template <class R>
struct FieldOf;
template <class O, class F>
struct FieldOf<F O::*> {
  using Owner = O;
  using Type = F;
  static FieldRef<O, F> ref(F O::*m) { return field(m); }
};
template <class O, class F>
struct FieldOf<FieldRef<O, F>> {
  using Owner = O;
  using Type = F;
  static FieldRef<O, F> ref(FieldRef<O, F> r) { return r; }
};
template <class T>
struct IsArray : std::false_type {};
template <std::size_t N>
struct IsArray<std::array<double, N>> : std::true_type {
  static constexpr std::size_t size = N;
};
template <class F>
constexpr bool kIsInt = std::is_integral_v<F> && !std::is_same_v<F, bool>;
// Reads a resolved value into a field (the resolver has checked kind, range and length).
template <class F>
void assign(F& out, const ParamValue& v) {
  if constexpr (std::is_same_v<F, bool>) {
    out = std::get<bool>(v);
  } else if constexpr (kIsInt<F>) {
    out = static_cast<F>(std::get<std::int64_t>(v));
  } else if constexpr (std::is_floating_point_v<F>) {
    out = std::holds_alternative<std::int64_t>(v) ? static_cast<F>(std::get<std::int64_t>(v))
                                                   : static_cast<F>(std::get<double>(v));
  } else if constexpr (std::is_same_v<F, std::string>) {
    out = std::get<std::string>(v);
  } else if constexpr (std::is_same_v<F, std::vector<double>>) {
    out = std::get<std::vector<double>>(v);
  } else {
    static_assert(IsArray<F>::value, "a bound param field is bool, integer, floating point, "
                                     "std::string, an enum (with choices), std::vector<double> "
                                     "or std::array<double, N>");
    const auto& list = std::get<std::vector<double>>(v);
    if (list.size() != out.size()) throw std::invalid_argument("wrong list length");
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = list[i];
  }
}
template <class F>
ParamValue to_value(const F& f) {
  if constexpr (std::is_same_v<F, bool>) {
    return ParamValue(f);
  } else if constexpr (kIsInt<F>) {
    return ParamValue(static_cast<std::int64_t>(f));
  } else if constexpr (std::is_floating_point_v<F>) {
    return ParamValue(static_cast<double>(f));
  } else if constexpr (std::is_same_v<F, std::string>) {
    return ParamValue(f);
  } else if constexpr (std::is_same_v<F, std::vector<double>>) {
    return ParamValue(f);
  } else {
    return ParamValue(std::vector<double>(f.begin(), f.end()));
  }
}
template <class F>
constexpr Param::Kind kind_of() {
  if constexpr (std::is_same_v<F, bool>) return Param::kBool;
  else if constexpr (kIsInt<F>) return Param::kInt;
  else if constexpr (std::is_floating_point_v<F>) return Param::kFloat;
  else if constexpr (std::is_same_v<F, std::string>) return Param::kString;
  else return Param::kFloatList;
}
}  // namespace detail

class Contract {
 public:
  Contract() = default;
  Contract(std::string type, std::string doc) : type_(std::move(type)), doc_(std::move(doc)) {}

  Contract& input(std::string name, std::string type, Port::Kind kind, std::string doc);
  Contract& optional_input(std::string name, std::string type, Port::Kind kind, std::string doc);
  Contract& output(std::string name, std::string type, Port::Kind kind, std::string doc);

  Contract& param_bool(std::string name, bool def, std::string doc);
  Contract& param_int(std::string name, std::int64_t def, std::int64_t min, std::int64_t max,
                      std::string doc);
  Contract& param_float(std::string name, double def, double min, double max, std::string doc);
  Contract& param_string(std::string name, std::string def, std::string doc);
  Contract& param_choice(std::string name, std::string def, std::vector<std::string> choices,
                         std::string doc);
  Contract& param_floats(std::string name, std::vector<double> def, std::string doc);
  Contract& param_required(std::string name, Param::Kind kind, std::string doc);

  // ---- params bound to the fields of one options struct (see the top of this file) ----
  // bool, string, std::vector<double> or std::array<double, N> (then exactly N numbers).
  template <class Ref>
  Contract& param(std::string name, Ref ref, std::string doc);
  // Integer or floating-point field in [min, max]; for a list, each element is.
  template <class Ref>
  Contract& param(std::string name, Ref ref, double min, double max, std::string doc);
  // A string field that must hold one of `choices`.
  template <class Ref>
    requires std::is_same_v<typename detail::FieldOf<Ref>::Type, std::string>
  Contract& param(std::string name, Ref ref, std::vector<std::string> choices, std::string doc);
  // An enum field, named in graphs by the strings of `choices`.
  template <class Ref>
    requires std::is_enum_v<typename detail::FieldOf<Ref>::Type>
  Contract& param(std::string name, Ref ref,
                  std::vector<std::pair<std::string, typename detail::FieldOf<Ref>::Type>> choices,
                  std::string doc);
  // The param added last has no default: a graph must set it.
  Contract& required();
  // The param added last (a string) names a file the node writes: `check` refuses absolute
  // paths and ones with "..", so a graph cannot make the node write outside its artifacts.
  Contract& output_file();

  // Fills an options struct from resolved params (Params::options<O>() calls this). Throws when
  // O is not the struct this contract binds.
  void apply_options(void* options, std::type_index type,
                     const std::vector<std::pair<std::string, ParamValue>>& values) const;
  bool binds_options() const { return options_type_.has_value(); }

  // Ticks of a reentrant node may run in parallel (process() must then be thread-safe).
  Contract& reentrant();
  // The node needs a thread of its own (e.g. a torch loop that owns its thread pool).
  Contract& own_thread();
  // Outputs must never be restored from the cache (a live robot, a clock).
  Contract& uncacheable();
  // The outputs depend on the run's thread count (ctx.threads()), e.g. a torch training whose
  // reductions split by thread: the count enters the node's cache key, so a run with other
  // --threads recomputes it instead of restoring another count's result.
  Contract& depends_on_threads();
  // A node without streams that trains one result on every rank at once (data-parallel): in a
  // run over many ranks every rank runs it, each on its share of the work, and ctx.communicator()
  // joins them (all-reduce of gradients, say); rank 0's outputs are the node's. Data-parallel
  // nodes run one at a time, in graph order, on every rank (their collectives pair up). Its
  // cache key records the number of ranks when above 1 (the sums' order depends on it).
  // `when` (optional) decides per node from its params (e.g. a `data_parallel` switch), so that
  // graphs that do not ask for it keep their results and keys.
  Contract& data_parallel(std::function<bool(const Params&)> when = {});
  // A typical wall time in seconds (e.g. a training's): a run over many ranks places the node
  // by it until the cache has recorded the node's own time (docs/distributed.md). 0: cheap.
  Contract& cost(double seconds);
  // Bump when the node's behaviour changes: invalidates cached outputs.
  Contract& version(int v);
  // What else the outputs depend on, beyond the params, the inputs, the seed and the plugin's
  // build: e.g. the content of a data file that a param names. Called with the node's resolved
  // params when cache keys are computed; the returned text (a digest, say) enters the key, so
  // editing the file invalidates the node's entries and everything downstream. An exception
  // thrown here (the file is missing) is reported as the node's error before anything runs.
  using Fingerprint = std::function<std::string(const Params&)>;
  Contract& fingerprint(Fingerprint f);

  const std::string& type() const { return type_; }
  const std::string& doc() const { return doc_; }
  const std::vector<Port>& inputs() const { return inputs_; }
  const std::vector<Port>& outputs() const { return outputs_; }
  const std::vector<Param>& params() const { return params_; }
  bool is_reentrant() const { return reentrant_; }
  bool needs_own_thread() const { return own_thread_; }
  bool is_cacheable() const { return cacheable_; }
  bool threads_matter() const { return threads_matter_; }
  int node_version() const { return version_; }
  double declared_cost() const { return cost_; }
  bool runs_data_parallel(const Params& params) const {
    return data_parallel_ && (!data_parallel_when_ || data_parallel_when_(params));
  }
  const Fingerprint& fingerprint_fn() const { return fingerprint_; }

  const Port* find_input(const std::string& name) const;
  const Port* find_output(const std::string& name) const;
  const Param* find_param(const std::string& name) const;
  bool has_stream_input() const;
  bool has_stream_output() const;

 private:
  Contract& add_param(Param p);
  template <class O, class F>
  Contract& bind(Param p, FieldRef<O, F> ref,
                 std::function<void(F&, const ParamValue&)> assign);
  void set_options_type(std::type_index type, const char* name);

  struct Binder {
    std::string param;
    std::function<void(void*, const ParamValue&)> assign;
  };
  std::string type_, doc_;
  std::optional<std::type_index> options_type_;
  std::vector<Binder> binders_;
  std::vector<Port> inputs_, outputs_;
  std::vector<Param> params_;
  bool reentrant_ = false, own_thread_ = false, cacheable_ = true, threads_matter_ = false;
  int version_ = 1;
  double cost_ = 0;
  bool data_parallel_ = false;
  std::function<bool(const Params&)> data_parallel_when_;
  Fingerprint fingerprint_;
};

// ---- bound params: implementation ----

template <class O, class F>
Contract& Contract::bind(Param p, FieldRef<O, F> ref,
                         std::function<void(F&, const ParamValue&)> assign) {
  set_options_type(std::type_index(typeid(O)), typeid(O).name());
  if constexpr (!std::is_enum_v<F>) {  // an enum's default is named by the caller
    O defaults{};
    p.default_value = detail::to_value(ref.get(defaults));
    if constexpr (std::is_same_v<F, std::string>) {
      if (p.kind == Param::kChoice &&
          std::find(p.choices.begin(), p.choices.end(), ref.get(defaults)) == p.choices.end()) {
        throw std::logic_error("param '" + p.name + "': the options struct's default '" +
                               ref.get(defaults) + "' is not among its choices");
      }
    }
  }
  binders_.push_back({p.name, [ref, assign](void* o, const ParamValue& v) {
                        assign(ref.get(*static_cast<O*>(o)), v);
                      }});
  return add_param(std::move(p));
}

template <class Ref>
Contract& Contract::param(std::string name, Ref r, std::string doc) {
  using F = typename detail::FieldOf<Ref>::Type;
  static_assert(!detail::kIsInt<F> && !std::is_floating_point_v<F>,
                "a numeric param needs its range: param(name, field, min, max, doc)");
  static_assert(!std::is_enum_v<F>, "an enum param needs its choices");
  Param p{std::move(name), detail::kind_of<F>(), std::nullopt, {}, {}, {}, {}, std::move(doc)};
  if constexpr (detail::IsArray<F>::value) p.length = detail::IsArray<F>::size;
  return bind(std::move(p), detail::FieldOf<Ref>::ref(r),
              std::function<void(F&, const ParamValue&)>(&detail::assign<F>));
}

template <class Ref>
Contract& Contract::param(std::string name, Ref r, double min, double max, std::string doc) {
  using F = typename detail::FieldOf<Ref>::Type;
  static_assert(detail::kIsInt<F> || std::is_floating_point_v<F> || detail::IsArray<F>::value ||
                    std::is_same_v<F, std::vector<double>>,
                "a range is for numbers and lists of numbers");
  if constexpr (detail::kIsInt<F>) {  // the range must fit the field
    min = std::max(min, static_cast<double>(std::numeric_limits<F>::lowest()));
    max = std::min(max, static_cast<double>(std::numeric_limits<F>::max()));
  }
  Param p{std::move(name), detail::kind_of<F>(), std::nullopt, min, max, {}, {}, std::move(doc)};
  if constexpr (detail::IsArray<F>::value) p.length = detail::IsArray<F>::size;
  return bind(std::move(p), detail::FieldOf<Ref>::ref(r),
              std::function<void(F&, const ParamValue&)>(&detail::assign<F>));
}

template <class Ref>
  requires std::is_same_v<typename detail::FieldOf<Ref>::Type, std::string>
Contract& Contract::param(std::string name, Ref r, std::vector<std::string> choices,
                          std::string doc) {
  Param p{std::move(name), Param::kChoice, std::nullopt, {}, {}, std::move(choices), {},
          std::move(doc)};
  return bind(std::move(p), detail::FieldOf<Ref>::ref(r),
              std::function<void(std::string&, const ParamValue&)>(&detail::assign<std::string>));
}

template <class Ref>
  requires std::is_enum_v<typename detail::FieldOf<Ref>::Type>
Contract& Contract::param(
    std::string name, Ref r,
    std::vector<std::pair<std::string, typename detail::FieldOf<Ref>::Type>> choices,
    std::string doc) {
  using E = typename detail::FieldOf<Ref>::Type;
  const FieldRef<typename detail::FieldOf<Ref>::Owner, E> ref = detail::FieldOf<Ref>::ref(r);
  Param p{std::move(name), Param::kChoice, std::nullopt, {}, {}, {}, {}, std::move(doc)};
  typename detail::FieldOf<Ref>::Owner defaults{};
  for (const auto& [text, value] : choices) {
    p.choices.push_back(text);
    if (value == ref.get(defaults)) p.default_value = ParamValue(text);
  }
  if (!p.default_value) {
    throw std::logic_error("param '" + p.name + "': the options struct's default is not among "
                           "its choices");
  }
  auto assign = [choices](E& out, const ParamValue& v) {
    const std::string& text = std::get<std::string>(v);
    for (const auto& [t, value] : choices) {
      if (t == text) {
        out = value;
        return;
      }
    }
    throw std::invalid_argument("'" + text + "' is not a choice");
  };
  return bind(std::move(p), ref, std::function<void(E&, const ParamValue&)>(assign));
}

}  // namespace cmpflow
