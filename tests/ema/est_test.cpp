// EST track reader/writer: hand-written files with known values, byte-built binary files in
// both byte orders, round trips, and one test per kind of bad input.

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
using test::format_error_of;
using test::mm_bits;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Appends the 4 bytes of a float32 bit pattern, least significant byte first or last.
void put_bits(std::string& out, std::uint32_t bits, bool little_endian) {
  for (int i = 0; i < 4; ++i) {
    const int shift = little_endian ? 8 * i : 8 * (3 - i);
    out.push_back(static_cast<char>((bits >> shift) & 0xFFu));
  }
}




// Checks that reading `bytes` throws FormatError at `line` with `text` in the message, and
// leaves the input as it was.
void expect_error_at_line(const std::string& bytes, std::int64_t line, const std::string& text) {
  test::expect_format_error_at_line(
      [](const std::string& b, const std::filesystem::path& f) { read_est(b, f); }, bytes,
      "bad.est", line, text);
}

void expect_error_at_byte(const std::string& bytes, std::int64_t offset,
                          const std::string& text) {
  const std::string copy = bytes;
  EXPECT_THROW(read_est(bytes, "bad.est"), FormatError);
  const FormatError e = format_error_of([&] { read_est(bytes, "bad.est"); });
  EXPECT_EQ(e.byte_offset(), offset) << e.what();
  EXPECT_NE(e.detail().find(text), std::string::npos) << e.what();
  EXPECT_EQ(bytes, copy);
}

// A small mngu0-style ASCII track: keys shuffled, blank lines, a comment, trailing spaces
// after names, a "****" channel, a break frame and a NaN value.
const std::string kAsciiTrack =
    "EST_File Track\n"
    "NumChannels 8\n"
    "DataType ascii\n"
    "\n"
    "BreaksPresent true\n"
    "Channel_1 T1_py   \n"
    "NumFrames 3\n"
    "; a comment line\n"
    "EqualSpace 1\n"
    "Channel_0 T1_px\n"
    "CommentChar ;\n"
    "Channel_2 T1_pz\t \n"
    "Channel_3 ****\n"
    "Channel_7 T2_pz\n"
    "Channel_4 T2_px\n"
    "Channel_5 T2_py\n"
    "Channel_6 T2_rms\n"
    "NumAuxChannels 0\n"
    "name mngu0_s1_0001\n"
    "\n"
    "EST_Header_End\n"
    "0.000000 1 1.5 -2.25 3 999 10 20 0.5 -30\n"
    "0.005000 0 1.75 -2 3.25 999 11 21 0.75 -31\n"
    "0.010000 1 2 -1.75 3.5 999 nan 22 1 -32\n";

TEST(EstTest, reads_ascii_track_with_shuffled_header_and_checks_every_value) {
  const Recording rec = read_est(kAsciiTrack, "s1.ema");
  ASSERT_EQ(rec.num_channels(), 2);
  EXPECT_EQ(rec.channel_names()[0], "T1");
  EXPECT_EQ(rec.channel_names()[1], "T2");
  ASSERT_EQ(rec.num_frames(), 3);
  EXPECT_EQ(rec.sample_rate_hz(), 200.0);
  EXPECT_EQ(rec.time_origin_s(), 0.0);
  EXPECT_FALSE(rec.has_orientation());
  ASSERT_EQ(rec.quality_kind(), QualityKind::rms);

  // mngu0 values are millimetres; the values chosen are exact in float32 and in binary.
  const double t1[3][3] = {{1.5, -2.25, 3}, {1.75, -2, 3.25}, {2, -1.75, 3.5}};
  const double t2[3][3] = {{10, 20, -30}, {11, 21, -31}, {kNaN, 22, -32}};
  const float rms[3] = {0.5f, 0.75f, 1.0f};
  for (int f = 0; f < 3; ++f) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(rec.position(f, 0)[a], t1[f][a] / 1000.0) << f << " " << a;
      if (std::isnan(t2[f][a])) {
        EXPECT_TRUE(std::isnan(rec.position(f, 1)[a]));
      } else {
        EXPECT_EQ(rec.position(f, 1)[a], t2[f][a] / 1000.0) << f << " " << a;
      }
    }
    EXPECT_EQ(rec.quality(f, 1), rms[f]);
    EXPECT_TRUE(std::isnan(rec.quality(f, 0))); // T1 has no _rms channel
  }
  // Frame 1 is a break (flag 0): invalid, values kept. Frame 2 T2 has a NaN: invalid.
  EXPECT_TRUE(rec.is_valid(0, 0));
  EXPECT_TRUE(rec.is_valid(0, 1));
  EXPECT_FALSE(rec.is_valid(1, 0));
  EXPECT_FALSE(rec.is_valid(1, 1));
  EXPECT_TRUE(rec.is_valid(2, 0));
  EXPECT_FALSE(rec.is_valid(2, 1));

  const auto& m = rec.metadata();
  EXPECT_EQ(m.at("format"), "est");
  EXPECT_EQ(m.at("est.datatype"), "ascii");
  EXPECT_EQ(m.count("est.byteorder"), 0u);
  EXPECT_EQ(m.at("source_unit"), "mm");
  EXPECT_EQ(m.at("dimensions"), "3");
  EXPECT_EQ(m.at("est.breaks"), "1");
  EXPECT_EQ(m.at("est.header.CommentChar"), ";");
  EXPECT_EQ(m.at("est.header.name"), "mngu0_s1_0001");
}

// A MOCHA-style binary track (2-D `_x/_y` channels, 500 Hz) built byte by byte.
std::string mocha_binary(bool little_endian) {
  std::string s = "EST_File Track\n"
                  "DataType binary\n";
  s += little_endian ? "ByteOrder 01\n" : "ByteOrder 10\n";
  s += "NumFrames 3\n"
       "NumChannels 4\n"
       "EqualSpace 1\n"
       "BreaksPresent true\n"
       "CommentChar ;\n"
       "\n"
       "Channel_0 ui_x\n"
       "Channel_1 ui_y\n"
       "Channel_2 ll_x\n"
       "Channel_3 ll_y\n"
       "EST_Header_End\n";
  // time, flag, ui_x, ui_y, ll_x, ll_y per frame, as float32 bit patterns:
  // 0x00000000 = 0, 0x3B03126F = 0.002f, 0x3B83126F = 0.004f, 0x3F800000 = 1,
  // 0x42C80000 = 100, 0xC0400000 = -3, 0x41200000 = 10, 0xBF000000 = -0.5,
  // 0x3E800000 = 0.25, 0x7FC00000 = NaN, 0x40200000 = 2.5.
  const std::uint32_t frames[3][6] = {
      {0x00000000, 0x3F800000, 0x42C80000, 0xC0400000, 0x41200000, 0xBF000000},
      {0x3B03126F, 0x00000000, 0x3E800000, 0x42C80000, 0x40200000, 0x3F800000},
      {0x3B83126F, 0x3F800000, 0x41200000, 0x7FC00000, 0xC0400000, 0x42C80000},
  };
  for (const auto& frame : frames) {
    for (std::uint32_t bits : frame) {
      put_bits(s, bits, little_endian);
    }
  }
  return s;
}

void check_mocha(const Recording& rec) {
  ASSERT_EQ(rec.num_channels(), 2);
  EXPECT_EQ(rec.channel_names()[0], "ui");
  EXPECT_EQ(rec.channel_names()[1], "ll");
  ASSERT_EQ(rec.num_frames(), 3);
  // 0.002f is not exactly 0.002; the rate snaps to the round value the float allows.
  EXPECT_EQ(rec.sample_rate_hz(), 500.0);
  EXPECT_EQ(rec.time_origin_s(), 0.0);
  // MOCHA values are hundredths of a millimetre: 100 → 1 mm = 0.001 m; z is 0 (2-D).
  const double ui[3][2] = {{100, -3}, {0.25, 100}, {10, kNaN}};
  const double ll[3][2] = {{10, -0.5}, {2.5, 1}, {-3, 100}};
  for (int f = 0; f < 3; ++f) {
    for (int a = 0; a < 2; ++a) {
      if (std::isnan(ui[f][a])) {
        EXPECT_TRUE(std::isnan(rec.position(f, 0)[a]));
      } else {
        EXPECT_EQ(rec.position(f, 0)[a], ui[f][a] / 1e5) << f << " " << a;
      }
      EXPECT_EQ(rec.position(f, 1)[a], ll[f][a] / 1e5) << f << " " << a;
    }
    EXPECT_EQ(rec.position(f, 0).z(), 0.0);
    EXPECT_EQ(rec.position(f, 1).z(), 0.0);
  }
  EXPECT_TRUE(rec.is_valid(0, 0));
  EXPECT_TRUE(rec.is_valid(0, 1));
  EXPECT_FALSE(rec.is_valid(1, 0)); // break frame
  EXPECT_FALSE(rec.is_valid(1, 1));
  EXPECT_FALSE(rec.is_valid(2, 0)); // NaN
  EXPECT_TRUE(rec.is_valid(2, 1));
  EXPECT_EQ(rec.metadata().at("dimensions"), "2");
  EXPECT_EQ(rec.metadata().at("source_unit"), "0.01mm");
  EXPECT_EQ(rec.metadata().at("est.datatype"), "binary");
}

TEST(EstTest, reads_little_endian_binary_built_byte_by_byte) {
  const Recording rec = read_est(mocha_binary(true), "fsew0_001.ema");
  check_mocha(rec);
  EXPECT_EQ(rec.metadata().at("est.byteorder"), "01");
}

TEST(EstTest, reads_big_endian_binary_built_byte_by_byte) {
  const Recording rec = read_est(mocha_binary(false), "fsew0_001.ema");
  check_mocha(rec);
  EXPECT_EQ(rec.metadata().at("est.byteorder"), "10");
}

TEST(EstTest, binary_without_byte_order_is_read_as_little_endian_and_says_so) {
  std::string bytes = mocha_binary(true);
  const std::string key = "ByteOrder 01\n";
  bytes.erase(bytes.find(key), key.size());
  const Recording rec = read_est(bytes, "x.ema");
  check_mocha(rec);
  EXPECT_EQ(rec.metadata().at("est.byteorder"), "01");
  EXPECT_EQ(rec.metadata().at("est.byteorder_assumed"), "true");
}

TEST(EstTest, reads_orientation_channels_and_plain_xyz_names) {
  const std::string text = "EST_File Track\n"
                           "DataType ascii\n"
                           "NumFrames 2\n"
                           "NumChannels 6\n"
                           "BreaksPresent true\n"
                           "EqualSpace 1\n"
                           "Channel_0 TT_px\nChannel_1 TT_py\nChannel_2 TT_pz\n"
                           "Channel_3 TT_ox\nChannel_4 TT_oy\nChannel_5 TT_oz\n"
                           "EST_Header_End\n"
                           "1.25 1 1 2 3 0 0 1\n"
                           "1.5 1 4 5 6 0.6 0.8 0\n";
  const Recording rec = read_est(text, "o.ema");
  ASSERT_EQ(rec.num_channels(), 1);
  ASSERT_TRUE(rec.has_orientation());
  EXPECT_EQ(rec.time_origin_s(), 1.25);
  EXPECT_EQ(rec.sample_rate_hz(), 4.0);
  EXPECT_EQ(rec.position(1, 0), Eigen::Vector3d(4, 5, 6) / 1000.0);
  EXPECT_EQ(rec.orientation(0, 0), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(rec.orientation(1, 0), Eigen::Vector3d(double(0.6f), double(0.8f), 0));
  EXPECT_EQ(rec.quality_kind(), QualityKind::none);

  // Plain `_x/_y/_z` in 3-D are millimetres too; no breaks column when BreaksPresent false.
  const std::string plain = "EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 3\n"
                            "BreaksPresent false\n"
                            "Channel_0 jaw_x\nChannel_1 jaw_y\nChannel_2 jaw_z\n"
                            "EST_Header_End\n"
                            "0 7 8 9\n0.01 -7 -8 -9\n";
  const Recording p = read_est(plain, "p.ema");
  EXPECT_EQ(p.position(0, 0), Eigen::Vector3d(7, 8, 9) / 1000.0);
  EXPECT_EQ(p.position(1, 0), Eigen::Vector3d(-7, -8, -9) / 1000.0);
  EXPECT_TRUE(p.is_valid(0, 0));
  EXPECT_EQ(p.sample_rate_hz(), 100.0);
  EXPECT_EQ(p.metadata().at("source_unit"), "mm");
}

TEST(EstTest, skips_ascii_aux_channels) {
  const std::string text = "EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 2\n"
                           "NumAuxChannels 1\nEqualSpace 1\n"
                           "Channel_0 a_y\nChannel_1 a_z\nAux_Channel_0 label\n"
                           "EST_Header_End\n"
                           "0 5 6 sil\n0.005 7 8 aa\n";
  const Recording rec = read_est(text, "aux.ema");
  ASSERT_EQ(rec.num_frames(), 2);
  // Only y and z: x is 0, and the track is 2-D (mngu0-style names would say _py/_pz).
  EXPECT_EQ(rec.position(1, 0), Eigen::Vector3d(0, 7, 8) / 1000.0);
  EXPECT_EQ(rec.metadata().at("dimensions"), "2");
  EXPECT_EQ(rec.metadata().at("est.header.Aux_Channel_0"), "label");
}

TEST(EstTest, length_unit_key_overrides_the_guess) {
  const std::string text = "EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 2\n"
                           "LengthUnit cm\n"
                           "Channel_0 ui_x\nChannel_1 ui_y\n"
                           "EST_Header_End\n"
                           "0 1.5 2\n0.002 3 4\n";
  const Recording rec = read_est(text, "cm.ema");
  EXPECT_EQ(rec.position(0, 0), Eigen::Vector3d(0.015, 0.02, 0));
  EXPECT_EQ(rec.position(1, 0), Eigen::Vector3d(0.03, 0.04, 0));
  EXPECT_EQ(rec.metadata().at("source_unit"), "cm");
}

TEST(EstTest, uneven_times_leave_gaps_as_invalid_frames) {
  // EqualSpace 0: rows at 0, 10, 30, 40 ms → 5 frames at 100 Hz, frame 2 missing.
  const std::string text = "EST_File Track\nDataType ascii\nNumFrames 4\nNumChannels 3\n"
                           "EqualSpace 0\nBreaksPresent true\n"
                           "Channel_0 a_x\nChannel_1 a_y\nChannel_2 a_z\n"
                           "EST_Header_End\n"
                           "0 1 1 1 1\n0.01 1 2 2 2\n0.03 1 3 3 3\n0.04 1 4 4 4\n";
  const Recording rec = read_est(text, "gap.ema");
  ASSERT_EQ(rec.num_frames(), 5);
  EXPECT_EQ(rec.sample_rate_hz(), 100.0);
  EXPECT_EQ(rec.metadata().at("inserted_frames"), "1");
  const double x[5] = {1, 2, kNaN, 3, 4};
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(rec.is_valid(f, 0), f != 2) << f;
    if (f != 2) {
      EXPECT_EQ(rec.position(f, 0).x(), x[f] / 1000.0);
    }
  }
}

// A recording built from float32 millimetre values, with orientation, RMS, a NaN sample in a
// valid frame and an all-invalid frame.
Recording sample_recording() {
  Recording rec({"TT", "TB"}, 4, 250.0);
  rec.set_time_origin_s(0.5);
  rec.enable_orientation();
  rec.set_quality_kind(QualityKind::rms);
  for (int f = 0; f < 4; ++f) {
    for (int c = 0; c < 2; ++c) {
      const float mm[3] = {12.345f + f + 10 * c, -0.1f * float(f + 1), 87.5f - 3.3f * c};
      rec.position(f, c) = Eigen::Vector3d(mm[0], mm[1], mm[2]) / 1000.0;
      rec.orientation(f, c) = Eigen::Vector3d(0.6, 0.0, 0.8);
      rec.quality(f, c) = 0.01f * float(f + c + 1);
      rec.set_valid(f, c, true);
    }
  }
  rec.set_valid(1, 1, false); // invalid sample in a valid frame
  rec.set_valid(3, 0, false); // a whole invalid frame
  rec.set_valid(3, 1, false);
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
    bool frame_valid = false;
    for (int c = 0; c < in.num_channels(); ++c) {
      frame_valid = frame_valid || in.is_valid(f, c);
    }
    for (int c = 0; c < in.num_channels(); ++c) {
      EXPECT_EQ(out.is_valid(f, c), in.is_valid(f, c)) << f << " " << c;
      for (int a = 0; a < 3; ++a) {
        if (in.is_valid(f, c) || !frame_valid) {
          EXPECT_EQ(mm_bits(out.position(f, c)[a]), mm_bits(in.position(f, c)[a]))
              << f << " " << c << " " << a;
        } else {
          EXPECT_TRUE(std::isnan(out.position(f, c)[a]));
        }
        EXPECT_EQ(bits_of(float(out.orientation(f, c)[a])),
                  bits_of(float(in.orientation(f, c)[a])));
      }
      EXPECT_EQ(bits_of(out.quality(f, c)), bits_of(in.quality(f, c)));
    }
  }
}

TEST(EstTest, round_trips_binary_little_endian_bit_exact) {
  const Recording in = sample_recording();
  const Recording out = read_est(write_est(in, {true, true}), "rt.ema");
  expect_round_trip(in, out);
  EXPECT_EQ(out.metadata().at("est.byteorder"), "01");
}

TEST(EstTest, round_trips_binary_big_endian_bit_exact) {
  const Recording in = sample_recording();
  const std::string bytes = write_est(in, {true, false});
  EXPECT_NE(bytes.find("ByteOrder 10\n"), std::string::npos);
  const Recording out = read_est(bytes, "rt.ema");
  expect_round_trip(in, out);
  EXPECT_EQ(out.metadata().at("est.byteorder"), "10");
}

TEST(EstTest, round_trips_ascii_bit_exact) {
  const Recording in = sample_recording();
  const std::string text = write_est(in, {false, true});
  EXPECT_EQ(text.find("ByteOrder"), std::string::npos);
  const Recording out = read_est(text, "rt.ema");
  expect_round_trip(in, out);
  EXPECT_EQ(out.metadata().at("est.datatype"), "ascii");
}

TEST(EstTest, writer_layout_decoded_independently) {
  const Recording in = sample_recording();
  const std::string bytes = write_est(in, {true, false});
  const std::string end = "EST_Header_End\n";
  const std::size_t data = bytes.find(end) + end.size();
  const std::string header = bytes.substr(0, data);
  EXPECT_EQ(header.rfind("EST_File Track\nDataType binary\nByteOrder 10\nNumFrames 4\n"
                         "NumChannels 14\n", 0),
            0u);
  EXPECT_NE(header.find("EqualSpace 1\nBreaksPresent true\n"), std::string::npos);
  EXPECT_NE(header.find("Channel_0 TT_x\nChannel_1 TT_y\nChannel_2 TT_z\nChannel_3 TT_ox\n"
                        "Channel_4 TT_oy\nChannel_5 TT_oz\nChannel_6 TT_rms\nChannel_7 TB_x\n"),
            std::string::npos);
  // 4 frames × (time, flag, 14 values) big-endian float32.
  ASSERT_EQ(bytes.size() - data, 4u * 16u * 4u);
  auto word = [&](std::size_t frame, std::size_t k) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + data +
                                                           (frame * 16 + k) * 4);
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
           (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
  };
  EXPECT_EQ(word(0, 0), 0x3F000000u);              // time 0.5
  EXPECT_EQ(word(0, 1), 0x3F800000u);              // flag 1
  EXPECT_EQ(word(0, 2), mm_bits(in.position(0, 0).x()));
  EXPECT_EQ(word(3, 1), 0x00000000u);              // all-invalid frame: flag 0
  EXPECT_EQ(word(1, 9) & 0x7F800000u, 0x7F800000u); // TB_x of the invalid sample is NaN
  EXPECT_NE(word(1, 9) & 0x007FFFFFu, 0u);
}

TEST(EstTest, writer_rejects_unwritable_recordings_and_leaves_them_unchanged) {
  const Recording empty;
  EXPECT_THROW(write_est(empty), InputError);

  Recording one({"TT"}, 1, 100.0);
  EXPECT_THROW(write_est(one), InputError);
  EXPECT_EQ(one.num_frames(), 1);

  Recording spaced({"tongue tip "}, 3, 100.0);
  EXPECT_THROW(write_est(spaced), InputError);
  EXPECT_EQ(spaced.channel_names()[0], "tongue tip ");
  Recording tabbed({"tongue\ttip"}, 3, 100.0);
  EXPECT_THROW(write_est(tabbed), InputError);

  Recording twice({"TT", "TT"}, 3, 100.0);
  EXPECT_THROW(write_est(twice), InputError);
  EXPECT_EQ(twice.num_channels(), 2);
}

// ---- bad input -----------------------------------------------------------------------

std::string ascii_with(const std::string& header_lines, const std::string& data) {
  return "EST_File Track\n" + header_lines + "EST_Header_End\n" + data;
}

const std::string kHeader3 = "DataType ascii\nNumFrames 2\nNumChannels 3\nBreaksPresent true\n"
                             "Channel_0 a_x\nChannel_1 a_y\nChannel_2 a_z\n";

TEST(EstTest, rejects_empty_file) { expect_error_at_byte("", 0, "empty file"); }

TEST(EstTest, rejects_a_file_that_is_not_an_est_track) {
  expect_error_at_line("EST_File Wave\nEST_Header_End\n", 1, "not a track");
  expect_error_at_line("hello\n", 1, "expected 'EST_File Track'");
}

TEST(EstTest, rejects_missing_header_end) {
  expect_error_at_line("EST_File Track\nDataType ascii\nNumFrames 2\n", 3, "EST_Header_End");
  // Binary data where the header should end: the line with the bytes is named.
  std::string bytes = "EST_File Track\nDataType binary\nNumFrames 1\n";
  put_bits(bytes, 0x3F800001, true);
  expect_error_at_line(bytes, 4, "missing EST_Header_End");
}

TEST(EstTest, rejects_missing_num_frames_and_num_channels) {
  expect_error_at_line(ascii_with("DataType ascii\nNumChannels 3\n", "0 1 2 3\n"), 4,
                       "no NumFrames");
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 2\n", "0 1 2 3\n"), 4,
                       "no NumChannels");
  expect_error_at_line(ascii_with("NumFrames two\nNumChannels 3\n", ""), 2,
                       "expected an integer");
}

TEST(EstTest, rejects_unknown_data_type_and_byte_order) {
  expect_error_at_line(ascii_with("NumFrames 2\nDataType float\nNumChannels 3\n", ""), 3,
                       "DataType: expected ascii or binary, found 'float'");
  expect_error_at_line(ascii_with("DataType binary\nByteOrder 11\nNumFrames 2\n", ""), 3,
                       "ByteOrder");
}

TEST(EstTest, rejects_frame_count_not_matching_the_data) {
  // ASCII: one frame line too few, one too many.
  expect_error_at_line(ascii_with(kHeader3, "0 1 1 2 3\n"), 10, "only 1 frame lines");
  expect_error_at_line(ascii_with(kHeader3, "0 1 1 2 3\n0.01 1 1 2 3\n0.02 1 1 2 3\n"), 12,
                       "more frame lines than NumFrames 2");
  // A header asking for far more values than the file holds is refused before allocating.
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 1000\nNumChannels 100000\n",
                                  "0 1 2 3\n"),
                       6, "too short for NumFrames 1000");
  // Binary: 4 extra bytes after the last frame.
  const std::string header = "EST_File Track\nDataType binary\nByteOrder 01\nNumFrames 2\n"
                             "NumChannels 2\nBreaksPresent true\nChannel_0 a_x\n"
                             "Channel_1 a_y\nEST_Header_End\n";
  std::string bytes = header;
  // Two frames of (time, flag, a_x, a_y), then one stray float.
  for (std::uint32_t w : {0x00000000u, 0x3F800000u, 0x3F800000u, 0x3F800000u, 0x3C23D70Au,
                          0x3F800000u, 0x3F800000u, 0x3F800000u, 0x3F800000u}) {
    put_bits(bytes, w, true);
  }
  expect_error_at_byte(bytes, static_cast<std::int64_t>(header.size() + 32),
                       "4 bytes after the last of NumFrames 2");
}

TEST(EstTest, rejects_truncated_binary_data_at_the_frame_that_is_cut) {
  std::string bytes = mocha_binary(true);
  const std::size_t data = bytes.find("EST_Header_End\n") + 15;
  bytes.resize(bytes.size() - 5); // cuts into the third frame (24 bytes each)
  expect_error_at_byte(bytes, static_cast<std::int64_t>(data + 48),
                       "truncated data: frame 2 of NumFrames 3 needs 24 bytes");
}

TEST(EstTest, rejects_non_numeric_fields) {
  expect_error_at_line(ascii_with(kHeader3, "0 1 1 2 3\n0.01 1 1 two 3\n"), 11,
                       "Channel_1 'a_y': expected a number, found 'two'");
  expect_error_at_line(ascii_with(kHeader3, "zero 1 1 2 3\n0.01 1 1 2 3\n"), 10,
                       "time: expected a number");
}

TEST(EstTest, rejects_ragged_rows_naming_the_counts) {
  expect_error_at_line(ascii_with(kHeader3, "0 1 1 2 3\n0.01 1 1 2\n"), 11,
                       "frame line has 4 fields, expected 5");
}

TEST(EstTest, rejects_duplicate_coil_channels) {
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 2\nNumChannels 4\n"
                                  "Channel_0 a_x\nChannel_1 a_y\nChannel_2 a_z\n"
                                  "Channel_3 a_x\n",
                                  "0 1 2 3 4\n0.01 1 2 3 4\n"),
                       8, "duplicate column 'a_x'");
}

TEST(EstTest, rejects_channels_that_fit_no_coil_pattern) {
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 2\nNumChannels 4\n"
                                  "Channel_0 a_x\nChannel_1 a_y\nChannel_2 a_z\n"
                                  "Channel_3 f0\n",
                                  "0 1 2 3 4\n0.01 1 2 3 4\n"),
                       8, "Channel_3: 'f0' does not name a coil field");
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 2\nNumChannels 1\n"
                                  "Channel_5 a_x\n",
                                  "0 1\n0.01 1\n"),
                       5, "'Channel_5' does not name a channel in [0, 1)");
}

TEST(EstTest, rejects_too_few_frames_and_times_that_do_not_increase) {
  expect_error_at_line(ascii_with("DataType ascii\nNumFrames 1\nNumChannels 3\n"
                                  "Channel_0 a_x\nChannel_1 a_y\nChannel_2 a_z\n",
                                  "0 1 2 3\n"),
                       3, "at least 2 frames");
  expect_error_at_line(ascii_with(kHeader3, "0.01 1 1 2 3\n0.01 1 1 2 3\n"), 11,
                       "is not after the previous time");
}

TEST(EstTest, rejects_duplicate_header_keys) {
  expect_error_at_line(ascii_with("NumFrames 2\nNumFrames 3\n", ""), 3,
                       "duplicate header key 'NumFrames' (first given at line 2)");
}

} // namespace
} // namespace artimate::ema
