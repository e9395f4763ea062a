// SHA-256's compression function (internal to hash.cpp, and its tests): the portable one of
// FIPS 180-4 §6.2.2, and the same on the x86 SHA extensions (Intel SHA-NI, AMD Zen and later),
// which does a block in about a tenth of the time. Sha256 picks the latter where the CPU has it;
// both give the same state for the same blocks (tests/framework/hash_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace cmpflow::detail {

// Compresses the `n` 64-byte blocks at `p` into the state `h`.
void sha256_blocks_portable(std::uint32_t h[8], const unsigned char* p, std::size_t n);
void sha256_blocks_x86(std::uint32_t h[8], const unsigned char* p, std::size_t n);
// Whether this CPU has the SHA extensions (and SSSE3, SSE4.1) sha256_blocks_x86 needs.
bool sha256_x86_available();

}  // namespace cmpflow::detail
