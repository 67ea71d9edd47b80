// EST tracks as m2ci-msp's articulography toolkit (artk) writes them: Carstens channels
// Ch<k>_X, _Y, _Z, _phi, _theta (degrees), _RMS, _Extra; and binary files whose ByteOrder
// does not match their data.

#include "core/error.h"
#include "core/text.h"
#include "ema/formats.h"
#include "ema/orientation.h"
#include "ema/read.h"
#include "ema_helpers.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace artimate::ema {
namespace {

const char* kFields[] = {"X", "Y", "Z", "phi", "theta", "RMS", "Extra"};

std::string artk_header(const std::string& datatype, const std::string& byteorder, int frames,
                        int coils) {
  std::string h = "EST_File Track\nDataType " + datatype + "\n";
  if (!byteorder.empty()) {
    h += "ByteOrder " + byteorder + "\n";
  }
  h += "NumFrames " + std::to_string(frames) + "\nNumChannels " + std::to_string(7 * coils) +
       "\nNumAuxChannels 0\nEqualSpace 1\nBreaksPresent true\nCommentChar ;\n\n";
  int i = 0;
  for (int c = 1; c <= coils; ++c) {
    for (const char* f : kFields) {
      h += "Channel_" + std::to_string(i++) + " Ch" + std::to_string(c) + "_" + f + "\n";
    }
  }
  return h + "EST_Header_End\n";
}

// Frame f, coil c: x, y, z (mm), phi, theta (degrees), rms, extra.
std::vector<float> artk_values(int f, int c) {
  return {10.0f * float(c) + float(f), -5.0f + float(c), 2.5f * float(f), 30.0f + 10.0f * float(c),
          -20.0f + float(f), 1.5f, 7.0f + float(c)};
}

std::string artk_binary(bool little_endian, int frames, int coils, const std::string& header_order) {
  std::string out = artk_header("binary", header_order, frames, coils);
  for (int f = 0; f < frames; ++f) {
    store_f32(out, float(f) / 250.0f, little_endian);
    store_f32(out, 1.0f, little_endian);
    for (int c = 1; c <= coils; ++c) {
      for (float v : artk_values(f, c)) {
        store_f32(out, v, little_endian);
      }
    }
  }
  return out;
}

void expect_artk(const Recording& rec, int frames, int coils) {
  ASSERT_EQ(rec.num_channels(), coils);
  ASSERT_EQ(rec.num_frames(), frames);
  EXPECT_DOUBLE_EQ(rec.sample_rate_hz(), 250.0);
  ASSERT_TRUE(rec.has_orientation());
  ASSERT_EQ(rec.quality_kind(), QualityKind::rms);
  ASSERT_TRUE(rec.has_extra());
  EXPECT_EQ(rec.metadata().at("layout"), "angles");
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < coils; ++c) {
      const std::vector<float> v = artk_values(f, c + 1);
      EXPECT_EQ(rec.channel_names()[std::size_t(c)], "Ch" + std::to_string(c + 1));
      EXPECT_DOUBLE_EQ(rec.position(f, c).x(), double(v[0]) / 1000.0);
      EXPECT_DOUBLE_EQ(rec.position(f, c).z(), double(v[2]) / 1000.0);
      const Eigen::Vector3d o = angles_to_unit_vector(double(v[3]), double(v[4]));
      EXPECT_NEAR((rec.orientation(f, c) - o).norm(), 0.0, 1e-12);
      EXPECT_FLOAT_EQ(rec.quality(f, c), v[5]);
      EXPECT_FLOAT_EQ(rec.extra(f, c), v[6]);
    }
  }
}

TEST(EstArtkTest, reads_ascii_carstens_channels) {
  std::string text = artk_header("ascii", "", 4, 2);
  for (int f = 0; f < 4; ++f) {
    text += format_float(float(f) / 250.0f) + " 1";
    for (int c = 1; c <= 2; ++c) {
      for (float v : artk_values(f, c)) {
        text += " " + format_float(v);
      }
    }
    text += "\n";
  }
  const Recording rec = read_recording_bytes(text, "artk.ema");
  expect_artk(rec, 4, 2);
}

TEST(EstArtkTest, reads_binary_in_both_byte_orders) {
  for (bool little : {true, false}) {
    const Recording rec = read_est(artk_binary(little, 5, 3, little ? "01" : "10"), "b.ema");
    expect_artk(rec, 5, 3);
    EXPECT_EQ(rec.metadata().count("est.byteorder_corrected"), 0u);
  }
}

TEST(EstArtkTest, byte_order_is_checked_against_the_values) {
  // Big-endian data under "ByteOrder 01", and little-endian data under "10" or no key.
  for (const auto& [little, header] :
       std::vector<std::pair<bool, std::string>>{{false, "01"}, {true, "10"}, {false, ""}}) {
    const Recording rec = read_est(artk_binary(little, 6, 2, header), "wrong.ema");
    expect_artk(rec, 6, 2);
    EXPECT_EQ(rec.metadata().at("est.byteorder_corrected"), "true") << header;
    EXPECT_EQ(rec.metadata().at("est.byteorder_used"), little ? "01" : "10");
  }
}

TEST(EstArtkTest, incomplete_angles_are_refused) {
  std::string h = "EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 4\nEqualSpace 1\n"
                  "Channel_0 Ch1_X\nChannel_1 Ch1_Y\nChannel_2 Ch1_Z\nChannel_3 Ch1_phi\n"
                  "EST_Header_End\n0 1 2 3 4\n0.004 1 2 3 4\n";
  const FormatError e = test::format_error_of([&] { read_est(h, "p.ema"); });
  EXPECT_NE(std::string(e.what()).find("_theta"), std::string::npos) << e.what();
  // The table reader does not convert angles: they stay unknown there.
  EXPECT_THROW(read_table("time,T_x,T_y,T_z,T_phi\n0,1,2,3,4\n0.01,1,2,3,4\n", "t.csv"), FormatError);
}

} // namespace
} // namespace artimate::ema
