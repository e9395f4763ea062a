// Task: "approach the object of class k" — the index of the target class among the object
// set's classes, and the number of classes, so the one-hot vector the networks condition on can
// be made without the object set at hand.
#pragma once

#include <Eigen/Core>
#include <string>

namespace cmpflow::common {

struct Task {
  int target_class = 0;     // in [0, num_classes)
  int num_classes = 1;      // classes in the object set
  std::string target_name;  // the class's name (for reports), e.g. "7" or "mustard_bottle"

  Eigen::VectorXf one_hot() const {
    Eigen::VectorXf v = Eigen::VectorXf::Zero(num_classes);
    if (target_class >= 0 && target_class < num_classes) v[target_class] = 1.0f;
    return v;
  }
  bool operator==(const Task& o) const {
    return target_class == o.target_class && num_classes == o.num_classes &&
           target_name == o.target_name;
  }
};

}  // namespace cmpflow::common
