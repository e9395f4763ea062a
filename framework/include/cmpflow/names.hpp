// The plain names of the framework: node ids and graph names name directories (a node's
// artifacts, the run directory), so they hold only ASCII letters, digits, '_' and '-'.
#pragma once

#include <string>

namespace cmpflow {

// What is wrong with `name` ("" if it is plain), showing the first offending character with its
// code point (look-alikes such as a Cyrillic 'а' or a '∕' are refused by what they are), e.g.
// "contains ' ' (U+0020); use ASCII letters, digits, '_' and '-'". Without `allow_dash` the
// set is that of C++ identifiers' characters (a plugin's name is also its namespace and library).
std::string plain_name_problem(const std::string& name, bool allow_dash = true);

}  // namespace cmpflow
