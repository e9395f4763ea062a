// Reading report Tables out of Values without including table.hpp (see table_access.cpp).
#pragma once

#include <cmpflow/value.hpp>
#include <string>
#include <vector>

namespace learning_test {
std::vector<std::string> table_columns(const cmpflow::Value& v);
std::size_t table_rows(const cmpflow::Value& v);
std::string table_text(const cmpflow::Value& v, std::size_t row, std::size_t col);
double table_number(const cmpflow::Value& v, std::size_t row, std::size_t col);
}  // namespace learning_test
