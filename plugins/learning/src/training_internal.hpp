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

// The kinds of model, as NetConfig::kind names them.
enum class Kind { kCmp, kNn, kLn, kPerception };
Kind kind_of(const std::string& kind);  // throws cmpflow::Error on an unknown name
const char* name(Kind kind);
// cmp and nn learn weights (their validation score, a CLL, is higher-better); ln and perception
// learn maps of the image (their score, an error or a loss, is lower-better).
inline bool learns_weights(Kind kind) { return kind == Kind::kCmp || kind == Kind::kNn; }
// The checkpoint entry of the validation score.
inline const char* score_entry(Kind kind) {
  return learns_weights(kind) ? "val_cll_per_dim" : kind == Kind::kLn ? "val_error_px" : "val_loss";
}

// ---- objectives: what each kind of model is trained to minimise, and how it is validated ----

// One minibatch of the train split: its rows, what the network reads for them (Objective::input)
// and their tasks.
struct Batch {
  torch::Tensor idx, input, onehot;
  double progress = 0;  // epochs done, fractional: epoch - 1 + step / steps per epoch
};

struct BatchLoss {
  torch::Tensor loss;  // what is minimised
  torch::Tensor kl;    // cmp: the KL per dimension; undefined for the others
};

class Objective {
 public:
  virtual ~Objective() = default;
  // What the network reads for rows `idx` of the train split (images, or a frozen trunk's
  // features: ContextInputs).
  virtual torch::Tensor input(const torch::Tensor& idx) = 0;
  virtual BatchLoss loss(const Batch& b) = 0;
  virtual bool trunk_cached() const { return false; }
  // cmp, nn: the validation CLL per dimension (higher is better); ln: the goal error in pixels;
  // perception: the loss on the validation split.
  virtual double validate(const Examples& val) = 0;
};

// The objective of `kind`; cmp and nn normalise the train split's weights into the network.
std::unique_ptr<Objective> make_objective(Kind kind, Network& n, const Examples& train,
                                          const TrainOptions& o, int weight_dim);

}  // namespace cmpflow::learning::detail
