// The dataset writer (layout in docs/datasets.md): checks the contents, builds the whole file in
// memory with HDF5's core driver, and hands its bytes to the atomic writer.
#include <algorithm>
#include <cmpflow/atomic_file.hpp>

#include "cmpflow/dataset/dataset.hpp"
#include "hdf5_io.hpp"

namespace cmpflow::common {
namespace fs = std::filesystem;
using namespace detail;

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Every split's arrays agree with its count, its trajectories' length and the dataset's
// classes, camera and table (the writer stores the camera and table once, for all scenes).
void check_contents(const DatasetContents& c) {
  if (c.splits.empty()) throw Error("dataset: no splits to write");
  if (c.class_names.empty()) throw Error("dataset: no class names");
  if (c.class_labels.size() != c.class_names.size()) {
    throw Error("dataset: " + std::to_string(c.class_labels.size()) + " class labels for " +
                std::to_string(c.class_names.size()) + " classes");
  }
  std::vector<std::string> seen;
  for (const auto& s : c.splits) {
    if (s.name.empty() || s.name.find('/') != std::string::npos) {
      throw Error("dataset: bad split name '" + s.name + "'");
    }
    if (std::find(seen.begin(), seen.end(), s.name) != seen.end()) {
      throw Error("dataset: split '" + s.name + "' given twice");
    }
    seen.push_back(s.name);
    const auto n = s.size();
    auto need = [&](bool ok, const std::string& what) {
      if (!ok) throw Error("dataset: split '" + s.name + "': " + what);
    };
    need(static_cast<std::int64_t>(s.images.size()) == n * s.height * s.width * 3,
         "images do not match N x H x W x 3");
    need(static_cast<std::int64_t>(s.masks.size()) == n * s.height * s.width,
         "masks do not match N x H x W");
    need(static_cast<std::int64_t>(s.trajectories.size()) == n, "one trajectory per demo");
    need(static_cast<std::int64_t>(s.scenes.size()) == n, "one scene per demo");
    need(s.goals.rows() == n && (n == 0 || s.goals.cols() == 3), "goals must be N x 3");
    need(s.bboxes.rows() == n && (n == 0 || s.bboxes.cols() == 4), "bboxes must be N x 4");
    need(s.weights_position.empty() || s.weights_position.values.rows() == n,
         "position weights must have N rows");
    need(s.weights_force.empty() || s.weights_force.values.rows() == n,
         "force weights must have N rows");
    const Eigen::Index T = n > 0 ? s.trajectories.front().rows() : s.phase.size();
    need(s.phase.size() == T, "phase must have T samples");
    for (std::int64_t i = 0; i < n; ++i) {
      need(s.trajectories[i].rows() == T && s.trajectories[i].cols() == 3,
           "trajectory " + std::to_string(i) + " is not T x 3");
      need(s.tasks[i] >= 0 && s.tasks[i] < static_cast<int>(c.class_names.size()),
           "task " + std::to_string(i) + " is not a class index");
      need(s.scenes[i].camera == c.camera,
           "scene " + std::to_string(i) + " has another camera than the dataset's");
      need(s.scenes[i].table == c.table,
           "scene " + std::to_string(i) + " has another table than the dataset's");
    }
  }
}

// The file-level attributes (format, object set, splits, camera, table, start, provenance) and
// the class names and labels.
void write_header(H5::Group& root, const DatasetContents& c) {
  attr_string(root, "format", kDatasetFormatName);
  attr_int(root, "format_version", kDatasetFormatVersion);
  attr_string(root, "object_set", c.object_set);
  attr_int(root, "num_classes", static_cast<std::int64_t>(c.class_names.size()));
  std::string order;
  for (const auto& s : c.splits) order += (order.empty() ? "" : ",") + s.name;
  attr_string(root, "splits", order);
  attr_int(root, "samples", c.splits.front().phase.size());
  const Camera& k = c.camera;
  attr_doubles(root, "camera_intrinsics",
               {double(k.width), double(k.height), k.fx, k.fy, k.cx, k.cy});
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rot = k.rotation;
  attr_doubles(root, "camera_rotation", std::vector<double>(rot.data(), rot.data() + 9));
  attr_doubles(root, "camera_position", {k.position.x(), k.position.y(), k.position.z()});
  attr_doubles(root, "table",
               {c.table.centre.x(), c.table.centre.y(), c.table.size.x(), c.table.size.y(),
                c.table.z, c.table.colour.x(), c.table.colour.y(), c.table.colour.z()});
  attr_doubles(root, "start", {c.start.x(), c.start.y(), c.start.z()});
  for (const auto& [key, value] : c.attributes) attr_string(root, "info_" + key, value);
  write_strings(root, "class_names", c.class_names);
  write_strings(root, "class_labels", c.class_labels);
}

void write_weights(H5::Group& g, const std::string& name, const WeightsTable& w, std::int64_t n) {
  const std::vector<hsize_t> dims = {static_cast<hsize_t>(n),
                                     static_cast<hsize_t>(w.values.cols())};
  const RowMajor rm = w.values;
  H5::DataSet ds = write_array<double>(g, name, dims, rm.data());
  attr_string(ds, "space", w.space);
  for (const auto& [k, v] : w.attributes) {
    H5::Attribute a = ds.createAttribute(k, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &v);
  }
}

// Scenes: a flat object table plus, per scene, its first row, seed and rejection count (the
// camera and table are the file's).
void write_split_scenes(H5::H5File& file, const std::string& gname, const DatasetSplit& s) {
  const auto n = static_cast<hsize_t>(s.size());
  std::vector<double> objects;
  std::vector<std::int64_t> start = {0};
  std::vector<std::uint64_t> seeds;
  std::vector<std::int32_t> rejected;
  for (std::size_t i = 0; i < s.scenes.size(); ++i) {
    const Scene& sc = s.scenes[i];
    for (const auto& o : sc.objects) {
      const double row[] = {static_cast<double>(i),
                            static_cast<double>(o.id),
                            static_cast<double>(o.class_index),
                            static_cast<double>(static_cast<int>(o.shape)),
                            o.size.x(),
                            o.size.y(),
                            o.size.z(),
                            o.position.x(),
                            o.position.y(),
                            o.position.z(),
                            o.yaw,
                            o.colour.x(),
                            o.colour.y(),
                            o.colour.z(),
                            o.mass};
      objects.insert(objects.end(), std::begin(row), std::end(row));
    }
    start.push_back(start.back() + static_cast<std::int64_t>(sc.objects.size()));
    seeds.push_back(sc.seed);
    rejected.push_back(sc.rejected);
  }
  const std::string sg = gname + "/scenes";
  make_group(file, sg);
  H5::Group scenes = file.openGroup(sg);
  const auto m = static_cast<hsize_t>(start.back());
  H5::DataSet ods =
      write_array<double>(scenes, "objects", {m, kObjectColumns.size()}, objects.data());
  std::string cols;
  for (const auto& col : kObjectColumns) cols += (cols.empty() ? "" : ",") + col;
  attr_string(ods, "columns", cols);
  write_array<std::int64_t>(scenes, "object_start", {n + 1}, start.data());
  write_array<std::uint64_t>(scenes, "seed", {n}, seeds.data());
  write_array<std::int32_t>(scenes, "rejected", {n}, rejected.data());
}

// One split's group: its count, per-demonstration arrays and scenes.
void write_split(H5::H5File& file, const DatasetSplit& s) {
  const std::string gname = "/" + s.name;
  make_group(file, gname);
  H5::Group g = file.openGroup(gname);
  const auto n = static_cast<hsize_t>(s.size());
  const auto H = static_cast<hsize_t>(s.height), W = static_cast<hsize_t>(s.width);
  const auto T = static_cast<hsize_t>(s.phase.size());
  attr_int(g, "count", static_cast<std::int64_t>(n));
  write_array<std::uint8_t>(g, "images", {n, H, W, 3}, s.images.data(), true);
  write_array<std::uint8_t>(g, "masks", {n, H, W}, s.masks.data(), true);
  std::vector<std::int32_t> tasks(s.tasks.data(), s.tasks.data() + n);
  write_array<std::int32_t>(g, "tasks", {n}, tasks.data());
  write_array<double>(g, "phase", {T}, s.phase.data());
  std::vector<double> traj;
  traj.reserve(n * T * 3);
  for (const auto& m : s.trajectories) {
    for (Eigen::Index t = 0; t < m.rows(); ++t) {
      for (int k = 0; k < 3; ++k) traj.push_back(m(t, k));
    }
  }
  H5::DataSet tds = write_array<double>(g, "trajectories", {n, T, 3}, traj.data());
  attr_string(tds, "frame", "base");
  if (!s.weights_position.empty()) write_weights(g, "weights_position", s.weights_position, n);
  if (!s.weights_force.empty()) write_weights(g, "weights_force", s.weights_force, n);
  const RowMajor goals = s.goals;
  write_array<double>(g, "goals", {n, 3}, goals.data());
  const RowMajor boxes = s.bboxes;
  write_array<double>(g, "bboxes", {n, 4}, boxes.data());
  write_split_scenes(file, gname, s);
}

// The whole file's bytes, built in memory (HDF5's core driver without a backing store).
std::string file_image(const fs::path& path, const DatasetContents& c) {
  H5::FileAccPropList in_memory;
  in_memory.setCore(16 << 20, false);
  H5::H5File file(path.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, in_memory);
  H5::Group root = file.openGroup("/");
  write_header(root, c);
  const Camera& k = c.camera;
  for (const auto& s : c.splits) {
    if (s.size() > 0 && (s.height != k.height || s.width != k.width)) {
      throw Error("dataset: split '" + s.name + "' has " + std::to_string(s.width) + "x" +
                  std::to_string(s.height) + " images, the camera is " + std::to_string(k.width) +
                  "x" + std::to_string(k.height));
    }
    if (s.phase.size() != c.splits.front().phase.size()) {
      throw Error("dataset: split '" + s.name + "' has another number of phase samples");
    }
    write_split(file, s);
  }
  file.flush(H5F_SCOPE_GLOBAL);
  const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);
  if (size <= 0) throw Error("dataset " + path.string() + ": HDF5 gave no file image");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file.getId(), bytes.data(), bytes.size()) != size) {
    throw Error("dataset " + path.string() + ": HDF5 gave an incomplete file image");
  }
  file.close();
  return bytes;
}

}  // namespace

Dataset write_dataset(const fs::path& path, const DatasetContents& c) {
  check_contents(c);
  // Built in memory, then written by the atomic writer: libhdf5 never writes the disk itself, so
  // a full disk is the atomic writer's clean error (after a failed write of its own, libhdf5 kept
  // the half-closed file in its tables and crashed at exit), and a reader sees the old file or
  // the whole new one.
  const std::string image = guarded(path, [&] { return file_image(path, c); });
  write_file_atomic(path, image);
  return open_dataset(path);
}

}  // namespace cmpflow::common
