// Fuzzes the dataset reader's own validation (plugins/common/dataset: open_dataset, read_split,
// read_dataset). A valid small file is written once by write_dataset; each input is a list of
// edits applied to a copy through the HDF5 API, so the file stays well-formed HDF5 while its
// integers, floats, shapes and members are wrong:
//   set an element of an array or of an attribute to a chosen number (offsets, counts, classes,
//   sizes, NaN and infinities), give an array another shape (rank and extents), or delete an
//   array or an attribute.
// Corrupt HDF5 structure itself is libhdf5's business (third-party) and not generated here.
#include <H5Cpp.h>
#include <fuzzer/FuzzedDataProvider.h>

#include <Eigen/Core>
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "support/sample_dataset.hpp"

namespace fs = std::filesystem;
using namespace cmpflow::common;

namespace {

fs::path template_file, work_file;
struct Target {
  std::string object;     // a dataset's path, or the object an attribute is on
  std::string attribute;  // empty for a dataset
};
std::vector<Target> targets;

// The dataset library tests' sample, two objects per scene.
DatasetContents contents() { return cmpflow::test_support::sample_dataset(1, 2); }

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* object) {
  targets.push_back({*static_cast<std::string*>(object), name});
  return 0;
}

herr_t collect_object(hid_t root, const char* name, const H5O_info_t* info, void*) {
  std::string path = std::string("/") + (std::string(name) == "." ? "" : name);
  if (info->type == H5O_TYPE_DATASET) targets.push_back({path, ""});
  hid_t o = H5Oopen(root, name, H5P_DEFAULT);
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, collect_attribute, &path);
  H5Oclose(o);
  return 0;
}

std::int64_t pick_number(FuzzedDataProvider& in) {
  static const std::int64_t kSpecial[] = {-1, 0, 1, 2, 3, 5, -4, 255, 256, 1 << 16,
                                          std::numeric_limits<std::int32_t>::max(),
                                          std::numeric_limits<std::int64_t>::min(),
                                          std::numeric_limits<std::int64_t>::max()};
  if (in.ConsumeBool()) return in.PickValueInArray(kSpecial);
  return in.ConsumeIntegral<std::int64_t>();
}

double pick_double(FuzzedDataProvider& in) {
  static const double kSpecial[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(), 0.0, -1.0, 1e300};
  if (in.ConsumeBool()) return in.PickValueInArray(kSpecial);
  return static_cast<double>(in.ConsumeIntegral<std::int32_t>()) / 8.0;
}

// One element (linear index) of a dataset or an attribute set to a number.
void set_element(hid_t file, const Target& t, FuzzedDataProvider& in) {
  const bool is_attr = !t.attribute.empty();
  const hid_t obj = is_attr ? H5Aopen_by_name(file, t.object.c_str(), t.attribute.c_str(),
                                              H5P_DEFAULT, H5P_DEFAULT)
                            : H5Dopen2(file, t.object.c_str(), H5P_DEFAULT);
  if (obj < 0) return;
  const hid_t type = is_attr ? H5Aget_type(obj) : H5Dget_type(obj);
  const H5T_class_t cls = H5Tget_class(type);
  const hid_t space = is_attr ? H5Aget_space(obj) : H5Dget_space(obj);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if ((cls == H5T_INTEGER || cls == H5T_FLOAT) && n > 0) {
    const bool as_int = cls == H5T_INTEGER || in.ConsumeBool();
    const std::int64_t i = pick_number(in);
    const double d = pick_double(in);
    const hid_t mem = as_int ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
    const void* value = as_int ? static_cast<const void*>(&i) : static_cast<const void*>(&d);
    const auto at = in.ConsumeIntegralInRange<hssize_t>(0, n - 1);
    if (is_attr) {  // attributes are small: read all, change one, write all
      std::vector<std::int64_t> iv(static_cast<std::size_t>(n));
      std::vector<double> dv(static_cast<std::size_t>(n));
      H5Aread(obj, mem, as_int ? static_cast<void*>(iv.data()) : static_cast<void*>(dv.data()));
      if (as_int) iv[static_cast<std::size_t>(at)] = i;
      else dv[static_cast<std::size_t>(at)] = d;
      H5Awrite(obj, mem, as_int ? static_cast<void*>(iv.data()) : static_cast<void*>(dv.data()));
    } else {
      const int rank = H5Sget_simple_extent_ndims(space);
      std::vector<hsize_t> dims(static_cast<std::size_t>(rank)), coord(dims.size());
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      auto rest = static_cast<hsize_t>(at);
      for (int k = rank - 1; k >= 0; --k) {
        coord[k] = rest % dims[k];
        rest /= dims[k];
      }
      H5Sselect_elements(space, H5S_SELECT_SET, 1, coord.data());
      const hsize_t one = 1;
      const hid_t mspace = H5Screate_simple(1, &one, nullptr);
      H5Dwrite(obj, mem, mspace, space, H5P_DEFAULT, value);
      H5Sclose(mspace);
    }
  }
  H5Sclose(space);
  H5Tclose(type);
  is_attr ? H5Aclose(obj) : H5Dclose(obj);
}

// A dataset replaced by one of the same type and another shape (its elements: the fill value).
void reshape(hid_t file, const Target& t, FuzzedDataProvider& in) {
  if (!t.attribute.empty()) return;
  const hid_t ds = H5Dopen2(file, t.object.c_str(), H5P_DEFAULT);
  if (ds < 0) return;
  const hid_t type = H5Dget_type(ds);
  const hid_t old_space = H5Dget_space(ds);
  const int old_rank = H5Sget_simple_extent_ndims(old_space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(old_rank));
  H5Sget_simple_extent_dims(old_space, dims.data(), nullptr);
  H5Sclose(old_space);
  H5Dclose(ds);
  const int rank = in.ConsumeIntegralInRange(0, 4);
  dims.resize(static_cast<std::size_t>(rank), 1);
  hsize_t total = 1;
  for (auto& d : dims) {
    d = in.ConsumeBool() ? d : in.ConsumeIntegralInRange<hsize_t>(0, 40);
    total *= std::max<hsize_t>(d, 1);
  }
  if (total <= (1u << 20)) {
    H5Ldelete(file, t.object.c_str(), H5P_DEFAULT);
    const hid_t space = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims.data(), nullptr);
    const hid_t created =
        H5Dcreate2(file, t.object.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (created >= 0) H5Dclose(created);
    H5Sclose(space);
  }
  H5Tclose(type);
}

void remove(hid_t file, const Target& t) {
  if (t.attribute.empty()) H5Ldelete(file, t.object.c_str(), H5P_DEFAULT);
  else H5Adelete_by_name(file, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT);
}

void edit(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  fs::copy_file(template_file, work_file, fs::copy_options::overwrite_existing);
  const hid_t file = H5Fopen(work_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) std::abort();
  for (int k = 0; k < 8 && in.remaining_bytes() > 0; ++k) {
    const Target& t = targets[in.ConsumeIntegralInRange<std::size_t>(0, targets.size() - 1)];
    switch (in.ConsumeIntegralInRange(0, 5)) {
      case 0: case 1: case 2: set_element(file, t, in); break;
      case 3: case 4: reshape(file, t, in); break;
      default: remove(file, t); break;
    }
  }
  H5Fclose(file);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the reader's checks speak, not HDF5's stack
  template_file = cmpflow::fuzz::scratch() / "template.h5";
  work_file = cmpflow::fuzz::scratch() / "work.h5";
  write_dataset(template_file, contents());
  const hid_t file = H5Fopen(template_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_NATIVE, collect_object, nullptr, H5O_INFO_BASIC);
  H5Fclose(file);
  if (targets.empty()) std::abort();
  // Seeds: no edit; and the edits tests/common/dataset_test makes by hand, by target index.
  cmpflow::fuzz::emit_seed("dataset-none", "");
  for (std::size_t i = 0; i < targets.size() && i < 250; ++i) {
    const std::uint8_t seed[] = {static_cast<std::uint8_t>(i), 0, 1, 0, 0, 0, 0, 0, 0, 0xff};
    cmpflow::fuzz::emit_seed("dataset-edit-" + std::to_string(i),
                             std::string_view(reinterpret_cast<const char*>(seed), sizeof seed));
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  edit(data, size);
  cmpflow::fuzz::expect_only_errors([] {
    const Dataset d = open_dataset(work_file);
    for (const auto& s : d.splits) {
      const DatasetSplit split = read_split(work_file, s);
      for (std::int64_t i = 0; i < split.size(); ++i) {
        (void)split.image(i);
        (void)split.mask(i);
      }
    }
  });
  cmpflow::fuzz::expect_only_errors([] { (void)read_dataset(work_file); });
  return 0;
}
