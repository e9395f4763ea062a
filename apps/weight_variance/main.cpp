// weight_variance DATASET.h5 [SPLIT]: how much of a dataset's variance the goal explains, in the
// trajectories and in the RBF weights standardised per weight (docs/learning.md, "Normalisation:
// the trajectory metric"). For each, the least-squares fit on [1, goal] and the fraction of the
// variance it leaves, averaged over the columns of the standardised weights and pooled over the
// trajectories' samples. Exit codes: 0 done, 1 bad file, 2 bad usage.
#include <Eigen/Dense>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/error.hpp>
#include <cstdio>
#include <exception>
#include <string>

namespace {

// The residual of the least-squares fit of y's columns on x, per column.
Eigen::MatrixXd residual(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  return y - x * x.colPivHouseholderQr().solve(y);
}

void report(const cmpflow::common::DatasetSplit& s) {
  const Eigen::Index n = s.tasks.size();
  Eigen::MatrixXd x(n, 4);
  x.col(0).setOnes();
  x.rightCols(3) = s.goals;
  for (const auto* w : {&s.weights_position, &s.weights_force}) {
    if (w->empty()) continue;
    const Eigen::MatrixXd r = residual(x, w->values);
    const Eigen::RowVectorXd mean = w->values.colwise().mean();
    double sum = 0;
    for (Eigen::Index j = 0; j < w->values.cols(); ++j) {
      const double total = (w->values.col(j).array() - mean(j)).square().sum();
      sum += total > 1e-20 ? r.col(j).squaredNorm() / total : 1.0;
    }
    std::printf("%s weights, standardised per weight: the goal leaves %.1f %% of the variance\n",
                w->space.c_str(), 100.0 * sum / static_cast<double>(w->values.cols()));
  }
  if (!s.trajectories.empty()) {
    Eigen::MatrixXd y(n, s.trajectories[0].size());
    for (Eigen::Index i = 0; i < n; ++i) y.row(i) = s.trajectories[i].reshaped().transpose();
    const double total = (y.rowwise() - y.colwise().mean()).squaredNorm();
    std::printf("trajectories: the goal leaves %.1f %% of the variance\n",
                100.0 * residual(x, y).squaredNorm() / total);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: weight_variance DATASET.h5 [SPLIT (default train)]\n");
    return 2;
  }
  const std::string split = argc == 3 ? argv[2] : "train";
  try {
    const auto contents = cmpflow::common::read_dataset(argv[1]);
    for (const auto& s : contents.splits) {
      if (s.name != split) continue;
      std::printf("%s, split %s, %ld demonstrations\n", argv[1], split.c_str(),
                  static_cast<long>(s.tasks.size()));
      report(s);
      return 0;
    }
    std::fprintf(stderr, "weight_variance: %s has no split '%s'\n", argv[1], split.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "weight_variance: %s\n", e.what());
    return 1;
  }
}
