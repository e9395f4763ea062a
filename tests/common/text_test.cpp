// cmpflow_draw's TextPainter: text beyond ASCII drawn (where the Hershey fonts draw "?"), the same
// picture every time, and clear errors for a missing font and for text that is not UTF-8.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/error.hpp>
#include <opencv2/imgproc.hpp>

#include "cmpflow/draw/text.hpp"

namespace cmpflow::common {
namespace {

using ::testing::HasSubstr;

cv::Mat white() { return cv::Mat(60, 240, CV_8UC3, cv::Scalar(255, 255, 255)); }

// The rows of `img` in columns [x0, x1) that hold ink (a channel below 160).
std::vector<int> ink_rows(const cv::Mat& img, int x0, int x1) {
  std::vector<int> rows;
  for (int y = 0; y < img.rows; ++y)
    for (int x = x0; x < x1; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] < 160 || p[1] < 160 || p[2] < 160) {
        rows.push_back(y);
        break;
      }
    }
  return rows;
}

// "CMP − LN": the minus (U+2212) after "CMP " is a short horizontal bar at mid-height — ink in a
// few rows between the baseline and the capitals' top. Hershey draws a question mark per byte
// there, three of them, as tall as the capitals.
TEST(TextPainter, DrawsTheMinusSign) {
  TextPainter text;
  const int h = 24, base = 40, x = 10;
  const int x0 = x + text.size("CMP ", h).width, x1 = x + text.size("CMP −", h).width;
  ASSERT_GT(x1 - x0, 4);
  cv::Mat img = white();
  text.put(img, "CMP − LN", {x, base}, h, {0, 0, 0});
  const std::vector<int> rows = ink_rows(img, x0 + 1, x1 - 1);
  ASSERT_FALSE(rows.empty()) << "nothing drawn where the minus belongs";
  EXPECT_LE(rows.size(), 4u);  // a bar, not a glyph as tall as the capitals
  EXPECT_LT(rows.back(), base - 3);
  EXPECT_GT(rows.front(), base - h * 3 / 4);
  cv::Mat hershey = white();
  cv::putText(hershey, "CMP − LN", {x, base}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {0, 0, 0}, 1);
  EXPECT_GT(ink_rows(hershey, x0 + 1, x1 - 1).size(), 8u);  // what the test tells apart: "???"
}

// σ and × are drawn as themselves: ink, and not the picture of a "?" (nor of an "x" for ×).
TEST(TextPainter, DrawsGreekAndTheTimesSign) {
  TextPainter text;
  auto drawn = [&](const std::string& s) {
    cv::Mat img = white();
    text.put(img, s, {10, 40}, 24, {0, 0, 0});
    return img;
  };
  for (const std::string s : {"σ", "×"}) {
    const cv::Mat img = drawn(s);
    EXPECT_FALSE(ink_rows(img, 0, img.cols).empty()) << s;
    EXPECT_GT(cv::norm(img, drawn("?"), cv::NORM_L1), 0.0) << s;
    EXPECT_GT(cv::norm(img, drawn("??"), cv::NORM_L1), 0.0) << s;  // Hershey: "?" per byte
  }
  EXPECT_GT(cv::norm(drawn("×"), drawn("x"), cv::NORM_L1), 0.0);
}

TEST(TextPainter, DrawsTheSameLabelIdenticallyTwice) {
  cv::Mat a = white(), b = white();
  TextPainter(TextPainter::default_font()).put(a, "CMP − LN: σ = 2 × 3", {4, 40}, 20, {20, 40, 60});
  TextPainter().put(b, "CMP − LN: σ = 2 × 3", {4, 40}, 20, {20, 40, 60});
  EXPECT_GT(ink_rows(a, 0, a.cols).size(), 10u);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(TextPainter, NamesAMissingFontAndItsPackage) {
  try {
    TextPainter p("/nonexistent/font.ttf");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/font.ttf"));
    EXPECT_THAT(e.what(), HasSubstr("fonts-dejavu-core"));
  }
}

TEST(TextPainter, RefusesTextThatIsNotUtf8) {
  TextPainter text;
  cv::Mat img = white();
  for (const std::string& bad : {std::string("ab\xE2\x88"), std::string("\xC0\xAF"),
                                std::string("x\xFFy"), std::string("\xED\xA0\x80")}) {
    try {
      text.put(img, bad, {4, 40}, 20, {0, 0, 0});
      ADD_FAILURE() << "no error for a bad sequence";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("is not valid UTF-8 at byte"));
    }
  }
  EXPECT_EQ(cv::norm(img, white(), cv::NORM_INF), 0.0);  // nothing drawn
}

}  // namespace
}  // namespace cmpflow::common
