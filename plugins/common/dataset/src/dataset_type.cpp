// The Dataset handle's cache serializer: the HDF5 file travels as an attached file; the handle's
// fields are re-read from it on load so that a stale or altered entry is caught by the reader's
// checks.
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <string>

#include "cmpflow/dataset/dataset.hpp"
#include "cmpflow/dataset/register.hpp"

namespace cmpflow::common {
namespace {

constexpr std::int32_t kDatasetVersion = 1;

void save_dataset(const Dataset& d, OutArchive& a) {
  a.write(kDatasetVersion);
  a.attach_file(d.path, "dataset.h5");
}
Dataset load_dataset(InArchive& a) {
  const auto v = a.read<std::int32_t>();
  if (v != kDatasetVersion) {
    throw Error("cached Dataset has layout version " + std::to_string(v) +
                ", this build reads version " + std::to_string(kDatasetVersion) +
                "; rerun the node (--rerun) or clear the cache");
  }
  return open_dataset(a.file("dataset.h5"));
}

}  // namespace

void register_dataset_type(Registrar& r) {
  r.add_type<Dataset>("Dataset", "handle to an HDF5 file of demonstrations with named splits",
                      save_dataset, load_dataset);
}

}  // namespace cmpflow::common
