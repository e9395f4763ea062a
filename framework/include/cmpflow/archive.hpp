// Archives: what a value type's serializer writes to and reads from when the cache stores or
// restores an output. A byte stream for small data, plus attached files for large payloads
// (a dataset's HDF5 file is attached, i.e. copied into the cache entry, and restored as a path).
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace cmpflow {

class OutArchive {
 public:
  OutArchive(std::ostream& out, std::filesystem::path files_dir);
  // An archive for shipping a value to another rank (docs/distributed.md): attached files are
  // recorded (attached()), not copied; the sender sends their bytes after the archive's.
  explicit OutArchive(std::ostream& out);

  void write_bytes(const void* data, std::size_t size);
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void write(const T& x) {
    write_bytes(&x, sizeof(T));
  }
  void write_string(const std::string& s);
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void write_vector(const std::vector<T>& v) {
    write<std::uint64_t>(v.size());
    write_bytes(v.data(), v.size() * sizeof(T));
  }
  // Copies (or hard-links) `source` into the entry under `name`; returns nothing to keep:
  // InArchive::file(name) gives the restored path.
  void attach_file(const std::filesystem::path& source, const std::string& name);
  // The files attached so far (name, source), in order.
  const std::vector<std::pair<std::string, std::filesystem::path>>& attached() const {
    return attached_;
  }

 private:
  std::ostream& out_;
  std::filesystem::path files_dir_;
  bool record_only_ = false;
  std::vector<std::pair<std::string, std::filesystem::path>> attached_;
};

class InArchive {
 public:
  InArchive(std::istream& in, std::filesystem::path files_dir, std::string what);
  // A value received from another rank: attached names map to where their bytes were written.
  static InArchive with_files(std::istream& in, std::map<std::string, std::filesystem::path> files,
                              std::string what);

  void read_bytes(void* data, std::size_t size);  // throws Error on a truncated archive
  template <class T>
    requires std::is_trivially_copyable_v<T>
  T read() {
    T x;
    read_bytes(&x, sizeof(T));
    return x;
  }
  std::string read_string();
  template <class T>
    requires std::is_trivially_copyable_v<T>
  std::vector<T> read_vector() {
    const auto n = read<std::uint64_t>();
    check_size(n, sizeof(T));
    std::vector<T> v(n);
    read_bytes(v.data(), n * sizeof(T));
    return v;
  }
  // Path of a file attached under `name`; throws Error when it is missing.
  std::filesystem::path file(const std::string& name) const;
  // Throws Error unless `n` elements of `element` bytes can still be read: a serializer that
  // reads a count (rows, a packet number) checks it before allocating.
  void check_size(std::uint64_t n, std::size_t element) const;

 private:
  std::string subject() const { return mapped_ ? what_ : "cache entry " + what_; }
  std::istream& in_;
  std::filesystem::path files_dir_;
  std::map<std::string, std::filesystem::path> files_;  // when given: the only names there are
  bool mapped_ = false;
  std::string what_;
};

}  // namespace cmpflow
