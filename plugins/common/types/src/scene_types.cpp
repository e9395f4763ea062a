// The scene-related domain types: their small methods, and their registration with the
// framework (names, docs, versioned binary serializers for the cache).
#include <cmath>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstring>

#include "cmpflow/types/archive_eigen.hpp"
#include "cmpflow/types/camera.hpp"
#include "cmpflow/types/crop.hpp"
#include "cmpflow/types/image.hpp"
#include "cmpflow/types/scene.hpp"
#include "cmpflow/types/task.hpp"
#include "registrations.hpp"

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
constexpr std::int32_t kCameraVersion = 2;  // 2: matrices in archive_eigen.hpp's layout
constexpr std::int32_t kSceneVersion = 2;   // 2: archive_eigen.hpp
constexpr std::int32_t kImageVersion = 3;   // 3: archive_eigen.hpp
constexpr std::int32_t kTaskVersion = 1;
constexpr std::int32_t kCropSetVersion = 1;

void save_camera_body(const Camera& c, OutArchive& a) {
  a.write<std::int32_t>(c.width);
  a.write<std::int32_t>(c.height);
  a.write(c.fx);
  a.write(c.fy);
  a.write(c.cx);
  a.write(c.cy);
  save_matrix(a, c.rotation);
  save_matrix(a, c.position);
}
Camera load_camera_body(InArchive& a, const char* type) {
  Camera c;
  c.width = a.read<std::int32_t>();
  c.height = a.read<std::int32_t>();
  c.fx = a.read<double>();
  c.fy = a.read<double>();
  c.cx = a.read<double>();
  c.cy = a.read<double>();
  c.rotation = load_matrix<Eigen::Matrix3d>(a, type, "camera rotation");
  c.position = load_matrix<Eigen::Vector3d>(a, type, "camera position");
  return c;
}

void save_camera(const Camera& c, OutArchive& a) {
  a.write(kCameraVersion);
  save_camera_body(c, a);
}
Camera load_camera(InArchive& a) {
  check_version(a, kCameraVersion, "Camera");
  return load_camera_body(a, "Camera");
}

void save_scene(const Scene& s, OutArchive& a) {
  a.write(kSceneVersion);
  save_matrix(a, s.table.centre);
  save_matrix(a, s.table.size);
  a.write(s.table.z);
  save_matrix(a, s.table.colour);
  a.write_string(s.object_set);
  a.write<std::int32_t>(s.num_classes);
  a.write<std::uint64_t>(s.objects.size());
  for (const auto& o : s.objects) {
    a.write<std::int32_t>(o.id);
    a.write<std::int32_t>(o.class_index);
    a.write_string(o.class_name);
    a.write<std::int32_t>(static_cast<std::int32_t>(o.shape));
    save_matrix(a, o.size);
    save_matrix(a, o.position);
    a.write(o.yaw);
    save_matrix(a, o.colour);
    a.write_string(o.label);
    a.write(o.mass);
  }
  save_camera_body(s.camera, a);
  save_matrix(a, s.start);
  a.write<std::uint64_t>(s.seed);
  a.write<std::int32_t>(s.rejected);
}
Scene load_scene(InArchive& a) {
  check_version(a, kSceneVersion, "Scene");
  Scene s;
  s.table.centre = load_matrix<Eigen::Vector2d>(a, "Scene", "table centre");
  s.table.size = load_matrix<Eigen::Vector2d>(a, "Scene", "table size");
  s.table.z = a.read<double>();
  s.table.colour = load_matrix<Eigen::Vector3d>(a, "Scene", "table colour");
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
    o.size = load_matrix<Eigen::Vector3d>(a, "Scene", "object size");
    o.position = load_matrix<Eigen::Vector3d>(a, "Scene", "object position");
    o.yaw = a.read<double>();
    o.colour = load_matrix<Eigen::Vector3d>(a, "Scene", "object colour");
    o.label = a.read_string();
    o.mass = a.read<double>();
  }
  s.camera = load_camera_body(a, "Scene");
  s.start = load_matrix<Eigen::Vector3d>(a, "Scene", "start");
  s.seed = a.read<std::uint64_t>();
  s.rejected = a.read<std::int32_t>();
  return s;
}

void save_image(const Image& im, OutArchive& a) {
  a.write(kImageVersion);
  save_camera_body(im.camera, a);
  save_mat(a, im.rgb);
  const bool has_mask = im.has_target();
  a.write<std::uint8_t>(has_mask ? 1 : 0);
  if (has_mask) save_mat(a, im.target_mask);
  save_matrix(a, im.target_box);
}
Image load_image(InArchive& a) {
  check_version(a, kImageVersion, "Image");
  Image im;
  im.camera = load_camera_body(a, "Image");
  im.rgb = load_mat(a, CV_8UC3, "Image", "rgb");
  if (a.read<std::uint8_t>() != 0) {
    im.target_mask = load_mat(a, CV_8UC1, "Image", "target mask");
    if (im.target_mask.size() != im.rgb.size()) {
      throw Error("cached Image is corrupt: mask size differs; clear the cache");
    }
  }
  im.target_box = load_matrix<Eigen::Vector4d>(a, "Image", "target box");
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

void save_crop_set(const CropSet& c, OutArchive& a) {
  a.write(kCropSetVersion);
  a.write<double>(c.spec.factor);
  a.write<double>(c.spec.window);
  a.write<std::uint64_t>(c.splits.size());
  for (const CropSet::Split& s : c.splits) {
    if (s.centres.size() != s.crops.size()) {
      throw Error("CropSet split '" + s.name + "' holds " + std::to_string(s.crops.size()) +
                  " crops and " + std::to_string(s.centres.size()) + " centres");
    }
    a.write_string(s.name);
    a.write<std::uint64_t>(s.crops.size());
    for (std::size_t i = 0; i < s.crops.size(); ++i) {
      save_image(s.crops[i], a);
      save_matrix(a, s.centres[i]);
    }
  }
}
CropSet load_crop_set(InArchive& a) {
  check_version(a, kCropSetVersion, "CropSet");
  CropSet c;
  c.spec.factor = a.read<double>();
  c.spec.window = a.read<double>();
  const auto splits = a.read<std::uint64_t>();
  a.check_size(splits, 8);
  for (std::uint64_t k = 0; k < splits; ++k) {
    CropSet::Split s;
    s.name = a.read_string();
    const auto n = a.read<std::uint64_t>();
    a.check_size(n, 64);  // an image's header alone is larger
    for (std::uint64_t i = 0; i < n; ++i) {
      s.crops.push_back(load_image(a));
      s.centres.push_back(load_matrix<Eigen::Vector3d>(a, "CropSet", "centre"));
    }
    c.splits.push_back(std::move(s));
  }
  return c;
}

}  // namespace

void register_scene_types(Registrar& r) {
  r.add_type<Camera>("Camera", "pinhole camera: intrinsics and pose in Baxter's base frame",
                     save_camera, load_camera);
  r.add_type<Image>("Image", "8-bit RGB image with the camera that took it", save_image,
                    load_image);
  r.add_type<Scene>("Scene", "table, objects (class, shape, size, pose, colour) and camera",
                    save_scene, load_scene);
  r.add_type<CropSet>("CropSet",
                      "crops of the scene camera at a higher resolution around each "
                      "demonstration's target, per split (cmpflow/types/crop.hpp)",
                      save_crop_set, load_crop_set);
  r.add_type<Task>("Task", "target object class and the number of classes (one-hot on demand)",
                   save_task, load_task);
}

}  // namespace cmpflow::common
