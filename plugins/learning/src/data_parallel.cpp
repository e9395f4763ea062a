// Data-parallel training's pieces: shards, per-sample noise, the gradients' all-reduce, rank 0's
// validation shared (data_parallel.hpp, training_internal.hpp).
#include "data_parallel.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cstdio>
#include <cstring>
#include <span>
#include <string>

#include "training_internal.hpp"

namespace cmpflow::learning::detail {

namespace {

// SplitMix64's finaliser (Steele, Lea, Flood 2014): a well-mixed seed from a counter.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

torch::Tensor batch_mean(const torch::Tensor& x, const Batch& b) {
  if (b.global_rows == 0) return x.mean();
  std::int64_t per_row = 1;
  for (std::int64_t d = 1; d < x.dim(); ++d) per_row *= x.size(d);
  return x.sum() / static_cast<double>(b.global_rows * per_row);
}

torch::Tensor sample_normal(const Batch& b, std::int64_t cols, std::uint64_t seed,
                            std::uint64_t stream) {
  const auto idx = b.idx.contiguous();
  const std::int64_t* rows = idx.data_ptr<std::int64_t>();
  auto out = torch::empty({idx.size(0), cols}, torch::kFloat32);
  const std::uint64_t base = mix(mix(mix(seed) ^ stream) ^ static_cast<std::uint64_t>(b.epoch));
  for (std::int64_t i = 0; i < idx.size(0); ++i) {
    auto gen = at::detail::createCPUGenerator(mix(base ^ static_cast<std::uint64_t>(rows[i])));
    out.select(0, i).normal_(0.0, 1.0, gen);
  }
  return out;
}

std::pair<std::int64_t, std::int64_t> shard_of(std::int64_t rows, int rank, int size) {
  return {rows * rank / size, rows * (rank + 1) / size};
}

GradientAllReduce::GradientAllReduce(const std::vector<torch::Tensor>& params, Communicator& comm)
    : comm_(comm) {
  for (const auto& p : params) {
    if (!p.requires_grad()) continue;
    params_.push_back(p);
    grad_floats_ += p.numel();
  }
}

torch::Tensor GradientAllReduce::sum(const torch::Tensor& extra) {
  const std::int64_t n_extra = extra.defined() ? extra.numel() : 0;
  buffer_.assign(static_cast<std::size_t>(grad_floats_ + n_extra), 0.f);
  const auto flat = torch::from_blob(buffer_.data(), {grad_floats_ + n_extra}, torch::kFloat32);
  std::int64_t at = 0;
  for (const auto& p : params_) {
    if (p.grad().defined()) flat.narrow(0, at, p.numel()).copy_(p.grad().reshape(-1));
    at += p.numel();
  }
  if (n_extra) flat.narrow(0, at, n_extra).copy_(extra.reshape(-1));
  comm_.all_reduce_sum(std::span<float>(buffer_));
  at = 0;
  for (auto& p : params_) {
    const auto summed = flat.narrow(0, at, p.numel()).view(p.sizes());
    if (p.grad().defined()) {
      p.mutable_grad().copy_(summed);
    } else {
      p.mutable_grad() = summed.clone();
    }
    at += p.numel();
  }
  return n_extra ? flat.narrow(0, at, n_extra).clone() : torch::Tensor();
}

double share_from_rank0(double score, torch::nn::Module& module, Communicator& comm) {
  if (comm.size() == 1) return score;
  std::vector<torch::Tensor> buffers;
  std::size_t floats = 0;
  for (const auto& b : module.buffers()) {
    if (b.scalar_type() != torch::kFloat32) {
      throw Error("data-parallel training shares float buffers only; a buffer of the network is " +
                  std::string(c10::toString(b.scalar_type())));
    }
    buffers.push_back(b);
    floats += static_cast<std::size_t>(b.numel());
  }
  const std::size_t size = sizeof(double) + floats * sizeof(float);
  Bytes bytes;
  if (comm.rank() == 0) {
    bytes.resize(size);
    std::memcpy(bytes.data(), &score, sizeof score);
    std::size_t at = sizeof score;
    for (const auto& b : buffers) {
      const auto c = b.contiguous();
      std::memcpy(bytes.data() + at, c.data_ptr<float>(), c.numel() * sizeof(float));
      at += c.numel() * sizeof(float);
    }
  }
  comm.broadcast(bytes, 0);
  if (bytes.size() != size) {
    throw CommError("the validation rank 0 sent is " + std::to_string(bytes.size()) +
                    " bytes; this rank's network expects " + std::to_string(size));
  }
  if (comm.rank() == 0) return score;
  std::memcpy(&score, bytes.data(), sizeof score);
  std::size_t at = sizeof score;
  torch::NoGradGuard g;
  for (auto& b : buffers) {
    const auto from = torch::from_blob(bytes.data() + at, b.sizes(), torch::kFloat32);
    b.copy_(from);
    at += b.numel() * sizeof(float);
  }
  return score;
}

std::string same_model_everywhere(torch::nn::Module& module, Communicator& comm) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto add = [&h](const torch::Tensor& t) {
    const auto c = t.contiguous();
    const auto* p = static_cast<const std::uint8_t*>(c.data_ptr());
    const auto n = static_cast<std::size_t>(c.numel()) * static_cast<std::size_t>(c.element_size());
    for (std::size_t i = 0; i < n; ++i) {
      h = (h ^ p[i]) * 0x100000001b3ULL;
    }
  };
  for (const auto& p : module.parameters()) add(p);
  for (const auto& b : module.buffers()) add(b);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  const std::vector<Bytes> all = comm.all_gather(Bytes(hex, hex + 16));
  std::string differ;
  for (std::size_t r = 1; r < all.size(); ++r) {
    if (all[r] != all[0]) differ += (differ.empty() ? "" : ", ") + std::to_string(r);
  }
  if (!differ.empty()) {
    throw Error("data-parallel training: the model of rank(s) " + differ +
                " differs from rank 0's after training (a non-deterministic operation or a "
                "rank with other data or threads)");
  }
  return hex;
}

}  // namespace cmpflow::learning::detail
