// Reading report Tables out of Values, in a file of its own: common's report Table (table.hpp)
// and its scene Table (scene.hpp, pulled in by dataset.hpp) share a name.
#include "table_access.hpp"

#include <cmpflow/common/table.hpp>

namespace learning_test {

std::vector<std::string> table_columns(const cmpflow::Value& v) {
  return v.get<cmpflow::common::Table>().columns();
}
std::size_t table_rows(const cmpflow::Value& v) { return v.get<cmpflow::common::Table>().rows().size(); }
std::string table_text(const cmpflow::Value& v, std::size_t row, std::size_t col) {
  return v.get<cmpflow::common::Table>().rows().at(row).at(col).str();
}
double table_number(const cmpflow::Value& v, std::size_t row, std::size_t col) {
  return v.get<cmpflow::common::Table>().rows().at(row).at(col).number();
}

}  // namespace learning_test
