// The context network's inputs, with a frozen trunk's features computed once (context_inputs.hpp).
#include "context_inputs.hpp"

namespace cmpflow::learning {
namespace {

constexpr std::int64_t kFeatureBatch = 64;

ContextEmbedding* embedding_of(Network& net) {
  if (net.cmp) return &net.cmp->embedding;
  if (net.nn) return &net.nn->embedding;
  return nullptr;
}

}  // namespace

bool trunk_frozen(Network& net) {
  ContextEmbedding* e = embedding_of(net);
  if (e == nullptr) return false;
  for (const auto& p : (*e)->trunk()->parameters()) {
    if (p.requires_grad()) return false;
  }
  return true;
}

ContextInputs::ContextInputs(Network& net, const Examples& data, bool cache_trunk)
    : net_(net), data_(data) {
  if (!cache_trunk || !trunk_frozen(net) || data.size() == 0) return;
  ConvTrunk& trunk = (*embedding_of(net))->trunk();
  torch::NoGradGuard no_grad;
  for (std::int64_t b = 0; b < data.size(); b += kFeatureBatch) {
    const auto idx = torch::arange(b, std::min(data.size(), b + kFeatureBatch), torch::kInt64);
    const auto f = trunk->forward(image_batch(data, idx));  // B × C × h × w
    if (!features_.defined()) {
      features_ = torch::empty({data.size(), f.size(1), f.size(2), f.size(3)}, f.options());
    }
    features_.narrow(0, b, f.size(0)).copy_(f);
  }
}

torch::Tensor ContextInputs::input(const torch::Tensor& idx) const {
  if (!features_.defined()) return image_batch(data_, idx);
  return features_.index_select(0, idx);
}

torch::Tensor ContextInputs::cmp_embedding(const torch::Tensor& input,
                                           const torch::Tensor& onehot) const {
  return features_.defined() ? net_.cmp->embed_features(input, onehot)
                             : net_.cmp->embed(input, onehot);
}

torch::Tensor ContextInputs::nn_weights(const torch::Tensor& input,
                                        const torch::Tensor& onehot) const {
  return features_.defined() ? net_.nn->forward_features(input, onehot)
                             : net_.nn->forward(input, onehot);
}

}  // namespace cmpflow::learning
