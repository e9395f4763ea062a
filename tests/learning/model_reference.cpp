// model_reference: the C++ side of tests/python/test_models.py. Runs a checkpoint through the
// Predictor the learning nodes use on images and noise the Python test wrote, and writes the
// numbers for the test to compare with python/cmpflow/models.py:
//   model_reference CHECKPOINT IMAGES N H W TASKS SAMPLES NOISE|mean OUT
// IMAGES: N·H·W·3 uint8 RGB (resized by the Predictor when not the network's size); TASKS:
// comma-separated classes;
// NOISE: (N·SAMPLES) × latent float32 (cmp), or "mean"; OUT: float64 rows, sample()'s
// (N·SAMPLES) × W weights (cmp, nn), localize_pixels' N × 2 pixels (ln) or perception_readout's
// N × 4 (perception).
#include <cmpflow/error.hpp>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "cmpflow/learning/networks.hpp"

namespace {
std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw cmpflow::Error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 10) {
    std::cerr << "usage: model_reference CHECKPOINT IMAGES N H W TASKS SAMPLES NOISE|mean OUT\n";
    return 2;
  }
  try {
    namespace L = cmpflow::learning;
    std::map<std::string, std::string> config;
    const L::Network net = L::load_checkpoint(argv[1], &config);
    const cmpflow::common::Model model{argv[1], net.config.kind, L::kCheckpointVersion, config};
    const auto predictor = L::Predictor::load(model);
    const int n = std::stoi(argv[3]), h = std::stoi(argv[4]), w = std::stoi(argv[5]);
    const int samples = std::stoi(argv[7]);
    std::vector<char> pixels = read_all(argv[2]);
    if (static_cast<std::int64_t>(pixels.size()) != static_cast<std::int64_t>(n) * h * w * 3) {
      throw cmpflow::Error("IMAGES has the wrong size");
    }
    std::vector<cv::Mat> images;
    for (int i = 0; i < n; ++i) {
      images.emplace_back(h, w, CV_8UC3, pixels.data() + static_cast<std::size_t>(i) * h * w * 3);
    }
    std::vector<int> tasks;
    std::istringstream t(argv[6]);
    for (std::string item; std::getline(t, item, ',');) tasks.push_back(std::stoi(item));
    Eigen::MatrixXd out;
    if (net.config.kind == "ln") {
      out = predictor->localize_pixels(images, tasks);
    } else if (net.config.kind == "perception") {
      out = predictor->perception_readout(images, tasks);
    } else if (std::string(argv[8]) == "mean" || net.config.kind == "nn") {
      out = predictor->sample(images, tasks, samples, true, 0);
    } else {
      const std::vector<char> raw = read_all(argv[8]);
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> eps(
          static_cast<Eigen::Index>(n) * samples, net.config.latent);
      if (raw.size() != static_cast<std::size_t>(eps.size()) * sizeof(float)) {
        throw cmpflow::Error("NOISE has the wrong size");
      }
      std::memcpy(eps.data(), raw.data(), raw.size());
      out = predictor->sample_noise(images, tasks, samples, eps);
    }
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = out;
    std::ofstream o(argv[9], std::ios::binary);
    o.write(reinterpret_cast<const char*>(rows.data()),
            static_cast<std::streamsize>(rows.size() * sizeof(double)));
    std::cout << rows.rows() << " " << rows.cols() << "\n";
    return o ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "model_reference: " << e.what() << "\n";
    return 1;
  }
}
