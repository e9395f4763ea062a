// Object sets are data: a YAML file per set (plugins/scene/objects/<name>.yaml) lists the classes
// with their shape, size, colour, label and mass, so a user adds a set without writing C++.
//
//   name: cubes
//   doc: nine 5 cm cubes ...
//   classes:
//     - {name: "1", shape: box, size: [0.05, 0.05, 0.05], colour: [220, 40, 40], label: "1",
//        mass: 0.5}
//
// Sizes are metres (box: x, y, height; cylinder: diameter, diameter, height; sphere: d, d, d),
// colours RGB 0-255, masses kg. Errors give the file, line and column, and what was expected.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "cmpflow/types/scene.hpp"

namespace cmpflow::scene {

struct ObjectClass {
  std::string name;
  common::Shape shape = common::Shape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d colour = Eigen::Vector3d::Constant(0.5);  // RGB in [0, 1]
  std::string label;
  double mass = 0.1;
};

struct ObjectSet {
  std::string name;
  std::string doc;
  std::filesystem::path file;
  std::vector<ObjectClass> classes;
};

// The directory the object sets are looked up in when none is given: $CMPFLOW_SCENE_OBJECTS when
// set, else share/cmpflow/objects of the install or build tree (cmpflow/data_dir.hpp; an Error
// saying where it looked when there is none).
std::filesystem::path default_objects_dir();

// `name_or_path` is a set name ("cubes": <dir>/cubes.yaml) or a path to a .yaml file.
// `dir` empty means default_objects_dir(). Throws cmpflow::Error with the file's place.
ObjectSet load_object_set(const std::string& name_or_path, const std::filesystem::path& dir = {});
// The file load_object_set reads for these arguments (the same lookup and the same errors when it
// does not exist); its content is part of scene.SampleScenes' cache key.
std::filesystem::path object_set_file(const std::string& name_or_path,
                                      const std::filesystem::path& dir = {});
ObjectSet parse_object_set(const std::string& yaml_text, const std::string& file_name);

}  // namespace cmpflow::scene
