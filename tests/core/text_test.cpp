#include "core/error.h"
#include "core/text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace artimate;

TEST(TextTest, split_keeps_empty_fields) {
  const auto f = split("a\t\tb\t", '\t');
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[3], "");
}

TEST(TextTest, detect_csv_separator_takes_first_candidate_present) {
  EXPECT_EQ(detect_csv_separator("name,x,y,z"), ',');
  EXPECT_EQ(detect_csv_separator("name;x;y;z"), ';');
  EXPECT_EQ(detect_csv_separator("name\tx\ty\tz"), '\t');
  // ',' wins over ';' and tab wherever they stand; no separator at all reads as ','.
  EXPECT_EQ(detect_csv_separator("a;b\tc,d"), ',');
  EXPECT_EQ(detect_csv_separator("a\tb;c"), ';');
  EXPECT_EQ(detect_csv_separator("name"), ',');
  EXPECT_EQ(detect_csv_separator(""), ',');
}

TEST(TextTest, is_blank_or_comment_after_trimming) {
  EXPECT_TRUE(is_blank_or_comment(""));
  EXPECT_TRUE(is_blank_or_comment(" \t\r"));
  EXPECT_TRUE(is_blank_or_comment("# note"));
  EXPECT_TRUE(is_blank_or_comment("   #indented"));
  EXPECT_FALSE(is_blank_or_comment("a,#b"));
  EXPECT_FALSE(is_blank_or_comment(" x"));
}

TEST(TextTest, split_lines_handles_crlf_and_missing_final_newline) {
  const auto l = split_lines("a\r\nb\nc");
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0], "a");
  EXPECT_EQ(l[2], "c");
  EXPECT_EQ(split_lines("a\n").size(), 1u);
}

TEST(TextTest, parse_double_rejects_garbage) {
  EXPECT_EQ(parse_double(" 1.5 "), 1.5);
  EXPECT_EQ(parse_double("+2"), 2.0);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_TRUE(std::isnan(*parse_double("nan")));
  EXPECT_THROW(parse_double_or_throw("abc", "f.txt", 3, "x"), FormatError);
}

TEST(TextTest, utf8_validation) {
  EXPECT_FALSE(find_invalid_utf8("plain ʃ aː ə"));
  EXPECT_EQ(find_invalid_utf8("ab\xff"), 2u);
  EXPECT_EQ(find_invalid_utf8("a\xc3"), 1u);     // truncated sequence
  EXPECT_EQ(find_invalid_utf8("\xc0\xaf"), 0u);  // overlong
}

TEST(TextTest, float_round_trips_bit_exactly) {
  for (float v : {0.1f, -123.456f, 1e-30f, 3.4e38f, 1.0f / 3.0f}) {
    const float back = static_cast<float>(*parse_double(format_float(v)));
    EXPECT_EQ(std::memcmp(&v, &back, 4), 0) << format_float(v);
  }
  std::string bytes;
  store_f32(bytes, 1.0f, false);
  EXPECT_EQ(bytes, std::string("\x3f\x80\x00\x00", 4));
  EXPECT_EQ(load_f32(bytes.data(), false), 1.0f);
}
