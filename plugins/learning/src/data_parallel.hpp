// Internal to the learning library: what the training loop needs to train one model over the
// ranks of a Communicator (TrainOptions::data_parallel; docs/learning.md, "Data-parallel
// training"): the shard of a batch, the gradients' all-reduce, rank 0's validation shared.
#pragma once

#include <cmpflow/comm.hpp>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/learning/networks.hpp"

namespace cmpflow::learning::detail {

// Rank `rank`'s contiguous part [first, last) of rows [0, rows) split over `size` ranks; the
// parts' sizes differ by at most one.
std::pair<std::int64_t, std::int64_t> shard_of(std::int64_t rows, int rank, int size);

// Sums the gradients of the parameters that train, and a few statistics, over the ranks: one
// flattened float buffer and one all_reduce_sum per step (no buckets: the networks are small
// enough that one buffer is what a bucketed reducer would send, and the Communicator's
// collectives are blocking, so there is no overlap with the backward pass to gain).
class GradientAllReduce {
 public:
  GradientAllReduce(const std::vector<torch::Tensor>& params, Communicator& comm);
  // Packs every parameter's gradient (zeros when it has none) and `extra` (1-D float, may be
  // undefined), all-reduces, writes the sums back into the gradients; returns the summed extra.
  torch::Tensor sum(const torch::Tensor& extra);
  std::int64_t floats(std::int64_t extra) const { return grad_floats_ + extra; }

 private:
  std::vector<torch::Tensor> params_;
  Communicator& comm_;
  std::int64_t grad_floats_ = 0;
  std::vector<float> buffer_;
};

// Rank 0's validation score and the module's buffers (e.g. the NN's σ fitted on validation) sent
// to every rank, so that every rank keeps the same model and takes the same early-stopping
// decision. Returns the score on every rank.
double share_from_rank0(double score, torch::nn::Module& module, Communicator& comm);

// A digest of the module's parameters and buffers (FNV-1a over their bytes) compared over the
// ranks: returns it (hex) when every rank holds the same model; throws Error naming the ranks
// that differ from rank 0 otherwise (their consumers would read another model than rank 0's).
std::string same_model_everywhere(torch::nn::Module& module, Communicator& comm);

}  // namespace cmpflow::learning::detail
