// Fuzzes the cache entry reader (framework/src/cache.hpp, read_entry: meta.yaml checked, every
// file's digest verified, each output's archive loaded by its type's serializer) on an entry
// directory made from the input. Input parts:
//   0: the outputs, one line each, "<Type> value" or "<Type> stream" (Type: a registered type:
//      the framework's Int, Float, String, Bool, plugins/common's types); a line "fix" makes the
//      harness rewrite meta.yaml's `files:` to the files' real digests, so that the fuzzer gets
//      past the digest check into the archives;
//   1: meta.yaml;  2, 3, ...: out_0.bin, out_1.bin, ...
#include <yaml-cpp/yaml.h>

#include <cmpflow/contract.hpp>
#include <cmpflow/dataset/register.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/registry.hpp>
#include <cmpflow/report/register.hpp>
#include <cmpflow/report/table.hpp>
#include <cmpflow/types/camera.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/register.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>

#include "cache.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;
using cmpflow::Port;
using cmpflow::cache::Output;

namespace {

cmpflow::Registry* registry = nullptr;
fs::path cache_dir;
const std::string kKey(64, 'a');

std::vector<Port> parse_ports(std::string_view header, bool& fix) {
  std::vector<Port> ports;
  std::istringstream lines{std::string(header)};
  for (std::string line; std::getline(lines, line) && ports.size() < 4;) {
    if (line == "fix") {
      fix = true;
      continue;
    }
    const auto sp = line.find(' ');
    if (sp == std::string::npos) continue;
    Port p;
    p.name = "out" + std::to_string(ports.size());
    p.type = line.substr(0, sp);
    p.kind = line.substr(sp + 1) == "stream" ? Port::kStream : Port::kValue;
    const cmpflow::TypeInfo* t = registry->find_type(p.type);
    if (t == nullptr || !t->serializable()) continue;  // read_entry's callers never pass those
    ports.push_back(p);
  }
  return ports;
}

// meta.yaml with `files:` set to what the entry directory really holds.
std::string with_real_digests(std::string_view meta, const fs::path& dir) {
  try {
    YAML::Node m = YAML::Load(std::string(meta));
    if (!m.IsMap()) return std::string(meta);
    YAML::Node files(YAML::NodeType::Map);
    for (const auto& f : fs::recursive_directory_iterator(dir)) {
      if (!f.is_regular_file() || f.path().filename() == "meta.yaml") continue;
      files[fs::relative(f.path(), dir).generic_string()] =
          std::to_string(f.file_size()) + " " + cmpflow::sha256_file(f.path());
    }
    m["files"] = files;
    YAML::Emitter e;
    e << m;
    return e.c_str();
  } catch (const YAML::Exception&) {
    return std::string(meta);
  }
}

Port port(const std::string& name, const std::string& type, Port::Kind kind = Port::kValue) {
  Port p;
  p.name = name;
  p.type = type;
  p.kind = kind;
  return p;
}

// Seeds: entries written by the cache's own writer, for values of several types.
void emit_seeds() {
  using namespace cmpflow::common;
  struct Case {
    std::string name;
    std::vector<std::pair<Port, std::vector<cmpflow::Value>>> outputs;
  };
  const auto& r = *registry;
  Trajectory traj;
  traj.phase = Eigen::VectorXd::LinSpaced(4, 0, 1);
  traj.positions = Eigen::MatrixXd::Random(4, 3);
  Table table("t", {"a", "b"});
  std::vector<Case> cases = {
      {"int", {{port("out0", "Int"), {r.make<std::int64_t>("Int", 42)}}}},
      {"strings",
       {{port("out0", "String", Port::kStream), {r.make<std::string>("String", "ab"), r.make<std::string>("String", "")}},
        {port("out1", "Float"), {r.make<double>("Float", 0.5)}}}},
      {"camera", {{port("out0", "Camera"), {r.make<Camera>("Camera", Camera::look_at({0.3, 0.3, 0.6},
                      {0.65, 0.3, -0.155}, {1, 0, 0}, 60, 12, 8))}}}},
      {"scene", {{port("out0", "Scene", Port::kStream), {r.make<Scene>("Scene", Scene{})}}}},
      {"trajectory", {{port("out0", "Trajectory"), {r.make<Trajectory>("Trajectory", traj)}}}},
      {"goal", {{port("out0", "Goal"), {r.make<Goal>("Goal", Goal{})}}}},
      {"task", {{port("out0", "Task"), {r.make<Task>("Task", Task{})}}}},
      {"table", {{port("out0", "Table"), {r.make<Table>("Table", table)}}}},
  };
  for (const auto& c : cases) {
    cmpflow::Contract contract("fuzz.Node", "writes the seed");
    std::vector<Output> outs;
    std::string header;
    std::int64_t ticks = -1;
    for (const auto& [port, values] : c.outputs) {
      contract.output(port.name, port.type, port.kind, "an output");
      header += port.type + (port.kind == Port::kStream ? " stream\n" : " value\n");
      if (port.kind == Port::kStream) ticks = static_cast<std::int64_t>(values.size());
    }
    for (std::size_t i = 0; i < c.outputs.size(); ++i) {
      Output o;
      o.port = &contract.outputs()[i];
      if (o.port->kind == Port::kStream) o.packets = c.outputs[i].second;
      else o.value = c.outputs[i].second.front();
      outs.push_back(o);
    }
    const fs::path seeds = cmpflow::fuzz::scratch() / "seeds";
    const std::string key(64, 'b');
    cmpflow::cache::write_entry(seeds, key, "node", contract, ticks, outs, true);
    const fs::path dir = cmpflow::cache::entry_dir(seeds, key);
    std::vector<std::string> parts = {header, cmpflow::fuzz::read_file(dir / "meta.yaml")};
    for (std::size_t i = 0; i < outs.size(); ++i) {
      parts.push_back(cmpflow::fuzz::read_file(dir / ("out_" + std::to_string(i) + ".bin")));
    }
    cmpflow::fuzz::emit_seed("entry-" + c.name, cmpflow::fuzz::join_parts(parts));
    parts[0] = "fix\n" + header;
    cmpflow::fuzz::emit_seed("entry-fix-" + c.name, cmpflow::fuzz::join_parts(parts));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  registry = new cmpflow::Registry;
  registry->register_in_process("common", [](cmpflow::Registrar& r) {
    cmpflow::common::register_types(r);
    cmpflow::common::register_dataset_type(r);
    cmpflow::common::register_table_type(r);
  });
  cache_dir = cmpflow::fuzz::scratch() / "cache";
  emit_seeds();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts =
      cmpflow::fuzz::split_parts(std::string_view(reinterpret_cast<const char*>(data), size));
  if (parts.size() < 2) return -1;  // not an entry: not worth keeping in the corpus
  bool fix = false;
  const std::vector<Port> ports = parse_ports(parts[0], fix);
  const fs::path dir = cmpflow::cache::entry_dir(cache_dir, kKey);
  fs::remove_all(cache_dir);
  fs::create_directories(dir);
  for (std::size_t i = 2; i < parts.size() && i < 6; ++i) {
    cmpflow::fuzz::write_file(dir / ("out_" + std::to_string(i - 2) + ".bin"), parts[i]);
  }
  cmpflow::fuzz::write_file(dir / "meta.yaml", fix ? with_real_digests(parts[1], dir) : parts[1]);
  std::vector<Output> outputs(ports.size());
  for (std::size_t i = 0; i < ports.size(); ++i) outputs[i].port = &ports[i];
  cmpflow::fuzz::expect_only_errors(
      [&] { cmpflow::cache::read_entry(cache_dir, kKey, *registry, "node", outputs); });
  return 0;
}
