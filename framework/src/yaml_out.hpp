// Writing YAML fast (internal): the run directory's files list every node, so they are written
// with string appends instead of yaml-cpp's emitter (which tests every scalar against a dozen
// regular expressions: ~1 µs a scalar, most of a small node's cost). The quoting follows
// yaml-cpp's: a scalar is written plain when it reads back as the same string, else in double
// quotes with escapes; a graph written here is byte for byte what yaml-cpp wrote before
// (tests/framework/yaml_out_test.cpp).
#pragma once

#include <string>
#include <string_view>

namespace cmpflow::detail {

// `s` as a plain scalar when that reads back as `s`, else double-quoted.
std::string yaml_scalar(std::string_view s);
// `s` double-quoted, with YAML escapes.
std::string yaml_quoted(std::string_view s);
// `x` as printf's %.<precision>g writes it in the C locale, which is what an ostream of that
// precision writes by default, without the cost of a stream (params in cache keys and graphs,
// times in the manifest and timings.csv).
std::string format_g(double x, int precision);

// Lines of a block document; each call writes one line at `indent` levels of two spaces.
class YamlLines {
 public:
  YamlLines& key(int indent, std::string_view k);  // "k:" opening a nested map or sequence
  YamlLines& pair(int indent, std::string_view k, std::string_view value);  // plain or quoted
  YamlLines& pair_raw(int indent, std::string_view k, std::string_view text);  // text as given
  YamlLines& item_raw(int indent, std::string_view text);  // "- text"
  const std::string& str() const { return out_; }

 private:
  void pad(int indent) { out_.append(static_cast<std::size_t>(2 * indent), ' '); }
  std::string out_;
};

}  // namespace cmpflow::detail
