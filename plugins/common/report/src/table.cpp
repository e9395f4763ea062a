#include "cmpflow/report/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <cmpflow/atomic_file.hpp>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>

#include "cmpflow/report/register.hpp"

namespace cmpflow::common {
namespace fs = std::filesystem;

double Cell::number() const {
  if (const double* d = std::get_if<double>(&value)) return *d;
  throw Error("table cell '" + str() + "' is not a number");
}

std::string Cell::str(int precision) const {
  if (const double* d = std::get_if<double>(&value)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", precision, *d);
    std::string s = buf;
    if (stderr_) {
      std::snprintf(buf, sizeof buf, " ± %.*f", precision, *stderr_);
      s += buf;
    }
    return s;
  }
  if (const std::string* t = std::get_if<std::string>(&value)) return *t;
  return "";
}

void Table::add_row(std::vector<Cell> row) {
  if (row.size() != columns_.size()) {
    throw Error("table '" + title_ + "': a row of " + std::to_string(row.size()) + " cells for " +
                std::to_string(columns_.size()) + " columns");
  }
  // A reported metric is a finite number: a NaN or an infinity is a failed computation, which
  // must stop the node that reports it rather than reach a table as a result.
  for (std::size_t c = 0; c < row.size(); ++c) {
    const bool bad_value = row[c].is_number() && !std::isfinite(row[c].number());
    const bool bad_error = row[c].stderr_ && !std::isfinite(*row[c].stderr_);
    if (!bad_value && !bad_error) continue;
    const std::string key = !row.empty() && !row[0].is_number() ? row[0].str() : std::string();
    throw Error("table '" + title_ + "': column '" + columns_[c] + "'" +
                (key.empty() ? std::string() : " of row '" + key + "'") + " is " +
                (bad_value ? std::to_string(row[c].number()) + "; "
                           : "± " + std::to_string(*row[c].stderr_) + "; ") +
                "a reported metric must be a finite number");
  }
  rows_.push_back(std::move(row));
}

std::size_t Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  throw Error("table '" + title_ + "' has no column '" + name + "'" + did_you_mean(name, columns_));
}

const std::vector<Cell>& Table::row(const std::string& key) const {
  std::vector<std::string> keys;
  for (const auto& r : rows_) {
    if (!r.empty() && r[0].str() == key) return r;
    if (!r.empty()) keys.push_back(r[0].str());
  }
  throw Error("table '" + title_ + "' has no row '" + key + "'" + did_you_mean(key, keys));
}

std::string Table::to_markdown(int precision) const {
  std::ostringstream s;
  if (!title_.empty()) s << "**" << title_ << "**\n\n";
  s << "|";
  for (const auto& c : columns_) s << " " << c << " |";
  s << "\n|";
  for (std::size_t i = 0; i < columns_.size(); ++i) s << "---|";
  s << "\n";
  // A column of counts (every number integral, none with an error) prints them as integers:
  // episodes 300, not 300.000.
  std::vector<int> digits(columns_.size(), precision);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    bool counts = false;
    for (const auto& r : rows_) {
      const double* d = std::get_if<double>(&r[i].value);
      if (d == nullptr) continue;
      counts = !r[i].stderr_ && std::abs(*d) < 1e15 && *d == std::round(*d);
      if (!counts) break;
    }
    if (counts) digits[i] = 0;
  }
  for (const auto& r : rows_) {
    s << "|";
    for (std::size_t i = 0; i < r.size(); ++i) s << " " << r[i].str(digits[i]) << " |";
    s << "\n";
  }
  if (!note_.empty()) s << "\n" << note_ << "\n";
  return s.str();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

namespace {
std::string full(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  return buf;
}
void write_text(const fs::path& path, const std::string& text) {
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  write_file_atomic(path, text);
}
}  // namespace

std::string Table::to_csv() const {
  std::vector<bool> has_se(columns_.size(), false);
  for (const auto& r : rows_)
    for (std::size_t i = 0; i < r.size(); ++i) has_se[i] = has_se[i] || r[i].stderr_.has_value();
  std::ostringstream s;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    s << (i ? "," : "") << csv_field(columns_[i]);
    if (has_se[i]) s << "," << csv_field(columns_[i] + " stderr");
  }
  s << "\n";
  for (const auto& r : rows_) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      s << (i ? "," : "");
      if (const double* d = std::get_if<double>(&r[i].value)) {
        s << full(*d);
      } else {
        s << csv_field(r[i].str());
      }
      if (has_se[i]) s << "," << (r[i].stderr_ ? full(*r[i].stderr_) : "");
    }
    s << "\n";
  }
  return s.str();
}

void Table::write_markdown(const fs::path& path, int precision) const {
  write_text(path, to_markdown(precision));
}
void Table::write_csv(const fs::path& path) const { write_text(path, to_csv()); }

namespace {
constexpr std::uint32_t kTableFormat = 1;

void save_table(const Table& t, OutArchive& a) {
  a.write(kTableFormat);
  a.write_string(t.title());
  a.write_string(t.note());
  a.write<std::uint64_t>(t.columns().size());
  for (const auto& c : t.columns()) a.write_string(c);
  a.write<std::uint64_t>(t.rows().size());
  for (const auto& r : t.rows()) {
    for (const auto& c : r) {
      a.write<std::uint8_t>(static_cast<std::uint8_t>(c.value.index()));
      if (const double* d = std::get_if<double>(&c.value)) a.write(*d);
      if (const std::string* s = std::get_if<std::string>(&c.value)) a.write_string(*s);
      a.write<std::uint8_t>(c.stderr_ ? 1 : 0);
      if (c.stderr_) a.write(*c.stderr_);
    }
  }
}

Table load_table(InArchive& a) {
  if (a.read<std::uint32_t>() != kTableFormat) throw Error("Table: unknown serialised format");
  std::string title = a.read_string();
  std::string note = a.read_string();
  // Counts are checked against the bytes left before anything is allocated: a column name takes
  // 8 bytes at least (its length), a cell 2 (its kind and its standard-error flag).
  const auto n_columns = a.read<std::uint64_t>();
  a.check_size(n_columns, sizeof(std::uint64_t));
  std::vector<std::string> columns(n_columns);
  for (auto& c : columns) c = a.read_string();
  Table t(title, columns);
  t.set_note(note);
  const auto rows = a.read<std::uint64_t>();
  a.check_size(rows, std::max<std::size_t>(2 * columns.size(), 1));
  for (std::uint64_t k = 0; k < rows; ++k) {
    std::vector<Cell> r(columns.size());
    for (auto& c : r) {
      const auto kind = a.read<std::uint8_t>();
      if (kind == 1) c.value = a.read<double>();
      if (kind == 2) c.value = a.read_string();
      if (a.read<std::uint8_t>()) c.stderr_ = a.read<double>();
    }
    t.add_row(std::move(r));
  }
  return t;
}

}  // namespace

void register_table_type(Registrar& r) {
  r.add_type<Table>("Table", "named columns of numbers or text, for reports", save_table,
                    load_table);
}

}  // namespace cmpflow::common
