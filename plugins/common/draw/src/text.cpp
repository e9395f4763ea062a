#include "cmpflow/draw/text.hpp"

#include <cmpflow/error.hpp>
#include <fstream>
#include <opencv2/imgproc.hpp>

namespace cmpflow::common {
namespace {

// Throws when `s` is not valid UTF-8 (RFC 3629: no overlong forms, no surrogates, ≤ U+10FFFF).
void check_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80           ? 1
                  : (c >> 5) == 0x6  ? 2
                  : (c >> 4) == 0xE  ? 3
                  : (c >> 3) == 0x1E ? 4
                                     : 0;
    bool ok = n > 0 && i + n <= s.size();
    std::uint32_t cp = n == 1 ? c : n == 2 ? (c & 0x1F) : n == 3 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; ok && k < n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      ok = (d & 0xC0) == 0x80;
      cp = (cp << 6) | (d & 0x3F);
    }
    static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    ok = ok && cp >= kMin[n] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok) {
      throw Error("the text '" + s + "' is not valid UTF-8 at byte " + std::to_string(i) +
                  "; write labels and titles in UTF-8");
    }
    i += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::filesystem::path TextPainter::default_font() { return CMPFLOW_FONT; }

TextPainter::TextPainter() : TextPainter(default_font()) {}

TextPainter::TextPainter(const std::filesystem::path& font) {
  if (!std::ifstream(font)) {
    throw Error("cannot read the font " + font.string() +
                " for the pictures' text; install Debian's fonts-dejavu-core (./run.sh build "
                "installs it) or configure with -DCMPFLOW_FONT=<a .ttf file>");
  }
  ft_ = cv::freetype::createFreeType2();
  ft_->loadFontData(font.string(), 0);
}

void TextPainter::put(cv::Mat& img, const std::string& utf8, cv::Point origin, int height,
                      const cv::Scalar& colour) {
  check_utf8(utf8);
  if (utf8.empty() || height <= 0) return;
  ft_->putText(img, utf8, origin, height, colour, -1, cv::LINE_AA, true);
}

cv::Size TextPainter::size(const std::string& utf8, int height, int* baseline) {
  check_utf8(utf8);
  int base = 0;
  const cv::Size s =
      utf8.empty() || height <= 0 ? cv::Size() : ft_->getTextSize(utf8, height, -1, &base);
  if (baseline) *baseline = base;
  return s;
}

}  // namespace cmpflow::common
