// The learning plugin's torch-free API: data in the networks' format, training, the CLL
// estimate, and a loaded model for sampling and localization. The networks themselves (libtorch
// modules) are in networks.hpp, which only the plugin's own .cpp files and its tests include, so
// that this header (and the nodes) compile in seconds.
//
// Three kinds of model (cmp-method.md, "The generative model"):
//   cmp  the CMP conditional VAE: encoder q(z|w,c,t), prior p(z|c,t) (or N(0, I)), decoder
//        p(w|z,c,t), one shared context embedding;
//   nn   the NN baseline: the same context network regressing w, a Gaussian of per-dimension σ
//        fitted on the validation split around its prediction;
//   ln   the localization network: a task-conditioned objectness map whose spatial soft-argmax
//        is the goal pixel, lifted to the table plane through the camera;
//   perception  the grasp perception: the LN's layers with three more maps — the target's yaw
//        (modulo its shape's symmetry) read under the target's soft-argmax, and the neighbours'
//        silhouettes, lifted to the table plane — what the actor grasps from (a Perception).
//   yaw  the yaw from a crop: a small CNN reading (cos kθ, sin kθ) of the target's yaw from the
//        top view of a high-resolution crop around the localised target (docs/learning.md, "The
//        yaw from a crop"); it refines a perception's yaw.
// Weights are normalised per dimension with the train split's mean and std (kept in the
// checkpoint); every likelihood reported here is in the ORIGINAL w-space (the log-Jacobian of the
// normalisation is added), so CMP and NN numbers compare.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cmpflow/dataset/dataset.hpp"
#include "cmpflow/types/camera.hpp"
#include "cmpflow/types/crop.hpp"
#include "cmpflow/types/image.hpp"
#include "cmpflow/types/model.hpp"
#include "cmpflow/types/perception.hpp"
#include "cmpflow/types/task.hpp"
#include "cmpflow/types/weights.hpp"

namespace cmpflow {
class Communicator;  // cmpflow/comm.hpp
}

namespace cmpflow::learning {

// The checkpoint layout written by this build; another version is refused on load.
inline constexpr int kCheckpointVersion = 2;  // 2: the weight metric (w_metric buffers)
inline constexpr const char* kCheckpointFormat = "cmpflow-learning-checkpoint";

// One split in the networks' format: images resized to width × height, the chosen weights.
struct Examples {
  int width = 0, height = 0;                // network input size
  int source_width = 0, source_height = 0;  // the dataset's image size (pixel mapping)
  int num_classes = 0;
  std::vector<std::uint8_t> images;  // N·height·width·3, RGB, row-major
  std::vector<std::uint8_t> masks;   // N·height·width, target box mask (0..255, area-resized)
  std::vector<int> tasks;            // N target classes
  Eigen::MatrixXf weights;           // N × W, in w-space (empty for LN data)
  Eigen::MatrixXd goals;             // N × 3 grasp points, base frame
  Eigen::MatrixXd boxes;             // N × 4 target boxes (u0, v0, u1, v1), source pixels
  common::Camera camera;
  // space, and the dataset's basis attributes as basis_kernels, basis_width, basis_dims, ...
  std::map<std::string, std::string> basis;
  // Perception labels (space "perception"), from the scenes: per example the target's yaw
  // symmetry order k (common::yaw_symmetry: 4 a box of equal sides, 2 another box, 0 a round
  // solid, whose yaw means nothing) and (cos kθ, sin kθ) of its yaw θ; the other objects'
  // silhouettes (N·height·width, 255 inside), their footprint and top face projected through the
  // camera.
  std::vector<int> yaw_order;
  Eigen::MatrixXf yaw_labels;  // N × 2
  std::vector<std::uint8_t> neighbour_masks;
  double table_z = 0.0;  // the table's top (base frame), where the neighbours stand
  // Per class: its shape and size as "box 0.05 0.05 0.05" (the robot's object catalogue; empty
  // for a class no scene of the split holds).
  std::vector<std::string> class_shapes;
  // Yaw examples (make_yaw_examples): the crops' geometry; the images are their top views.
  common::CropSpec crop;

  std::int64_t size() const { return static_cast<std::int64_t>(tasks.size()); }
};

// Reads a split of a dataset file and resizes its images (area interpolation) to `width`
// pixels wide, keeping the aspect ratio. space: "position", "force", "" (no weights: LN) or
// "perception" (no weights; the perception labels from the split's scenes).
// Throws cmpflow::Error when the split or the weights of that space are missing.
Examples load_examples(const common::Dataset& dataset, const std::string& split, int width,
                       const std::string& space);
// The same from a split in memory (tests, benchmarks).
Examples make_examples(const common::DatasetSplit& split, const common::Camera& camera,
                       int num_classes, int width, const std::string& space);

// Yaw examples (kind "yaw") of a split: per demonstration i the top view (view_size² px) of the
// crop crops.crops[i] around crops.centres[i], its task, and the perception's yaw labels of its
// target (yaw_order, yaw_labels) and the class shapes from split.scenes. Throws cmpflow::Error
// naming the split and the demonstration when the crops and the demonstrations differ in number,
// a scene is missing or has no object of its task's class, or a crop is empty.
Examples make_yaw_examples(const common::DatasetSplit& split, const common::CropSet& crops,
                           int num_classes, int view_size);
// The same from a dataset file: its split `split` and the crops' split of that name.
Examples load_yaw_examples(const common::Dataset& dataset, const common::CropSet& crops,
                           const std::string& split, int view_size);
// The yaw error in degrees modulo the symmetry 360°/k between the yaw whose (cos kθ, sin kθ) is
// (c, s) and the true yaw θ (0 .. 180/k); NaN for k = 0 (a round solid has no yaw).
double yaw_error_deg(double c, double s, double yaw, int k);
// The median (the element at n / 2 once sorted) of the finite entries; NaN when there are none.
double median_finite(std::vector<double> v);

// The trajectory metric of a weight space, from the basis entries of Examples::basis
// (basis_kernels, basis_width, basis_dims, space): the W x W block-diagonal upper triangular R
// with R^T R = the Gram matrix of the (gated, in force space) normalised RBFs over the phase, so
// that |R (w - w')|^2 is the mean squared distance of the two paths (or forcing terms). The
// networks learn in that metric (docs/learning.md, "Normalisation: the trajectory metric").
// Identity when the basis is not known (hand-made examples).
Eigen::MatrixXd trajectory_metric(const std::map<std::string, std::string>& basis, int weight_dim);

// The network's shape: what a checkpoint must agree with.
struct NetConfig {
  std::string kind = "cmp";     // cmp | nn | ln | perception | yaw
  int width = 64, height = 64;  // input image size (yaw: the top view's side)
  int channels = 32;  // feature maps of every convolution (yaw: the first's; then 2 × channels)
  bool spatial_softmax = true;  // false: flattened last feature map (ablation "- SAS")
  // Where the task enters the context network: "early", also tiled as feature maps into the
  // convolutions after the trunk (as in the LN), so that the feature points can be the target's;
  // or "late", only concatenated to the image features before the MLP (the paper's two streams;
  // docs/learning.md, "Task fusion").
  std::string task_fusion = "early";
  // Initial soft-argmax temperature of the context network (learned from there on; the trained
  // value is a tensor of the checkpoint, so this is not part of the config map).
  double sas_temperature = 1.0;
  int hidden = 128;           // MLP width
  int latent = 16;            // cmp: dimension of z
  bool learned_prior = true;  // cmp: false = z ~ N(0, I) in training and inference
  int num_classes = 1;
  int weight_dim = 0;  // W (cmp, nn)

  std::map<std::string, std::string> to_map() const;
  // Throws cmpflow::Error naming a missing or malformed entry.
  static NetConfig from_map(const std::map<std::string, std::string>& m);
};

struct TrainOptions {
  int epochs = 100;
  int batch = 64;
  double lr = 1e-3;
  double weight_decay = 0.0;
  int patience = 10;  // epochs without a better validation score before stopping
  // Learning-rate drop on a plateau: after lr_patience epochs without a better validation score
  // (counted from the best epoch or the last drop), the learning rate is multiplied by lr_drop.
  // 1: off (a constant learning rate).
  double lr_drop = 1.0;
  int lr_patience = 3;
  int val_samples = 20;  // cmp: importance samples per validation demonstration
  int kl_warmup = 0;     // cmp: epochs over which the KL weight rises linearly to 1
  // cmp: weight g of the GSNN term of Sohn et al. 2015's hybrid objective,
  // (1 - g) * negative ELBO + g * (- log p(w | z ~ p(z | c, t))): the decoder also learns to
  // reconstruct w from a z drawn from the prior, as at test time, so that what the prior cannot
  // tell (the target's place) is read from the context, not only carried by q's z. 0: the ELBO.
  double gsnn_weight = 0.0;
  // cmp: the decoder σ in the training loss, one for all dimensions, in normalised w-space (the
  // reconstruction weight, 1/σ²). The likelihoods (validation, CLL) use the fitted σ per
  // dimension instead. See docs/learning.md, "Posterior collapse".
  double train_sigma = 0.2;
  double coord_weight = 100.0;  // ln, perception: weight of the soft-argmax coordinate term
  double yaw_weight = 1.0;      // perception: weight of the yaw term (squared error of (cos, sin))
  // yaw: each training view mirrored (y -> -y) at random and turned by a random multiple of 90°,
  // its label with it (yaw θ -> ±θ + n·90°), drawn from the seed; false: the views as they are.
  bool augment = false;
  // cmp, nn: an LN checkpoint whose first convolutions (the trunk the two networks share, see
  // docs/learning.md) initialise the context network's; empty: random initialisation.
  std::filesystem::path trunk_from;
  bool freeze_trunk = true;  // with trunk_from: keep those layers fixed while training
  // With a frozen trunk: compute its features once per split, not at every step (the same
  // numbers; false runs the trunk at every step, for the equivalence test and benchmarks).
  bool cache_trunk = true;
  int threads = 1;
  std::uint64_t seed = 0;
  // Which of several trainings of the same network on the same data this is: 0 trains from the
  // node's seed, n > 0 from that seed mixed with n (training_seed in node_support.hpp). Only
  // the training's own draws change (initial weights, batches, z); the data stay the same.
  int replicate = 0;
  std::int64_t max_steps = 0;  // > 0: stop after that many steps (benchmarks)
  // Data-parallel training over the ranks of `comm` (docs/learning.md, "Data-parallel
  // training"): every rank runs train() with the same data and options; each computes on its
  // contiguous shard of every global batch, the gradients are summed by one all-reduce per step,
  // per-sample noise is drawn from the sample's index, rank 0 validates and broadcasts. Runs at a
  // world size of 1 too (then without collectives). False: the one-process loop, unchanged.
  bool data_parallel = false;
  Communicator* comm = nullptr;  // required with data_parallel; not owned
};

struct TrainCallbacks {
  std::function<void(double done, double total, const std::string& message)> progress;
  std::function<void(const std::string& message)> log;
  std::function<bool()> stop;  // true: stop now, keep the best checkpoint, throw Cancelled
};

struct EpochRecord {
  int epoch = 0;
  double train_loss = 0;  // per weight dimension (cmp: negative ELBO; nn: MSE; ln: BCE + coord)
  double train_kl = 0;    // cmp: KL per dimension
  // cmp, nn: CLL per dimension in w-space; ln: goal error in pixels; perception: loss; yaw:
  // median yaw error in degrees
  double val_score = 0;
  double seconds = 0;  // wall time of the epoch
};

// Where a training's time went, in seconds (wall time of the thread that trains).
struct TrainPhases {
  double setup = 0;       // before the first step: weight normalisation, a frozen trunk's features
  double data = 0;        // batches: indexing the train split, uint8 -> float, one-hot
  double forward = 0;     // the networks and the loss
  double backward = 0;    // autograd
  double optimizer = 0;   // zero_grad + the optimiser's step
  double validation = 0;  // the score on the validation split, each epoch
  double checkpoint = 0;  // saving the best model, the curves
  double all_reduce = 0;  // data-parallel: the gradients' all-reduce (waiting for peers included)
};

struct TrainReport {
  common::Model model;  // the best checkpoint
  std::vector<EpochRecord> curve;
  int best_epoch = -1;
  double best_score = 0;
  std::int64_t steps = 0;
  std::int64_t examples = 0;        // demonstrations trained on (summed over the epochs)
  std::vector<double> step_losses;  // the minibatch loss of every optimiser step, in order
  bool trunk_cached = false;        // a frozen trunk's features were computed once (cache_trunk)
  double seconds = 0;
  double examples_per_second = 0;
  TrainPhases phases;
  int world_size = 0;                  // data-parallel: the ranks trained on; 0: not data-parallel
  std::int64_t all_reduce_floats = 0;  // data-parallel: the floats all-reduced per step
};
// "12.3 s: data 2 %, forward 31 %, backward 52 %, optimizer 6 %, validation 8 %, checkpoint 1 %"
// (data-parallel: ", all-reduce 3 %" too).
std::string phases_summary(const TrainReport& report);

// Trains a network of `net.kind` on `train`, validates on `val` every epoch, keeps the best
// checkpoint (highest validation CLL; ln: lowest goal error) as <out_dir>/model.pt and writes
// <out_dir>/curves.csv and <out_dir>/curves.png. Non-finite losses throw cmpflow::Error naming
// the epoch and step. The same seed and threads give the same checkpoint, bit for bit.
TrainReport train(NetConfig net, const Examples& train, const Examples& val,
                  const TrainOptions& options, const std::filesystem::path& out_dir,
                  const TrainCallbacks& callbacks = {});

// log p(w | c, t) of every demonstration of `data`, in w-space.
struct CllResult {
  std::vector<double> per_demo;  // nats per demonstration (sum over the W dimensions)
  int dims = 0;
  double mean = 0, stderr_ = 0;                 // per demonstration
  double mean_per_dim = 0, stderr_per_dim = 0;  // per weight dimension
};
// cmp: importance sampling with `samples` draws from q per demonstration; nn: its Gaussian.
CllResult evaluate_cll(const common::Model& model, const Examples& data, int samples,
                       std::uint64_t seed, int threads = 1);

// The yaw error of a yaw model on yaw examples (make_yaw_examples), per example in the data's
// order: degrees modulo the symmetry, NaN where the target is round (k = 0).
struct YawResult {
  std::vector<double> error_deg;
  std::vector<int> order;  // k per example
  std::vector<int> tasks;
};
YawResult evaluate_yaw(const common::Model& model, const Examples& data);

// Localization error of an ln model on `data`: per demonstration, in metres and pixels.
struct LocalizationResult {
  std::vector<double> error_m, error_px;  // per example, in the data's order
  double mean_cm = 0, stderr_cm = 0, median_cm = 0, mean_px = 0;
  double p90_cm = 0;    // 90th percentile of the error
  double over_2cm = 0;  // fraction of examples more than 2 cm off (the grasp's tolerance)
};
LocalizationResult evaluate_localization(const common::Model& model, const Examples& data);
// Fills r's statistics (mean ± s.e., median, p90 in cm; mean px; share over 2 cm) from its
// per-example errors (e.g. after selecting the examples of one class).
void summarise_localization(LocalizationResult& r);

// A loaded model, for inference. const methods are thread-safe (no grad, eval mode).
class Predictor {
 public:
  // Loads the checkpoint of `model` and checks it: format, version, kind (== expected_kind
  // unless empty), and that the file's config and tensors match the Model's config.
  // Throws cmpflow::Error naming the file, what was expected and what was found.
  static std::shared_ptr<const Predictor> load(const common::Model& model,
                                               const std::string& expected_kind = "");
  ~Predictor();

  const NetConfig& config() const;
  const common::Model& model() const;

  // cmp, nn: n weight vectors (rows, w-space) for each (image, task), batched: rows
  // [i·n, (i+1)·n) belong to image i. cmp: z from the prior (mean: its mean), w = decoder mean;
  // nn: its prediction (n copies). Images: CV_8UC3 RGB of any size (resized here).
  Eigen::MatrixXd sample(const std::vector<cv::Mat>& images, const std::vector<int>& tasks, int n,
                         bool mean, std::uint64_t seed) const;
  // cmp: the same with the standard normal noise given: z = prior mean + prior σ · eps, eps
  // (images · n) × latent, rows in sample()'s order (the check of python/cmpflow/models.py).
  Eigen::MatrixXd sample_noise(const std::vector<cv::Mat>& images, const std::vector<int>& tasks,
                               int n, const Eigen::MatrixXf& eps) const;
  // ln: the goal pixel (u, v) in each image's own pixel coordinates.
  Eigen::MatrixX2d localize_pixels(const std::vector<cv::Mat>& images,
                                   const std::vector<int>& tasks) const;
  // ln: the goal in the base frame: the pixel lifted to the plane of the class's grasp height.
  Eigen::Vector3d localize(const cv::Mat& image, const common::Camera& camera, int task) const;
  // perception: what the image shows of the task's target and its neighbours (docs/learning.md,
  // "Grasp perception"). No target (its objectness nowhere above one half) is found = false with
  // the reason; confidence is the objectness peak.
  common::Perception perceive(const cv::Mat& image, const common::Camera& camera, int task) const;
  // perception: the raw readout per (image, task), N × 4 — the objectness soft-argmax pixel (u, v)
  // in the image's own pixels and the attended (cos kθ, sin kθ) — what Python's
  // cmpflow.models.PerceptionNet.readout gives (tests/python/test_models.py).
  Eigen::MatrixXd perception_readout(const std::vector<cv::Mat>& images,
                                     const std::vector<int>& tasks) const;
  // yaw: (cos kθ, sin kθ) per (top view, task), N × 2; views CV_8UC3 RGB (resized to the
  // model's view size when they differ).
  Eigen::MatrixX2d yaw_readout(const std::vector<cv::Mat>& views,
                               const std::vector<int>& tasks) const;
  // yaw: `p` with the target's yaw read from `crop` (its top view around p.grasp_point, of the
  // window the model was trained on), and the source saying so; `p` unchanged when it found no
  // target, the crop is empty or the target is round (k = 0).
  common::Perception refine_yaw(const common::Perception& p, const common::Image& crop,
                                int task) const;

  struct Impl;

 private:
  explicit Predictor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Writes the curves as CSV and as a PNG plot (OpenCV): training loss and validation score.
void write_curves(const std::vector<EpochRecord>& curve, const std::string& kind,
                  const std::filesystem::path& csv, const std::filesystem::path& png);

// The Weights every draw of the weight model `m` fills in: its basis, space and the force space's
// gains, from the model's config (absent keys: BasisSpec's defaults and zero gains). Throws
// cmpflow::Error naming the model and key when a value is malformed.
common::Weights model_weights(const common::Model& m);
// Throws cmpflow::Error when `task` is not one of the `c.num_classes` tasks the model was trained on.
void check_task(const common::Task& task, const NetConfig& c);

}  // namespace cmpflow::learning
