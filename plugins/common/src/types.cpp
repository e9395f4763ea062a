#include "cmpflow/common/types.hpp"

#include <vector>

namespace cmpflow::common {
namespace {
std::vector<TypeRegistration>& registrations() {
  static std::vector<TypeRegistration> list;  // filled by static initialisers, then read-only
  return list;
}
}  // namespace

bool add_type_registration(TypeRegistration fn) {
  registrations().push_back(fn);
  return true;
}

void register_all_types(Registrar& registrar) {
  for (auto fn : registrations()) fn(registrar);
}

}  // namespace cmpflow::common
