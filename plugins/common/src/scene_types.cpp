// The scene-related domain types: their small methods, and their registration with the
// framework (names, docs, versioned binary serializers for the cache).
#include <cmath>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstring>

#include "cmpflow/common/camera.hpp"
#include "cmpflow/common/dataset.hpp"
#include "cmpflow/common/image.hpp"
#include "cmpflow/common/scene.hpp"
#include "cmpflow/common/task.hpp"
#include "cmpflow/common/types.hpp"

namespace cmpflow::common {

const char* to_string(Shape shape) {
  switch (shape) {
    case Shape::kBox:
      return "box";
    case Shape::kCylinder:
      return "cylinder";
    case Shape::kSphere:
      return "sphere";
  }
  return "unknown";
}

Shape shape_from_string(const std::string& name) {
  if (name == "box") return Shape::kBox;
  if (name == "cylinder") return Shape::kCylinder;
  if (name == "sphere") return Shape::kSphere;
  throw Error("unknown shape '" + name + "'; expected one of: box, cylinder, sphere");
}

double SceneObject::footprint_radius() const {
  if (shape == Shape::kBox) return 0.5 * std::hypot(size.x(), size.y());
  return 0.5 * size.x();
}

bool SceneObject::operator==(const SceneObject& o) const {
  return id == o.id && class_index == o.class_index && class_name == o.class_name &&
         shape == o.shape && size == o.size && position == o.position && yaw == o.yaw &&
         colour == o.colour && label == o.label && mass == o.mass;
}

bool TableTop::operator==(const TableTop& o) const {
  return centre == o.centre && size == o.size && z == o.z && colour == o.colour;
}

const SceneObject* Scene::find_class(int class_index) const {
  for (const auto& o : objects) {
    if (o.class_index == class_index) return &o;
  }
  return nullptr;
}

bool Scene::operator==(const Scene& o) const {
  return table == o.table && object_set == o.object_set && num_classes == o.num_classes &&
         objects == o.objects && camera == o.camera && start == o.start && seed == o.seed &&
         rejected == o.rejected;
}

Eigen::Vector3d grasp_point(const SceneObject& object) {
  const double h = object.size.z();
  const double below_top = std::min(0.5 * h, 0.04);
  return {object.position.x(), object.position.y(), object.position.z() + 0.5 * h - below_top};
}

namespace {

// Binary layout versions: bump when a serializer changes; loading another version is an error.
constexpr std::int32_t kCameraVersion = 1;
constexpr std::int32_t kSceneVersion = 1;
constexpr std::int32_t kImageVersion = 2;
constexpr std::int32_t kTaskVersion = 1;
constexpr std::int32_t kDatasetVersion = 1;

void check_version(InArchive& a, std::int32_t expected, const char* type) {
  const auto v = a.read<std::int32_t>();
  if (v != expected) {
    throw Error(std::string("cached ") + type + " has layout version " + std::to_string(v) +
                ", this build reads version " + std::to_string(expected) +
                "; rerun the node (--rerun) or clear the cache");
  }
}

template <class Derived>
void write_matrix(OutArchive& a, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) a.write<double>(m.derived().data()[i]);
}
template <class M>
void read_matrix(InArchive& a, M& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = a.read<double>();
}

void save_camera_body(const Camera& c, OutArchive& a) {
  a.write<std::int32_t>(c.width);
  a.write<std::int32_t>(c.height);
  a.write(c.fx);
  a.write(c.fy);
  a.write(c.cx);
  a.write(c.cy);
  write_matrix(a, c.rotation);
  write_matrix(a, c.position);
}
Camera load_camera_body(InArchive& a) {
  Camera c;
  c.width = a.read<std::int32_t>();
  c.height = a.read<std::int32_t>();
  c.fx = a.read<double>();
  c.fy = a.read<double>();
  c.cx = a.read<double>();
  c.cy = a.read<double>();
  read_matrix(a, c.rotation);
  read_matrix(a, c.position);
  return c;
}

void save_camera(const Camera& c, OutArchive& a) {
  a.write(kCameraVersion);
  save_camera_body(c, a);
}
Camera load_camera(InArchive& a) {
  check_version(a, kCameraVersion, "Camera");
  return load_camera_body(a);
}

void save_scene(const Scene& s, OutArchive& a) {
  a.write(kSceneVersion);
  write_matrix(a, s.table.centre);
  write_matrix(a, s.table.size);
  a.write(s.table.z);
  write_matrix(a, s.table.colour);
  a.write_string(s.object_set);
  a.write<std::int32_t>(s.num_classes);
  a.write<std::uint64_t>(s.objects.size());
  for (const auto& o : s.objects) {
    a.write<std::int32_t>(o.id);
    a.write<std::int32_t>(o.class_index);
    a.write_string(o.class_name);
    a.write<std::int32_t>(static_cast<std::int32_t>(o.shape));
    write_matrix(a, o.size);
    write_matrix(a, o.position);
    a.write(o.yaw);
    write_matrix(a, o.colour);
    a.write_string(o.label);
    a.write(o.mass);
  }
  save_camera_body(s.camera, a);
  write_matrix(a, s.start);
  a.write<std::uint64_t>(s.seed);
  a.write<std::int32_t>(s.rejected);
}
Scene load_scene(InArchive& a) {
  check_version(a, kSceneVersion, "Scene");
  Scene s;
  read_matrix(a, s.table.centre);
  read_matrix(a, s.table.size);
  s.table.z = a.read<double>();
  read_matrix(a, s.table.colour);
  s.object_set = a.read_string();
  s.num_classes = a.read<std::int32_t>();
  const auto n = a.read<std::uint64_t>();
  if (n > 100000) throw Error("cached Scene is corrupt: " + std::to_string(n) + " objects");
  s.objects.resize(n);
  for (auto& o : s.objects) {
    o.id = a.read<std::int32_t>();
    o.class_index = a.read<std::int32_t>();
    o.class_name = a.read_string();
    const auto shape = a.read<std::int32_t>();
    if (shape < 0 || shape > 2)
      throw Error("cached Scene is corrupt: shape code " + std::to_string(shape));
    o.shape = static_cast<Shape>(shape);
    read_matrix(a, o.size);
    read_matrix(a, o.position);
    o.yaw = a.read<double>();
    read_matrix(a, o.colour);
    o.label = a.read_string();
    o.mass = a.read<double>();
  }
  s.camera = load_camera_body(a);
  read_matrix(a, s.start);
  s.seed = a.read<std::uint64_t>();
  s.rejected = a.read<std::int32_t>();
  return s;
}

void save_image(const Image& im, OutArchive& a) {
  a.write(kImageVersion);
  save_camera_body(im.camera, a);
  const cv::Mat rgb = im.rgb.isContinuous() ? im.rgb : im.rgb.clone();
  a.write<std::int32_t>(rgb.rows);
  a.write<std::int32_t>(rgb.cols);
  a.write<std::int32_t>(rgb.type());
  a.write_bytes(rgb.data, rgb.total() * rgb.elemSize());
  const bool has_mask = im.has_target();
  a.write<std::uint8_t>(has_mask ? 1 : 0);
  if (has_mask) {
    const cv::Mat m = im.target_mask.isContinuous() ? im.target_mask : im.target_mask.clone();
    a.write<std::int32_t>(m.rows);
    a.write<std::int32_t>(m.cols);
    a.write_bytes(m.data, m.total());
  }
  write_matrix(a, im.target_box);
}
Image load_image(InArchive& a) {
  check_version(a, kImageVersion, "Image");
  Image im;
  im.camera = load_camera_body(a);
  const auto rows = a.read<std::int32_t>();
  const auto cols = a.read<std::int32_t>();
  const auto type = a.read<std::int32_t>();
  if (rows < 0 || cols < 0 || rows > 100000 || cols > 100000 || type != CV_8UC3) {
    throw Error("cached Image is corrupt: " + std::to_string(rows) + "x" + std::to_string(cols) +
                " of OpenCV type " + std::to_string(type) + ", expected CV_8UC3");
  }
  im.rgb.create(rows, cols, CV_8UC3);
  a.read_bytes(im.rgb.data, im.rgb.total() * im.rgb.elemSize());
  if (a.read<std::uint8_t>() != 0) {
    const auto mr = a.read<std::int32_t>();
    const auto mc = a.read<std::int32_t>();
    if (mr != rows || mc != cols) throw Error("cached Image is corrupt: mask size differs");
    im.target_mask.create(mr, mc, CV_8UC1);
    a.read_bytes(im.target_mask.data, im.target_mask.total());
  }
  read_matrix(a, im.target_box);
  return im;
}

void save_task(const Task& t, OutArchive& a) {
  a.write(kTaskVersion);
  a.write<std::int32_t>(t.target_class);
  a.write<std::int32_t>(t.num_classes);
  a.write_string(t.target_name);
}
Task load_task(InArchive& a) {
  check_version(a, kTaskVersion, "Task");
  Task t;
  t.target_class = a.read<std::int32_t>();
  t.num_classes = a.read<std::int32_t>();
  t.target_name = a.read_string();
  return t;
}

// The HDF5 file travels as an attached file; the handle's fields are re-read from it on load so
// that a stale or altered entry is caught by the reader's checks.
void save_dataset(const Dataset& d, OutArchive& a) {
  a.write(kDatasetVersion);
  a.attach_file(d.path, "dataset.h5");
}
Dataset load_dataset(InArchive& a) {
  check_version(a, kDatasetVersion, "Dataset");
  return open_dataset(a.file("dataset.h5"));
}

void register_scene_types(Registrar& r) {
  r.add_type<Camera>("Camera", "pinhole camera: intrinsics and pose in Baxter's base frame",
                     save_camera, load_camera);
  r.add_type<Image>("Image", "8-bit RGB image with the camera that took it", save_image,
                    load_image);
  r.add_type<Scene>("Scene", "table, objects (class, shape, size, pose, colour) and camera",
                    save_scene, load_scene);
  r.add_type<Task>("Task", "target object class and the number of classes (one-hot on demand)",
                   save_task, load_task);
  r.add_type<Dataset>("Dataset", "handle to an HDF5 file of demonstrations with named splits",
                      save_dataset, load_dataset);
}

}  // namespace

CMPFLOW_COMMON_TYPES(register_scene_types);

}  // namespace cmpflow::common
