// Scene: a table with objects on it and the camera above it, in Baxter's base frame (x forward,
// y left, z up, metres). It is what the scene plugin samples, renders and plans in, and what the
// Baxter plugin builds its physics world from — so it holds every object's shape, size, pose and
// colour explicitly, with no reference to the object-set file it came from.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cmpflow/types/camera.hpp"

namespace cmpflow::common {

enum class Shape : std::int32_t { kBox = 0, kCylinder = 1, kSphere = 2 };
const char* to_string(Shape shape);
// Throws cmpflow::Error naming the accepted names.
Shape shape_from_string(const std::string& name);

struct SceneObject {
  int id = 0;              // index in Scene::objects
  int class_index = 0;     // in the object set
  std::string class_name;  // e.g. "7", "tomato_soup_can"
  Shape shape = Shape::kBox;
  // Box: extents along the object's x, y, z. Cylinder: (diameter, diameter, height), axis
  // vertical. Sphere: (diameter, diameter, diameter).
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d position = Eigen::Vector3d::Zero();       // centre of the solid, base frame
  double yaw = 0.0;                                         // about base z, radians
  Eigen::Vector3d colour = Eigen::Vector3d::Constant(0.5);  // RGB in [0, 1]
  std::string label;  // text printed on the top face ("1".."9" for cubes), may be empty
  double mass = 0.1;  // kg, for physics

  double half_height() const { return 0.5 * size.z(); }
  // Radius of the circle around the footprint (for quick rejection tests).
  double footprint_radius() const;
  bool operator==(const SceneObject& o) const;
};

struct TableTop {  // the table the objects stand on (not common::Table, the report table)
  Eigen::Vector2d centre = Eigen::Vector2d(0.65, 0.30);        // base frame
  Eigen::Vector2d size = Eigen::Vector2d(0.90, 0.90);          // along base x, y
  double z = -0.155;                                           // top surface height in base
  Eigen::Vector3d colour = Eigen::Vector3d(0.13, 0.25, 0.62);  // blue cloth
  bool operator==(const TableTop& o) const;
};

struct Scene {
  TableTop table;
  std::string object_set;  // e.g. "cubes"
  int num_classes = 0;     // classes in the object set
  std::vector<SceneObject> objects;
  Camera camera;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // fixed start of the demonstrations (gripper)
  std::uint64_t seed = 0;                           // the seed the scene was sampled with
  int rejected = 0;  // candidate scenes discarded (unreachable / blocked) before this one

  // The object of class `class_index`, or nullptr (classes are unique within a scene).
  const SceneObject* find_class(int class_index) const;
  bool operator==(const Scene& o) const;
};

// Where the gripper closes on an object approached from above: the centre of the top face lowered
// by half the height for short objects (a cube is grasped at its centre) and by 4 cm for tall ones.
Eigen::Vector3d grasp_point(const SceneObject& object);

}  // namespace cmpflow::common
