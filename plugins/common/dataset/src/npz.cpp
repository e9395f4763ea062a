// .npy and .npz bytes (npz.hpp). The zip layout: PKWARE APPNOTE 6.3, sections 4.3.7 (local file
// header), 4.3.12 (central directory header), 4.3.16 (end of central directory record).
#include "npz.hpp"

#include <array>
#include <cmpflow/error.hpp>
#include <limits>

namespace cmpflow::common::detail {
namespace {

std::uint32_t crc32(const std::string& s) {  // IEEE 802.3, reflected polynomial 0xEDB88320
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : s) c = table[(c ^ static_cast<unsigned char>(ch)) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put16(std::string& o, std::uint32_t v) {
  o += static_cast<char>(v & 0xFF);
  o += static_cast<char>((v >> 8) & 0xFF);
}
void put32(std::string& o, std::uint32_t v) {
  put16(o, v & 0xFFFF);
  put16(o, v >> 16);
}

// The fields the local and the central headers share, from "version needed" to the name length.
void common_fields(std::string& o, std::uint32_t crc, std::uint32_t size, std::size_t name) {
  put16(o, 20);                               // version needed: 2.0
  put16(o, 0);                                // flags
  put16(o, 0);                                // method: stored
  put16(o, 0);                                // time 00:00:00
  put16(o, (1980 - 1980) << 9 | 1 << 5 | 1);  // date 1980-01-01: no timestamp in the bytes
  put32(o, crc);
  put32(o, size);  // compressed
  put32(o, size);  // uncompressed
  put16(o, static_cast<std::uint32_t>(name));
}

}  // namespace

std::string npy_bytes(const NpyArray& a) {
  std::string shape = "(";
  for (std::size_t i = 0; i < a.shape.size(); ++i) {
    shape += std::to_string(a.shape[i]) + (a.shape.size() == 1      ? ","
                                           : i + 1 < a.shape.size() ? ", "
                                                                    : "");
  }
  shape += ")";
  std::string header =
      "{'descr': '" + a.descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  const std::size_t preamble = 10;  // magic (6), version (2), header length (2)
  const std::size_t total = (preamble + header.size() + 1 + 63) / 64 * 64;
  header.append(total - preamble - header.size() - 1, ' ');
  header += '\n';
  std::string o = "\x93NUMPY";
  o += '\x01';
  o += '\x00';
  put16(o, static_cast<std::uint32_t>(header.size()));
  return o + header + a.bytes;
}

std::string npz_bytes(const std::vector<NpyArray>& arrays) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint32_t>::max();
  std::string out, central;
  for (const auto& a : arrays) {
    const std::string data = npy_bytes(a);
    const std::string name = a.name + ".npy";
    if (data.size() >= kMax || out.size() + data.size() + 128 >= kMax) {
      throw Error("array '" + a.name +
                  "' takes the .npz past 4 GiB, more than a zip without "
                  "ZIP64 holds; export fewer demonstrations per split");
    }
    const auto crc = crc32(data);
    const auto size = static_cast<std::uint32_t>(data.size());
    const auto offset = static_cast<std::uint32_t>(out.size());
    put32(out, 0x04034b50);
    common_fields(out, crc, size, name.size());
    put16(out, 0);  // extra field length
    out += name;
    out += data;
    put32(central, 0x02014b50);
    put16(central, 20);  // version made by
    common_fields(central, crc, size, name.size());
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0);  // external attributes
    put32(central, offset);
    central += name;
  }
  const auto directory = static_cast<std::uint32_t>(out.size());
  out += central;
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(arrays.size()));
  put16(out, static_cast<std::uint32_t>(arrays.size()));
  put32(out, static_cast<std::uint32_t>(central.size()));
  put32(out, directory);
  put16(out, 0);
  return out;
}

}  // namespace cmpflow::common::detail
