// SHA-256's compression on the x86 SHA extensions (sha256_blocks.hpp). The state is kept as the
// instructions want it, ABEF and CDGH; each group of four rounds adds the round constants to
// four message words and runs two sha256rnds2; sha256msg1/msg2 extend the message schedule
// (Intel, "New Instructions Supporting the Secure Hash Algorithm on Intel Architecture
// Processors", 2013). Compiled for those instructions function by function, so the library
// needs no flags and runs on CPUs without them (where it is never called).
#include "sha256_blocks.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#endif

#include <cstdlib>

namespace cmpflow::detail {

#if defined(__x86_64__) || defined(__i386__)

bool sha256_x86_available() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool ssse3 = c & (1u << 9), sse41 = c & (1u << 19);
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const bool sha = b & (1u << 29);
  return ssse3 && sse41 && sha;
}

__attribute__((target("sha,sse4.1,ssse3"))) void sha256_blocks_x86(std::uint32_t h[8],
                                                                   const unsigned char* p,
                                                                   std::size_t n) {
  // Big-endian message words: reverse the bytes of each 32-bit lane.
  const __m128i bswap = _mm_set_epi64x(0x0c0d0e0f08090a0bLL, 0x0405060700010203LL);
  __m128i dcba = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h));
  __m128i hgfe = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h + 4));
  const __m128i cdab = _mm_shuffle_epi32(dcba, 0xB1);
  const __m128i efgh = _mm_shuffle_epi32(hgfe, 0x1B);
  __m128i abef = _mm_alignr_epi8(cdab, efgh, 8);
  __m128i cdgh = _mm_blend_epi16(efgh, cdab, 0xF0);
  for (; n > 0; --n, p += 64) {
    const __m128i abef_in = abef, cdgh_in = cdgh;
    __m128i w[4];  // the last four groups of message words, w[j % 4] = words 4j .. 4j+3
    for (int j = 0; j < 16; ++j) {
      __m128i x;
      if (j < 4) {
        x = _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * j)), bswap);
      } else {  // W[t-16] + s0(W[t-15]) + W[t-7], then + s1(W[t-2])
        const __m128i t = _mm_add_epi32(_mm_sha256msg1_epu32(w[j % 4], w[(j + 1) % 4]),
                                        _mm_alignr_epi8(w[(j + 3) % 4], w[(j + 2) % 4], 4));
        x = _mm_sha256msg2_epu32(t, w[(j + 3) % 4]);
      }
      w[j % 4] = x;
      const __m128i wk =
          _mm_add_epi32(x, _mm_load_si128(reinterpret_cast<const __m128i*>(kSha256K + 4 * j)));
      // Two rounds each: the new ABEF lands in the first operand, whose old value (the ABEF
      // before) is then the CDGH; after both, each variable holds its name again.
      cdgh = _mm_sha256rnds2_epu32(cdgh, abef, wk);                           // rounds 4j, 4j+1
      abef = _mm_sha256rnds2_epu32(abef, cdgh, _mm_shuffle_epi32(wk, 0x0E));  // 4j+2, 4j+3
    }
    abef = _mm_add_epi32(abef, abef_in);
    cdgh = _mm_add_epi32(cdgh, cdgh_in);
  }
  const __m128i feba = _mm_shuffle_epi32(abef, 0x1B);
  const __m128i dchg = _mm_shuffle_epi32(cdgh, 0xB1);
  dcba = _mm_blend_epi16(feba, dchg, 0xF0);
  hgfe = _mm_alignr_epi8(dchg, feba, 8);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(h), dcba);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(h + 4), hgfe);
}

#else

bool sha256_x86_available() { return false; }
void sha256_blocks_x86(std::uint32_t*, const unsigned char*, std::size_t) { std::abort(); }

#endif

}  // namespace cmpflow::detail
