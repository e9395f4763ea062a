// The dataset reader (layout in docs/datasets.md): opens a file only when it is a cmpflow dataset
// of this format version, and checks every count, shape, offset and code before it indexes with
// it, so that a truncated, foreign or altered file is an Error naming the file, never a crash.
#include <algorithm>

#include "cmpflow/dataset/dataset.hpp"
#include "hdf5_io.hpp"

namespace cmpflow::common {
namespace fs = std::filesystem;
using namespace detail;

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The file opened read-only, its format name and version checked.
Reader open_reader(const fs::path& path) {
  H5::Exception::dontPrint();
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw Error("dataset " + path.string() + " does not exist; build it with scene.BuildDataset");
  }
  if (!H5::H5File::isHdf5(path.string())) {
    throw Error("dataset " + path.string() + " is not an HDF5 file (truncated or foreign?)");
  }
  Reader r{path, H5::H5File()};
  try {
    r.file.openFile(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw Error("dataset " + path.string() + " cannot be opened (truncated?): " + e.getDetailMsg());
  }
  H5::Group root = r.file.openGroup("/");
  if (!root.attrExists("format") || r.get_string(root, "format") != kDatasetFormatName) {
    r.fail(std::string("is not a cmpflow dataset (no format = '") + kDatasetFormatName +
           "' attribute)");
  }
  const auto version = r.get_int(root, "format_version");
  if (version != kDatasetFormatVersion) {
    r.fail("has format version " + std::to_string(version) + ", this build reads version " +
           std::to_string(kDatasetFormatVersion) + "; rebuild the dataset with this build");
  }
  return r;
}

// The handle: splits in file order with their counts, image size, T and number of classes.
Dataset handle_from(const Reader& r) {
  Dataset d;
  d.path = r.path;
  H5::Group root = r.file.openGroup("/");
  d.object_set = r.get_string(root, "object_set");
  const std::string order = r.get_string(root, "splits");
  std::stringstream ss(order);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (!root.nameExists(name)) r.fail("split '" + name + "' is listed but missing (truncated?)");
    H5::Group g = r.file.openGroup("/" + name);
    d.splits.push_back(name);
    d.counts.push_back(r.get_int(g, "count"));
  }
  const auto intr = r.get_doubles(root, "camera_intrinsics", 6);
  d.image_width = r.to_int(intr[0], "the camera's width (camera_intrinsics[0])");
  d.image_height = r.to_int(intr[1], "the camera's height (camera_intrinsics[1])");
  if (d.image_width < 1 || d.image_height < 1) {
    r.fail("the camera is " + std::to_string(d.image_width) + "x" + std::to_string(d.image_height) +
           " px (camera_intrinsics); images need a pixel at least");
  }
  d.num_classes = r.to_int(r.get_int(root, "num_classes"), "attribute 'num_classes'");
  d.samples = r.to_int(r.get_int(root, "samples"), "attribute 'samples'");
  return d;
}

// The file-level part of the contents: object set, classes, camera, table, start, provenance.
DatasetContents read_header_locked(const Reader& r) {
  DatasetContents c;
  H5::Group root = r.file.openGroup("/");
  c.object_set = r.get_string(root, "object_set");
  const auto nc = static_cast<hsize_t>(r.get_int(root, "num_classes"));
  c.class_names = r.read_strings(root, "class_names", nc);
  c.class_labels = r.read_strings(root, "class_labels", nc);
  const auto intr = r.get_doubles(root, "camera_intrinsics", 6);
  c.camera.width = r.to_int(intr[0], "the camera's width (camera_intrinsics[0])");
  c.camera.height = r.to_int(intr[1], "the camera's height (camera_intrinsics[1])");
  c.camera.fx = intr[2];
  c.camera.fy = intr[3];
  c.camera.cx = intr[4];
  c.camera.cy = intr[5];
  const auto rot = r.get_doubles(root, "camera_rotation", 9);
  c.camera.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rot.data());
  const auto pos = r.get_doubles(root, "camera_position", 3);
  c.camera.position = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  const auto table = r.get_doubles(root, "table", 8);
  c.table.centre = Eigen::Vector2d(table[0], table[1]);
  c.table.size = Eigen::Vector2d(table[2], table[3]);
  c.table.z = table[4];
  c.table.colour = Eigen::Vector3d(table[5], table[6], table[7]);
  const auto st = r.get_doubles(root, "start", 3);
  c.start = Eigen::Vector3d(st[0], st[1], st[2]);
  for (int i = 0; i < root.getNumAttrs(); ++i) {
    H5::Attribute a = root.openAttribute(static_cast<unsigned>(i));
    const std::string an = a.getName();
    if (an.rfind("info_", 0) == 0) {
      std::string v;
      a.read(a.getStrType(), v);
      c.attributes[an.substr(5)] = v;
    }
  }
  return c;
}

// A split's weights of one space (absent: an empty table), with their basis attributes.
WeightsTable read_weights(const Reader& r, const H5::Group& g, const std::string& gname,
                          const std::string& name, std::int64_t n) {
  WeightsTable w;
  if (!g.nameExists(name)) return w;
  H5::DataSet ds = g.openDataSet(name);
  const auto d = r.dims(ds);
  if (d.size() != 2 || static_cast<std::int64_t>(d[0]) != n) {
    r.fail("array '" + gname + "/" + name + "' must be N x W with N = " + std::to_string(n));
  }
  std::vector<double> v(d[0] * d[1]);
  if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  w.values = Eigen::Map<RowMajor>(v.data(), d[0], d[1]);
  for (int i = 0; i < ds.getNumAttrs(); ++i) {
    H5::Attribute a = ds.openAttribute(static_cast<unsigned>(i));
    const std::string an = a.getName();
    if (an == "space") {
      std::string s;
      a.read(a.getStrType(), s);
      w.space = s;
    } else if (a.getTypeClass() == H5T_FLOAT && a.getSpace().getSimpleExtentNpoints() == 1) {
      double x = 0;
      a.read(H5::PredType::NATIVE_DOUBLE, &x);
      w.attributes[an] = x;
    }
  }
  return w;
}

// The split's per-demonstration arrays: images, masks, tasks, phase, trajectories, weights,
// goals, boxes (each read with its shape checked).
void read_split_arrays(const Reader& r, H5::Group& g, const std::string& name, const Dataset& d,
                       hsize_t n, DatasetSplit& s) {
  const auto H = static_cast<hsize_t>(d.image_height), W = static_cast<hsize_t>(d.image_width);
  const auto T = static_cast<hsize_t>(d.samples);
  s.height = d.image_height;
  s.width = d.image_width;
  s.images = r.read<std::uint8_t>(g, name, "images", {n, H, W, 3});
  s.masks = r.read<std::uint8_t>(g, name, "masks", {n, H, W});
  const auto tasks = r.read<std::int32_t>(g, name, "tasks", {n});
  s.tasks = Eigen::Map<const Eigen::VectorXi>(tasks.data(), static_cast<Eigen::Index>(n));
  const auto phase = r.read<double>(g, name, "phase", {T});
  s.phase = Eigen::Map<const Eigen::VectorXd>(phase.data(), static_cast<Eigen::Index>(T));
  const auto traj = r.read<double>(g, name, "trajectories", {n, T, 3});
  s.trajectories.resize(n);
  for (hsize_t i = 0; i < n; ++i) {
    s.trajectories[i] = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        traj.data() + i * T * 3, static_cast<Eigen::Index>(T), 3);
  }
  s.weights_position = read_weights(r, g, name, "weights_position", n);
  s.weights_force = read_weights(r, g, name, "weights_force", n);
  const auto goals = r.read<double>(g, name, "goals", {n, 3});
  s.goals = Eigen::Map<const RowMajor>(goals.data(), n, 3);
  const auto boxes = r.read<double>(g, name, "bboxes", {n, 4});
  s.bboxes = Eigen::Map<const RowMajor>(boxes.data(), n, 4);
}

// One row of a split's scenes/objects table as an object (its class checked against the set).
SceneObject object_from_row(const Reader& r, const double* row, const DatasetContents& header,
                            hsize_t scene) {
  SceneObject o;
  const int classes = static_cast<int>(header.class_names.size());
  const std::string of = "scene " + std::to_string(scene) + "'s object ";
  o.id = r.to_int(row[1], of + "id");
  o.class_index = r.to_int(row[2], of + "class");
  if (o.class_index < 0 || o.class_index >= classes) {
    r.fail("object of scene " + std::to_string(scene) + " has class " +
           std::to_string(o.class_index) + " outside [0, " + std::to_string(classes) + ")");
  }
  o.class_name = header.class_names[o.class_index];
  o.label = header.class_labels[o.class_index];
  const int shape = r.to_int(row[3], of + "shape code");
  if (shape < 0 || shape > 2) r.fail("bad shape code " + std::to_string(shape));
  o.shape = static_cast<Shape>(shape);
  o.size = Eigen::Vector3d(row[4], row[5], row[6]);
  o.position = Eigen::Vector3d(row[7], row[8], row[9]);
  o.yaw = row[10];
  o.colour = Eigen::Vector3d(row[11], row[12], row[13]);
  o.mass = row[14];
  return o;
}

// The split's scenes: the objects of scene i are rows object_start[i] .. object_start[i+1] of
// the objects table, so the offsets must start at 0, never fall and end at the table's length.
void read_split_scenes(const Reader& r, H5::Group& g, const std::string& name, hsize_t n,
                       const DatasetContents& header, DatasetSplit& s) {
  if (!g.nameExists("scenes")) r.fail("missing group '" + name + "/scenes'");
  H5::Group sg = g.openGroup("scenes");
  const std::string sgn = name + "/scenes";
  const auto start = r.read<std::int64_t>(sg, sgn, "object_start", {n + 1});
  if (start.front() != 0 || start.back() < 0) {
    r.fail("'" + sgn + "/object_start' runs from " + std::to_string(start.front()) + " to " +
           std::to_string(start.back()) + "; it must start at 0 and not fall");
  }
  for (hsize_t i = 0; i < n; ++i) {
    if (start[i] > start[i + 1]) r.fail("'" + sgn + "/object_start' is not monotone");
  }
  const auto m = static_cast<hsize_t>(start.back());
  const auto objects = r.read<double>(sg, sgn, "objects", {m, kObjectColumns.size()});
  const auto seeds = r.read<std::uint64_t>(sg, sgn, "seed", {n});
  const auto rejected = r.read<std::int32_t>(sg, sgn, "rejected", {n});
  const std::size_t C = kObjectColumns.size();
  s.scenes.resize(n);
  for (hsize_t i = 0; i < n; ++i) {
    Scene& sc = s.scenes[i];
    sc.table = header.table;
    sc.camera = header.camera;
    sc.start = header.start;
    sc.object_set = header.object_set;
    sc.num_classes = static_cast<int>(header.class_names.size());
    sc.seed = seeds[i];
    sc.rejected = rejected[i];
    for (std::int64_t k = start[i]; k < start[i + 1]; ++k) {
      sc.objects.push_back(object_from_row(r, objects.data() + k * C, header, i));
    }
  }
}

DatasetSplit read_split_locked(const Reader& r, const std::string& name,
                               const DatasetContents& header) {
  H5::Group root = r.file.openGroup("/");
  const Dataset d = handle_from(r);
  if (std::find(d.splits.begin(), d.splits.end(), name) == d.splits.end()) {
    std::string have;
    for (const auto& s : d.splits) have += (have.empty() ? "" : ", ") + s;
    r.fail("has no split '" + name + "'; it has: " + have);
  }
  H5::Group g = r.file.openGroup("/" + name);
  DatasetSplit s;
  s.name = name;
  const auto n = static_cast<hsize_t>(r.get_int(g, "count"));
  read_split_arrays(r, g, name, d, n, s);
  read_split_scenes(r, g, name, n, header, s);
  return s;
}

}  // namespace

Dataset open_dataset(const fs::path& path) {
  return guarded(path, [&] { return handle_from(open_reader(path)); });
}

DatasetSplit read_split(const fs::path& path, const std::string& split) {
  return guarded(path, [&] {
    const Reader r = open_reader(path);
    return read_split_locked(r, split, read_header_locked(r));
  });
}

DatasetContents read_dataset(const fs::path& path) {
  return guarded(path, [&] {
    const Reader r = open_reader(path);
    DatasetContents c = read_header_locked(r);
    for (const auto& name : handle_from(r).splits) {
      c.splits.push_back(read_split_locked(r, name, c));
    }
    return c;
  });
}

}  // namespace cmpflow::common
