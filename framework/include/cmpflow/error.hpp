// Errors a user can cause: each carries where (file:line:column when it has a place in a file),
// what was expected, what was found, and the fix. Diagnostics collect several before failing.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cmpflow {

// A place in a graph file. line and column are 1-based; line 0 means "no place in a file".
struct Location {
  std::string file;
  int line = 0;
  int column = 0;

  bool known() const { return line > 0; }
  std::string str() const;  // "file:line:column", or "file", or "" when unknown
};

// One problem found while loading or checking a graph.
struct Diagnostic {
  Location where;
  std::string message;
  std::string str() const;  // "file:line:column: error: message"
};

// Thrown for anything a user did wrong (bad graph, bad params, bad input data, bad plugin).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(Location where, const std::string& message);
  const Location& where() const { return where_; }

 private:
  Location where_;
};

// Thrown when the graph is invalid: all problems found, in file order.
class GraphError : public Error {
 public:
  explicit GraphError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Thrown by nodes (or the executor) when a run was asked to stop (first error elsewhere, SIGINT).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// " (did you mean 'x'?)" when some candidate is close to `word`, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace cmpflow
