#include "cmpflow/archive.hpp"

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <istream>
#include <ostream>
#include <system_error>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/error.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {
bool reflink(const fs::path& source, const fs::path& target) {
  const int in = ::open(source.c_str(), O_RDONLY);
  if (in < 0) return false;
  const int out = ::open(target.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  bool ok = false;
  if (out >= 0) {
    ok = ::ioctl(out, FICLONE, in) == 0;
    ::close(out);
    if (!ok) ::unlink(target.c_str());
  }
  ::close(in);
  return ok;
}
}  // namespace

OutArchive::OutArchive(std::ostream& out, fs::path files_dir)
    : out_(out), files_dir_(std::move(files_dir)) {}

void OutArchive::write_bytes(const void* data, std::size_t size) {
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out_) {
    const std::string cause = write_failure_cause(files_dir_.parent_path());
    throw Error("cannot write to the cache (" + (cause.empty() ? "disk full?" : cause) + ")");
  }
}

void OutArchive::write_string(const std::string& s) {
  write<std::uint64_t>(s.size());
  write_bytes(s.data(), s.size());
}

OutArchive::OutArchive(std::ostream& out) : out_(out), record_only_(true) {}

void OutArchive::attach_file(const fs::path& source, const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    throw Error("attached file name '" + name + "' must be a plain file name");
  }
  attached_.emplace_back(name, source);
  if (record_only_) {
    std::error_code ec;
    if (!fs::is_regular_file(source, ec)) {
      throw Error("attached file " + source.string() + " does not exist");
    }
    return;
  }
  fs::create_directories(files_dir_);
  const fs::path target = files_dir_ / name;
  std::error_code ec;
  fs::remove(target, ec);
  // A copy, never a hard link: editing the run's file must not change the cache. A reflink
  // (copy-on-write clone) where the file system has them, else the bytes.
  if (!reflink(source, target)) fs::copy_file(source, target, fs::copy_options::overwrite_existing);
}

InArchive::InArchive(std::istream& in, fs::path files_dir, std::string what)
    : in_(in), files_dir_(std::move(files_dir)), what_(std::move(what)) {}

InArchive InArchive::with_files(std::istream& in, std::map<std::string, fs::path> files,
                                std::string what) {
  InArchive a(in, fs::path(), std::move(what));
  a.files_ = std::move(files);
  a.mapped_ = true;
  return a;
}

void InArchive::read_bytes(void* data, std::size_t size) {
  in_.read(static_cast<char*>(data), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in_.gcount()) != size) {
    throw Error(subject() + " is truncated (wanted " + std::to_string(size) +
                " more bytes)");
  }
}

std::string InArchive::read_string() {
  const auto n = read<std::uint64_t>();
  check_size(n, 1);
  std::string s(n, '\0');
  read_bytes(s.data(), n);
  return s;
}

void InArchive::check_size(std::uint64_t n, std::size_t element) const {
  std::uint64_t left = std::uint64_t{1} << 40;  // a non-seekable stream: 1 TiB at most
  const std::streampos pos = in_.tellg();
  if (pos != std::streampos(-1)) {
    in_.seekg(0, std::ios::end);
    const std::streampos end = in_.tellg();
    in_.seekg(pos);
    if (end != std::streampos(-1) && end >= pos) left = static_cast<std::uint64_t>(end - pos);
  }
  if (element != 0 && n > left / element) {
    throw Error(subject() + " is corrupt (a length of " + std::to_string(n) +
                " elements of " + std::to_string(element) + " bytes, with " +
                std::to_string(left) + " bytes left)");
  }
}

fs::path InArchive::file(const std::string& name) const {
  if (mapped_) {
    const auto it = files_.find(name);
    if (it == files_.end()) throw Error(what_ + " lacks its attached file " + name);
    return it->second;
  }
  const fs::path p = files_dir_ / name;
  if (!fs::exists(p)) throw Error("cache entry " + what_ + " lacks its attached file " + name);
  return p;
}

}  // namespace cmpflow
