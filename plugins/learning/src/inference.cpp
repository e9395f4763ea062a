// Predictor: a loaded, checked model for sampling weights and localizing goals.
#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>

#include "cmpflow/learning/networks.hpp"
#include "perception_internal.hpp"

namespace cmpflow::learning {

struct Predictor::Impl {
  common::Model model;
  Network net;
  std::vector<double> heights;  // ln, perception
  // perception: each class's shape and size (shape unset: a class the training split lacked)
  std::vector<std::optional<common::PerceivedObject>> shapes;
  double table_z = 0.0;
  double crop_window = 0.0;  // yaw: the side of the crops' square (m)
};

namespace {

// A perception checkpoint's class shapes and table height; throws Error naming the file.
// A checkpoint's number entry `key`; throws Error naming the file when missing or malformed.
double config_double(const std::map<std::string, std::string>& config, const std::string& key,
                     const std::string& kind, const std::string& where) {
  const auto it = config.find(key);
  if (it == config.end()) throw Error(kind + " checkpoint " + where + " has no " + key);
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw Error(kind + " checkpoint " + where + ": malformed " + key + " '" + it->second + "'");
  }
}

// A perception or yaw checkpoint's class shapes ("-" for a class its training split lacked).
void parse_class_shapes(const std::map<std::string, std::string>& config, const std::string& kind,
                        const std::string& where, int classes, Predictor::Impl& impl) {
  const auto shapes = config.find("class_shapes");
  if (shapes == config.end()) throw Error(kind + " checkpoint " + where + " has no class shapes");
  std::istringstream in(shapes->second);
  for (std::string item; std::getline(in, item, ';');) {
    impl.shapes.push_back(item == "-" ? std::nullopt
                                      : std::optional(parse_shape_entry(item, where)));
  }
  if (static_cast<int>(impl.shapes.size()) != classes) {
    throw Error(kind + " checkpoint " + where + " has " + std::to_string(impl.shapes.size()) +
                " class shapes for " + std::to_string(classes) + " classes");
  }
}

// A perception checkpoint's class shapes and table height; throws Error naming the file.
void parse_perception_meta(const std::map<std::string, std::string>& config,
                           const std::string& where, int classes, Predictor::Impl& impl) {
  parse_class_shapes(config, "perception", where, classes, impl);
  impl.table_z = config_double(config, "table_z", "perception", where);
}

// A yaw checkpoint's class shapes and the crops' window.
void parse_yaw_meta(const std::map<std::string, std::string>& config, const std::string& where,
                    int classes, Predictor::Impl& impl) {
  parse_class_shapes(config, "yaw", where, classes, impl);
  impl.crop_window = config_double(config, "window", "yaw", where);
  if (!(impl.crop_window > 0)) {
    throw Error("yaw checkpoint " + where + ": the window must be positive, not " +
                config.at("window"));
  }
}

}  // namespace

Predictor::Predictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Predictor::~Predictor() = default;
const NetConfig& Predictor::config() const { return impl_->net.config; }
const common::Model& Predictor::model() const { return impl_->model; }

std::vector<double> parse_heights(const std::map<std::string, std::string>& config,
                                  const std::string& where, int classes) {
  const auto it = config.find("grasp_height");
  if (it == config.end()) throw Error("ln checkpoint " + where + " has no grasp heights");
  std::vector<double> h;
  std::istringstream in(it->second);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      h.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw Error("ln checkpoint " + where + ": malformed grasp height '" + item + "'");
    }
  }
  if (static_cast<int>(h.size()) != classes) {
    throw Error("ln checkpoint " + where + " has " + std::to_string(h.size()) +
                " grasp heights for " + std::to_string(classes) + " classes");
  }
  return h;
}

std::shared_ptr<const Predictor> Predictor::load(const common::Model& model,
                                                 const std::string& expected_kind) {
  const std::string where = "model " + model.path.string();
  if (!expected_kind.empty() && model.kind != expected_kind) {
    throw Error(where + " is a '" + model.kind + "' model; this node needs a '" + expected_kind +
                "' model (train it with learning.Train" +
                (expected_kind == "ln"           ? std::string("LN")
                 : expected_kind == "perception" ? std::string("Perception")
                 : expected_kind == "yaw"        ? std::string("Yaw")
                                                 : std::string("CMP or TrainNN")) +
                ")");
  }
  if (model.format_version != kCheckpointVersion) {
    throw Error(where + " was written with checkpoint version " +
                std::to_string(model.format_version) + ", this build reads version " +
                std::to_string(kCheckpointVersion) + "; retrain it (--rerun the training node)");
  }
  auto impl = std::make_unique<Impl>();
  impl->model = model;
  std::map<std::string, std::string> file_config;
  impl->net = load_checkpoint(model.path, &file_config);
  const NetConfig& c = impl->net.config;
  if (c.kind != model.kind) {
    throw Error(where + ": the Model value says kind '" + model.kind + "' but the file holds a '" +
                c.kind + "' network");
  }
  for (const auto& [key, value] : c.to_map()) {
    const auto it = model.config.find(key);
    if (it == model.config.end()) {
      throw Error(where + ": the Model value has no '" + key + "' entry (the file has " + key +
                  "=" + value + ")");
    }
    if (it->second != value) {
      throw Error(where + ": the Model value says " + key + "=" + it->second +
                  " but the checkpoint file has " + key + "=" + value +
                  "; the file was replaced by another network's; retrain (--rerun)");
    }
  }
  if (c.kind == "ln" || c.kind == "perception") {
    impl->heights = parse_heights(file_config, model.path.string(), c.num_classes);
  }
  if (c.kind == "perception") {
    parse_perception_meta(file_config, model.path.string(), c.num_classes, *impl);
  }
  if (c.kind == "yaw") parse_yaw_meta(file_config, model.path.string(), c.num_classes, *impl);
  impl->net.module().eval();
  return std::shared_ptr<const Predictor>(new Predictor(std::move(impl)));
}

namespace {
void check_tasks(const std::vector<cv::Mat>& images, const std::vector<int>& tasks) {
  if (images.size() != tasks.size()) {
    throw Error(std::to_string(images.size()) + " images but " + std::to_string(tasks.size()) +
                " tasks");
  }
}
}  // namespace

namespace {
Eigen::MatrixXd to_eigen(const torch::Tensor& t) {
  const auto w = t.to(torch::kFloat64).contiguous();
  Eigen::MatrixXd out(w.size(0), w.size(1));
  const auto a = w.accessor<double, 2>();
  for (std::int64_t i = 0; i < w.size(0); ++i)
    for (std::int64_t j = 0; j < w.size(1); ++j) out(i, j) = a[i][j];
  return out;
}

// cmp: w for the noise `eps` (undefined: z = the prior's mean).
torch::Tensor cmp_weights(CmpNet& net, const torch::Tensor& x, const torch::Tensor& onehot, int n,
                          const torch::Tensor& eps) {
  const auto h = net->embed(x, onehot).repeat_interleave(n, 0);
  const auto p = net->prior(h);
  const torch::Tensor z = eps.defined() ? p.mean + (0.5 * p.logvar).exp() * eps : p.mean;
  return denormalize_weights(net->decode(h, z), net->w_mean, net->w_std, net->w_metric_inv);
}
}  // namespace

Eigen::MatrixXd Predictor::sample(const std::vector<cv::Mat>& images, const std::vector<int>& tasks,
                                  int n, bool mean, std::uint64_t seed) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.cmp && !net.nn) {
    throw Error("a '" + net.config.kind + "' model does not sample weights");
  }
  if (n < 1) throw Error("samples per image must be at least 1, got " + std::to_string(n));
  torch::NoGradGuard no_grad;
  const auto x = image_tensor(images, net.config.width, net.config.height);
  const auto onehot = one_hot(tasks, {}, net.config.num_classes);
  if (!net.cmp) {
    return to_eigen(denormalize_weights(net.nn->forward(x, onehot), net.nn->w_mean, net.nn->w_std,
                                        net.nn->w_metric_inv)
                        .repeat_interleave(n, 0));
  }
  torch::Tensor eps;
  if (!mean) {
    // Noise from a local generator: concurrent calls do not share torch's global one.
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> normal;
    eps = torch::empty({static_cast<std::int64_t>(images.size()) * n, net.config.latent},
                       torch::kFloat32);
    auto* e = eps.data_ptr<float>();
    for (std::int64_t i = 0; i < eps.numel(); ++i) e[i] = normal(rng);
  }
  return to_eigen(cmp_weights(net.cmp, x, onehot, n, eps));
}

Eigen::MatrixXd Predictor::sample_noise(const std::vector<cv::Mat>& images,
                                        const std::vector<int>& tasks, int n,
                                        const Eigen::MatrixXf& eps) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.cmp) throw Error("only a cmp model samples from noise");
  const auto rows = static_cast<std::int64_t>(images.size()) * n;
  if (n < 1 || eps.rows() != rows || eps.cols() != net.config.latent) {
    throw Error("noise of " + std::to_string(eps.rows()) + " x " + std::to_string(eps.cols()) +
                " for " + std::to_string(rows) + " samples of a latent of " +
                std::to_string(net.config.latent));
  }
  torch::NoGradGuard no_grad;
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> e = eps;
  const auto noise =
      torch::from_blob(const_cast<float*>(e.data()), {rows, eps.cols()}, torch::kFloat32).clone();
  return to_eigen(cmp_weights(net.cmp, image_tensor(images, net.config.width, net.config.height),
                              one_hot(tasks, {}, net.config.num_classes), n, noise));
}

Eigen::MatrixX2d Predictor::localize_pixels(const std::vector<cv::Mat>& images,
                                            const std::vector<int>& tasks) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.ln) throw Error("a '" + net.config.kind + "' model does not localize; use an ln model");
  torch::NoGradGuard no_grad;
  const auto loc =
      net.ln->locate(net.ln->forward(image_tensor(images, net.config.width, net.config.height),
                                     one_hot(tasks, {}, net.config.num_classes)));
  const auto a = loc.accessor<float, 2>();
  Eigen::MatrixX2d px(loc.size(0), 2);
  for (std::int64_t i = 0; i < loc.size(0); ++i) {
    px.row(i) = to_source_pixel(a[i][0], a[i][1], net.config.width, net.config.height,
                                images[i].cols, images[i].rows)
                    .transpose();
  }
  return px;
}

namespace {
// A pixel of `image` (which may be a resized copy of the camera's) lifted to the plane z.
Eigen::Vector3d lift(const Eigen::Vector2d& px, const cv::Mat& image, const common::Camera& camera,
                     double z) {
  const Eigen::Vector2d cam_px((px.x() + 0.5) * camera.width / image.cols - 0.5,
                               (px.y() + 0.5) * camera.height / image.rows - 0.5);
  return camera.unproject(cam_px, z);
}
}  // namespace

Eigen::Vector3d Predictor::localize(const cv::Mat& image, const common::Camera& camera,
                                    int task) const {
  const Eigen::Vector2d px = localize_pixels({image}, {task}).row(0).transpose();
  return lift(px, image, camera, impl_->heights.at(task));
}

namespace {

// The neighbours in a perception's map (CV_32F probabilities at the network's size): each
// connected region above one half, its pixels' corners lifted to the table plane, as the smallest
// rectangle around them. Their height is not seen: each stands as a tall box (30 cm), so that it
// counts against the fingers whatever its height.
std::vector<common::PerceivedObject> neighbours_of(const cv::Mat& probability,
                                                   const common::Camera& camera, double table_z) {
  cv::Mat occupied = probability > 0.5;
  cv::Mat labels;
  const int n = cv::connectedComponents(occupied, labels, 8, CV_32S);
  std::vector<std::vector<cv::Point2f>> regions(std::max(0, n - 1));
  const double sx = static_cast<double>(camera.width) / probability.cols;
  const double sy = static_cast<double>(camera.height) / probability.rows;
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) {
      const int l = labels.at<int>(v, u);
      if (l == 0) continue;
      for (const auto& [du, dv] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
        const Eigen::Vector2d cam_px((u + du) * sx - 0.5, (v + dv) * sy - 0.5);
        const Eigen::Vector3d p = camera.unproject(cam_px, table_z);
        regions[l - 1].emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
    }
  }
  constexpr double kHeight = 0.30;
  std::vector<common::PerceivedObject> out;
  for (const auto& points : regions) {
    const cv::RotatedRect r = cv::minAreaRect(points);
    common::PerceivedObject o;
    o.shape = common::Shape::kBox;
    o.size = Eigen::Vector3d(r.size.width, r.size.height, kHeight);
    o.position = Eigen::Vector3d(r.center.x, r.center.y, table_z + 0.5 * kHeight);
    o.yaw = r.angle * M_PI / 180.0;
    out.push_back(o);
  }
  return out;
}

}  // namespace

Eigen::MatrixXd Predictor::perception_readout(const std::vector<cv::Mat>& images,
                                              const std::vector<int>& tasks) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.perception) {
    throw Error("a '" + net.config.kind + "' model does not perceive; use a perception model");
  }
  torch::NoGradGuard no_grad;
  const auto maps =
      net.perception->forward(image_tensor(images, net.config.width, net.config.height),
                              one_hot(tasks, {}, net.config.num_classes));
  const auto loc = net.perception->locate(maps).to(torch::kFloat64);
  const auto yaw = PerceptionNetImpl::yaw(maps).to(torch::kFloat64);
  Eigen::MatrixXd out(loc.size(0), 4);
  for (std::int64_t i = 0; i < loc.size(0); ++i) {
    out.row(i).head<2>() =
        to_source_pixel(loc[i][0].item<double>(), loc[i][1].item<double>(), net.config.width,
                        net.config.height, images[i].cols, images[i].rows)
            .transpose();
    out(i, 2) = yaw[i][0].item<double>();
    out(i, 3) = yaw[i][1].item<double>();
  }
  return out;
}

common::Perception Predictor::perceive(const cv::Mat& image, const common::Camera& camera,
                                       int task) const {
  Network& net = impl_->net;
  if (!net.perception) {
    throw Error("a '" + net.config.kind + "' model does not perceive; use a perception model");
  }
  if (task < 0 || task >= net.config.num_classes) {
    throw Error("task class " + std::to_string(task) + " is outside the model's " +
                std::to_string(net.config.num_classes) + " classes");
  }
  torch::NoGradGuard no_grad;
  const auto maps =
      net.perception->forward(image_tensor({image}, net.config.width, net.config.height),
                              one_hot({task}, {}, net.config.num_classes));
  const double peak = torch::sigmoid(maps[0][0]).max().item<double>();
  const auto loc = net.perception->locate(maps);
  const auto yaw = PerceptionNetImpl::yaw(maps);
  common::Perception p;
  p.source = "learned perception (" + impl_->model.path.filename().string() + ")";
  p.confidence = std::clamp(peak, 0.0, 1.0);
  p.found = peak >= 0.5 && impl_->shapes[task].has_value();
  if (!impl_->shapes[task]) {
    p.reason = "the model knows no shape for class " + std::to_string(task);
  } else if (!p.found) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "the target's objectness peaks at %.2f (< 0.5)", peak);
    p.reason = buf;
  }
  const Eigen::Vector2d px =
      to_source_pixel(loc[0][0].item<double>(), loc[0][1].item<double>(), net.config.width,
                      net.config.height, image.cols, image.rows);
  p.grasp_point = lift(px, image, camera, impl_->heights.at(task));
  if (impl_->shapes[task]) {
    p.target = *impl_->shapes[task];
    const int k = common::yaw_symmetry(p.target.shape, p.target.size);
    p.target.yaw = k > 0 ? std::atan2(yaw[0][1].item<double>(), yaw[0][0].item<double>()) / k : 0.0;
    // The solid's centre under the grasp point (common::grasp_point's rule, inverted).
    const double h = p.target.size.z();
    p.target.position = p.grasp_point - Eigen::Vector3d(0, 0, 0.5 * h - std::min(0.5 * h, 0.04));
  }
  cv::Mat neighbours(net.config.height, net.config.width, CV_32F);
  const auto prob = torch::sigmoid(maps[0][3]).contiguous();
  std::memcpy(neighbours.data, prob.data_ptr<float>(), sizeof(float) * prob.numel());
  p.neighbours = neighbours_of(neighbours, camera, impl_->table_z);
  return p;
}

Eigen::MatrixX2d Predictor::yaw_readout(const std::vector<cv::Mat>& views,
                                        const std::vector<int>& tasks) const {
  check_tasks(views, tasks);
  Network& net = impl_->net;
  if (!net.yaw) {
    throw Error("a '" + net.config.kind + "' model does not read yaws from crops; use a yaw model");
  }
  torch::NoGradGuard no_grad;
  const auto y = net.yaw
                     ->forward(image_tensor(views, net.config.width, net.config.height),
                               one_hot(tasks, {}, net.config.num_classes))
                     .to(torch::kFloat64)
                     .contiguous();
  Eigen::MatrixX2d out(y.size(0), 2);
  const auto a = y.accessor<double, 2>();
  for (std::int64_t i = 0; i < y.size(0); ++i) out.row(i) << a[i][0], a[i][1];
  return out;
}

common::Perception Predictor::refine_yaw(const common::Perception& p, const common::Image& crop,
                                         int task) const {
  if (!p.found || crop.rgb.empty()) return p;
  const int k = common::yaw_symmetry(p.target.shape, p.target.size);
  if (k == 0) return p;
  const NetConfig& c = impl_->net.config;
  if (task < 0 || task >= c.num_classes) {
    throw Error("task class " + std::to_string(task) + " is outside the yaw model's " +
                std::to_string(c.num_classes) + " classes");
  }
  const cv::Mat view = common::top_view(crop, p.grasp_point, impl_->crop_window, c.width);
  const Eigen::MatrixX2d cs = yaw_readout({view}, {task});
  common::Perception out = p;
  out.target.yaw = std::atan2(cs(0, 1), cs(0, 0)) / k;
  out.source += " + yaw from a crop (model " + impl_->model.path.filename().string() + ")";
  return out;
}

}  // namespace cmpflow::learning
