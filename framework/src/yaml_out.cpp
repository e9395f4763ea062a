#include "yaml_out.hpp"

#include <charconv>
#include <cstdio>

namespace cmpflow::detail {

namespace {

bool is_null_word(std::string_view s) {
  return s == "~" || s == "null" || s == "Null" || s == "NULL";
}

// Whether `s` may be written plain (yaml-cpp's IsValidPlainScalar, for block context).
bool plain_ok(std::string_view s) {
  if (s.empty() || is_null_word(s)) return false;
  const char c0 = s.front();
  const std::string_view indicators = "?:,[]{}#&*!|>'\"%@`";
  if (indicators.find(c0) != std::string_view::npos) {
    if (!((c0 == '?' || c0 == ':') && s.size() > 1 && s[1] != ' ')) return false;
  }
  if (c0 == '-' && (s.size() == 1 || s[1] == ' ')) return false;
  if (c0 == ' ' || s.back() == ' ' || s.back() == ':') return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) return false;
    if (c == ':' && i + 1 < s.size() && s[i + 1] == ' ') return false;
    if (c == '#' && i > 0 && s[i - 1] == ' ') return false;
  }
  return true;
}

// Appends `s` double-quoted, with YAML escapes.
void append_quoted(std::string& o, std::string_view s) {
  o += '"';
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      case '\b': o += "\\b"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char b[8];
          std::snprintf(b, sizeof b, "\\x%02x", c);
          o += b;
        } else {
          o += ch;
        }
    }
  }
  o += '"';
}

// Appends `s` plain when that reads back as `s`, else double-quoted.
void append_scalar(std::string& o, std::string_view s) {
  if (plain_ok(s)) {
    o.append(s);
  } else {
    append_quoted(o, s);
  }
}

}  // namespace

std::string yaml_quoted(std::string_view s) {
  std::string o;
  append_quoted(o, s);
  return o;
}

std::string format_g(double x, int precision) {
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, precision);
  return std::string(buf, end.ptr);
}

std::string yaml_scalar(std::string_view s) {
  std::string o;
  append_scalar(o, s);
  return o;
}

// The lines are appended in place: no string is made per scalar.
YamlLines& YamlLines::key(int indent, std::string_view k) {
  pad(indent);
  append_scalar(out_, k);
  out_ += ":\n";
  return *this;
}

YamlLines& YamlLines::pair(int indent, std::string_view k, std::string_view value) {
  pad(indent);
  append_scalar(out_, k);
  out_ += ": ";
  append_scalar(out_, value);
  out_ += '\n';
  return *this;
}

YamlLines& YamlLines::pair_raw(int indent, std::string_view k, std::string_view text) {
  pad(indent);
  append_scalar(out_, k);
  out_ += ": ";
  out_ += text;
  out_ += '\n';
  return *this;
}

YamlLines& YamlLines::item_raw(int indent, std::string_view text) {
  pad(indent);
  out_ += "- ";
  out_ += text;
  out_ += '\n';
  return *this;
}

}  // namespace cmpflow::detail
