// The wire format of a run over many ranks (internal; scheduler_dist.cpp sends,
// scheduler_receive.cpp reads): one channel per pair of ranks on tag kTag, each message a u32
// kind, the node's index in graph order, then the kind's fields (BytesWriter/BytesReader); the
// bytes of the files a message names follow it in chunks of kChunk.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "plain_path.hpp"

namespace cmpflow::detail::wire {

constexpr std::uint32_t kTag = 1;
constexpr std::size_t kMaxHeader = (std::size_t{1} << 31) - 1;
constexpr std::uint64_t kChunk = std::uint64_t{64} << 20;  // file bytes per message
constexpr std::size_t kMaxName = 4096;

enum Kind : std::uint32_t {
  kTicks = 1, kTick = 2, kDone = 3, kFile = 4, kEnd = 5, kTrace = 6,
  kBatch = 7,  // several tick messages without files, in the order sent
};
constexpr std::size_t kBatchBytes = std::size_t{1} << 20;  // sent at once beyond this
constexpr auto kBatchDelay = std::chrono::milliseconds(50);   // else at most this late

// A relative path another rank names is checked by detail::safe_relative (plain_path.hpp), whose
// default length limit is kMaxName.
}  // namespace cmpflow::detail::wire
