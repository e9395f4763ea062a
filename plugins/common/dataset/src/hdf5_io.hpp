// The dataset codec's HDF5 layer (internal to cmpflow_dataset): the one lock every HDF5 call
// goes through, typed arrays, strings and attributes written without timestamps (same contents,
// same bytes), and the Reader, which checks every shape and attribute it reads and names the file
// in every message. The writer (dataset_writer.cpp) and the reader (dataset_reader.cpp) are built
// on it; nothing outside this library includes it.
#pragma once

#include <H5Cpp.h>

#include <cmath>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace cmpflow::common::detail {

// Debian's HDF5 is not built thread-safe: every call into it goes through this lock.
std::mutex& hdf5_mutex();

// Runs `f` under the HDF5 lock; an HDF5 exception becomes an Error naming the file.
template <class F>
auto guarded(const std::filesystem::path& path, F&& f) {
  std::lock_guard lock(hdf5_mutex());
  H5::Exception::dontPrint();
  try {
    return f();
  } catch (const H5::Exception& e) {
    throw Error("dataset " + path.string() + ": HDF5 error in " + e.getFuncName() + ": " +
                e.getDetailMsg() + " (truncated or corrupt file?)");
  }
}

// Object-column layout of the per-split scene table (documented in docs/datasets.md).
inline const std::vector<std::string> kObjectColumns = {
    "scene", "id", "class", "shape", "size_x", "size_y", "size_z", "x",
    "y",     "z",  "yaw",   "r",     "g",      "b",      "mass"};

// The HDF5 type of each element type the files hold.
template <class T>
H5::PredType pred();
template <>
inline H5::PredType pred<double>() {
  return H5::PredType::NATIVE_DOUBLE;
}
template <>
inline H5::PredType pred<std::int32_t>() {
  return H5::PredType::NATIVE_INT32;
}
template <>
inline H5::PredType pred<std::int64_t>() {
  return H5::PredType::NATIVE_INT64;
}
template <>
inline H5::PredType pred<std::uint64_t>() {
  return H5::PredType::NATIVE_UINT64;
}
template <>
inline H5::PredType pred<std::uint8_t>() {
  return H5::PredType::NATIVE_UINT8;
}

// ---- writing ----

// A dataset creation property list without timestamps.
H5::DSetCreatPropList plain_dcpl();
// Creates the group `name` (an absolute path in the file), without timestamps.
void make_group(H5::H5File& file, const std::string& name);

// Deflate level of compressed arrays (images and masks): the fastest, since the images' sensor
// noise leaves a higher level almost nothing to gain (docs/benchmarks.md).
constexpr int kDeflateLevel = 1;

// Writes an array of shape `dims` (row-major `data`); `compress`: deflated, one row per chunk.
template <class T>
H5::DataSet write_array(H5::Group& g, const std::string& name, const std::vector<hsize_t>& dims,
                        const T* data, bool compress = false) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList dcpl = plain_dcpl();
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (compress && total > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;  // one image per chunk: a reader can load any demonstration alone
    dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
    dcpl.setDeflate(kDeflateLevel);
  }
  H5::DataSet ds = g.createDataSet(name, pred<T>(), space, dcpl);
  if (total > 0) ds.write(data, pred<T>());
  return ds;
}

// A 1-D array of variable-length UTF-8 strings.
void write_strings(H5::Group& g, const std::string& name, const std::vector<std::string>& v);

// Scalar and vector attributes of a group or an array.
template <class Obj>
void attr_string(Obj& o, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  const char* p = value.c_str();
  a.write(type, &p);
}
template <class Obj>
void attr_int(Obj& o, const std::string& name, std::int64_t value) {
  H5::Attribute a = o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}
template <class Obj>
void attr_doubles(Obj& o, const std::string& name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  H5::Attribute a = o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  a.write(H5::PredType::NATIVE_DOUBLE, v.data());
}

// ---- reading ----

// Reading context: names the file in every message.
struct Reader {
  std::filesystem::path path;
  H5::H5File file;

  [[noreturn]] void fail(const std::string& what) const {
    throw Error("dataset " + path.string() + ": " + what);
  }

  template <class Obj>
  std::string get_string(const Obj& o, const std::string& name) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    H5::Attribute a = o.openAttribute(name);
    H5::StrType type = a.getStrType();
    std::string s;
    a.read(type, s);
    return s;
  }
  // A number of the file that becomes an int (a size, a count, a class, a code): refused unless
  // it is a whole number in int's range (the cast of anything else is undefined behaviour).
  template <class Number>
  int to_int(Number x, const std::string& what) const {
    if (!(x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max()) ||
        std::floor(static_cast<double>(x)) != static_cast<double>(x)) {
      std::ostringstream v;
      v << x;
      fail(what + " is " + v.str() + ", not a whole number in int's range");
    }
    return static_cast<int>(x);
  }

  template <class Obj>
  std::int64_t get_int(const Obj& o, const std::string& name) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    std::int64_t v = 0;
    o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
    return v;
  }
  template <class Obj>
  std::vector<double> get_doubles(const Obj& o, const std::string& name, std::size_t n) const {
    if (!o.attrExists(name)) fail("missing attribute '" + name + "'");
    H5::Attribute a = o.openAttribute(name);
    if (static_cast<std::size_t>(a.getSpace().getSimpleExtentNpoints()) != n) {
      fail("attribute '" + name + "' has " + std::to_string(a.getSpace().getSimpleExtentNpoints()) +
           " values, expected " + std::to_string(n));
    }
    std::vector<double> v(n);
    a.read(H5::PredType::NATIVE_DOUBLE, v.data());
    return v;
  }

  std::vector<hsize_t> dims(const H5::DataSet& ds) const;
  H5::DataSet open(const H5::Group& g, const std::string& group_name,
                   const std::string& name) const;

  // Reads an array whose shape must equal `expect` (a 0 in `expect` accepts any extent).
  template <class T>
  std::vector<T> read(const H5::Group& g, const std::string& group_name, const std::string& name,
                      std::vector<hsize_t> expect) const {
    H5::DataSet ds = open(g, group_name, name);
    const auto d = dims(ds);
    check_shape(d, expect, group_name, name);
    hsize_t total = 1;
    for (auto x : d) total *= x;
    std::vector<T> v(total);
    if (total > 0) ds.read(v.data(), pred<T>());
    return v;
  }

  // A 1-D array of `n` variable-length strings.
  std::vector<std::string> read_strings(const H5::Group& g, const std::string& name,
                                        hsize_t n) const;

 private:
  // Fails naming both shapes unless `d` matches `expect` (0: any extent).
  void check_shape(const std::vector<hsize_t>& d, const std::vector<hsize_t>& expect,
                   const std::string& group_name, const std::string& name) const;
};

}  // namespace cmpflow::common::detail
