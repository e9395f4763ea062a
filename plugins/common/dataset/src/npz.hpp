// NumPy's file formats, written by hand (internal to cmpflow_dataset): .npy (format 1.0: the magic,
// a header dict padded to 64 bytes, the little-endian C-order data; numpy.lib.format) and .npz, a
// zip archive of .npy members, stored (no compression), as np.savez writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cmpflow::common::detail {

// One array of a .npz: its name ("images" -> member images.npy), NumPy dtype descr ("|u1",
// "<i4", "<i8", "<u8", "<f8"), shape and raw little-endian bytes.
struct NpyArray {
  std::string name, descr;
  std::vector<std::uint64_t> shape;
  std::string bytes;
};

std::string npy_bytes(const NpyArray& a);
// The .npz bytes of `arrays`; throws Error past the 4 GiB a zip without ZIP64 holds.
std::string npz_bytes(const std::vector<NpyArray>& arrays);

}  // namespace cmpflow::common::detail
