// HDF5 reader and writer of demonstration datasets (layout in docs/datasets.md).
#include "cmpflow/dataset/dataset.hpp"

#include <H5Cpp.h>

#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>

namespace cmpflow::common {
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// In-memory helpers
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// HDF5
// ---------------------------------------------------------------------------------------------
namespace {

// Debian's HDF5 is not built thread-safe: every call into it goes through this lock.
std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

// Object-column layout of the per-split scene table (documented in docs/datasets.md).
const std::vector<std::string> kObjectColumns = {"scene",  "id",     "class", "shape", "size_x",
                                                 "size_y", "size_z", "x",     "y",     "z",
                                                 "yaw",    "r",      "g",     "b",     "mass"};

H5::DSetCreatPropList plain_dcpl() {
  H5::DSetCreatPropList p;
  H5Pset_obj_track_times(p.getId(), 0);  // no timestamps: same contents, same bytes
  return p;
}

void make_group(H5::H5File& file, const std::string& name) {
  // Created with the C API to switch timestamps off (the C++ API has no group property list).
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  const hid_t g = H5Gcreate2(file.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (g < 0) throw Error("dataset: cannot create group " + name);
  H5Gclose(g);
}

template <class T>
H5::PredType pred();
template <>
H5::PredType pred<double>() {
  return H5::PredType::NATIVE_DOUBLE;
}
template <>
H5::PredType pred<std::int32_t>() {
  return H5::PredType::NATIVE_INT32;
}
template <>
H5::PredType pred<std::int64_t>() {
  return H5::PredType::NATIVE_INT64;
}
template <>
H5::PredType pred<std::uint64_t>() {
  return H5::PredType::NATIVE_UINT64;
}
template <>
H5::PredType pred<std::uint8_t>() {
  return H5::PredType::NATIVE_UINT8;
}

template <class T>
H5::DataSet write_array(H5::Group& g, const std::string& name, const std::vector<hsize_t>& dims,
                        const T* data, bool compress = false) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList dcpl = plain_dcpl();
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (compress && total > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;  // one image per chunk: a reader can load any demonstration alone
    dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
    dcpl.setDeflate(4);
  }
  H5::DataSet ds = g.createDataSet(name, pred<T>(), space, dcpl);
  if (total > 0) ds.write(data, pred<T>());
  return ds;
}

void write_strings(H5::Group& g, const std::string& name, const std::vector<std::string>& v) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  const hsize_t n = v.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = g.createDataSet(name, type, space, plain_dcpl());
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  if (n > 0) ds.write(ptrs.data(), type);
}

template <class Obj>
void attr_string(Obj& o, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  const char* p = value.c_str();
  a.write(type, &p);
}
template <class Obj>
void attr_int(Obj& o, const std::string& name, std::int64_t value) {
  H5::Attribute a = o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}
template <class Obj>
void attr_doubles(Obj& o, const std::string& name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  H5::Attribute a = o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  a.write(H5::PredType::NATIVE_DOUBLE, v.data());
}

template <class Obj>
bool has_attr(const Obj& o, const std::string& name) {
  return o.attrExists(name);
}

// Reading context: names the file in every message.
struct Reader {
  fs::path path;
  H5::H5File file;

  [[noreturn]] void fail(const std::string& what) const {
    throw Error("dataset " + path.string() + ": " + what);
  }

  template <class Obj>
  std::string get_string(const Obj& o, const std::string& name) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    H5::Attribute a = o.openAttribute(name);
    H5::StrType type = a.getStrType();
    std::string s;
    a.read(type, s);
    return s;
  }
  // A number of the file that becomes an int (a size, a count, a class, a code): refused unless
  // it is a whole number in int's range (the cast of anything else is undefined behaviour).
  template <class Number>
  int to_int(Number x, const std::string& what) const {
    if (!(x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max()) ||
        std::floor(static_cast<double>(x)) != static_cast<double>(x)) {
      std::ostringstream v;
      v << x;
      fail(what + " is " + v.str() + ", not a whole number in int's range");
    }
    return static_cast<int>(x);
  }

  template <class Obj>
  std::int64_t get_int(const Obj& o, const std::string& name) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    std::int64_t v = 0;
    o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
    return v;
  }
  template <class Obj>
  std::vector<double> get_doubles(const Obj& o, const std::string& name, std::size_t n) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    H5::Attribute a = o.openAttribute(name);
    if (static_cast<std::size_t>(a.getSpace().getSimpleExtentNpoints()) != n) {
      fail("attribute '" + name + "' has " + std::to_string(a.getSpace().getSimpleExtentNpoints()) +
           " values, expected " + std::to_string(n));
    }
    std::vector<double> v(n);
    a.read(H5::PredType::NATIVE_DOUBLE, v.data());
    return v;
  }

  std::vector<hsize_t> dims(const H5::DataSet& ds) const {
    H5::DataSpace s = ds.getSpace();
    std::vector<hsize_t> d(s.getSimpleExtentNdims());
    s.getSimpleExtentDims(d.data());
    return d;
  }

  H5::DataSet open(const H5::Group& g, const std::string& group_name,
                   const std::string& name) const {
    if (!g.nameExists(name)) fail("missing array '" + group_name + "/" + name + "'");
    return g.openDataSet(name);
  }

  // Reads an array whose shape must equal `expect` (a 0 in `expect` accepts any extent).
  template <class T>
  std::vector<T> read(const H5::Group& g, const std::string& group_name, const std::string& name,
                      std::vector<hsize_t> expect) const {
    H5::DataSet ds = open(g, group_name, name);
    const auto d = dims(ds);
    bool ok = d.size() == expect.size();
    for (std::size_t i = 0; ok && i < d.size(); ++i) ok = expect[i] == 0 || expect[i] == d[i];
    if (!ok) {
      auto str = [](const std::vector<hsize_t>& v) {
        std::string s = "(";
        for (std::size_t i = 0; i < v.size(); ++i) {
          s += (i ? ", " : "") + (v[i] ? std::to_string(v[i]) : std::string("*"));
        }
        return s + ")";
      };
      fail("array '" + group_name + "/" + name + "' has shape " + str(d) + ", expected " +
           str(expect));
    }
    hsize_t total = 1;
    for (auto x : d) total *= x;
    std::vector<T> v(total);
    if (total > 0) ds.read(v.data(), pred<T>());
    return v;
  }

  std::vector<std::string> read_strings(const H5::Group& g, const std::string& name,
                                        hsize_t n) const {
    H5::DataSet ds = open(g, "", name);
    const auto d = dims(ds);
    if (d.size() != 1 || d[0] != n) fail("array '" + name + "' has the wrong length");
    std::vector<std::string> out(n);
    if (n == 0) return out;
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    std::vector<char*> ptrs(n, nullptr);
    ds.read(ptrs.data(), type);
    for (hsize_t i = 0; i < n; ++i) out[i] = ptrs[i] ? ptrs[i] : "";
    H5::DataSpace space = ds.getSpace();
    H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
    return out;
  }
};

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

void write_weights(H5::Group& g, const std::string& name, const WeightsTable& w, std::int64_t n) {
  const std::vector<hsize_t> dims = {static_cast<hsize_t>(n),
                                     static_cast<hsize_t>(w.values.cols())};
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = w.values;
  H5::DataSet ds = write_array<double>(g, name, dims, rm.data());
  attr_string(ds, "space", w.space);
  for (const auto& [k, v] : w.attributes) {
    H5::Attribute a = ds.createAttribute(k, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &v);
  }
}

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
  w.values = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), d[0], d[1]);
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

void write_split(H5::H5File& file, const DatasetContents& c, const DatasetSplit& s) {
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
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> goals = s.goals;
  write_array<double>(g, "goals", {n, 3}, goals.data());
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> boxes = s.bboxes;
  write_array<double>(g, "bboxes", {n, 4}, boxes.data());
  // Scenes: a flat object table plus, per scene, its first row, seed and rejection count.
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
  (void)c;
}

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
    r.fail("the camera is " + std::to_string(d.image_width) + "x" +
           std::to_string(d.image_height) + " px (camera_intrinsics); images need a pixel at least");
  }
  d.num_classes = r.to_int(r.get_int(root, "num_classes"), "attribute 'num_classes'");
  d.samples = r.to_int(r.get_int(root, "samples"), "attribute 'samples'");
  return d;
}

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

template <class F>
auto guarded(const fs::path& path, F&& f) {
  std::lock_guard lock(hdf5_mutex());
  H5::Exception::dontPrint();
  try {
    return f();
  } catch (const H5::Exception& e) {
    throw Error("dataset " + path.string() + ": HDF5 error in " + e.getFuncName() + ": " +
                e.getDetailMsg() + " (truncated or corrupt file?)");
  }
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
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const auto goals = r.read<double>(g, name, "goals", {n, 3});
  s.goals = Eigen::Map<const RowMat>(goals.data(), n, 3);
  const auto boxes = r.read<double>(g, name, "bboxes", {n, 4});
  s.bboxes = Eigen::Map<const RowMat>(boxes.data(), n, 4);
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

}  // namespace

Dataset write_dataset(const fs::path& path, const DatasetContents& c) {
  check_contents(c);
  // Built in memory (HDF5's core driver without a backing store), then written by the atomic
  // writer: libhdf5 never writes the disk itself, so a full disk is the atomic writer's clean
  // error (after a failed write of its own, libhdf5 kept the half-closed file in its tables and
  // crashed at exit), and a reader sees the old file or the whole new one.
  const std::string image = guarded(path, [&] {
    H5::FileAccPropList in_memory;
    in_memory.setCore(16 << 20, false);
    H5::H5File file(path.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, in_memory);
    H5::Group root = file.openGroup("/");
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
    for (const auto& s : c.splits) {
      if (s.size() > 0 && (s.height != k.height || s.width != k.width)) {
        throw Error("dataset: split '" + s.name + "' has " + std::to_string(s.width) + "x" +
                    std::to_string(s.height) + " images, the camera is " +
                    std::to_string(k.width) + "x" + std::to_string(k.height));
      }
      if (s.phase.size() != c.splits.front().phase.size()) {
        throw Error("dataset: split '" + s.name + "' has another number of phase samples");
      }
      write_split(file, c, s);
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
  });
  write_file_atomic(path, image);
  return open_dataset(path);
}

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
