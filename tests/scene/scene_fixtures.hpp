// Small helpers shared by the scene tests: object sets and sampled scenes.
#pragma once

#include <cmpflow/scene/object_set.hpp>
#include <cmpflow/scene/sampler.hpp>

namespace scene_test {

inline const cmpflow::scene::ObjectSet& cubes() {
  static const auto set = cmpflow::scene::load_object_set("cubes");
  return set;
}
inline const cmpflow::scene::ObjectSet& ycb() {
  static const auto set = cmpflow::scene::load_object_set("ycb");
  return set;
}

// A hand-made scene: cube "1" (the target) straight ahead of the start, with cube "2" half-way,
// right in the way, so a path must go left or right around it.
inline cmpflow::common::Scene blocked_scene() {
  cmpflow::scene::SamplerConfig cfg;
  auto s = cmpflow::scene::sample_scene(cubes(), cfg, 1).scene;
  s.objects.resize(2);
  for (int i = 0; i < 2; ++i) {
    const auto& oc = cubes().classes[i];
    auto& o = s.objects[i];
    o.id = i;
    o.class_index = i;
    o.class_name = oc.name;
    o.label = oc.label;
    o.colour = oc.colour;
    o.shape = oc.shape;
    o.size = oc.size;
    o.yaw = 0.0;
  }
  s.objects[0].position = Eigen::Vector3d(0.72, s.start.y(), s.table.z + 0.025);
  s.objects[1].position = Eigen::Vector3d(0.56, s.start.y(), s.table.z + 0.025);
  return s;
}

}  // namespace scene_test
