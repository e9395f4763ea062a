#include "cmpflow/types/reach_map.hpp"

#include <cmath>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>

#include "cmpflow/types/archive_eigen.hpp"
#include "registrations.hpp"

namespace cmpflow::common {

bool ReachMap::reachable_at(const Eigen::Vector3d& p) const {
  if (nx < 2 || ny < 2 || nz < 1) return false;
  const Eigen::Vector3d g = (p - origin).cwiseQuotient(step);
  int lo[3], hi[3];
  const int n[3] = {nx, ny, nz};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(g[a])) return false;
    lo[a] = static_cast<int>(std::floor(g[a]));
    hi[a] = static_cast<int>(std::ceil(g[a]));
    if (n[a] == 1 && std::abs(g[a]) < 1e-9) lo[a] = hi[a] = 0;
    if (lo[a] < 0 || hi[a] > n[a] - 1) return false;
  }
  for (int iz : {lo[2], hi[2]})
    for (int iy : {lo[1], hi[1]})
      for (int ix : {lo[0], hi[0]})
        if (!reachable[index(ix, iy, iz)]) return false;
  return true;
}

double ReachMap::reachable_fraction() const {
  if (reachable.empty()) return 0;
  double k = 0;
  for (auto r : reachable) k += r;
  return k / static_cast<double>(reachable.size());
}

namespace {
constexpr std::uint32_t kReachMapFormat = 2;  // 2: origin and step in archive_eigen.hpp's layout

void save(const ReachMap& m, OutArchive& a) {
  a.write(kReachMapFormat);
  save_matrix(a, m.origin);
  save_matrix(a, m.step);
  a.write(m.nx), a.write(m.ny), a.write(m.nz);
  a.write_vector(m.reachable);
  a.write(m.lift);
  a.write_string(m.robot);
}

ReachMap load(InArchive& a) {
  if (a.read<std::uint32_t>() != kReachMapFormat)
    throw Error("ReachMap: unknown serialised format");
  ReachMap m;
  m.origin = load_matrix<Eigen::Vector3d>(a, "ReachMap", "origin");
  m.step = load_matrix<Eigen::Vector3d>(a, "ReachMap", "step");
  m.nx = a.read<int>(), m.ny = a.read<int>(), m.nz = a.read<int>();
  m.reachable = a.read_vector<std::uint8_t>();
  if (m.nx < 0 || m.ny < 0 || m.nz < 0 ||
      m.reachable.size() != static_cast<std::size_t>(m.nx) * m.ny * m.nz) {
    throw Error("ReachMap: corrupt grid");
  }
  m.lift = a.read<double>();
  m.robot = a.read_string();
  return m;
}

}  // namespace

void register_reach_map_type(Registrar& r) {
  r.add_type<ReachMap>("ReachMap", "where a robot reaches with its gripper pointing down (a grid)",
                       save, load);
}

}  // namespace cmpflow::common
