#include "core/limits.h"

#include "core/error.h"

#include <gtest/gtest.h>

namespace artimate {
namespace {

TEST(LimitsTest, parses_sizes) {
  EXPECT_EQ(parse_memory_size("16G"), 16ull << 30);
  EXPECT_EQ(parse_memory_size("512M"), 512ull << 20);
  EXPECT_EQ(parse_memory_size("512MiB"), 512ull << 20);
  EXPECT_EQ(parse_memory_size("1.5G"), 3ull << 29);
  EXPECT_EQ(parse_memory_size("4096"), 4096u);
  EXPECT_EQ(parse_memory_size("2gb"), 2ull << 30);
  for (const char* bad : {"", "G", "-1G", "12Q", "nan", "0"}) {
    EXPECT_THROW(parse_memory_size(bad), InputError) << bad;
  }
}

TEST(LimitsTest, refuses_what_does_not_fit_naming_file_size_and_limit) {
  const std::uint64_t before = memory_limit_bytes();
  set_memory_limit_bytes(1ull << 30);
  EXPECT_NO_THROW(require_allocation("a.nii", "voxels", 1000, 8));
  try {
    require_allocation("head.nii", "voxels", 30000ull * 30000ull * 30000ull, 2);
    FAIL();
  } catch (const FormatError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("head.nii"), std::string::npos) << m;
    EXPECT_NE(m.find("27000000000000 voxels"), std::string::npos) << m;
    EXPECT_NE(m.find("1.0 GiB"), std::string::npos) << m;
    EXPECT_NE(m.find("ARTIMATE_MEMORY_LIMIT"), std::string::npos) << m;
  }
  // Overflow of count × bytes is refused too, not wrapped around.
  EXPECT_THROW(require_allocation("x", "items", ~0ull, 16), FormatError);
  set_memory_limit_bytes(before);
  EXPECT_THROW(set_memory_limit_bytes(0), InputError);
}

TEST(LimitsTest, declared_counts_must_fit_the_file) {
  EXPECT_NO_THROW(require_file_holds("a.pos", "frames", 10, 28, 280));
  EXPECT_THROW(require_file_holds("a.pos", "frames", 11, 28, 280), FormatError);
  EXPECT_THROW(require_file_holds("a.pos", "frames", ~0ull, 28, 280), FormatError);
}

TEST(LimitsTest, formats_bytes) {
  EXPECT_EQ(format_bytes(40), "40 B");
  EXPECT_EQ(format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(format_bytes(double(3ull << 29)), "1.5 GiB");
}

} // namespace
} // namespace artimate
