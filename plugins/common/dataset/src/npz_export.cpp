// export_npz (npz_export.hpp): the checked file's arrays read raw from HDF5, in their dtypes,
// into .npz files (npz.hpp).
#include "cmpflow/dataset/npz_export.hpp"

#include <cmpflow/atomic_file.hpp>
#include <cstring>
#include <sstream>

#include "cmpflow/dataset/dataset.hpp"
#include "hdf5_io.hpp"
#include "npz.hpp"

namespace cmpflow::common {
namespace fs = std::filesystem;
using detail::NpyArray;

namespace {

template <class T>
NpyArray raw_array(const detail::Reader& r, const H5::Group& g, const std::string& group_name,
                   const std::string& name, const std::string& npz_name, const char* descr) {
  const H5::DataSet ds = r.open(g, group_name, name);
  const auto dims = r.dims(ds);
  const auto v = r.read<T>(g, group_name, name, std::vector<hsize_t>(dims.size(), 0));
  NpyArray a{npz_name, descr, {dims.begin(), dims.end()}, std::string(v.size() * sizeof(T), '\0')};
  if (!v.empty()) std::memcpy(a.bytes.data(), v.data(), a.bytes.size());
  return a;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o + "\"";
}

// The split's arrays, and its weight bases as JSON (null when absent).
std::vector<NpyArray> split_arrays(const detail::Reader& r, const std::string& split,
                                   std::string* bases) {
  const H5::Group g = r.file.openGroup(split);
  std::vector<NpyArray> a;
  a.push_back(raw_array<std::uint8_t>(r, g, split, "images", "images", "|u1"));
  a.push_back(raw_array<std::uint8_t>(r, g, split, "masks", "masks", "|u1"));
  a.push_back(raw_array<std::int32_t>(r, g, split, "tasks", "tasks", "<i4"));
  a.push_back(raw_array<double>(r, g, split, "phase", "phase", "<f8"));
  a.push_back(raw_array<double>(r, g, split, "trajectories", "trajectories", "<f8"));
  a.push_back(raw_array<double>(r, g, split, "goals", "goals", "<f8"));
  a.push_back(raw_array<double>(r, g, split, "bboxes", "bboxes", "<f8"));
  for (const std::string w : {"weights_position", "weights_force"}) {
    std::string basis = "null";
    if (g.nameExists(w)) {
      a.push_back(raw_array<double>(r, g, split, w, w, "<f8"));
      const H5::DataSet ds = g.openDataSet(w);
      std::ostringstream b;
      b.precision(17);
      b << "{\"space\": " << json_string(r.get_string(ds, "space"));
      for (const char* k :
           {"kernels", "width", "dims", "stiffness", "damping", "min_jerk_reference"}) {
        if (ds.attrExists(k)) b << ", \"" << k << "\": " << r.get_doubles(ds, k, 1).front();
      }
      basis = b.str() + "}";
    }
    *bases += ", " + json_string(w) + ": " + basis;
  }
  const H5::Group sg = g.openGroup("scenes");
  const std::string sgn = split + "/scenes";
  a.push_back(raw_array<double>(r, sg, sgn, "objects", "scenes_objects", "<f8"));
  a.push_back(raw_array<std::int64_t>(r, sg, sgn, "object_start", "scenes_object_start", "<i8"));
  a.push_back(raw_array<std::uint64_t>(r, sg, sgn, "seed", "scenes_seed", "<u8"));
  a.push_back(raw_array<std::int32_t>(r, sg, sgn, "rejected", "scenes_rejected", "<i4"));
  return a;
}

}  // namespace

std::vector<fs::path> export_npz(const fs::path& dataset, const fs::path& out_dir) {
  const Dataset handle = open_dataset(dataset);
  (void)read_dataset(dataset);  // every split's counts, shapes, offsets and codes checked
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw Error("export dataset: cannot create the output directory " + out_dir.string() + " (" +
                (ec ? ec.message() : std::string("a file is in the way")) + ")");
  }
  std::vector<fs::path> written;
  std::string splits;
  for (std::size_t i = 0; i < handle.splits.size(); ++i) {
    const std::string& name = handle.splits[i];
    std::string bases;
    const std::string bytes = detail::guarded(dataset, [&] {
      detail::Reader r{dataset, H5::H5File(dataset.string(), H5F_ACC_RDONLY)};
      const auto arrays = split_arrays(r, name, &bases);
      std::string names;
      for (const auto& a : arrays) names += (names.empty() ? "" : ", ") + json_string(a.name);
      bases = ", \"arrays\": [" + names + "]" + bases;
      return detail::npz_bytes(arrays);
    });
    written.push_back(out_dir / (name + ".npz"));
    write_file_atomic(written.back(), bytes);
    splits += std::string(i ? ",\n" : "") + "    " + json_string(name) +
              ": {\"file\": " + json_string(name + ".npz") +
              ", \"count\": " + std::to_string(handle.counts[i]) + bases + "}";
  }
  const std::string json =
      "{\n  \"format\": \"cmpflow-dataset-npz\",\n  \"format_version\": 1,\n"
      "  \"source\": " +
      json_string(fs::absolute(dataset).string()) +
      ",\n  \"writer\": \"cmpflow export dataset\",\n  \"split_contents\": {\n" + splits +
      "\n  }\n}\n";
  written.push_back(out_dir / "dataset.json");
  write_file_atomic(written.back(), json);
  return written;
}

}  // namespace cmpflow::common
