// cmpflow_report: the report Table — markdown and CSV as the reports print them, the errors a
// wrong row or name gives, and its cache serializer (registered in-process: this links
// cmpflow_report and the framework only).
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/registry.hpp>
#include <cmpflow/report/register.hpp>
#include <cmpflow/report/table.hpp>
#include <filesystem>
#include <sstream>

namespace cmpflow::common {
namespace {

using ::testing::HasSubstr;

Table example() {
  Table t("Table 2", {"model", "episodes", "success %"});
  t.add_row({Cell::text("CMP"), Cell::num(300), Cell::num(56.25, 2.5)});
  t.add_row({Cell::text("NN, baseline"), Cell::num(300), Cell::empty()});
  t.set_note("binomial standard errors");
  return t;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Table, MarkdownPrintsCountsWholeAndErrorsBeside) {
  EXPECT_EQ(example().to_markdown(1),
            "**Table 2**\n\n| model | episodes | success % |\n|---|---|---|\n"
            "| CMP | 300 | 56.2 ± 2.5 |\n| NN, baseline | 300 |  |\n\nbinomial standard errors\n");
}

TEST(Table, CsvHasFullPrecisionAndAStderrColumn) {
  EXPECT_EQ(example().to_csv(),
            "model,episodes,success %,success % stderr\nCMP,300,56.25,2.5\n"
            "\"NN, baseline\",300,,\n");
}

TEST(Table, ANanOrInfiniteMetricIsAnErrorNamingItsCell) {
  Table t("Table 2", {"model", "success", "CLL"});
  t.add_row({Cell::text("CMP"), Cell::num(0.9), Cell::num(-1.2, 0.1)});
  try {
    t.add_row({Cell::text("NN"), Cell::num(0.5), Cell::num(std::nan(""))});
    ADD_FAILURE() << "a NaN reached the table";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("table 'Table 2': column 'CLL' of row 'NN' is nan"));
  }
  EXPECT_THROW(t.add_row({Cell::text("LN"), Cell::num(HUGE_VAL), Cell::num(1.0)}), Error);
  EXPECT_THROW(t.add_row({Cell::text("LN"), Cell::num(1.0), Cell::num(1.0, std::nan(""))}), Error);
  EXPECT_EQ(t.rows().size(), 1u);
}

TEST(Table, WrongRowsAndNamesAreClearErrors) {
  Table t = example();
  EXPECT_EQ(error_of([&] { t.add_row({Cell::text("x")}); }),
            "table 'Table 2': a row of 1 cells for 3 columns");
  EXPECT_EQ(t.column("episodes"), 1u);
  EXPECT_THAT(error_of([&] { t.column("episode"); }), HasSubstr("did you mean 'episodes'"));
  EXPECT_EQ(t.row("CMP")[2].number(), 56.25);
  EXPECT_THAT(error_of([&] { t.row("CPM"); }), HasSubstr("has no row 'CPM'"));
  EXPECT_THAT(error_of([&] { t.row("CMP")[0].number(); }), HasSubstr("is not a number"));
}

TEST(Table, SerializerRoundTrip) {
  Registry registry;
  registry.register_in_process("report", [](Registrar& r) { register_table_type(r); });
  const Table t = example();
  std::ostringstream out;
  OutArchive a(out, std::filesystem::temp_directory_path());
  registry.type("Table").save(&t, a);
  std::istringstream in(out.str());
  InArchive b(in, std::filesystem::temp_directory_path(), "Table");
  const auto p = registry.type("Table").load(b);
  const Table& back = *static_cast<const Table*>(p.get());
  EXPECT_EQ(back.to_csv(), t.to_csv());
  EXPECT_EQ(back.to_markdown(), t.to_markdown());
}

// Found by tests/fuzz/archive_fuzz: a cached Table's column count was allocated unchecked (a bare
// std::bad_alloc or length_error), and a huge row count of a table without columns looped on.
TEST(Table, HugeCountsInACachedTableAreErrors) {
  Registry registry;
  registry.register_in_process("report", [](Registrar& r) { register_table_type(r); });
  std::ostringstream out;
  OutArchive a(out, std::filesystem::temp_directory_path());
  const Table empty("t", {});
  registry.type("Table").save(&empty, a);
  const std::string good = out.str();  // format, "t", "", 0 columns, 0 rows
  ASSERT_EQ(good.size(), 4u + 9 + 8 + 8 + 8);
  const auto load_with = [&](std::size_t at, std::uint64_t count) {
    std::string bytes = good;
    bytes.replace(at, 8, reinterpret_cast<const char*>(&count), 8);
    std::istringstream in(bytes);
    InArchive b(in, std::filesystem::temp_directory_path(), "Table");
    try {
      registry.type("Table").load(b);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(load_with(21, std::uint64_t{1} << 40), ::testing::HasSubstr("is corrupt (a length of"));
  EXPECT_THAT(load_with(29, std::uint64_t{1} << 62), ::testing::HasSubstr("is corrupt (a length of"));
}

}  // namespace
}  // namespace cmpflow::common
