// Fuzzes the archive reader every cached value and restored output goes through: InArchive
// (framework/include/cmpflow/archive.hpp) and plugins/common's matrix and image readers
// (cmpflow/types/archive_eigen.hpp), directly and through every serializable registered type's
// loader (the framework's Int, Float, String, Bool; plugins/common's Camera, Image, Scene, ...,
// Table). Input: one byte choosing the reader, then the archive's bytes. (libtorch checkpoints
// are not covered: the core tree builds no torch.)
#include <cmpflow/archive.hpp>
#include <cmpflow/registry.hpp>
#include <cmpflow/report/register.hpp>
#include <cmpflow/report/table.hpp>
#include <cmpflow/types/archive_eigen.hpp>
#include <cmpflow/types/camera.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/register.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"

namespace fs = std::filesystem;

namespace {

cmpflow::Registry* registry = nullptr;
std::vector<std::string> type_names;  // the serializable ones
fs::path files_dir;

// The direct readers, before the registered types.
constexpr int kDirect = 6;
void read_direct(int which, cmpflow::InArchive& a) {
  using namespace cmpflow::common;
  switch (which) {
    case 0: (void)load_matrix<Eigen::MatrixXd>(a, "Fuzz", "matrix"); break;
    case 1: (void)load_matrix<Eigen::Vector3d>(a, "Fuzz", "vector"); break;
    case 2: (void)load_matrix<Eigen::VectorXi>(a, "Fuzz", "ints"); break;
    case 3: (void)load_mat(a, CV_8UC3, "Fuzz", "image"); break;
    case 4: (void)a.read_string(); break;
    default: (void)a.read_vector<double>(); break;
  }
}

void seed(int which, const std::function<void(cmpflow::OutArchive&)>& write) {
  std::ostringstream out;
  out.put(static_cast<char>(which));
  cmpflow::OutArchive a(out, files_dir);
  write(a);
  cmpflow::fuzz::emit_seed("archive-" + std::to_string(which), out.str());
}

template <class T>
void seed_type(const std::string& name, const T& value) {
  const auto it = std::find(type_names.begin(), type_names.end(), name);
  if (it == type_names.end()) return;
  seed(kDirect + static_cast<int>(it - type_names.begin()),
       [&](cmpflow::OutArchive& a) { registry->type(name).save(&value, a); });
}

void emit_seeds() {
  using namespace cmpflow::common;
  seed(0, [](auto& a) { save_matrix(a, Eigen::MatrixXd::Random(3, 2)); });
  seed(1, [](auto& a) { save_matrix(a, Eigen::Vector3d(1, 2, 3)); });
  seed(2, [](auto& a) { save_matrix(a, Eigen::VectorXi::LinSpaced(4, 0, 3)); });
  seed(3, [](auto& a) { save_mat(a, cv::Mat(2, 3, CV_8UC3, cv::Scalar(1, 2, 3))); });
  seed(4, [](auto& a) { a.write_string("text"); });
  seed(5, [](auto& a) { a.write_vector(std::vector<double>{1.5, 2.5}); });
  seed_type<std::int64_t>("Int", 7);
  seed_type<std::string>("String", "abc");
  seed_type("Camera", Camera::look_at({0.3, 0.3, 0.6}, {0.65, 0.3, -0.155}, {1, 0, 0}, 60, 12, 8));
  Scene scene;
  scene.objects.resize(2);
  seed_type("Scene", scene);
  Trajectory t;
  t.phase = Eigen::VectorXd::LinSpaced(4, 0, 1);
  t.positions = Eigen::MatrixXd::Random(4, 3);
  seed_type("Trajectory", t);
  seed_type("Goal", Goal{});
  seed_type("Task", Task{});
  seed_type("Table", Table("t", {"a", "b"}));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  registry = new cmpflow::Registry;
  registry->register_in_process("common", [](cmpflow::Registrar& r) {
    cmpflow::common::register_types(r);
    cmpflow::common::register_table_type(r);
  });
  for (const auto& n : registry->type_names()) {
    if (registry->type(n).serializable()) type_names.push_back(n);
  }
  files_dir = cmpflow::fuzz::scratch() / "files";
  fs::create_directories(files_dir);
  emit_seeds();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return -1;
  const int which = data[0] % (kDirect + static_cast<int>(type_names.size()));
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  cmpflow::InArchive a(in, files_dir, "fuzz");
  cmpflow::fuzz::expect_only_errors([&] {
    if (which < kDirect) read_direct(which, a);
    else (void)registry->type(type_names[static_cast<std::size_t>(which - kDirect)]).load(a);
  });
  return 0;
}
