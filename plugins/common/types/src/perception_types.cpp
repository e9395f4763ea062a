// The Perception type: the ground-truth perception, equality, and the registration with its
// versioned binary serializer. Every count and code read back is checked before use.
#include <cmath>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>

#include "cmpflow/types/archive_eigen.hpp"
#include "cmpflow/types/perception.hpp"
#include "registrations.hpp"

namespace cmpflow::common {

bool PerceivedObject::operator==(const PerceivedObject& o) const {
  return shape == o.shape && size == o.size && position == o.position && yaw == o.yaw;
}

bool Perception::operator==(const Perception& o) const {
  return found == o.found && confidence == o.confidence && source == o.source &&
         reason == o.reason && target == o.target && grasp_point == o.grasp_point &&
         neighbours == o.neighbours;
}

int yaw_symmetry(Shape shape, const Eigen::Vector3d& size) {
  if (shape != Shape::kBox) return 0;
  return std::abs(size.x() - size.y()) < 1e-6 ? 4 : 2;
}

namespace {

PerceivedObject perceived(const SceneObject& o) {
  PerceivedObject p;
  p.shape = o.shape;
  p.size = o.size;
  p.position = o.position;
  p.yaw = o.yaw;
  return p;
}

}  // namespace

Perception perceive_ground_truth(const Scene& scene, int target_class) {
  const SceneObject* target = scene.find_class(target_class);
  if (!target) {
    throw Error("ground-truth perception: the scene has no object of class " +
                std::to_string(target_class));
  }
  Perception p;
  p.found = true;
  p.confidence = 1.0;
  p.source = "ground truth (scene)";
  p.target = perceived(*target);
  p.grasp_point = grasp_point(*target);
  for (const SceneObject& o : scene.objects) {
    if (&o != target) p.neighbours.push_back(perceived(o));
  }
  return p;
}

namespace {

constexpr std::int32_t kPerceptionVersion = 1;
constexpr std::uint64_t kMaxNeighbours = 100000;

void save_object(OutArchive& a, const PerceivedObject& o) {
  a.write<std::int32_t>(static_cast<std::int32_t>(o.shape));
  save_matrix(a, o.size);
  save_matrix(a, o.position);
  a.write(o.yaw);
}

PerceivedObject load_object(InArchive& a) {
  PerceivedObject o;
  const auto shape = a.read<std::int32_t>();
  if (shape < 0 || shape > 2) {
    throw Error("cached Perception is corrupt: shape code " + std::to_string(shape));
  }
  o.shape = static_cast<Shape>(shape);
  o.size = load_matrix<Eigen::Vector3d>(a, "Perception", "object size");
  o.position = load_matrix<Eigen::Vector3d>(a, "Perception", "object position");
  o.yaw = a.read<double>();
  return o;
}

void save_perception(const Perception& p, OutArchive& a) {
  a.write(kPerceptionVersion);
  a.write<std::uint8_t>(p.found ? 1 : 0);
  a.write(p.confidence);
  a.write_string(p.source);
  a.write_string(p.reason);
  save_object(a, p.target);
  save_matrix(a, p.grasp_point);
  a.write<std::uint64_t>(p.neighbours.size());
  for (const PerceivedObject& o : p.neighbours) save_object(a, o);
}

Perception load_perception(InArchive& a) {
  check_version(a, kPerceptionVersion, "Perception");
  Perception p;
  const auto found = a.read<std::uint8_t>();
  if (found > 1) throw Error("cached Perception is corrupt: found flag " + std::to_string(found));
  p.found = found == 1;
  p.confidence = a.read<double>();
  if (!(p.confidence >= 0.0 && p.confidence <= 1.0)) {
    throw Error("cached Perception is corrupt: confidence " + std::to_string(p.confidence));
  }
  p.source = a.read_string();
  p.reason = a.read_string();
  p.target = load_object(a);
  p.grasp_point = load_matrix<Eigen::Vector3d>(a, "Perception", "grasp point");
  const auto n = a.read<std::uint64_t>();
  if (n > kMaxNeighbours) {
    throw Error("cached Perception is corrupt: " + std::to_string(n) + " neighbours");
  }
  p.neighbours.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) p.neighbours.push_back(load_object(a));
  return p;
}

}  // namespace

void register_perception_type(Registrar& r) {
  r.add_type<Perception>("Perception",
                         "what the robot perceived for one task: the target (place, shape, yaw "
                         "modulo its symmetry), its grasp point, the neighbours' footprints",
                         save_perception, load_perception);
}

}  // namespace cmpflow::common
