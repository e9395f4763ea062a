// A checkpoint as files Python reads (model_export.hpp's export_model): the module's tensors as a
// pickled dict (torch::pickle_save, which Python's torch.load reads) and its config as JSON.
#include "model_export.hpp"

#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <cstdio>
#include <sstream>

#include "cmpflow/learning/networks.hpp"

namespace cmpflow::learning {
namespace fs = std::filesystem;

namespace {

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

// The network's shape with JSON types (numbers and booleans), for the Python loader.
std::string net_json(const NetConfig& c) {
  std::ostringstream o;
  o << "{\"kind\": " << json_string(c.kind) << ", \"width\": " << c.width
    << ", \"height\": " << c.height << ", \"channels\": " << c.channels
    << ", \"spatial_softmax\": " << (c.spatial_softmax ? "true" : "false")
    << ", \"task_fusion\": " << json_string(c.task_fusion) << ", \"hidden\": " << c.hidden
    << ", \"latent\": " << c.latent
    << ", \"learned_prior\": " << (c.learned_prior ? "true" : "false")
    << ", \"num_classes\": " << c.num_classes << ", \"weight_dim\": " << c.weight_dim << "}";
  return o.str();
}

std::string shape_json(const torch::Tensor& t) {
  std::string s = "[";
  for (std::int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

}  // namespace

fs::path find_checkpoint(const fs::path& source) {
  std::error_code ec;
  if (!fs::exists(source, ec)) {
    throw Error("export model: " + source.string() +
                " does not exist; give a model.pt, a run directory's node folder (RUN_DIR/NODE) "
                "or a cache entry");
  }
  if (fs::is_regular_file(source, ec)) return source;
  if (fs::is_regular_file(source / "model.pt", ec)) return source / "model.pt";
  std::vector<fs::path> found;  // a cache entry: out_<i>.files/model.pt
  for (const auto& e : fs::directory_iterator(source, ec)) {
    if (e.is_directory() && fs::is_regular_file(e.path() / "model.pt", ec)) {
      found.push_back(e.path() / "model.pt");
    }
  }
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    throw Error("export model: " + source.string() +
                " holds no model (no model.pt in it nor in an out_*.files folder of a cache "
                "entry); is it a training node's output?");
  }
  throw Error("export model: " + source.string() + " holds " + std::to_string(found.size()) +
              " models; name the model.pt to export");
}

ModelExport export_model(const fs::path& checkpoint, const fs::path& out_dir) {
  std::map<std::string, std::string> config;
  Network net = load_checkpoint(checkpoint, &config);
  c10::Dict<std::string, at::Tensor> tensors;
  std::string shapes;
  auto add = [&](const std::string& name, const torch::Tensor& t) {
    tensors.insert(name, t.detach().to(torch::kCPU).contiguous().clone());
    shapes += std::string(shapes.empty() ? "" : ", ") + json_string(name) + ": " + shape_json(t);
  };
  for (const auto& p : net.module().named_parameters()) add(p.key(), p.value());
  for (const auto& b : net.module().named_buffers()) add(b.key(), b.value());
  const std::vector<char> bytes = torch::pickle_save(c10::IValue(tensors));

  std::string entries;
  for (const auto& [k, v] : config) {
    entries += std::string(entries.empty() ? "" : ", ") + json_string(k) + ": " + json_string(v);
  }
  std::ostringstream json;
  json << "{\n  \"format\": " << json_string(kModelExportFormat)
       << ",\n  \"version\": " << kModelExportVersion
       << ",\n  \"checkpoint_version\": " << kCheckpointVersion
       << ",\n  \"source\": " << json_string(fs::absolute(checkpoint).string())
       << ",\n  \"tensors_file\": \"model.pt\",\n  \"net\": " << net_json(net.config)
       << ",\n  \"config\": {" << entries << "},\n  \"tensors\": {" << shapes << "}\n}\n";

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw Error("export model: cannot create the output directory " + out_dir.string() + " (" +
                (ec ? ec.message() : std::string("a file is in the way")) + ")");
  }
  ModelExport out{out_dir / "model.pt", out_dir / "model.json"};
  write_file_atomic(out.tensors, std::string(bytes.begin(), bytes.end()));
  write_file_atomic(out.config, json.str());
  return out;
}

}  // namespace cmpflow::learning
