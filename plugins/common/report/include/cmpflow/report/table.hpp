// Table: named columns of numbers or text, for reports (Table 1, Table 2, timings, ...).
// Rows are added as a whole; every cell is a number or a text, with an optional standard error
// for numbers so that "1.704 ± 0.012" can be printed and compared.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace cmpflow::common {

struct Cell {
  std::variant<std::monostate, double, std::string> value;  // monostate: empty
  std::optional<double> stderr_;                            // for numbers

  static Cell num(double v) { return Cell{v, std::nullopt}; }
  static Cell num(double v, double se) { return Cell{v, se}; }
  static Cell text(std::string s) { return Cell{std::move(s), std::nullopt}; }
  static Cell empty() { return Cell{}; }
  bool is_number() const { return std::holds_alternative<double>(value); }
  double number() const;  // throws Error when not a number
  std::string str(int precision = 3) const;
};

class Table {
 public:
  Table() = default;
  Table(std::string title, std::vector<std::string> columns)
      : title_(std::move(title)), columns_(std::move(columns)) {}

  void add_row(std::vector<Cell> row);  // throws Error when the width is wrong
  const std::string& title() const { return title_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::vector<std::vector<Cell>>& rows() const { return rows_; }
  std::size_t column(const std::string& name) const;  // throws Error, with "did you mean"
  // The row whose first cell is the text `key`; throws Error when absent.
  const std::vector<Cell>& row(const std::string& key) const;
  void set_note(std::string note) { note_ = std::move(note); }
  const std::string& note() const { return note_; }

  std::string to_markdown(int precision = 3) const;
  std::string to_csv()
      const;  // full precision; a standard error gets its own "<col> stderr" column
  void write_markdown(const std::filesystem::path& path, int precision = 3) const;  // atomic
  void write_csv(const std::filesystem::path& path) const;                          // atomic

 private:
  std::string title_, note_;
  std::vector<std::string> columns_;
  std::vector<std::vector<Cell>> rows_;
};

// One CSV field (RFC 4180): as it is, or quoted with its quotes doubled when it holds a comma, a
// quote or a line break (a label such as "CMP, best of S").
std::string csv_field(const std::string& s);

}  // namespace cmpflow::common
