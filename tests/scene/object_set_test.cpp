#include <algorithm>
#include <gtest/gtest.h>

#include <cmpflow/error.hpp>
#include <cmpflow/scene/object_set.hpp>

namespace {

using cmpflow::scene::load_object_set;
using cmpflow::scene::parse_object_set;

std::string message_of(const std::string& yaml) {
  try {
    parse_object_set(yaml, "set.yaml");
  } catch (const cmpflow::Error& e) {
    return e.what();
  }
  return "";
}

TEST(ObjectSet, CubesHasNineDistinctLabelledCubes) {
  const auto set = load_object_set("cubes");
  ASSERT_EQ(set.classes.size(), 9u);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(set.classes[i].label, std::to_string(i + 1));
    EXPECT_EQ(set.classes[i].shape, cmpflow::common::Shape::kBox);
    EXPECT_DOUBLE_EQ(set.classes[i].size.x(), 0.05);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GT((set.classes[i].colour - set.classes[j].colour).norm(), 0.15) << i << " " << j;
    }
  }
}

TEST(ObjectSet, YcbHasTenProxiesWithPublishedSizes) {
  const auto set = load_object_set("ycb");
  ASSERT_EQ(set.classes.size(), 10u);
  int cylinders = 0, spheres = 0;
  for (const auto& c : set.classes) {
    cylinders += c.shape == cmpflow::common::Shape::kCylinder;
    spheres += c.shape == cmpflow::common::Shape::kSphere;
    if (c.name == "cracker_box") {
      EXPECT_DOUBLE_EQ(c.size.z(), 0.210);
      EXPECT_DOUBLE_EQ(c.size.y(), 0.158);
    }
  }
  EXPECT_EQ(cylinders, 1);
  EXPECT_EQ(spheres, 1);
}

// The set is chosen for the Baxter's parallel gripper (plugins/baxter/urdf: the fingers' inner
// faces close from 7.17 to 3.0 cm apart): every object's narrowest horizontal side fits between.
TEST(ObjectSet, EveryYcbObjectFitsBetweenTheFingers) {
  for (const auto& c : load_object_set("ycb").classes) {
    const double narrow = std::min(c.size.x(), c.size.y());
    EXPECT_GT(narrow, 0.030 + 0.002) << c.name;
    EXPECT_LT(narrow, 0.0717 - 0.002) << c.name;
  }
}

TEST(ObjectSet, UnknownSetNamesTheKnownOnes) {
  try {
    load_object_set("cubez");
    FAIL();
  } catch (const cmpflow::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("did you mean 'cubes'"), std::string::npos) << m;
    EXPECT_NE(m.find("ycb"), std::string::npos) << m;
  }
}

TEST(ObjectSet, BadFilesGiveLineAndWhat) {
  const std::string ok_head = "name: t\nclasses:\n";
  EXPECT_NE(message_of("name: t\nclases: []\n").find("did you mean 'classes'"), std::string::npos);
  const auto bad_shape =
      message_of(ok_head + "  - {name: a, shape: cone, size: [1, 1, 1], colour: [1, 2, 3]}\n");
  EXPECT_NE(bad_shape.find("set.yaml:3:"), std::string::npos) << bad_shape;
  EXPECT_NE(bad_shape.find("unknown shape 'cone'"), std::string::npos) << bad_shape;
  const auto bad_size =
      message_of(ok_head + "  - {name: a, shape: box, size: [0.1, 0.1], colour: [1, 2, 3]}\n");
  EXPECT_NE(bad_size.find("list of 3 numbers"), std::string::npos) << bad_size;
  const auto big =
      message_of(ok_head + "  - {name: a, shape: box, size: [0.1, 0.1, 9], colour: [1, 2, 3]}\n");
  EXPECT_NE(big.find("outside [0.005, 0.5]"), std::string::npos) << big;
  const auto colour = message_of(
      ok_head + "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], colour: [1, 2, 300]}\n");
  EXPECT_NE(colour.find("colour value 300"), std::string::npos) << colour;
  const auto missing = message_of(ok_head + "  - {name: a, shape: box, size: [0.1, 0.1, 0.1]}\n");
  EXPECT_NE(missing.find("has no 'colour'"), std::string::npos) << missing;
  const auto twice =
      message_of(ok_head + "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], colour: [1, 2, 3]}\n" +
                 "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], colour: [1, 2, 3]}\n");
  EXPECT_NE(twice.find("given twice"), std::string::npos) << twice;
  const auto cyl = message_of(
      ok_head + "  - {name: a, shape: cylinder, size: [0.1, 0.2, 0.1], colour: [1, 2, 3]}\n");
  EXPECT_NE(cyl.find("equal x and y"), std::string::npos) << cyl;
  EXPECT_NE(message_of("name: [\n").find("invalid YAML"), std::string::npos);
  EXPECT_NE(message_of("name: t\nclasses: []\n").find("non-empty list"), std::string::npos);
}

}  // namespace
