// Eigen matrices and cv::Mat in a cache archive (cmpflow/archive.hpp): the one layout every
// value type's serializer writes them in.
//   - An Eigen matrix or vector of any shape, fixed or dynamic: rows and cols (uint64), then the
//     coefficients in column-major order.
//   - A cv::Mat: rows, cols and its OpenCV type (int32), then the pixels row by row.
// The loaders check what they read (a fixed-size matrix comes back at its size, at most 2^32
// coefficients, the expected OpenCV type) and throw cmpflow::Error "cached <type> is corrupt:
// <what> ...; clear the cache" otherwise.
#pragma once

#include <Eigen/Core>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <type_traits>

namespace cmpflow::common {

// More coefficients than this is a corrupt entry, not data.
inline constexpr std::uint64_t kMaxArchivedEntries = std::uint64_t{1} << 32;
// A side of a cv::Mat longer than this is a corrupt entry.
inline constexpr std::int32_t kMaxArchivedPixels = 100000;

template <class Derived>
void save_matrix(OutArchive& a, const Eigen::MatrixBase<Derived>& m) {
  using Plain = typename Derived::PlainObject;
  static_assert(std::is_arithmetic_v<typename Derived::Scalar>, "numbers only");
  static_assert(!Plain::IsRowMajor || Plain::IsVectorAtCompileTime,
                "column-major matrices only (the layout is column-major)");
  const Plain& plain = m.derived().eval();
  a.write<std::uint64_t>(static_cast<std::uint64_t>(plain.rows()));
  a.write<std::uint64_t>(static_cast<std::uint64_t>(plain.cols()));
  a.write_bytes(plain.data(),
                static_cast<std::size_t>(plain.size()) * sizeof(typename Derived::Scalar));
}

// Reads a matrix of type M (e.g. Eigen::MatrixXd, Eigen::Vector3d) written by save_matrix.
// `type` and `what` name it in errors: "cached Scene is corrupt: table centre is 3 x 1, expected
// 2 x 1; clear the cache".
template <class M>
M load_matrix(InArchive& a, const char* type, const char* what) {
  const auto rows = a.read<std::uint64_t>();
  const auto cols = a.read<std::uint64_t>();
  constexpr auto kRows = M::RowsAtCompileTime, kCols = M::ColsAtCompileTime;
  const bool fixed_ok = (kRows == Eigen::Dynamic || rows == static_cast<std::uint64_t>(kRows)) &&
                        (kCols == Eigen::Dynamic || cols == static_cast<std::uint64_t>(kCols));
  // rows * cols by division: 2^32 x 2^32 would wrap to 0.
  if (!fixed_ok || rows > kMaxArchivedEntries || cols > kMaxArchivedEntries ||
      (cols != 0 && rows > kMaxArchivedEntries / cols)) {
    std::string expected;
    if (!fixed_ok) {
      expected = ", expected " +
                 (kRows == Eigen::Dynamic ? std::string("R") : std::to_string(kRows)) + " x " +
                 (kCols == Eigen::Dynamic ? std::string("C") : std::to_string(kCols));
    }
    throw Error(std::string("cached ") + type + " is corrupt: " + what + " is " +
                std::to_string(rows) + " x " + std::to_string(cols) + expected +
                "; clear the cache");
  }
  a.check_size(rows * cols, sizeof(typename M::Scalar));  // as many bytes as are left, at most
  M m;
  m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  a.read_bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(typename M::Scalar));
  return m;
}

inline void save_mat(OutArchive& a, const cv::Mat& m) {
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  a.write<std::int32_t>(c.rows);
  a.write<std::int32_t>(c.cols);
  a.write<std::int32_t>(c.type());
  a.write_bytes(c.data, c.total() * c.elemSize());
}

// Reads a cv::Mat written by save_mat; it must have OpenCV type `expected_type` (e.g. CV_8UC3).
inline cv::Mat load_mat(InArchive& a, int expected_type, const char* type, const char* what) {
  const auto rows = a.read<std::int32_t>();
  const auto cols = a.read<std::int32_t>();
  const auto mat_type = a.read<std::int32_t>();
  // An empty cv::Mat has OpenCV's default type whatever it was meant to hold: any type will do.
  if (rows == 0 && cols == 0) return cv::Mat(0, 0, expected_type);
  if (rows < 0 || cols < 0 || rows > kMaxArchivedPixels || cols > kMaxArchivedPixels ||
      mat_type != expected_type) {
    throw Error(std::string("cached ") + type + " is corrupt: " + what + " is " +
                std::to_string(rows) + "x" + std::to_string(cols) + " of OpenCV type " +
                std::to_string(mat_type) + ", expected type " + std::to_string(expected_type) +
                "; clear the cache");
  }
  a.check_size(static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols),
               CV_ELEM_SIZE(expected_type));
  cv::Mat m(rows, cols, expected_type);
  a.read_bytes(m.data, m.total() * m.elemSize());
  return m;
}

}  // namespace cmpflow::common
