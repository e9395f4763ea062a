// The dataset codec's HDF5 layer (hdf5_io.hpp): what is not a template.
#include "hdf5_io.hpp"

namespace cmpflow::common::detail {

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

H5::DSetCreatPropList plain_dcpl() {
  H5::DSetCreatPropList p;
  H5Pset_obj_track_times(p.getId(), 0);  // no timestamps: same contents, same bytes
  return p;
}

void make_group(H5::H5File& file, const std::string& name) {
  // Created with the C API to switch timestamps off (the C++ API has no group property list).
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  const hid_t g = H5Gcreate2(file.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (g < 0) throw Error("dataset: cannot create group " + name);
  H5Gclose(g);
}

void write_strings(H5::Group& g, const std::string& name, const std::vector<std::string>& v) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  const hsize_t n = v.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = g.createDataSet(name, type, space, plain_dcpl());
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  if (n > 0) ds.write(ptrs.data(), type);
}

std::vector<hsize_t> Reader::dims(const H5::DataSet& ds) const {
  H5::DataSpace s = ds.getSpace();
  std::vector<hsize_t> d(s.getSimpleExtentNdims());
  s.getSimpleExtentDims(d.data());
  return d;
}

H5::DataSet Reader::open(const H5::Group& g, const std::string& group_name,
                         const std::string& name) const {
  if (!g.nameExists(name)) fail("missing array '" + group_name + "/" + name + "'");
  return g.openDataSet(name);
}

void Reader::check_shape(const std::vector<hsize_t>& d, const std::vector<hsize_t>& expect,
                         const std::string& group_name, const std::string& name) const {
  bool ok = d.size() == expect.size();
  for (std::size_t i = 0; ok && i < d.size(); ++i) ok = expect[i] == 0 || expect[i] == d[i];
  if (ok) return;
  auto str = [](const std::vector<hsize_t>& v) {
    std::string s = "(";
    for (std::size_t i = 0; i < v.size(); ++i) {
      s += (i ? ", " : "") + (v[i] ? std::to_string(v[i]) : std::string("*"));
    }
    return s + ")";
  };
  fail("array '" + group_name + "/" + name + "' has shape " + str(d) + ", expected " + str(expect));
}

std::vector<std::string> Reader::read_strings(const H5::Group& g, const std::string& name,
                                              hsize_t n) const {
  H5::DataSet ds = open(g, "", name);
  const auto d = dims(ds);
  if (d.size() != 1 || d[0] != n) fail("array '" + name + "' has the wrong length");
  std::vector<std::string> out(n);
  if (n == 0) return out;
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  std::vector<char*> ptrs(n, nullptr);
  ds.read(ptrs.data(), type);
  for (hsize_t i = 0; i < n; ++i) out[i] = ptrs[i] ? ptrs[i] : "";
  H5::DataSpace space = ds.getSpace();
  H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
  return out;
}

}  // namespace cmpflow::common::detail
