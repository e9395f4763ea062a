#include "git_revision.hpp"

#include <cctype>
#include <fstream>
#include <optional>
#include <system_error>

#include "plain_path.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxFile = 1 << 20;  // HEAD, a ref, `.git`, commondir: a line each
constexpr std::size_t kMaxPacked = std::size_t{64} << 20;
constexpr int kMaxSymbolic = 8;  // HEAD -> ref -> ref ...

std::optional<std::string> read_small(const fs::path& p, std::size_t limit = kMaxFile) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  const auto size = fs::file_size(p, ec);
  if (ec || size > limit) return std::nullopt;
  std::ifstream in(p, std::ios::binary);
  std::string s(static_cast<std::size_t>(size), '\0');
  if (!in.read(s.data(), static_cast<std::streamsize>(size))) return std::nullopt;
  return s;
}

std::string first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

bool is_commit(const std::string& s) {
  if (s.size() != 40 && s.size() != 64) return false;  // SHA-1 or SHA-256 object names
  for (char c : s) {
    if (!std::isxdigit(static_cast<unsigned char>(c)) || std::isupper(static_cast<unsigned char>(c))) {
      return false;
    }
  }
  return true;
}

// A ref name git could have written: "refs/" and plain components (no "..", no absolute path):
// it names a file inside the repository.
bool safe_ref(const std::string& r) { return r.rfind("refs/", 0) == 0 && safe_relative(r, 1024); }

struct Repo {
  fs::path git_dir;     // HEAD lives here (a worktree's own directory)
  fs::path common_dir;  // refs and packed-refs live here
};

// `.git` as a directory, or as a file "gitdir: PATH" (a worktree, a submodule).
std::optional<Repo> find_repo(fs::path dir) {
  std::error_code ec;
  dir = fs::absolute(dir, ec);
  if (ec) return std::nullopt;
  for (fs::path d = dir;; d = d.parent_path()) {
    const fs::path dot = d / ".git";
    if (fs::is_directory(dot, ec)) return Repo{dot, dot};
    if (const auto f = read_small(dot)) {
      const std::string line = first_line(*f);
      if (line.rfind("gitdir: ", 0) != 0) return std::nullopt;
      fs::path g = line.substr(8);
      if (g.is_relative()) g = d / g;
      Repo r{g, g};
      if (const auto c = read_small(g / "commondir")) {
        fs::path common = first_line(*c);
        r.common_dir = common.is_relative() ? g / common : common;
      }
      return r;
    }
    if (d == d.parent_path()) return std::nullopt;
  }
}

std::string packed_ref(const Repo& r, const std::string& ref) {
  const auto packed = read_small(r.common_dir / "packed-refs", kMaxPacked);
  if (!packed) return "";
  std::size_t start = 0;
  while (start < packed->size()) {
    const std::size_t end = std::min(packed->find('\n', start), packed->size());
    const std::string line = packed->substr(start, end - start);
    start = end + 1;
    const std::size_t space = line.find(' ');  // "<hash> <ref>"; "#" and "^" lines have none
    if (space != std::string::npos && line.compare(space + 1, std::string::npos, ref) == 0) {
      const std::string hash = line.substr(0, space);
      return is_commit(hash) ? hash : "";
    }
  }
  return "";
}

}  // namespace

std::string git_revision_of(const fs::path& dir) {
  const auto repo = find_repo(dir.empty() ? fs::path(".") : dir);
  if (!repo) return "";
  const auto head = read_small(repo->git_dir / "HEAD");
  if (!head) return "";
  std::string line = first_line(*head);
  for (int depth = 0; depth < kMaxSymbolic; ++depth) {
    if (is_commit(line)) return line;  // detached, or a ref's content
    if (line.rfind("ref: ", 0) != 0) return "";
    const std::string ref = line.substr(5);
    if (!safe_ref(ref)) return "";
    // Per-worktree refs (bisect, rewritten) live in the worktree; branches in the common dir.
    std::optional<std::string> loose = read_small(repo->git_dir / ref);
    if (!loose) loose = read_small(repo->common_dir / ref);
    if (!loose) return packed_ref(*repo, ref);
    line = first_line(*loose);
  }
  return "";
}

}  // namespace cmpflow::detail
