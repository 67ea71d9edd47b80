// CSV/TSV table reader/writer: hand-written tables with known answers (separators, units,
// quoting, 2-D, invalid fields, gaps), bit-exact round trips, one test per bad input.

#include "core/error.h"
#include "ema_helpers.h"
#include "ema/formats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace artimate::ema {
namespace {

using test::bits_of;
using test::mm_bits;




void expect_error_at_line(const std::string& text, std::int64_t line, const std::string& what) {
  test::expect_format_error_at_line(
      [](const std::string& b, const std::filesystem::path& f) { read_table(b, f); }, text,
      "bad.csv", line, what);
}

TEST(TableTest, reads_csv_with_known_values_and_invalid_fields) {
  const std::string text = "time,TT_x,TT_y,TT_z,TB_x,TB_y,TB_z\n"
                           "0.5,1.5,-2,3,10,20,30\n"
                           "0.505,1.25,,3,nan,21,31\n"
                           "0.51,1,-2.5,3.75,12,22,32\n";
  const Recording rec = read_table(text, "t.csv");
  ASSERT_EQ(rec.num_channels(), 2);
  EXPECT_EQ(rec.channel_names()[0], "TT");
  EXPECT_EQ(rec.channel_names()[1], "TB");
  ASSERT_EQ(rec.num_frames(), 3);
  EXPECT_EQ(rec.sample_rate_hz(), 200.0);
  EXPECT_EQ(rec.time_origin_s(), 0.5);
  EXPECT_EQ(rec.position(0, 0), Eigen::Vector3d(1.5, -2, 3) / 1000.0);
  EXPECT_EQ(rec.position(2, 0), Eigen::Vector3d(1, -2.5, 3.75) / 1000.0);
  EXPECT_EQ(rec.position(2, 1), Eigen::Vector3d(12, 22, 32) / 1000.0);
  EXPECT_TRUE(rec.is_valid(0, 0));
  EXPECT_FALSE(rec.is_valid(1, 0)); // empty field
  EXPECT_FALSE(rec.is_valid(1, 1)); // "nan"
  EXPECT_TRUE(rec.is_valid(2, 1));
  EXPECT_FALSE(rec.has_orientation());
  EXPECT_EQ(rec.quality_kind(), QualityKind::none);
  EXPECT_EQ(rec.metadata().at("format"), "csv");
  EXPECT_EQ(rec.metadata().at("table.separator"), "comma");
  EXPECT_EQ(rec.metadata().at("source_unit"), "mm");
  EXPECT_EQ(rec.metadata().at("dimensions"), "3");
}

TEST(TableTest, reads_tabs_semicolons_quotes_and_units) {
  // Tab-separated, units in brackets per column, a UTF-8 BOM, CRLF line ends.
  const std::string tsv = "\xEF\xBB\xBFtime[ms]\tTT_x[cm]\tTT_y[m]\tTT_z[mm]\r\n"
                          "0\t1.5\t0.25\t3\r\n"
                          "10\t2\t0.5\t4\r\n";
  const Recording a = read_table(tsv, "t.tsv");
  EXPECT_EQ(a.metadata().at("table.separator"), "tab");
  EXPECT_EQ(a.sample_rate_hz(), 100.0);
  EXPECT_EQ(a.time_origin_s(), 0.0);
  EXPECT_EQ(a.position(0, 0), Eigen::Vector3d(0.015, 0.25, 0.003));
  EXPECT_EQ(a.position(1, 0), Eigen::Vector3d(0.02, 0.5, 0.004));
  EXPECT_EQ(a.metadata().at("source_unit"), "mixed");

  // Semicolons, quoted names, comment and blank lines, `t` as the time column, 2-D coils.
  const std::string semi = "# exported by hand\n"
                           "\"t\";\"ll_x\";\"ll_y\"\n"
                           "\n"
                           "1;10;-10\n"
                           "1.25;11;-11\n";
  const Recording b = read_table(semi, "t.csv");
  EXPECT_EQ(b.metadata().at("table.separator"), "semicolon");
  EXPECT_EQ(b.metadata().at("dimensions"), "2");
  EXPECT_EQ(b.sample_rate_hz(), 4.0);
  EXPECT_EQ(b.time_origin_s(), 1.0);
  EXPECT_EQ(b.position(1, 0), Eigen::Vector3d(0.011, -0.011, 0.0));
}

TEST(TableTest, reads_orientation_and_rms_columns) {
  const std::string text = "time_s,TT_x,TT_y,TT_z,TT_ox,TT_oy,TT_oz,TT_rms\n"
                           "0,1,2,3,0,0,1,0.5\n"
                           "0.004,1,2,3,0.6,0.8,0,\n";
  const Recording rec = read_table(text, "o.csv");
  ASSERT_TRUE(rec.has_orientation());
  ASSERT_EQ(rec.quality_kind(), QualityKind::rms);
  EXPECT_EQ(rec.sample_rate_hz(), 250.0);
  EXPECT_EQ(rec.orientation(0, 0), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(rec.orientation(1, 0), Eigen::Vector3d(0.6, 0.8, 0));
  EXPECT_EQ(rec.quality(0, 0), 0.5f);
  EXPECT_TRUE(std::isnan(rec.quality(1, 0)));
  EXPECT_TRUE(rec.is_valid(1, 0)); // a missing RMS does not invalidate the position
}

TEST(TableTest, time_gaps_become_invalid_frames) {
  const std::string text = "time,a_x,a_y,a_z\n"
                           "0.00,1,1,1\n0.01,2,2,2\n0.02,3,3,3\n0.04,5,5,5\n";
  const Recording rec = read_table(text, "gap.csv");
  ASSERT_EQ(rec.num_frames(), 5);
  EXPECT_EQ(rec.sample_rate_hz(), 100.0);
  EXPECT_EQ(rec.metadata().at("inserted_frames"), "1");
  EXPECT_FALSE(rec.is_valid(3, 0));
  EXPECT_TRUE(rec.is_valid(4, 0));
  EXPECT_EQ(rec.position(4, 0).x(), 0.005);
}

Recording sample_recording() {
  Recording rec({"TT", "jaw"}, 5, 237.5);
  rec.set_time_origin_s(12.25);
  rec.enable_orientation();
  rec.set_quality_kind(QualityKind::rms);
  for (int f = 0; f < 5; ++f) {
    for (int c = 0; c < 2; ++c) {
      const float mm[3] = {12.345f + 0.7f * f, -0.1f * float(f + 1) - c, 87.5f - 3.3f * c};
      rec.position(f, c) = Eigen::Vector3d(mm[0], mm[1], mm[2]) / 1000.0;
      rec.orientation(f, c) = Eigen::Vector3d(0.36, 0.48, 0.8);
      rec.quality(f, c) = 0.013f * float(f + c + 1);
      rec.set_valid(f, c, true);
    }
  }
  rec.set_valid(1, 1, false);
  rec.orientation(2, 0) = Eigen::Vector3d::Constant(std::nan(""));
  return rec;
}

void expect_round_trip(const Recording& in, const Recording& out) {
  ASSERT_EQ(out.channel_names(), in.channel_names());
  ASSERT_EQ(out.num_frames(), in.num_frames());
  EXPECT_EQ(out.sample_rate_hz(), in.sample_rate_hz());
  EXPECT_EQ(out.time_origin_s(), in.time_origin_s());
  ASSERT_TRUE(out.has_orientation());
  ASSERT_EQ(out.quality_kind(), QualityKind::rms);
  for (std::int64_t f = 0; f < in.num_frames(); ++f) {
    for (int c = 0; c < in.num_channels(); ++c) {
      EXPECT_EQ(out.is_valid(f, c), in.is_valid(f, c)) << f << " " << c;
      for (int a = 0; a < 3; ++a) {
        if (in.is_valid(f, c)) {
          EXPECT_EQ(mm_bits(out.position(f, c)[a]), mm_bits(in.position(f, c)[a]));
        } else {
          EXPECT_TRUE(std::isnan(out.position(f, c)[a]));
        }
        const double o = in.orientation(f, c)[a];
        if (std::isnan(o)) {
          EXPECT_TRUE(std::isnan(out.orientation(f, c)[a]));
        } else {
          EXPECT_EQ(bits_of(float(out.orientation(f, c)[a])), bits_of(float(o)));
        }
      }
      EXPECT_EQ(bits_of(out.quality(f, c)), bits_of(in.quality(f, c)));
    }
  }
}

TEST(TableTest, round_trips_csv_bit_exact) {
  const Recording in = sample_recording();
  const std::string text = write_table(in);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "time,TT_x,TT_y,TT_z,TT_ox,TT_oy,TT_oz,TT_rms,jaw_x,jaw_y,jaw_z,jaw_ox,jaw_oy,"
            "jaw_oz,jaw_rms");
  // The first value of the first row: 12.345f mm, shortest float text.
  EXPECT_EQ(text.substr(text.find('\n') + 1, 12), "12.25,12.345");
  expect_round_trip(in, read_table(text, "rt.csv"));
}

TEST(TableTest, round_trips_tsv_bit_exact) {
  const Recording in = sample_recording();
  TableWriteOptions options;
  options.separator = '\t';
  const std::string text = write_table(in, options);
  EXPECT_EQ(text.rfind("time\tTT_x\tTT_y\t", 0), 0u);
  const Recording out = read_table(text, "rt.tsv");
  expect_round_trip(in, out);
  EXPECT_EQ(out.metadata().at("table.separator"), "tab");
}

TEST(TableTest, round_trips_est_read_into_a_table) {
  // EST binary → table → recording: the float32 values survive both formats.
  const Recording in = sample_recording();
  const Recording via_est = read_est(write_est(in), "x.ema");
  const Recording out = read_table(write_table(via_est), "x.csv");
  for (std::int64_t f = 0; f < in.num_frames(); ++f) {
    for (int c = 0; c < in.num_channels(); ++c) {
      if (in.is_valid(f, c)) {
        for (int a = 0; a < 3; ++a) {
          EXPECT_EQ(mm_bits(out.position(f, c)[a]), mm_bits(in.position(f, c)[a]));
        }
      }
    }
  }
}

TEST(TableTest, writer_rejects_bad_options_and_names_and_leaves_input_unchanged) {
  const Recording in = sample_recording();
  TableWriteOptions pipe;
  pipe.separator = '|';
  EXPECT_THROW(write_table(in, pipe), InputError);
  Recording comma({"T,T"}, 3, 100.0);
  EXPECT_THROW(write_table(comma), InputError);
  EXPECT_EQ(comma.channel_names()[0], "T,T");
  Recording bracket({"TT[1]"}, 3, 100.0);
  EXPECT_THROW(write_table(bracket), InputError);
  Recording one({"TT"}, 1, 100.0);
  EXPECT_THROW(write_table(one), InputError);
  EXPECT_EQ(one.num_frames(), 1);
}

// ---- bad input -----------------------------------------------------------------------

TEST(TableTest, rejects_empty_file) {
  expect_error_at_line("", 1, "empty file");
  expect_error_at_line("\n\n# only a comment\n", 1, "empty file");
}

TEST(TableTest, rejects_header_without_time_column) {
  expect_error_at_line("TT_x,TT_y,TT_z\n1,2,3\n", 1, "no time column");
}

TEST(TableTest, rejects_duplicate_coil_columns) {
  expect_error_at_line("time,TT_x,TT_y,TT_z,TT_x[cm]\n0,1,2,3,4\n0.1,1,2,3,4\n", 1,
                       "column 5: duplicate column 'TT_x'");
  expect_error_at_line("time,t,TT_x,TT_y\n", 1, "a second time column");
}

TEST(TableTest, rejects_columns_that_fit_no_coil_and_bad_units) {
  expect_error_at_line("time,TT_x,TT_y,TT_z,label\n", 1,
                       "column 5: 'label' does not name a coil field");
  expect_error_at_line("time,TT_x[in],TT_y,TT_z\n", 1,
                       "column 2 'TT_x[in]': expected the length unit [mm], [cm] or [m]");
  expect_error_at_line("time[h],TT_x,TT_y,TT_z\n", 1, "expected the time unit [s] or [ms]");
  expect_error_at_line("time,TT_x,TT_y,TT_z,TT_ox[mm],TT_oy,TT_oz\n", 1, "takes no unit");
  expect_error_at_line("time,TT_x[mm,TT_y,TT_z\n", 1, "optional unit in brackets");
  expect_error_at_line("time,TT_x,TT_y,TB_x,TB_z\n", 1, "all coils need the same axes");
}

TEST(TableTest, rejects_ragged_rows_naming_the_counts) {
  expect_error_at_line("time,TT_x,TT_y,TT_z\n0,1,2,3\n0.01,1,2\n", 3,
                       "row has 3 fields, expected 4");
}

TEST(TableTest, rejects_non_numeric_fields_and_empty_times) {
  expect_error_at_line("time,TT_x,TT_y,TT_z\n0,1,2,3\n0.01,1,two,3\n", 3,
                       "column 3 'TT_y': expected a number, found 'two'");
  expect_error_at_line("time,TT_x,TT_y,TT_z\n0,1,2,3\n,1,2,3\n", 3,
                       "expected a time, found an empty field");
}

TEST(TableTest, rejects_too_few_rows_and_times_that_do_not_increase) {
  expect_error_at_line("time,TT_x,TT_y,TT_z\n0,1,2,3\n", 2, "at least 2 are needed");
  expect_error_at_line("time,TT_x,TT_y,TT_z\n0,1,2,3\n0.01,1,2,3\n0.005,1,2,3\n", 4,
                       "is not after the previous time");
  // One absurd time stamp must not ask for a billion empty frames.
  expect_error_at_line("time,TT_x,TT_y\n0,1,2\n1,2,3\n1e9,2,3\n", 4, "time jumps from 1 s");
}

} // namespace
} // namespace artimate::ema
