// Registers Outcome with the framework (type name "Outcome") with a versioned serializer.
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>

#include "cmpflow/types/archive_eigen.hpp"
#include "cmpflow/types/outcome.hpp"
#include "registrations.hpp"

namespace cmpflow::common {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kSuccess:
      return "success";
    case Verdict::kUnfeasible:
      return "unfeasible";
    case Verdict::kWrong:
      return "wrong";
  }
  return "?";
}

namespace {
// 2: the paths in archive_eigen.hpp's layout (rows and cols unsigned).
constexpr std::uint32_t kOutcomeFormat = 2;

void save_outcome(const Outcome& o, OutArchive& a) {
  a.write(kOutcomeFormat);
  a.write(o.episode);
  a.write_string(o.label);
  a.write(o.target_class);
  a.write<std::int32_t>(static_cast<std::int32_t>(o.verdict));
  a.write_string(o.reason);
  a.write(o.failed_waypoint);
  a.write<std::uint64_t>(o.touched.size());
  for (const auto& t : o.touched) a.write_string(t);
  a.write(o.approach_error_m);
  a.write<std::uint8_t>(o.lifted ? 1 : 0);
  save_matrix(a, o.planned);
  save_matrix(a, o.executed);
  save_matrix(a, o.joints);
  a.write(o.sim_seconds);
}

Outcome load_outcome(InArchive& a) {
  const auto format = a.read<std::uint32_t>();
  if (format != kOutcomeFormat) {
    throw Error("Outcome: serialised format " + std::to_string(format) + ", expected " +
                std::to_string(kOutcomeFormat));
  }
  Outcome o;
  o.episode = a.read<std::int64_t>();
  o.label = a.read_string();
  o.target_class = a.read<int>();
  const auto v = a.read<std::int32_t>();
  if (v < 0 || v > 2) throw Error("Outcome: corrupt verdict " + std::to_string(v));
  o.verdict = static_cast<Verdict>(v);
  o.reason = a.read_string();
  o.failed_waypoint = a.read<int>();
  const auto n = a.read<std::uint64_t>();
  if (n > 10000) throw Error("Outcome: corrupt list of touched objects");
  for (std::uint64_t k = 0; k < n; ++k) o.touched.push_back(a.read_string());
  o.approach_error_m = a.read<double>();
  o.lifted = a.read<std::uint8_t>() != 0;
  o.planned = load_matrix<Eigen::MatrixXd>(a, "Outcome", "planned");
  o.executed = load_matrix<Eigen::MatrixXd>(a, "Outcome", "executed");
  o.joints = load_matrix<Eigen::MatrixXd>(a, "Outcome", "joints");
  o.sim_seconds = a.read<double>();
  return o;
}

}  // namespace

void register_outcome_type(Registrar& r) {
  r.add_type<Outcome>("Outcome", "an executed episode: paths, contacts, verdict and why",
                      save_outcome, load_outcome);
}

}  // namespace cmpflow::common
