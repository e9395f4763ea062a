// LocalCommunicator and the byte reader/writer of messages between ranks.
#include "cmpflow/comm.hpp"

namespace cmpflow {

void LocalCommunicator::broadcast(Bytes&, int root) {
  if (root != 0) {
    throw CommError("broadcast from root " + std::to_string(root) +
                    ": a one-process run has rank 0 only");
  }
}

void LocalCommunicator::send(std::span<const std::uint8_t>, int dst, std::uint32_t) {
  throw CommError("send to rank " + std::to_string(dst) +
                  ": a one-process run has no other rank to send to");
}

Bytes LocalCommunicator::recv(int src, std::uint32_t, std::size_t) {
  throw CommError("recv from rank " + std::to_string(src) +
                  ": a one-process run has no other rank to receive from");
}

void BytesReader::need(std::size_t n, const char* field) const {
  if (bytes_.size() - pos_ < n) {
    throw CommError(what_ + ": truncated at byte " + std::to_string(pos_) + " of " +
                    std::to_string(bytes_.size()) + " reading " + field + " (" + std::to_string(n) +
                    " bytes needed)");
  }
}

std::uint64_t BytesReader::u64() {
  need(8, "a 64-bit integer");
  std::uint64_t x = 0;
  for (int i = 0; i < 8; ++i) x |= std::uint64_t{bytes_[pos_ + i]} << (8 * i);
  pos_ += 8;
  return x;
}

std::uint32_t BytesReader::u32() {
  need(4, "a 32-bit integer");
  std::uint32_t x = 0;
  for (int i = 0; i < 4; ++i) x |= std::uint32_t{bytes_[pos_ + i]} << (8 * i);
  pos_ += 4;
  return x;
}

std::span<const std::uint8_t> BytesReader::view(std::size_t max_len) {
  const std::size_t at = pos_;
  const std::uint64_t n = u64();
  if (n > max_len) {
    throw CommError(what_ + ": a string of " + std::to_string(n) + " bytes at byte " +
                    std::to_string(at) + " (at most " + std::to_string(max_len) + " allowed)");
  }
  need(n, "a string");
  const auto s = bytes_.subspan(pos_, n);
  pos_ += n;
  return s;
}

std::string BytesReader::string(std::size_t max_len) {
  const auto s = view(max_len);
  return {reinterpret_cast<const char*>(s.data()), s.size()};
}

void BytesReader::expect_end() const {
  if (!at_end()) {
    throw CommError(what_ + ": " + std::to_string(bytes_.size() - pos_) +
                    " unexpected bytes after byte " + std::to_string(pos_));
  }
}

BytesWriter& BytesWriter::u64(std::uint64_t x) {
  for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
  return *this;
}

BytesWriter& BytesWriter::u32(std::uint32_t x) {
  for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
  return *this;
}

BytesWriter& BytesWriter::string(const std::string& s) {
  u64(s.size());
  bytes_.insert(bytes_.end(), s.begin(), s.end());
  return *this;
}

}  // namespace cmpflow
