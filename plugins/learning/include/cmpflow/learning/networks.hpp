// The networks, as libtorch modules (torch::nn::Module subclasses with TORCH_MODULE holders),
// their checkpoints, and the densities the losses and the CLL are made of. Only the learning
// plugin's own .cpp files and its tests include this header (it pulls in <torch/torch.h>).
//
//   image c ──► ConvTrunk (5×5/2, 3×3/2) ──► 2 × conv 3×3 ──► SpatialSoftArgmax (2C points)
//                                                         └─► or flatten (ablation "- SAS")
//          ⊕ one-hot t ──► MLP (hidden, hidden) = h, the context embedding (one set of weights)
//   CMP:  q(z | w, c, t) = N(enc([h, w])),  p(z | c, t) = N(prior(h)) or N(0, I),
//         p(w | z, c, t) = N(dec([h, z]), diag σ²), σ per dimension calibrated in training.
//   NN:   w = out(h), σ per dimension fitted on the validation split.
//   LN:   ConvTrunk (the same module class; its own weights) ⊕ tiled one-hot t ──► 2 × conv 3×3
//         ──► 1×1 conv: objectness logits, upsampled to the input size; goal = soft-argmax.
//   perception: the LN's layers, the 1×1 conv giving 4 maps: objectness, the target's yaw as
//         (cos kθ, sin kθ) per pixel (read out under softmax(objectness)), neighbours' logits.
//   yaw:  top view v ──► 3 × (conv 3×3, ReLU, max-pool 2×2) ──► flatten ⊕ one-hot t ──► FC hidden,
//         ReLU ──► FC 2: (cos kθ, sin kθ) of the target's yaw θ.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "cmpflow/learning/learning.hpp"

namespace cmpflow::learning {

// Expected (x, y) of each channel's softmax over its map, on a grid of pixel centres spanning
// [-1, 1]: x over the width, y over the height (so non-square maps are right). softmax(f / T)
// with T = exp(log_temperature), learnable unless fixed. Levine et al. 2016, "End-to-end
// training of deep visuomotor policies", sec. 4.2.
class SpatialSoftArgmaxImpl : public torch::nn::Module {
 public:
  explicit SpatialSoftArgmaxImpl(double temperature = 1.0, bool learnable = true);
  // x: B × C × H × W  ->  B × C × 2 (x, y)
  torch::Tensor forward(const torch::Tensor& x);
  double temperature() const;

 private:
  torch::Tensor log_temperature_;
};
TORCH_MODULE(SpatialSoftArgmax);

// conv(features ⊕ the one-hot tiled as K constant maps): the task's maps convolved with their
// slice of the kernel are one pattern per class, computed once per call on K maps and added, so
// the costly convolution runs on the C feature channels alone (C = 32 is what oneDNN's kernels
// block by; C + K = 41 is not: 2.3× slower forward at 96 px). The same function as convolving the
// concatenation; `conv` holds the (C + K)-channel kernel, its checkpoint unchanged.
torch::Tensor task_conv(const torch::nn::Conv2d& conv, const torch::Tensor& features,
                        const torch::Tensor& onehot);

// The first convolutional layers, shared in design by the context embedding and the LN.
class ConvTrunkImpl : public torch::nn::Module {
 public:
  explicit ConvTrunkImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);  // B×3×H×W -> B×C×ceil(H/4)×ceil(W/4)

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr};
};
TORCH_MODULE(ConvTrunk);

class ContextEmbeddingImpl : public torch::nn::Module {
 public:
  explicit ContextEmbeddingImpl(const NetConfig& c);
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& onehot);  // B × hidden
  // The layers after the trunk, from the trunk's output (B × C × H/4 × W/4): forward(images) ==
  // after_trunk(trunk()(images)). Training with a frozen trunk computes its features once.
  torch::Tensor after_trunk(const torch::Tensor& features, const torch::Tensor& onehot);
  SpatialSoftArgmax& sas() { return sas_; }
  ConvTrunk& trunk() { return trunk_; }

 private:
  ConvTrunk trunk_{nullptr};
  torch::nn::Conv2d conv3_{nullptr}, conv4_{nullptr};
  bool early_ = false;  // task tiled into conv3's input
  SpatialSoftArgmax sas_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(ContextEmbedding);

// A diagonal Gaussian (mean, log-variance), both B × D.
struct Gaussian {
  torch::Tensor mean, logvar;
};

class CmpNetImpl : public torch::nn::Module {
 public:
  explicit CmpNetImpl(const NetConfig& c);
  torch::Tensor embed(const torch::Tensor& images, const torch::Tensor& onehot) {
    return embedding->forward(images, onehot);
  }
  // embed() from the trunk's features (ContextEmbeddingImpl::after_trunk).
  torch::Tensor embed_features(const torch::Tensor& features, const torch::Tensor& onehot) {
    return embedding->after_trunk(features, onehot);
  }
  Gaussian posterior(const torch::Tensor& h, const torch::Tensor& w_norm);
  Gaussian prior(const torch::Tensor& h);  // N(0, I) when the prior is fixed
  torch::Tensor decode(const torch::Tensor& h, const torch::Tensor& z);  // mean of w_norm

  NetConfig config;
  ContextEmbedding embedding{nullptr};
  torch::nn::Linear enc1{nullptr}, enc2{nullptr}, prior1{nullptr}, prior2{nullptr};
  torch::nn::Linear dec1{nullptr}, dec2{nullptr}, dec3{nullptr};
  // W buffer, normalised w-space: the decoder's σ, set in training to the calibrated optimum
  // σ_d² = E[(w_d - dec_d)²] (Rybkin et al. 2021, "σ-VAE"), an average over recent batches.
  torch::Tensor dec_log_sigma;
  // The normalisation w_norm = ((w - mean) R^T) / std: mean and std W buffers, R = w_metric
  // (W x W, trajectory_metric()) and its inverse.
  torch::Tensor w_mean, w_std, w_metric, w_metric_inv;
};
TORCH_MODULE(CmpNet);

class NnNetImpl : public torch::nn::Module {
 public:
  explicit NnNetImpl(const NetConfig& c);
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& onehot);  // w_norm
  torch::Tensor forward_features(const torch::Tensor& features, const torch::Tensor& onehot) {
    return out->forward(embedding->after_trunk(features, onehot));
  }

  NetConfig config;
  ContextEmbedding embedding{nullptr};
  torch::nn::Linear out{nullptr};
  torch::Tensor log_sigma;  // W buffer, fitted on the validation split (normalised space)
  torch::Tensor w_mean, w_std, w_metric, w_metric_inv;  // as CmpNetImpl's
};
TORCH_MODULE(NnNet);

class LnNetImpl : public torch::nn::Module {
 public:
  // `maps`: the 1×1 head's output maps (1 for the LN; the perception's 4).
  explicit LnNetImpl(const NetConfig& c, int maps = 1);
  // Objectness logits, B × maps × H × W (the input's size).
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& onehot);
  torch::Tensor locate(const torch::Tensor& logits);  // B × 2, (x, y) in [-1, 1]

  NetConfig config;
  ConvTrunk trunk{nullptr};
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, head{nullptr};
  SpatialSoftArgmax sas{nullptr};
};
TORCH_MODULE(LnNet);

// The LN with four maps (its layers, their initialisation order and forward are the LN's).
class PerceptionNetImpl : public LnNetImpl {
 public:
  explicit PerceptionNetImpl(const NetConfig& c) : LnNetImpl(c, 4) {}
  // forward: B × 4 × H × W — objectness logits, cos kθ, sin kθ, neighbour logits.
  torch::Tensor locate(const torch::Tensor& maps);  // B × 2, (x, y) in [-1, 1] of the objectness
  // B × 2: the yaw maps' mean under softmax(objectness): (cos kθ, sin kθ) of the target's yaw θ.
  static torch::Tensor yaw(const torch::Tensor& maps);
};
TORCH_MODULE(PerceptionNet);

// The yaw from a crop's top view (S × S, S = config.width): convolutions of channels, 2 ×
// channels and 2 × channels maps, each followed by a ReLU and a 2×2 max-pool, the flattened
// S/8 × S/8 maps with the one-hot task, then an MLP of one hidden layer.
class YawNetImpl : public torch::nn::Module {
 public:
  explicit YawNetImpl(const NetConfig& c);
  // views B × 3 × S × S, onehot B × K  ->  B × 2, (cos kθ, sin kθ) (not normalised).
  torch::Tensor forward(const torch::Tensor& views, const torch::Tensor& onehot);

  NetConfig config;
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(YawNet);

// One network of any kind, as its holder.
struct Network {
  NetConfig config;
  CmpNet cmp{nullptr};
  NnNet nn{nullptr};
  LnNet ln{nullptr};
  PerceptionNet perception{nullptr};
  YawNet yaw{nullptr};
  torch::nn::Module& module();
};
// A network of `config`, its parameters initialised from `seed`. libtorch's layers draw their
// initial values from torch's one process-wide generator; every network is built here, the
// generator seeded and the layers made under one lock, so a network built on one thread (a
// training, or a checkpoint being loaded by another node) never takes numbers from another's draws.
Network make_network(const NetConfig& config, std::uint64_t seed);

// Checkpoint: a torch archive with the format name, its version, the kind, the full config map
// (network shape + metadata such as the basis and grasp heights) and the module's tensors.
// Written atomically (temp file + rename).
void save_checkpoint(const std::filesystem::path& path, Network& net,
                     const std::map<std::string, std::string>& config);
// Reads and checks a checkpoint: a file that is not one, is truncated, has another format or
// version, or whose tensors do not have the shapes its config implies, is a cmpflow::Error.
Network load_checkpoint(const std::filesystem::path& path,
                        std::map<std::string, std::string>* config = nullptr);

// Images N·H·W·3 uint8 (rows `index` of `all`, or all) -> float N × 3 × H × W in [-0.5, 0.5].
torch::Tensor image_batch(const Examples& data, const torch::Tensor& index);
torch::Tensor image_tensor(const std::vector<cv::Mat>& rgb, int width, int height);
torch::Tensor one_hot(const std::vector<int>& tasks, const torch::Tensor& index, int classes);

// log N(x; mean, exp(logvar)) summed over the last dimension.
torch::Tensor gaussian_log_density(const torch::Tensor& x, const torch::Tensor& mean,
                                   const torch::Tensor& logvar);
// KL(q ‖ p) of diagonal Gaussians, summed over the last dimension.
torch::Tensor gaussian_kl(const Gaussian& q, const Gaussian& p);

// Importance-sampled log p(w_norm | c, t) per row, in NORMALISED space, with S draws from q:
// logsumexp_s [log p(w|z_s) + log p(z_s) - log q(z_s|w)] - log S (cmp-method.md, "CLL").
torch::Tensor cmp_log_likelihood(CmpNet& net, const torch::Tensor& h, const torch::Tensor& w_norm,
                                 int samples, at::Generator& generator);
// The log-Jacobian of a diagonal normalisation: log p(w) = log p(w_norm) - sum_d log std_d.
double log_std_sum(const torch::Tensor& w_std);

// w_norm = ((w - mean) R^T) / std and back (rows are weight vectors); the log-Jacobian
// log p(w) = log p(w_norm) - weight_log_jacobian(std, R), = sum log std - log |det R|.
torch::Tensor normalize_weights(const torch::Tensor& w, const torch::Tensor& mean,
                                const torch::Tensor& std, const torch::Tensor& metric);
torch::Tensor denormalize_weights(const torch::Tensor& w_norm, const torch::Tensor& mean,
                                  const torch::Tensor& std, const torch::Tensor& metric_inv);
double weight_log_jacobian(const torch::Tensor& std, const torch::Tensor& metric);

// (x, y) in the network's [-1, 1] grid -> pixel (u, v) of the source image it was resized from.
Eigen::Vector2d to_source_pixel(double x, double y, int width, int height, int source_width,
                                int source_height);
// An ln checkpoint's grasp height per class (config "grasp_height"); throws Error when malformed.
std::vector<double> parse_heights(const std::map<std::string, std::string>& config,
                                  const std::string& where, int classes);

}  // namespace cmpflow::learning
