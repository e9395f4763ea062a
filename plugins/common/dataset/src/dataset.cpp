// The dataset's in-memory side: the handle's lookups and summary, a split's images and masks and
// how demonstrations are appended to it, and the box mask. The file is written by
// dataset_writer.cpp and read by dataset_reader.cpp, on the HDF5 layer of hdf5_io.hpp.
#include "cmpflow/dataset/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <cstring>
#include <sstream>

namespace cmpflow::common {

std::int64_t Dataset::count(const std::string& split) const {
  for (std::size_t i = 0; i < splits.size(); ++i) {
    if (splits[i] == split) return counts[i];
  }
  std::string have;
  for (const auto& s : splits) have += (have.empty() ? "" : ", ") + s;
  throw Error("dataset " + path.string() + " has no split '" + split + "'; it has: " + have);
}

std::string Dataset::summary() const {
  std::ostringstream s;
  s << object_set << ":";
  for (std::size_t i = 0; i < splits.size(); ++i) {
    s << (i ? ", " : " ") << splits[i] << " " << counts[i];
  }
  s << "; " << image_width << "x" << image_height << " px; T=" << samples << "; " << num_classes
    << " classes";
  return s.str();
}

cv::Mat DatasetSplit::image(std::int64_t i) const {
  if (i < 0 || i >= size()) throw Error("image index " + std::to_string(i) + " out of range");
  cv::Mat m(height, width, CV_8UC3);
  std::memcpy(m.data, images.data() + i * height * width * 3, height * width * 3);
  return m;
}

cv::Mat DatasetSplit::mask(std::int64_t i) const {
  if (i < 0 || i >= size()) throw Error("mask index " + std::to_string(i) + " out of range");
  cv::Mat m(height, width, CV_8UC1);
  std::memcpy(m.data, masks.data() + i * height * width, height * width);
  return m;
}

namespace {
void append_row(Eigen::MatrixXd& m, const Eigen::VectorXd& row, const char* what) {
  if (m.rows() > 0 && m.cols() != row.size()) {
    throw Error(std::string("dataset: ") + what + " has " + std::to_string(row.size()) +
                " values, earlier demonstrations have " + std::to_string(m.cols()));
  }
  m.conservativeResize(m.rows() + 1, row.size());
  m.row(m.rows() - 1) = row.transpose();
}
}  // namespace

void DatasetSplit::append(const cv::Mat& rgb, const cv::Mat& mask_in, int task,
                          const Eigen::MatrixXd& trajectory, const Eigen::VectorXd& w_position,
                          const Eigen::VectorXd& w_force, const Eigen::Vector3d& goal,
                          const Eigen::Vector4d& bbox, const Scene& scene) {
  if (rgb.type() != CV_8UC3) throw Error("dataset: image must be 8-bit RGB (CV_8UC3)");
  if (mask_in.type() != CV_8UC1 || mask_in.size() != rgb.size()) {
    throw Error("dataset: mask must be CV_8UC1 of the image's size");
  }
  if (size() == 0) {
    height = rgb.rows;
    width = rgb.cols;
  } else if (rgb.rows != height || rgb.cols != width) {
    throw Error("dataset: image is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                ", earlier images are " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (trajectory.cols() != 3) throw Error("dataset: trajectories must be T x 3");
  if (!trajectories.empty() && trajectory.rows() != trajectories.front().rows()) {
    throw Error("dataset: trajectory has " + std::to_string(trajectory.rows()) +
                " samples, earlier ones have " + std::to_string(trajectories.front().rows()));
  }
  const cv::Mat c = rgb.isContinuous() ? rgb : rgb.clone();
  images.insert(images.end(), c.data, c.data + c.total() * 3);
  const cv::Mat mc = mask_in.isContinuous() ? mask_in : mask_in.clone();
  masks.insert(masks.end(), mc.data, mc.data + mc.total());
  tasks.conservativeResize(tasks.size() + 1);
  tasks[tasks.size() - 1] = task;
  trajectories.push_back(trajectory);
  if (w_position.size() > 0) append_row(weights_position.values, w_position, "position weights");
  if (w_force.size() > 0) append_row(weights_force.values, w_force, "force weights");
  append_row(goals, goal, "goal");
  append_row(bboxes, bbox, "bounding box");
  scenes.push_back(scene);
}

const DatasetSplit& DatasetContents::split(const std::string& name) const {
  std::string have;
  for (const auto& s : splits) {
    if (s.name == name) return s;
    have += (have.empty() ? "" : ", ") + s.name;
  }
  throw Error("dataset has no split '" + name + "'; it has: " + have);
}

cv::Mat box_mask(const Eigen::Vector4d& bbox, int height, int width) {
  cv::Mat m = cv::Mat::zeros(height, width, CV_8UC1);
  const int u0 = std::max(0, static_cast<int>(std::ceil(bbox[0] - 1e-9)));
  const int v0 = std::max(0, static_cast<int>(std::ceil(bbox[1] - 1e-9)));
  const int u1 = std::min(width - 1, static_cast<int>(std::floor(bbox[2] + 1e-9)));
  const int v1 = std::min(height - 1, static_cast<int>(std::floor(bbox[3] + 1e-9)));
  if (u1 >= u0 && v1 >= v0) m(cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1)).setTo(1);
  return m;
}

}  // namespace cmpflow::common
