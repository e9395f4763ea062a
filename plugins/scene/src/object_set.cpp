#include "cmpflow/scene/object_set.hpp"

#include <yaml-cpp/yaml.h>

#include <cmpflow/data_dir.hpp>
#include <cmpflow/error.hpp>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace cmpflow::scene {
namespace fs = std::filesystem;
namespace {

struct Parser {
  std::string file;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    const YAML::Mark m = at.Mark();
    Location loc{file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
    throw Error(loc, "object set: " + what);
  }

  YAML::Node need(const YAML::Node& map, const std::string& key, const std::string& where) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, where + " has no '" + key + "'");
    return n;
  }

  std::string str(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.as<std::string>();
  }

  double num(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, what + " must be a number, found '" + n.as<std::string>() + "'");
    }
  }

  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& what, double lo, double hi) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be a list of 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      v[i] = num(n[i], what);
      if (!(v[i] >= lo && v[i] <= hi)) {
        std::ostringstream s;
        s << what << " value " << v[i] << " is outside [" << lo << ", " << hi << "]";
        fail(n[i], s.str());
      }
    }
    return v;
  }
};

}  // namespace

fs::path default_objects_dir() {
  if (const char* env = std::getenv("CMPFLOW_SCENE_OBJECTS"); env != nullptr && *env != '\0') {
    return env;
  }
  return data_dir() / "objects";
}

ObjectSet parse_object_set(const std::string& yaml_text, const std::string& file_name) {
  Parser p{file_name};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw Error(Location{file_name, e.mark.line + 1, e.mark.column + 1},
                "object set: invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) p.fail(root, "the file must be a map with 'name' and 'classes'");
  static const std::set<std::string> kTop = {"name", "doc", "classes"};
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (!kTop.contains(key)) {
      p.fail(kv.first, "unknown key '" + key + "'" + did_you_mean(key, {kTop.begin(), kTop.end()}) +
                           "; expected name, doc, classes");
    }
  }
  ObjectSet set;
  set.file = file_name;
  set.name = p.str(p.need(root, "name", "the object set"), "name");
  if (root["doc"]) set.doc = p.str(root["doc"], "doc");
  const YAML::Node classes = p.need(root, "classes", "the object set");
  if (!classes.IsSequence() || classes.size() == 0) {
    p.fail(classes, "'classes' must be a non-empty list");
  }
  static const std::set<std::string> kKeys = {"name", "shape", "size", "colour", "label", "mass"};
  std::set<std::string> names;
  for (const auto& c : classes) {
    if (!c.IsMap()) p.fail(c, "each class must be a map with name, shape, size, colour");
    for (const auto& kv : c) {
      const auto key = kv.first.as<std::string>();
      if (!kKeys.contains(key)) {
        p.fail(kv.first, "unknown class key '" + key + "'" +
                             did_you_mean(key, {kKeys.begin(), kKeys.end()}) +
                             "; expected name, shape, size, colour, label, mass");
      }
    }
    ObjectClass oc;
    oc.name = p.str(p.need(c, "name", "a class"), "name");
    if (!names.insert(oc.name).second) p.fail(c["name"], "class '" + oc.name + "' given twice");
    const YAML::Node shape = p.need(c, "shape", "class '" + oc.name + "'");
    try {
      oc.shape = common::shape_from_string(p.str(shape, "shape"));
    } catch (const Error& e) {
      p.fail(shape, e.what());
    }
    oc.size = p.vec3(p.need(c, "size", "class '" + oc.name + "'"), "size", 0.005, 0.5);
    if (oc.shape != common::Shape::kBox && oc.size.x() != oc.size.y()) {
      p.fail(c["size"], "a " + std::string(common::to_string(oc.shape)) +
                            " needs equal x and y sizes (its diameter)");
    }
    if (oc.shape == common::Shape::kSphere && oc.size.z() != oc.size.x()) {
      p.fail(c["size"], "a sphere needs three equal sizes (its diameter)");
    }
    oc.colour = p.vec3(p.need(c, "colour", "class '" + oc.name + "'"), "colour", 0, 255) / 255.0;
    if (c["label"]) oc.label = p.str(c["label"], "label");
    if (c["mass"]) {
      oc.mass = p.num(c["mass"], "mass");
      if (!(oc.mass > 0.0)) p.fail(c["mass"], "mass must be positive");
    }
    set.classes.push_back(oc);
  }
  return set;
}

fs::path object_set_file(const std::string& name_or_path, const fs::path& dir_in) {
  if (name_or_path.empty()) throw Error("object set: no name given; expected e.g. cubes or ycb");
  const bool is_path =
      name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".yaml";
  const fs::path dir = dir_in.empty() ? default_objects_dir() : dir_in;
  const fs::path file = is_path ? fs::path(name_or_path) : dir / (name_or_path + ".yaml");
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) return file;
  if (!is_path && fs::is_directory(dir, ec)) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    }
    std::sort(names.begin(), names.end());
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw Error("object set '" + name_or_path + "' not found: no " + file.string() +
                did_you_mean(name_or_path, names) + "; known sets: " + known);
  }
  throw Error("object set '" + name_or_path + "' not found: cannot read " + file.string());
}

ObjectSet load_object_set(const std::string& name_or_path, const fs::path& dir) {
  const fs::path file = object_set_file(name_or_path, dir);
  std::ifstream in(file);
  if (!in) throw Error("object set '" + name_or_path + "': cannot read " + file.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_object_set(ss.str(), file.string());
}

}  // namespace cmpflow::scene
