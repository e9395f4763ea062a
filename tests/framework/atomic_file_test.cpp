// The one atomic writer (atomic_file.hpp): whole files or none, the old file kept on failure.
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  TempDir d;
  write_file_atomic(d.path() / "a.csv", "one\n");
  EXPECT_EQ(read(d.path() / "a.csv"), "one\n");
  write_file_atomic(d.path() / "a.csv", "two\n", Durability::kSync);
  EXPECT_EQ(read(d.path() / "a.csv"), "two\n");
  EXPECT_EQ(files_in(d.path()), 1u);  // no temporary left
}

TEST(AtomicFile, AFailingWriterKeepsTheOldFileAndLeavesNoTemporary) {
  TempDir d;
  write_file_atomic(d.path() / "m.pt", "old");
  std::filesystem::path seen;
  EXPECT_THROW(write_atomic(d.path() / "m.pt",
                            [&](const std::filesystem::path& tmp) {
                              seen = tmp;
                              std::ofstream(tmp) << "half";
                              throw Error("disk full");
                            }),
               Error);
  EXPECT_EQ(read(d.path() / "m.pt"), "old");
  EXPECT_EQ(files_in(d.path()), 1u);
  EXPECT_EQ(seen.extension(), ".pt");  // format-by-extension writers still work
  EXPECT_TRUE(is_atomic_temp(seen));
  EXPECT_FALSE(is_atomic_temp(d.path() / "m.pt"));
}

TEST(AtomicFile, AWriterThatWritesNothingIsAnError) {
  TempDir d;
  try {
    write_atomic(d.path() / "x.png", [](const std::filesystem::path&) {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("x.png"));
    EXPECT_THAT(e.what(), testing::HasSubstr("produced no file"));
  }
  EXPECT_THROW(write_file_atomic(d.path() / "missing-dir" / "y.txt", "z"), Error);
}

}  // namespace
}  // namespace cmpflow::test
