// Internal to the learning library: what the training loop (training.cpp), the objectives
// (objectives.cpp) and the evaluations (evaluation.cpp) share.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "cmpflow/learning/learning.hpp"
#include "cmpflow/learning/networks.hpp"
#include "context_inputs.hpp"

namespace cmpflow::learning::detail {

constexpr std::int64_t kEvalBatch = 64;  // demonstrations per batch when scoring a split

torch::Tensor weights_tensor(const Eigen::MatrixXf& w);  // N × W, from Eigen's column-major N × W
torch::Tensor range_index(std::int64_t begin, std::int64_t end);

// Per-demonstration log p(w | c, t) in w-space (cmp: importance sampling; nn: its Gaussian).
std::vector<double> log_likelihoods(Network& net, const ContextInputs& in, int samples,
                                    std::uint64_t seed);
// NN: σ per dimension = the RMS residual on the split (normalised space), stored in the network.
void fit_nn_sigma(Network& net, const ContextInputs& in);
// LN: the source pixel of a demonstration's grasp point; all of them in the network's [-1, 1].
Eigen::Vector2d goal_pixel(const Examples& data, std::int64_t i);
torch::Tensor goal_coordinates(const Examples& data);
// LN: the goal pixels (source pixels) it finds for every demonstration; their mean error.
Eigen::MatrixX2d ln_pixels(Network& net, const Examples& data);
double mean_pixel_error(const Eigen::MatrixX2d& px, const Examples& data);

// Yaw: (cos kθ, sin kθ) of every example's top view; the yaw errors in degrees modulo the
// symmetry (NaN where k = 0), against the labels.
Eigen::MatrixX2d yaw_predictions(Network& net, const Examples& data);
std::vector<double> yaw_errors(Network& net, const Examples& data);

// The kinds of model, as NetConfig::kind names them.
enum class Kind { kCmp, kNn, kLn, kPerception, kYaw };
Kind kind_of(const std::string& kind);  // throws cmpflow::Error on an unknown name
const char* name(Kind kind);
// cmp and nn learn weights (their validation score, a CLL, is higher-better); ln, perception and
// yaw learn what an image shows (their score, an error or a loss, is lower-better).
inline bool learns_weights(Kind kind) { return kind == Kind::kCmp || kind == Kind::kNn; }
// The checkpoint entry of the validation score.
inline const char* score_entry(Kind kind) {
  if (learns_weights(kind)) return "val_cll_per_dim";
  if (kind == Kind::kLn) return "val_error_px";
  return kind == Kind::kYaw ? "val_yaw_error_deg" : "val_loss";
}

// ---- objectives: what each kind of model is trained to minimise, and how it is validated ----

// One minibatch of the train split: its rows, what the network reads for them (Objective::input)
// and their tasks.
struct Batch {
  torch::Tensor idx, input, onehot;
  double progress = 0;  // epochs done, fractional: epoch - 1 + step / steps per epoch
  // Data-parallel: idx is this rank's shard of a global batch of `global_rows` rows, and noise
  // is drawn per sample (sample_normal). 0: one process, idx is the whole batch.
  std::int64_t global_rows = 0;
  int epoch = 0;  // data-parallel: 1-based, seeds the per-sample noise
};

struct BatchLoss {
  torch::Tensor loss;  // what is minimised
  torch::Tensor kl;    // cmp: the KL per dimension; undefined for the others
  // Data-parallel: sums over the shard that the objective needs over the whole batch (1-D float;
  // cmp: the squared residual per dimension, for the decoder σ), all-reduced with the gradients
  // and handed to Objective::reduced. Undefined when there are none.
  torch::Tensor stats;
};

// The mean of `x` (rows first) over the whole batch: x.mean() in one process; data-parallel, this
// shard's sum over the global batch's element count, so that the ranks' losses (and gradients)
// sum to the whole batch's mean.
torch::Tensor batch_mean(const torch::Tensor& x, const Batch& b);
// Data-parallel: a rows × cols standard normal whose row i comes from a generator seeded by
// (seed, stream, b.epoch, the sample's index b.idx[i]), so that it does not depend on the shard.
torch::Tensor sample_normal(const Batch& b, std::int64_t cols, std::uint64_t seed,
                            std::uint64_t stream);

class Objective {
 public:
  virtual ~Objective() = default;
  // What the network reads for rows `idx` of the train split (images, or a frozen trunk's
  // features: ContextInputs).
  virtual torch::Tensor input(const torch::Tensor& idx) = 0;
  virtual BatchLoss loss(const Batch& b) = 0;
  virtual bool trunk_cached() const { return false; }
  // Data-parallel: the length of BatchLoss::stats (the same on every rank, an empty shard too).
  virtual std::int64_t stats_size() const { return 0; }
  // Data-parallel: BatchLoss::stats summed over the ranks, for a global batch of `rows` rows
  // (called before the optimiser's step).
  virtual void reduced(const torch::Tensor& stats, std::int64_t rows) {
    (void)stats;
    (void)rows;
  }
  // cmp, nn: the validation CLL per dimension (higher is better); ln: the goal error in pixels;
  // perception: the loss on the validation split; yaw: the median yaw error in degrees.
  virtual double validate(const Examples& val) = 0;
};

// The objective of `kind`; cmp and nn normalise the train split's weights into the network.
std::unique_ptr<Objective> make_objective(Kind kind, Network& n, const Examples& train,
                                          const TrainOptions& o, int weight_dim);

}  // namespace cmpflow::learning::detail
