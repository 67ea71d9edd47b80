// NDI Wave TSV reader: the real Example3.tsv checked against an independent parse, small
// hand-written files with known answers, and one test per kind of bad input.

#include "core/error.h"
#include "ema_helpers.h"
#include "ema/formats.h"
#include "helpers.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace artimate::ema {
namespace {

void expect_error_at_line(const std::string& text, std::int64_t line, const std::string& what) {
  test::expect_format_error_at_line(
      [](const std::string& b, const std::filesystem::path& f) { read_ndi_tsv(b, f); }, text,
      "bad.tsv", line, what);
}

// Independent tab splitter (no artimate helpers), keeping empty fields.
std::vector<std::string> tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, '\t')) {
    out.push_back(field);
  }
  if (!line.empty() && line.back() == '\t') {
    out.emplace_back();
  }
  return out;
}

TEST(NdiTest, reads_example3_like_an_independent_parse) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const auto path = data / "ema" / "ematoblender" / "Example3.tsv";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  // Independent parse: header names, then every row as doubles (empty → NaN).
  std::istringstream lines(text);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  const auto header = tabs(line);
  ASSERT_EQ(header.size(), 138u);
  std::vector<std::string> sensor_names;
  for (std::size_t b = 3; b < header.size(); b += 9) {
    sensor_names.push_back(header[b].substr(0, header[b].size() - 3)); // "Sensor N Id"
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(lines, line)) {
    std::vector<double> row;
    for (const auto& f : tabs(line)) {
      row.push_back(f.empty() ? std::nan("") : std::strtod(f.c_str(), nullptr));
    }
    ASSERT_EQ(row.size(), 138u);
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 100u);

  const Recording rec = read_ndi_tsv(text, path);
  ASSERT_EQ(rec.channel_names(), sensor_names);
  ASSERT_EQ(rec.num_channels(), 15);
  EXPECT_EQ(rec.channel_names()[0], "Sensor 1");
  EXPECT_EQ(rec.channel_names()[1], "Sensor 3");
  EXPECT_EQ(rec.quality_kind(), QualityKind::ndi_status);
  ASSERT_TRUE(rec.has_orientation());
  EXPECT_EQ(rec.time_origin_s(), 0.0193);
  EXPECT_EQ(rec.metadata().at("format"), "ndi");
  EXPECT_EQ(rec.metadata().at("source_unit"), "mm");

  // The last row comes 20 ms after the one before (MeasId jumps by 2: a dropped
  // measurement), so 100 rows fill 101 frames and frame 99 is empty.
  ASSERT_EQ(rec.num_frames(), 101);
  EXPECT_EQ(rec.metadata().at("inserted_frames"), "1");
  for (int c = 0; c < rec.num_channels(); ++c) {
    EXPECT_FALSE(rec.is_valid(99, c));
    EXPECT_TRUE(std::isnan(rec.quality(99, c)));
  }
  // The rate follows the audio clock: WavId counts audio samples (22050 Hz), 22032 of them
  // over the 100 frame steps, i.e. 100.08 Hz rather than the nominal 100 Hz.
  const double audio_rate = 22050.0 * 100.0 / (rows[99][2] - rows[0][2]);
  EXPECT_NEAR(rec.sample_rate_hz(), audio_rate, 0.02);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::int64_t f = r < 99 ? std::int64_t(r) : 100;
    EXPECT_NEAR(rec.time_s(f), rows[r][0], 2e-4) << "row " << r;
  }

  // First row, Sensor 1: X = 45.170494 mm.
  EXPECT_DOUBLE_EQ(rec.position(0, 0).x(), 0.045170494);
  int invalid_119 = 0;
  int valid = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::int64_t f = r < 99 ? std::int64_t(r) : 100;
    for (std::size_t s = 0; s < sensor_names.size(); ++s) {
      const int c = static_cast<int>(s);
      const double* v = rows[r].data() + 3 + 9 * s;
      const double status = v[1];
      EXPECT_EQ(rec.quality(f, c), static_cast<float>(status));
      const bool present = !std::isnan(v[2]) && !std::isnan(v[3]) && !std::isnan(v[4]);
      EXPECT_EQ(rec.is_valid(f, c), status == 55.0 && present) << "row " << r << " " << c;
      if (status == 119.0) {
        EXPECT_FALSE(rec.is_valid(f, c));
        ++invalid_119;
      }
      if (!present) {
        continue;
      }
      ++valid;
      for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(rec.position(f, c)[a], v[2 + a] / 1000.0);
      }
      // Sensor axis: z of the sensor frame rotated by (Q0, Qx, Qy, Qz), via Eigen.
      const Eigen::Vector3d axis =
          Eigen::Quaterniond(v[5], v[6], v[7], v[8]).normalized().toRotationMatrix().col(2);
      EXPECT_NEAR((rec.orientation(f, c) - axis).norm(), 0.0, 1e-12);
      EXPECT_NEAR(rec.orientation(f, c).norm(), 1.0, 1e-12);
    }
  }
  EXPECT_GT(invalid_119, 0);
  EXPECT_GT(valid, 0);
  // Sensor 7 reports status 55 with empty fields in the first row: invalid.
  EXPECT_EQ(rec.channel_names()[5], "Sensor 7");
  EXPECT_EQ(rec.quality(0, 5), 55.0f);
  EXPECT_TRUE(std::isnan(rec.position(0, 5).x()));
  EXPECT_FALSE(rec.is_valid(0, 5));
  EXPECT_NE(rec.metadata().at("ndi.sensor_ids").find("Sensor 1=0, Sensor 3=2"),
            std::string::npos);
}

const std::string kHeader =
    "AudioTime[s]\tMeasId\tWavId\t"
    "Sensor 1 Id\tSensor 1 Status\tX[mm]\tY[mm]\tZ[mm]\tQ0\tQx\tQy\tQz\t"
    "TT Id\tTT Status\tX[mm]\tY[mm]\tZ[mm]\tQ0\tQx\tQy\tQz\n";

TEST(NdiTest, reads_hand_written_rows_with_known_answers) {
  const std::string hs = "0.70710678118654752";
  const std::string text =
      kHeader +
      "1.000000\t1\t0\t0\t55\t1.5\t-2\t3\t1\t0\t0\t0\t5\t55\t10\t20\t30\t" + hs + "\t" + hs +
      "\t0\t0\n"
      "1.010000\t2\t220\t0\tOK\t1.5\t-2\t4\t1\t0\t0\t0\t5\t119\t\t\t\t\t\t\t\t\n" // trailing tab
      "1.020000\t3\t441\t0\t55\t\t\t\t\t\t\t\t5\t55\t11\t21\t31\t0\t0\t1\t0\n";
  const Recording rec = read_ndi_tsv(text, "hand.tsv");
  ASSERT_EQ(rec.num_channels(), 2);
  EXPECT_EQ(rec.channel_names()[1], "TT");
  ASSERT_EQ(rec.num_frames(), 3);
  EXPECT_EQ(rec.sample_rate_hz(), 100.0);
  EXPECT_EQ(rec.time_origin_s(), 1.0);
  EXPECT_EQ(rec.position(0, 0), Eigen::Vector3d(1.5, -2, 3) / 1000.0);
  EXPECT_EQ(rec.position(1, 0), Eigen::Vector3d(1.5, -2, 4) / 1000.0);
  EXPECT_EQ(rec.position(0, 1), Eigen::Vector3d(10, 20, 30) / 1000.0);
  EXPECT_TRUE(rec.is_valid(0, 0));
  EXPECT_TRUE(rec.is_valid(1, 0)); // "OK" is status 55
  EXPECT_EQ(rec.quality(1, 0), 55.0f);
  EXPECT_FALSE(rec.is_valid(2, 0)); // 55 with empty fields
  EXPECT_FALSE(rec.is_valid(1, 1)); // 119
  EXPECT_EQ(rec.quality(1, 1), 119.0f);
  EXPECT_TRUE(rec.is_valid(2, 1));
  // Identity: the axis is z. 90° about x: z → -y. 180° about y: z → -z.
  EXPECT_NEAR((rec.orientation(0, 0) - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((rec.orientation(0, 1) - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((rec.orientation(2, 1) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  EXPECT_TRUE(rec.orientation(2, 0).array().isNaN().all());
}

TEST(NdiTest, rejects_empty_file) { expect_error_at_line("", 1, "empty file"); }

TEST(NdiTest, rejects_a_header_that_is_not_ndi) {
  expect_error_at_line("time\tTT_x\n0\t1\n", 1, "expected an NDI Wave header");
  expect_error_at_line("AudioTime[s]\tMeasId\tWavId\tSensor 1 Id\tSensor 1 Status\n", 1,
                       "header has 5 columns; expected 3 + 9 per sensor");
  std::string wrong = kHeader;
  wrong.replace(wrong.find("TT Status"), 9, "TB Status");
  expect_error_at_line(wrong, 1, "column 14: expected 'TT Status', found 'TB Status'");
  std::string unit = kHeader;
  unit.replace(unit.find("Z[mm]"), 5, "Z[in]");
  expect_error_at_line(unit, 1, "column 8: expected Z with the unit [mm], [cm] or [m]");
}

TEST(NdiTest, rejects_ragged_rows_naming_the_counts) {
  expect_error_at_line(kHeader + "1\t1\t0\t0\t55\t1\t2\t3\n", 2,
                       "row has 8 fields, expected 21");
}

TEST(NdiTest, rejects_non_numeric_fields) {
  const std::string good = "1\t1\t0\t0\t55\t1\t2\t3\t1\t0\t0\t0\t5\t55\t1\t2\t3\t1\t0\t0\t0\n";
  std::string bad = "1.01\t2\t220\t0\t55\t1\t2\t3\t1\t0\t0\t0\t5\t55\t1\tabc\t3\t1\t0\t0\t0\n";
  expect_error_at_line(kHeader + good + bad, 3,
                       "column 16 'Y[mm]': expected a number, found 'abc'");
  std::string status = "1.01\t2\t220\t0\tgood\t1\t2\t3\t1\t0\t0\t0\t5\t55\t1\t2\t3\t1\t0\t0\t0\n";
  expect_error_at_line(kHeader + good + status, 3, "expected a status code");
  std::string time = "soon\t2\t220\t0\t55\t1\t2\t3\t1\t0\t0\t0\t5\t55\t1\t2\t3\t1\t0\t0\t0\n";
  expect_error_at_line(kHeader + good + time, 3, "column 1 'AudioTime[s]': expected a number");
}

TEST(NdiTest, rejects_too_few_rows_and_times_that_do_not_increase) {
  const std::string row = "1\t1\t0\t0\t55\t1\t2\t3\t1\t0\t0\t0\t5\t55\t1\t2\t3\t1\t0\t0\t0\n";
  expect_error_at_line(kHeader + row, 2, "at least 2 are needed");
  expect_error_at_line(kHeader + row + row, 3, "is not after the previous time");
}

} // namespace
} // namespace artimate::ema
