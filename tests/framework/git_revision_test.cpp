// The manifest's git revision, read from the repository's files (git_revision.hpp): loose and
// packed refs, a detached HEAD, a worktree, and paths or files an attacker may have shaped.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "git_revision.hpp"

namespace cmpflow::test {
namespace {
namespace fs = std::filesystem;
using detail::git_revision_of;

const std::string kA = "0123456789abcdef0123456789abcdef01234567";
const std::string kB = "89abcdef0123456789abcdef0123456789abcdef";

class GitRevision : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("cmpflow-git-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "repo" / "graphs" / "deep");
  }
  void TearDown() override { fs::remove_all(root_); }
  static void write(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
  }
  fs::path root_;
};

TEST_F(GitRevision, ABranchsLooseRefFromAnySubdirectory) {
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/main\n");
  write(root_ / "repo/.git/refs/heads/main", kA + "\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), kA);
  EXPECT_EQ(git_revision_of(root_ / "repo/graphs/deep"), kA);
}

TEST_F(GitRevision, APackedRefWhenNoLooseOneExists) {
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/main\n");
  write(root_ / "repo/.git/packed-refs", "# pack-refs with: peeled fully-peeled sorted \n" + kB +
                                              " refs/heads/mainline\n" + kA +
                                              " refs/heads/main\n^" + kB + "\n");
  EXPECT_EQ(git_revision_of(root_ / "repo/graphs"), kA);
}

TEST_F(GitRevision, ADetachedHead) {
  write(root_ / "repo/.git/HEAD", kB + "\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), kB);
}

TEST_F(GitRevision, AWorktreeReadsItsOwnHeadAndTheCommonRefs) {
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/main\n");
  write(root_ / "repo/.git/refs/heads/main", kA + "\n");
  write(root_ / "repo/.git/refs/heads/feature", kB + "\n");
  write(root_ / "repo/.git/worktrees/wt/HEAD", "ref: refs/heads/feature\n");
  write(root_ / "repo/.git/worktrees/wt/commondir", "../..\n");
  write(root_ / "wt/.git", "gitdir: " + (root_ / "repo/.git/worktrees/wt").string() + "\n");
  fs::create_directories(root_ / "wt/graphs");
  EXPECT_EQ(git_revision_of(root_ / "wt/graphs"), kB);
  EXPECT_EQ(git_revision_of(root_ / "repo"), kA);
}

TEST_F(GitRevision, NoRepositoryOrAnUnreadableOneGivesNothing) {
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");  // no .git up to the root of /tmp
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/unborn\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");  // a branch without a commit yet
  write(root_ / "repo/.git/HEAD", "garbage\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/main\n");
  write(root_ / "repo/.git/refs/heads/main", "not a hash\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");
}

TEST_F(GitRevision, ARefOutsideTheRepositoryIsNotFollowed) {
  write(root_ / "secret", kA + "\n");
  write(root_ / "repo/.git/HEAD", "ref: refs/../../../secret\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");
  write(root_ / "repo/.git/HEAD", "ref: " + (root_ / "secret").string() + "\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");
  // A ref that points at itself ends.
  write(root_ / "repo/.git/HEAD", "ref: refs/heads/loop\n");
  write(root_ / "repo/.git/refs/heads/loop", "ref: refs/heads/loop\n");
  EXPECT_EQ(git_revision_of(root_ / "repo"), "");
}

TEST_F(GitRevision, APathWithQuotesAndSemicolonsIsOnlyAPath) {
  // The graph's directory was once handed to a shell: `git -C '<dir>' rev-parse HEAD`.
  const fs::path odd = root_ / "repo" / "x'; touch pwned; echo '";
  fs::create_directories(odd);
  write(root_ / "repo/.git/HEAD", kA + "\n");
  EXPECT_EQ(git_revision_of(odd), kA);
  EXPECT_FALSE(fs::exists("pwned"));
  EXPECT_FALSE(fs::exists(root_ / "repo" / "pwned"));
}

TEST_F(GitRevision, AgreesWithGitOnARealRepository) {
  if (std::system("git --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no git here";
  const fs::path r = root_ / "real";
  fs::create_directories(r);
  const std::string q = "'" + r.string() + "'";  // the test's own path: no quotes in it
  const std::string init = "cd " + q + " && git init -q -b main . && echo a > f && git add f && " +
                           "git -c user.name=t -c user.email=t@t commit -qm one && " +
                           "git rev-parse HEAD > ../expected";
  ASSERT_EQ(std::system(init.c_str()), 0);
  std::ifstream in(root_ / "expected");
  std::string expected;
  std::getline(in, expected);
  EXPECT_EQ(git_revision_of(r), expected);
  ASSERT_EQ(std::system(("cd " + q + " && git pack-refs --all").c_str()), 0);
  EXPECT_EQ(git_revision_of(r), expected);  // now only in packed-refs
}

}  // namespace
}  // namespace cmpflow::test
