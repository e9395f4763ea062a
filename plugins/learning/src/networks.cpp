// The modules, their checkpoints and the densities (see networks.hpp).
#include "cmpflow/learning/networks.hpp"

#include <cmath>
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <fstream>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace cmpflow::learning {
namespace fs = std::filesystem;
namespace nn = torch::nn;

namespace {
constexpr double kLog2Pi = 1.8378770664093453;
int conv_out(int n, int kernel, int stride, int pad) { return (n + 2 * pad - kernel) / stride + 1; }
int map_size(int n) { return conv_out(conv_out(n, 5, 2, 2), 3, 2, 1); }
}  // namespace

// --- SpatialSoftArgmax ------------------------------------------------------------------------
SpatialSoftArgmaxImpl::SpatialSoftArgmaxImpl(double temperature, bool learnable) {
  auto t = torch::full({1}, std::log(temperature));
  if (learnable) {
    log_temperature_ = register_parameter("log_temperature", t);
  } else {
    log_temperature_ = register_buffer("log_temperature", t);
  }
}

torch::Tensor SpatialSoftArgmaxImpl::forward(const torch::Tensor& x) {
  const auto b = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  // x · e^(−log t), not x / e^(log t): the same maths, and autograd's backward of a product by a
  // broadcast scalar is half the time of a quotient's (docs/benchmarks.md, "Training profile").
  const auto p = torch::softmax((x * (-log_temperature_).exp()).reshape({b, c, h * w}), -1)
                     .reshape({b, c, h, w});
  const auto opts = x.options();
  // Pixel centres at -1 and 1 at the extreme pixels (linspace); a 1-pixel axis sits at 0.
  const auto xs = w > 1 ? torch::linspace(-1.0, 1.0, w, opts) : torch::zeros({1}, opts);
  const auto ys = h > 1 ? torch::linspace(-1.0, 1.0, h, opts) : torch::zeros({1}, opts);
  const auto ex = (p.sum(2) * xs).sum(-1);  // B × C: marginal over rows, then E[x]
  const auto ey = (p.sum(3) * ys).sum(-1);
  return torch::stack({ex, ey}, -1);
}

double SpatialSoftArgmaxImpl::temperature() const { return log_temperature_.exp().item<double>(); }

// --- the task convolution, ConvTrunk, ContextEmbedding -----------------------------------------
torch::Tensor task_conv(const nn::Conv2d& conv, const torch::Tensor& features,
                        const torch::Tensor& onehot) {
  namespace F = nn::functional;
  const auto& o = conv->options;
  const auto c = features.size(1), k = onehot.size(1), h = features.size(2), w = features.size(3);
  const auto& weight = conv->weight;
  auto y =
      F::conv2d(features, weight.narrow(1, 0, c),
                F::Conv2dFuncOptions().stride(o.stride()).padding(o.padding()).bias(conv->bias));
  // Class j's pattern: its slice of the kernel over a map of ones (zero-padded at the borders,
  // as the tiled one-hot is); the batch's rows pick theirs by a product with the one-hot.
  const auto maps = torch::eye(k, features.options()).view({k, k, 1, 1}).expand({k, k, h, w});
  const auto patterns = F::conv2d(maps.contiguous(), weight.narrow(1, c, k),
                                  F::Conv2dFuncOptions().stride(o.stride()).padding(o.padding()));
  return y + torch::mm(onehot, patterns.view({k, -1})).view_as(y);
}

ConvTrunkImpl::ConvTrunkImpl(int channels) {
  conv1_ =
      register_module("conv1", nn::Conv2d(nn::Conv2dOptions(3, channels, 5).stride(2).padding(2)));
  conv2_ = register_module(
      "conv2", nn::Conv2d(nn::Conv2dOptions(channels, channels, 3).stride(2).padding(1)));
}

torch::Tensor ConvTrunkImpl::forward(const torch::Tensor& x) {
  return torch::relu(conv2_->forward(torch::relu(conv1_->forward(x))));
}

ContextEmbeddingImpl::ContextEmbeddingImpl(const NetConfig& c) {
  const int ch = c.channels;
  trunk_ = register_module("trunk", ConvTrunk(ch));
  early_ = c.task_fusion == "early";
  conv3_ = register_module(
      "conv3", nn::Conv2d(nn::Conv2dOptions(ch + (early_ ? c.num_classes : 0), ch, 3).padding(1)));
  conv4_ = register_module("conv4", nn::Conv2d(nn::Conv2dOptions(ch, ch, 3).padding(1)));
  std::int64_t features = 2 * ch;
  if (c.spatial_softmax) {
    sas_ = register_module("sas", SpatialSoftArgmax(c.sas_temperature, true));
  } else {
    features = static_cast<std::int64_t>(ch) * map_size(c.height) * map_size(c.width);
  }
  fc1_ = register_module("fc1", nn::Linear(features + c.num_classes, c.hidden));
  fc2_ = register_module("fc2", nn::Linear(c.hidden, c.hidden));
}

torch::Tensor ContextEmbeddingImpl::forward(const torch::Tensor& images,
                                            const torch::Tensor& onehot) {
  return after_trunk(trunk_->forward(images), onehot);
}

torch::Tensor ContextEmbeddingImpl::after_trunk(const torch::Tensor& features,
                                                const torch::Tensor& onehot) {
  auto f = torch::relu(early_ ? task_conv(conv3_, features, onehot) : conv3_->forward(features));
  f = torch::relu(conv4_->forward(f));
  f = sas_ ? sas_->forward(f).flatten(1) : f.flatten(1);
  const auto h = torch::relu(fc1_->forward(torch::cat({f, onehot}, 1)));
  return torch::relu(fc2_->forward(h));
}

// --- CMP ----------------------------------------------------------------------------------------
CmpNetImpl::CmpNetImpl(const NetConfig& c) : config(c) {
  const int h = c.hidden, l = c.latent, w = c.weight_dim;
  embedding = register_module("embedding", ContextEmbedding(c));
  enc1 = register_module("enc1", nn::Linear(h + w, h));
  enc2 = register_module("enc2", nn::Linear(h, 2 * l));
  // Start q nearly deterministic (σ ≈ 0.14): with unit noise on z at initialisation the
  // decoder first learns to ignore z and the posterior collapses (the encoder then gets no
  // signal); a low initial variance lets the mode information through from the first step.
  {
    torch::NoGradGuard g;
    enc2->bias.slice(0, l, 2 * l).fill_(-4.0);
  }
  if (c.learned_prior) {
    prior1 = register_module("prior1", nn::Linear(h, h));
    prior2 = register_module("prior2", nn::Linear(h, 2 * l));
  }
  dec1 = register_module("dec1", nn::Linear(h + l, h));
  dec2 = register_module("dec2", nn::Linear(h, h));
  dec3 = register_module("dec3", nn::Linear(h, w));
  dec_log_sigma = register_buffer("dec_log_sigma", torch::zeros({w}));
  w_mean = register_buffer("w_mean", torch::zeros({w}));
  w_std = register_buffer("w_std", torch::ones({w}));
  w_metric = register_buffer("w_metric", torch::eye(w));
  w_metric_inv = register_buffer("w_metric_inv", torch::eye(w));
}

namespace {
Gaussian split_gaussian(const torch::Tensor& out) {
  auto parts = out.chunk(2, -1);
  return {parts[0], parts[1].clamp(-12.0, 6.0)};
}
}  // namespace

Gaussian CmpNetImpl::posterior(const torch::Tensor& h, const torch::Tensor& w_norm) {
  return split_gaussian(enc2->forward(torch::relu(enc1->forward(torch::cat({h, w_norm}, 1)))));
}

Gaussian CmpNetImpl::prior(const torch::Tensor& h) {
  if (!prior1) {
    const auto z = torch::zeros({h.size(0), config.latent}, h.options());
    return {z, z};
  }
  return split_gaussian(prior2->forward(torch::relu(prior1->forward(h))));
}

torch::Tensor CmpNetImpl::decode(const torch::Tensor& h, const torch::Tensor& z) {
  const auto a = torch::relu(dec1->forward(torch::cat({h, z}, 1)));
  return dec3->forward(torch::relu(dec2->forward(a)));
}

// --- NN, LN -------------------------------------------------------------------------------------
NnNetImpl::NnNetImpl(const NetConfig& c) : config(c) {
  embedding = register_module("embedding", ContextEmbedding(c));
  out = register_module("out", nn::Linear(c.hidden, c.weight_dim));
  log_sigma = register_buffer("log_sigma", torch::zeros({c.weight_dim}));
  w_mean = register_buffer("w_mean", torch::zeros({c.weight_dim}));
  w_std = register_buffer("w_std", torch::ones({c.weight_dim}));
  w_metric = register_buffer("w_metric", torch::eye(c.weight_dim));
  w_metric_inv = register_buffer("w_metric_inv", torch::eye(c.weight_dim));
}

torch::Tensor NnNetImpl::forward(const torch::Tensor& images, const torch::Tensor& onehot) {
  return out->forward(embedding->forward(images, onehot));
}

LnNetImpl::LnNetImpl(const NetConfig& c, int maps) : config(c) {
  const int ch = c.channels;
  trunk = register_module("trunk", ConvTrunk(ch));
  conv1 =
      register_module("conv1", nn::Conv2d(nn::Conv2dOptions(ch + c.num_classes, ch, 3).padding(1)));
  conv2 = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(ch, ch, 3).padding(1)));
  head = register_module("head", nn::Conv2d(nn::Conv2dOptions(ch, maps, 1)));
  sas = register_module("sas", SpatialSoftArgmax(1.0, true));
}

torch::Tensor LnNetImpl::forward(const torch::Tensor& images, const torch::Tensor& onehot) {
  auto f = torch::relu(task_conv(conv1, trunk->forward(images), onehot));
  f = head->forward(torch::relu(conv2->forward(f)));
  namespace F = torch::nn::functional;
  return F::interpolate(f, F::InterpolateFuncOptions()
                               .size(std::vector<std::int64_t>{images.size(2), images.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

torch::Tensor LnNetImpl::locate(const torch::Tensor& logits) {
  return sas->forward(logits).squeeze(1);
}

torch::Tensor PerceptionNetImpl::locate(const torch::Tensor& maps) {
  return sas->forward(maps.narrow(1, 0, 1)).squeeze(1);
}

torch::Tensor PerceptionNetImpl::yaw(const torch::Tensor& maps) {
  const auto b = maps.size(0);
  const auto attention = torch::softmax(maps.narrow(1, 0, 1).reshape({b, 1, -1}), 2);
  const auto yaw_maps = maps.narrow(1, 1, 2).reshape({b, 2, -1});
  return (yaw_maps * attention).sum(2);
}

// --- the yaw from a crop ------------------------------------------------------------------------
YawNetImpl::YawNetImpl(const NetConfig& c) : config(c) {
  const int ch = c.channels;
  conv1 = register_module("conv1", nn::Conv2d(nn::Conv2dOptions(3, ch, 3).padding(1)));
  conv2 = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(ch, 2 * ch, 3).padding(1)));
  conv3 = register_module("conv3", nn::Conv2d(nn::Conv2dOptions(2 * ch, 2 * ch, 3).padding(1)));
  const std::int64_t side = c.width / 8;  // three 2×2 pools (floor)
  fc1 = register_module("fc1", nn::Linear(2 * ch * side * side + c.num_classes, c.hidden));
  fc2 = register_module("fc2", nn::Linear(c.hidden, 2));
}

torch::Tensor YawNetImpl::forward(const torch::Tensor& views, const torch::Tensor& onehot) {
  auto f = torch::max_pool2d(torch::relu(conv1->forward(views)), 2);
  f = torch::max_pool2d(torch::relu(conv2->forward(f)), 2);
  f = torch::max_pool2d(torch::relu(conv3->forward(f)), 2);
  const auto h = torch::relu(fc1->forward(torch::cat({f.flatten(1), onehot}, 1)));
  return fc2->forward(h);
}

// --- Network, checkpoints -----------------------------------------------------------------------
torch::nn::Module& Network::module() {
  if (cmp) return *cmp;
  if (nn) return *nn;
  if (perception) return *perception;
  if (yaw) return *yaw;
  return *ln;
}

Network make_network(const NetConfig& config, std::uint64_t seed) {
  static std::mutex generator_mutex;
  std::lock_guard<std::mutex> lock(generator_mutex);
  torch::manual_seed(seed);
  Network n;
  n.config = config;
  if (config.kind == "cmp") {
    n.cmp = CmpNet(config);
  } else if (config.kind == "nn") {
    n.nn = NnNet(config);
  } else if (config.kind == "ln") {
    n.ln = LnNet(config);
  } else if (config.kind == "perception") {
    n.perception = PerceptionNet(config);
  } else if (config.kind == "yaw") {
    if (config.width < 8 || config.height != config.width) {
      throw Error("a yaw network reads square top views of at least 8 px, not " +
                  std::to_string(config.width) + "x" + std::to_string(config.height));
    }
    n.yaw = YawNet(config);
  } else {
    throw Error("unknown model kind '" + config.kind +
                "'; expected one of: cmp, nn, ln, perception, yaw");
  }
  return n;
}

namespace {
std::string encode(const std::map<std::string, std::string>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += k + "=" + v + "\n";
  return s;
}
std::map<std::string, std::string> decode(const std::string& s) {
  std::map<std::string, std::string> m;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return m;
}
}  // namespace

void save_checkpoint(const fs::path& path, Network& net,
                     const std::map<std::string, std::string>& config) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("version", c10::IValue(static_cast<std::int64_t>(kCheckpointVersion)));
  archive.write("kind", c10::IValue(net.config.kind));
  auto all = config;
  for (const auto& [k, v] : net.config.to_map()) all[k] = v;
  archive.write("config", c10::IValue(encode(all)));
  torch::serialize::OutputArchive tensors;
  net.module().save(tensors);
  archive.write("net", tensors);
  fs::create_directories(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  // torch names the archive's top folder after the file it writes ("model.pt" for
  // model.pt.tmp): the archive is written under that name in a scratch folder, then moved.
  write_atomic(path, [&](const fs::path& tmp) {
    const fs::path scratch = tmp.string() + ".d";
    const fs::path file = scratch / (path.filename().string() + ".tmp");
    std::error_code ec;
    try {
      fs::create_directory(scratch);
      archive.save_to(file.string());
      fs::rename(file, tmp);
    } catch (const c10::Error& e) {
      fs::remove_all(scratch, ec);
      throw Error(e.what_without_backtrace());
    } catch (...) {
      fs::remove_all(scratch, ec);
      throw;
    }
    fs::remove_all(scratch, ec);
  });
}

Network load_checkpoint(const fs::path& path, std::map<std::string, std::string>* config) {
  const std::string where = "checkpoint " + path.string();
  if (!fs::exists(path)) throw Error(where + " does not exist");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const c10::Error& e) {
    throw Error(where + " is truncated or not a torch archive (" +
                std::string(e.what_without_backtrace()).substr(0, 160) +
                "); retrain the model (--rerun the training node)");
  }
  c10::IValue v;
  if (!archive.try_read("format", v) || !v.isString() || v.toStringRef() != kCheckpointFormat) {
    throw Error(where + " is a torch archive but not a cmpflow learning checkpoint (no '" +
                std::string(kCheckpointFormat) + "' format entry)");
  }
  if (!archive.try_read("version", v) || !v.isInt() || v.toInt() != kCheckpointVersion) {
    throw Error(where + " has checkpoint version " +
                (v.isInt() ? std::to_string(v.toInt()) : std::string("?")) +
                ", this build reads version " + std::to_string(kCheckpointVersion) +
                "; retrain the model (--rerun the training node)");
  }
  if (!archive.try_read("config", v) || !v.isString()) throw Error(where + " has no config");
  const auto map = decode(v.toStringRef());
  NetConfig cfg;
  try {
    cfg = NetConfig::from_map(map);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  // The initial values are replaced by the archive's; the seed only keeps the draws in the lock.
  Network net = make_network(cfg, 0);
  // torch's load replaces tensors without checking shapes: check them against the config.
  std::map<std::string, std::vector<std::int64_t>> expected;
  for (const auto& p : net.module().named_parameters()) expected[p.key()] = p.value().sizes().vec();
  for (const auto& b : net.module().named_buffers()) expected[b.key()] = b.value().sizes().vec();
  torch::serialize::InputArchive tensors;
  if (!archive.try_read("net", tensors)) throw Error(where + " has no tensors");
  try {
    net.module().load(tensors);
  } catch (const c10::Error& e) {
    throw Error(where + " does not hold a '" + cfg.kind + "' network of its config: " +
                std::string(e.what_without_backtrace()).substr(0, 200));
  }
  auto shape = [](const std::vector<std::int64_t>& s) {
    std::string o = "[";
    for (std::size_t i = 0; i < s.size(); ++i) o += (i ? "x" : "") + std::to_string(s[i]);
    return o + "]";
  };
  for (const auto& p : net.module().named_parameters()) {
    if (p.value().sizes().vec() != expected[p.key()]) {
      throw Error(where + ": tensor '" + p.key() + "' has shape " + shape(p.value().sizes().vec()) +
                  ", its config implies " + shape(expected[p.key()]) +
                  "; the file is damaged or was written by another network");
    }
  }
  for (const auto& b : net.module().named_buffers()) {
    if (b.value().sizes().vec() != expected[b.key()]) {
      throw Error(where + ": tensor '" + b.key() + "' has shape " + shape(b.value().sizes().vec()) +
                  ", its config implies " + shape(expected[b.key()]));
    }
  }
  if (config) *config = map;
  return net;
}

// --- inputs, densities --------------------------------------------------------------------------
torch::Tensor image_batch(const Examples& data, const torch::Tensor& index) {
  const auto n = data.size();
  auto all = torch::from_blob(const_cast<std::uint8_t*>(data.images.data()),
                              {n, data.height, data.width, 3}, torch::kUInt8);
  auto picked = index.defined() ? all.index_select(0, index) : all;
  // NCHW: with Debian's oneDNN 2.6 on AVX2 the channels-last layout made a training step 1.5×
  // slower (docs/benchmarks.md, "Training against Python PyTorch").
  return picked.permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0).sub_(0.5).contiguous();
}

torch::Tensor image_tensor(const std::vector<cv::Mat>& rgb, int width, int height) {
  auto out = torch::empty({static_cast<std::int64_t>(rgb.size()), height, width, 3}, torch::kUInt8);
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const cv::Mat& m = rgb[i];
    if (m.empty() || m.type() != CV_8UC3) {
      throw Error("image " + std::to_string(i) + " is not an 8-bit RGB image (CV_8UC3)");
    }
    cv::Mat r;
    if (m.cols == width && m.rows == height) {
      r = m.isContinuous() ? m : m.clone();
    } else {
      cv::resize(m, r, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    }
    std::memcpy(out[static_cast<std::int64_t>(i)].data_ptr<std::uint8_t>(), r.data,
                static_cast<std::size_t>(width) * height * 3);
  }
  return out.permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0).sub_(0.5).contiguous();
}

torch::Tensor one_hot(const std::vector<int>& tasks, const torch::Tensor& index, int classes) {
  std::vector<std::int64_t> t;
  if (index.defined()) {
    const auto idx = index.contiguous();
    const auto* p = idx.data_ptr<std::int64_t>();
    for (std::int64_t i = 0; i < idx.numel(); ++i) t.push_back(tasks.at(p[i]));
  } else {
    t.assign(tasks.begin(), tasks.end());
  }
  for (auto k : t) {
    if (k < 0 || k >= classes) {
      throw Error("task class " + std::to_string(k) + " is outside the model's " +
                  std::to_string(classes) + " classes");
    }
  }
  auto tt = torch::tensor(t, torch::kInt64);
  return torch::one_hot(tt, classes).to(torch::kFloat32);
}

torch::Tensor gaussian_log_density(const torch::Tensor& x, const torch::Tensor& mean,
                                   const torch::Tensor& logvar) {
  return (-0.5 * ((x - mean).pow(2) * (-logvar).exp() + logvar + kLog2Pi)).sum(-1);
}

torch::Tensor gaussian_kl(const Gaussian& q, const Gaussian& p) {
  return (0.5 * (p.logvar - q.logvar +
                 (q.logvar.exp() + (q.mean - p.mean).pow(2)) * (-p.logvar).exp() - 1.0))
      .sum(-1);
}

torch::Tensor cmp_log_likelihood(CmpNet& net, const torch::Tensor& h, const torch::Tensor& w_norm,
                                 int samples, at::Generator& generator) {
  const auto b = h.size(0);
  const auto q = net->posterior(h, w_norm);
  const auto p = net->prior(h);
  auto rep = [samples](const torch::Tensor& t) { return t.repeat_interleave(samples, 0); };
  const Gaussian qs{rep(q.mean), rep(q.logvar)}, ps{rep(p.mean), rep(p.logvar)};
  const auto eps = torch::randn(qs.mean.sizes(), generator, qs.mean.options());
  const auto z = qs.mean + (0.5 * qs.logvar).exp() * eps;
  const auto dec_mean = net->decode(rep(h), z);
  const auto log_sigma2 = (2.0 * net->dec_log_sigma).expand_as(dec_mean);
  const auto log_w = gaussian_log_density(rep(w_norm), dec_mean, log_sigma2) +
                     gaussian_log_density(z, ps.mean, ps.logvar) -
                     gaussian_log_density(z, qs.mean, qs.logvar);
  return torch::logsumexp(log_w.reshape({b, samples}), 1) - std::log(static_cast<double>(samples));
}

double log_std_sum(const torch::Tensor& w_std) { return w_std.log().sum().item<double>(); }

torch::Tensor normalize_weights(const torch::Tensor& w, const torch::Tensor& mean,
                                const torch::Tensor& std, const torch::Tensor& metric) {
  return torch::matmul(w - mean, metric.t()) / std;
}

torch::Tensor denormalize_weights(const torch::Tensor& w_norm, const torch::Tensor& mean,
                                  const torch::Tensor& std, const torch::Tensor& metric_inv) {
  return torch::matmul(w_norm * std, metric_inv.t()) + mean;
}

double weight_log_jacobian(const torch::Tensor& std, const torch::Tensor& metric) {
  // R is triangular (block-diagonal of Cholesky factors): log |det R| = sum log |R_ii|.
  return log_std_sum(std) - metric.diagonal().abs().log().sum().item<double>();
}

}  // namespace cmpflow::learning
