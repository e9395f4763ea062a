// SHA-256 (framework/src/hash.cpp): the FIPS 180-4 test vectors, data fed in any pieces, and the
// two compression functions (portable, x86 SHA extensions) giving the same state.
#include <random>

#include "cmpflow/hash.hpp"
#include "helpers.hpp"
#include "sha256_blocks.hpp"

namespace cmpflow::test {
namespace {

TEST(Hash, FipsTestVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  std::string bytes;
  for (int k = 0; k < 4; ++k)
    for (int b = 0; b < 256; ++b) bytes += static_cast<char>(b);
  EXPECT_EQ(sha256_hex(bytes), "785b0751fc2c53dc14a4ce3d800e69ef9ce1009eb327ccf458afe09c242c26c9");
}

TEST(Hash, PiecesOfAnySizeGiveTheWholeDigest) {
  std::mt19937 rng(16);
  std::string data(5000, '\0');
  for (auto& c : data) c = static_cast<char>(rng());
  const std::string whole = sha256_hex(data);
  for (int trial = 0; trial < 50; ++trial) {
    Sha256 h;
    for (std::size_t at = 0; at < data.size();) {
      const std::size_t n = std::min<std::size_t>(rng() % 200, data.size() - at);
      h.update(std::string_view(data).substr(at, n));
      at += n;
    }
    EXPECT_EQ(h.hex(), whole);
  }
}

TEST(Hash, HardwareCompressionEqualsThePortableOne) {
  if (!detail::sha256_x86_available()) GTEST_SKIP() << "this CPU has no SHA extensions";
  std::mt19937 rng(7);
  for (std::size_t blocks : {1, 2, 3, 16, 100}) {
    std::vector<unsigned char> data(64 * blocks);
    for (auto& c : data) c = static_cast<unsigned char>(rng());
    std::uint32_t a[8], b[8];
    for (int i = 0; i < 8; ++i) a[i] = b[i] = static_cast<std::uint32_t>(rng());
    detail::sha256_blocks_portable(a, data.data(), blocks);
    detail::sha256_blocks_x86(b, data.data(), blocks);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(a[i], b[i]) << blocks << " blocks, word " << i;
  }
}

}  // namespace
}  // namespace cmpflow::test
