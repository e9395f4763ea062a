// What a cmp or nn network's context embedding reads for minibatches of one split: the images, or
// -- when the network's trunk is frozen (a trunk taken from the LN, freeze_trunk) -- the trunk's
// features, computed once for the split instead of at every step and every validation. The
// numbers are the ones each step would compute: a frozen trunk does not change, and the
// convolutions compute every demonstration of a batch independently (docs/learning.md,
// "Training speed").
#pragma once

#include <cmpflow/learning/learning.hpp>
#include <cmpflow/learning/networks.hpp>

namespace cmpflow::learning {

class ContextInputs {
 public:
  // cache_trunk: precompute the features when the trunk is frozen (a no-op when it trains).
  ContextInputs(Network& net, const Examples& data, bool cache_trunk);

  // What the network reads for rows `idx` of the split: their images, or their cached features.
  torch::Tensor input(const torch::Tensor& idx) const;
  // From input(idx): cmp: the context embedding h; nn: its regressed (normalised) weights.
  torch::Tensor cmp_embedding(const torch::Tensor& input, const torch::Tensor& onehot) const;
  torch::Tensor nn_weights(const torch::Tensor& input, const torch::Tensor& onehot) const;

  const Examples& data() const { return data_; }
  bool cached() const { return features_.defined(); }

 private:
  Network& net_;
  const Examples& data_;
  torch::Tensor features_;  // N × C × h × w, when cached
};

// True when no parameter of the network's trunk trains (cmp and nn; false for the LN).
bool trunk_frozen(Network& net);

}  // namespace cmpflow::learning
