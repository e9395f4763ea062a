// Datasets of demonstrations: the HDF5 file format and the Dataset value that names one.
//
// A Dataset value is a HANDLE (the file's path, its splits and a summary), never the data: graphs
// pass it between nodes and the cache copies the file once. The reader and writer live here, in
// plugins/common/dataset (cmpflow_dataset), because the learning plugin reads what the scene
// plugin writes and plugins may only share code through common. The layout (one file per object set
// and size; groups per split; images N×H×W×3 uint8, trajectories N×T×3, weights in position and
// force space, goals, boxes, masks, scene descriptions) is documented for h5py users in
// docs/datasets.md. HDF5 is this library's private dependency: its users include no HDF5 header and
// link no HDF5.
//
// Every failure a user can cause (missing file, truncated or foreign file, another format version,
// a missing split or array, inconsistent shapes) throws cmpflow::Error naming the file and the fix.
// Writes are atomic: a temp file in the same directory, renamed over the target when complete.
// The HDF5 library is not built thread-safe on Debian, so all calls here are serialised.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cmpflow/types/camera.hpp"
#include "cmpflow/types/scene.hpp"

namespace cmpflow::common {

inline constexpr int kDatasetFormatVersion = 1;
inline constexpr const char* kDatasetFormatName = "cmpflow-dataset";

// The value passed between nodes: where the file is and what is in it.
struct Dataset {
  std::filesystem::path path;
  std::vector<std::string> splits;   // in file order, e.g. train, val, test
  std::vector<std::int64_t> counts;  // demonstrations per split
  std::string object_set;
  int num_classes = 0;
  int image_width = 0, image_height = 0;
  int samples = 0;  // T, phase samples per trajectory

  std::int64_t count(const std::string& split) const;  // throws Error for an unknown split
  std::string summary() const;  // "cubes: train 1000, val 200, test 1000; 128x128 px; T=100"
};

// RBF weights of one space for every demonstration of a split, with the basis they belong to
// (copied from the primitives plugin's Weights so that a reader can rebuild the trajectories).
struct WeightsTable {
  Eigen::MatrixXd values;                    // N × W, one row per demonstration; 0 cols: absent
  std::string space;                         // "position" or "force"
  std::map<std::string, double> attributes;  // basis: kernels, width, dims, ... (free form)
  bool empty() const { return values.cols() == 0; }
};

struct DatasetSplit {
  std::string name;
  int height = 0, width = 0;
  std::vector<std::uint8_t> images;  // N·H·W·3, RGB, row-major (N, H, W, 3)
  std::vector<std::uint8_t> masks;   // N·H·W, 1 where the target is visible, else 0
  Eigen::VectorXi tasks;             // N target class indices
  Eigen::VectorXd phase;             // T phase samples in [0, 1] (shared by all demonstrations)
  std::vector<Eigen::MatrixXd> trajectories;  // N of T × 3 gripper positions, base frame
  WeightsTable weights_position, weights_force;
  Eigen::MatrixXd goals;      // N × 3 grasp points, base frame
  Eigen::MatrixXd bboxes;     // N × 4 target boxes (u0, v0, u1, v1) in pixels, inclusive
  std::vector<Scene> scenes;  // N scene descriptions

  std::int64_t size() const { return static_cast<std::int64_t>(tasks.size()); }
  // Image i as a CV_8UC3 RGB matrix (a copy), and its mask as CV_8UC1.
  cv::Mat image(std::int64_t i) const;
  cv::Mat mask(std::int64_t i) const;
  // Appends one demonstration (checks that its shapes match the split's).
  void append(const cv::Mat& rgb, const cv::Mat& mask, int task, const Eigen::MatrixXd& trajectory,
              const Eigen::VectorXd& w_position, const Eigen::VectorXd& w_force,
              const Eigen::Vector3d& goal, const Eigen::Vector4d& bbox, const Scene& scene);
};

// The whole file.
struct DatasetContents {
  std::string object_set;
  std::vector<std::string> class_names;   // per class index
  std::vector<std::string> class_labels;  // text on the objects' tops, per class index
  Camera camera;
  TableTop table;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  std::map<std::string, std::string> attributes;  // provenance: seed, planner, rejections, ...
  std::vector<DatasetSplit> splits;

  const DatasetSplit& split(const std::string& name) const;  // throws Error naming those present
};

// Writes atomically (temp + rename); throws Error on inconsistent contents or an I/O failure.
// The bytes depend only on the contents (no timestamps), so the same contents give the same file.
Dataset write_dataset(const std::filesystem::path& path, const DatasetContents& contents);
// Opens the file, checks its format and version, and returns the handle.
Dataset open_dataset(const std::filesystem::path& path);
// Reads one split (with the file-level camera, table and class names restored into its scenes).
DatasetSplit read_split(const std::filesystem::path& path, const std::string& split);
DatasetContents read_dataset(const std::filesystem::path& path);

// The filled rectangle of a box (u0, v0, u1, v1), as a CV_8UC1 0/1 mask: the localization
// network's per-pixel target.
cv::Mat box_mask(const Eigen::Vector4d& bbox, int height, int width);

}  // namespace cmpflow::common
