// SHA-256, for content addresses (cache keys, graph hashes).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace cmpflow {

class Sha256 {
 public:
  Sha256();
  Sha256& update(std::string_view data);
  Sha256& field(std::string_view data);  // length-prefixed, so fields cannot run together
  std::string hex();                      // finishes; the object is spent

 private:
  std::uint32_t h_[8];
  unsigned char buf_[64];
  std::uint64_t len_ = 0;
  std::size_t used_ = 0;
};

std::string sha256_hex(std::string_view data);
// The digest of a file's bytes; throws cmpflow::Error naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

}  // namespace cmpflow
