// Streams over the bytes of a message (internal): a value's serializer (cmpflow/archive.hpp)
// writes to a std::ostream and reads from a std::istream; these let it write straight into a
// message being built and read straight out of a message received, without the copies an
// ostringstream / istringstream of a std::string would make (scheduler_dist.cpp,
// scheduler_receive.cpp).
#pragma once

#include <cstdint>
#include <ios>
#include <span>
#include <streambuf>
#include <vector>

namespace cmpflow::detail {

// Appends whatever is written to `out` (a std::vector<std::uint8_t>, left as it was before).
class AppendBuf : public std::streambuf {
 public:
  explicit AppendBuf(std::vector<std::uint8_t>& out) : out_(out) {}

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.insert(out_.end(), reinterpret_cast<const std::uint8_t*>(s),
                reinterpret_cast<const std::uint8_t*>(s) + n);
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      out_.push_back(static_cast<std::uint8_t>(traits_type::to_char_type(c)));
    }
    return traits_type::not_eof(c);
  }

 private:
  std::vector<std::uint8_t>& out_;
};

// Reads (and seeks in) bytes it does not own; they must outlive the stream.
class SpanBuf : public std::streambuf {
 public:
  explicit SpanBuf(std::span<const std::uint8_t> bytes) {
    // The get area is only read from: the const_cast gives std::streambuf the char* it takes.
    char* begin = const_cast<char*>(reinterpret_cast<const char*>(bytes.data()));
    setg(begin, begin, begin + bytes.size());
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
    if ((which & std::ios_base::in) == 0) return pos_type(off_type(-1));
    const off_type size = egptr() - eback();
    const off_type base = dir == std::ios_base::beg   ? 0
                          : dir == std::ios_base::cur ? gptr() - eback()
                                                      : size;
    const off_type to = base + off;
    if (to < 0 || to > size) return pos_type(off_type(-1));
    setg(eback(), eback() + to, egptr());
    return pos_type(to);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

}  // namespace cmpflow::detail
