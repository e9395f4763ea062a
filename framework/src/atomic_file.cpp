#include "cmpflow/atomic_file.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "cmpflow/error.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {

void fsync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw Error("cannot open '" + p.string() + "' to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw Error("cannot sync '" + p.string() + "': " + std::strerror(err));
}

}  // namespace

std::string write_failure_cause(const fs::path& dir) {
  fs::path d = dir.empty() ? fs::path(".") : dir;
  std::error_code ec;
  while (!fs::is_directory(d, ec) && d.has_parent_path() && d != d.parent_path()) d = d.parent_path();
  struct statvfs v{};
  if (::statvfs(d.c_str(), &v) == 0 && (v.f_bavail == 0 || v.f_favail == 0)) {
    return "the disk holding " + d.string() + " is full";
  }
  struct rlimit r{};
  if (::getrlimit(RLIMIT_FSIZE, &r) == 0 && r.rlim_cur != RLIM_INFINITY) {
    return "a file may have reached this process's file-size limit of " +
           std::to_string(r.rlim_cur) + " bytes (ulimit -f)";
  }
  return "";
}

void sync_path(const fs::path& path) { fsync_path(path, fs::is_directory(path)); }

fs::path atomic_temp_path(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + path.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(counter++) + path.extension().string();
  return path.parent_path() / name;
}

bool is_atomic_temp(const fs::path& path) {
  const std::string name = path.filename().string();
  return name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos;
}

void write_atomic(const fs::path& path, const std::function<void(const fs::path&)>& write,
                  Durability durability) {
  const fs::path tmp = atomic_temp_path(path);
  try {
    write(tmp);
    if (!fs::exists(tmp)) throw Error("the writer produced no file");
    if (durability == Durability::kSync) fsync_path(tmp, false);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw Error("cannot rename it into place: " + ec.message());
    if (durability == Durability::kSync) {
      fsync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path(), true);
    }
  } catch (const Error& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    const std::string what = e.what();
    if (what.rfind("cannot write '", 0) == 0) throw;
    throw Error("cannot write '" + path.string() + "': " + what);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomic(const fs::path& path, std::string_view content, Durability durability) {
  write_atomic(
      path,
      [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(std::string("cannot create a temporary file: ") + std::strerror(errno));
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.flush();
        if (!out) {
          const std::string cause = write_failure_cause(tmp.parent_path());
          throw Error("the write failed (" + (cause.empty() ? "disk full?" : cause) + ")");
        }
      },
      durability);
}

}  // namespace cmpflow
