// MVIEW .mat sessions and .trans segmentations, on files written here with libmatio in the
// layout USC-TIMIT and Haskins HPRC distribute: a 1×K struct array with NAME, SRATE, SIGNAL.
#include "ema/mview.h"
#include "ema/read.h"
#include "ema/segmentation.h"
#include "ema/write.h"

#include "core/error.h"
#include "core/file_io.h"
#include "ema_helpers.h"
#include "helpers.h"

#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace artimate;
using namespace artimate::ema;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct SensorData {
  std::string name;
  double rate_hz;
  std::size_t rows, cols;
  std::vector<double> values; // column-major rows × cols
};

const char* kCoils[] = {"TT", "TB", "TD", "UL", "LL", "JAW"};
constexpr std::size_t kFrames = 12;
constexpr std::size_t kAudio = 2205; // 0.1 s at 22,050 Hz

double coil_value(std::size_t coil, std::size_t frame, std::size_t axis) {
  return 10.0 * double(coil) + 0.5 * double(frame) - 3.0 * double(axis) + 0.25;
}

/// The session USC-TIMIT ships: AUDIO at 22,050 Hz, then six coils N×3 at 100 Hz (mm),
/// with TB missing (NaN) at frame 4.
std::vector<SensorData> usc_session() {
  std::vector<SensorData> s;
  SensorData audio{"AUDIO", 22050.0, kAudio, 1, {}};
  for (std::size_t i = 0; i < kAudio; ++i) {
    audio.values.push_back(8000.0 * std::sin(double(i) * 0.05)); // 16-bit scale
  }
  s.push_back(audio);
  for (std::size_t c = 0; c < 6; ++c) {
    SensorData d{kCoils[c], 100.0, kFrames, 3, std::vector<double>(kFrames * 3)};
    for (std::size_t f = 0; f < kFrames; ++f) {
      for (std::size_t a = 0; a < 3; ++a) {
        d.values[a * kFrames + f] = (c == 1 && f == 4) ? kNaN : coil_value(c, f, a);
      }
    }
    s.push_back(d);
  }
  return s;
}

/// Writes `sensors` as the struct array `variable` (fields NAME, SRATE, SIGNAL).
bool write_mat(const std::filesystem::path& file, const std::vector<SensorData>& sensors,
               mat_ft version, const char* variable = "usctimit_ema",
               std::vector<const char*> fields = {"NAME", "SRATE", "SIGNAL"}) {
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, version);
  if (!mat) {
    return false;
  }
  std::size_t dims[2] = {1, sensors.size()};
  matvar_t* s = Mat_VarCreateStruct(variable, 2, dims, fields.data(), static_cast<unsigned>(fields.size()));
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const SensorData& d = sensors[i];
    std::size_t nd[2] = {1, d.name.size()};
    Mat_VarSetStructFieldByName(s, "NAME", i,
        Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, nd, const_cast<char*>(d.name.data()), 0));
    std::size_t sd[2] = {1, 1};
    double rate = d.rate_hz;
    Mat_VarSetStructFieldByName(s, "SRATE", i,
        Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, sd, &rate, 0));
    if (fields.size() > 2) {
      std::size_t gd[2] = {d.rows, d.cols};
      Mat_VarSetStructFieldByName(s, fields[2], i,
          Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, gd, const_cast<double*>(d.values.data()), 0));
    }
  }
  const int rc = Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE);
  Mat_VarFree(s);
  Mat_Close(mat);
  return rc == 0;
}

void expect_usc_session(const Recording& rec) {
  ASSERT_EQ(rec.num_channels(), 6);
  EXPECT_EQ(rec.num_frames(), std::int64_t(kFrames));
  EXPECT_DOUBLE_EQ(rec.sample_rate_hz(), 100.0);
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(rec.channel_names()[std::size_t(c)], kCoils[c]);
    for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
      if (c == 1 && f == 4) {
        EXPECT_FALSE(rec.is_valid(f, c));
        continue;
      }
      ASSERT_TRUE(rec.is_valid(f, c)) << c << " " << f;
      for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(rec.position(f, c)[a], coil_value(std::size_t(c), std::size_t(f), std::size_t(a)) * 1e-3);
      }
    }
  }
  EXPECT_EQ(rec.metadata().at("format"), "mview");
  EXPECT_EQ(rec.metadata().at("mview.variable"), "usctimit_ema");
  EXPECT_EQ(rec.metadata().at("mview.audio_samples"), std::to_string(kAudio));
}

TEST(MviewTest, reads_a_v5_session_detected_by_content) {
  test::ScratchDir dir;
  const auto file = dir / "sx123.dat"; // no telling extension: content decides
  ASSERT_TRUE(write_mat(file, usc_session(), MAT_FT_MAT5));
  EXPECT_EQ(detect_format(read_file(file), file), Format::mview_mat);
  const Recording rec = read_recording(file);
  expect_usc_session(rec);
  EXPECT_EQ(rec.metadata().at("mview.mat_version"), "5");
  const MviewSession s = read_mview(file);
  ASSERT_EQ(s.audio.size(), kAudio);
  EXPECT_DOUBLE_EQ(s.audio_rate_hz, 22050.0);
  EXPECT_FLOAT_EQ(s.audio[10], static_cast<float>(8000.0 * std::sin(0.5)));
  // The same from bytes in memory.
  expect_usc_session(read_recording_bytes(read_file(file), file));
}

TEST(MviewTest, reads_a_v73_session) {
  test::ScratchDir dir;
  const auto file = dir / "sx123.mat";
  if (!write_mat(file, usc_session(), MAT_FT_MAT73)) {
    GTEST_SKIP() << "libmatio was built without HDF5 (MATLAB v7.3)";
  }
  const Recording rec = read_recording(file);
  expect_usc_session(rec);
  EXPECT_EQ(rec.metadata().at("mview.mat_version"), "7.3");
  EXPECT_EQ(read_mview(file).audio.size(), kAudio);
}

TEST(MviewTest, converts_to_ag501_and_back) {
  test::ScratchDir dir;
  ASSERT_TRUE(write_mat(dir / "s.mat", usc_session(), MAT_FT_MAT5));
  const Recording rec = read_recording(dir / "s.mat");
  write_recording(rec, dir / "s.pos");
  const Recording back = read_recording(dir / "s.pos");
  ASSERT_EQ(back.num_channels(), 6);
  EXPECT_FALSE(back.is_valid(4, 1));
  EXPECT_NEAR(back.position(3, 2)[1], rec.position(3, 2)[1], 1e-7);
}

TEST(MviewTest, two_column_coils_are_2d) {
  test::ScratchDir dir;
  std::vector<SensorData> s = {{"TT", 200.0, 3, 2, {1, 2, 3, 4, 5, 6}}, {"UL", 200.0, 3, 2, {0, 0, 0, 1, 1, 1}}};
  ASSERT_TRUE(write_mat(dir / "s.mat", s, MAT_FT_MAT5));
  const Recording rec = read_recording(dir / "s.mat");
  EXPECT_EQ(rec.metadata().at("dimensions"), "2");
  EXPECT_DOUBLE_EQ(rec.position(2, 0)[1], 6e-3);
  EXPECT_DOUBLE_EQ(rec.position(2, 0)[2], 0.0);
  EXPECT_EQ(rec.metadata().count("mview.audio_samples"), 0u);
}

TEST(MviewTest, refuses_what_is_not_an_mview_session) {
  test::ScratchDir dir;
  // A struct without SIGNAL.
  ASSERT_TRUE(write_mat(dir / "a.mat", usc_session(), MAT_FT_MAT5, "x", {"NAME", "SRATE", "DATA"}));
  FormatError e = test::format_error_of([&] { read_recording(dir / "a.mat"); });
  EXPECT_NE(std::string(e.what()).find("no MVIEW struct array"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("x"), std::string::npos);
  // Coils at different rates.
  std::vector<SensorData> s = usc_session();
  s[3].rate_hz = 200.0;
  ASSERT_TRUE(write_mat(dir / "b.mat", s, MAT_FT_MAT5));
  e = test::format_error_of([&] { read_recording(dir / "b.mat"); });
  EXPECT_NE(std::string(e.what()).find("one rate"), std::string::npos) << e.what();
  // A non-positive SRATE.
  s = usc_session();
  s[2].rate_hz = 0.0;
  ASSERT_TRUE(write_mat(dir / "c.mat", s, MAT_FT_MAT5));
  e = test::format_error_of([&] { read_recording(dir / "c.mat"); });
  EXPECT_NE(std::string(e.what()).find("SRATE"), std::string::npos) << e.what();
  EXPECT_EQ(e.file(), dir / "c.mat");
  // Only audio.
  ASSERT_TRUE(write_mat(dir / "d.mat", {usc_session()[0]}, MAT_FT_MAT5));
  e = test::format_error_of([&] { read_recording(dir / "d.mat"); });
  EXPECT_NE(std::string(e.what()).find("no coil"), std::string::npos) << e.what();
  // A truncated file: an error, not a crash.
  std::string bytes = read_file(dir / "b.mat");
  write_file_atomic(dir / "t.mat", bytes.substr(0, 300));
  EXPECT_THROW(read_recording(dir / "t.mat"), FormatError);
  EXPECT_THROW(read_mview(dir / "absent.mat"), IoError);
}

TEST(MviewTest, is_mat_file_needs_the_text_header) {
  EXPECT_TRUE(is_mat_file("MATLAB 5.0 MAT-file, Platform: GLNXA64, Created on: ..."));
  EXPECT_TRUE(is_mat_file("MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: ... HDF5 schema"));
  EXPECT_FALSE(is_mat_file("MATLAB script"));
  EXPECT_FALSE(is_mat_file("EST_File Track\n"));
  EXPECT_EQ(parse_format("mview"), Format::mview_mat);
  EXPECT_EQ(to_string(Format::mview_mat), "mview");
  EXPECT_THROW(write_recording(Recording({"a"}, 2, 100.0), "x.pos", WriteOptions{Format::mview_mat, {}}),
               InputError);
}

// ---- .trans ----------------------------------------------------------------------------

TEST(TransTest, reads_phones_words_and_sentences) {
  const std::string text =
      "0.00,0.12,sil,,,\n"
      "0.12,0.20,dh,the,\"the birch canoe, slid\",1\n"
      "0.20,0.25,ah,the,\"the birch canoe, slid\",1\n"
      "0.25,0.40,b,birch,the birch canoe, slid,2\n"
      "\n"
      "0.40,0.50,sil,,,\n";
  const Segmentation s = read_segmentation_bytes(text, "sx1.trans");
  EXPECT_EQ(detect_segmentation_format(text, "sx1.txt"), SegmentationFormat::mview_trans);
  ASSERT_EQ(s.tiers.size(), 3u);
  EXPECT_EQ(s.tiers[0].name, "phones");
  ASSERT_EQ(s.tiers[0].items.size(), 5u);
  EXPECT_EQ(s.tiers[0].items[1].label, "dh");
  EXPECT_DOUBLE_EQ(s.tiers[0].items[4].end_s, 0.5);
  ASSERT_EQ(s.tiers[1].items.size(), 2u);
  EXPECT_EQ(s.tiers[1].items[0].label, "the");
  EXPECT_DOUBLE_EQ(s.tiers[1].items[0].start_s, 0.12);
  EXPECT_DOUBLE_EQ(s.tiers[1].items[0].end_s, 0.25);
  EXPECT_EQ(s.tiers[1].items[1].label, "birch");
  ASSERT_EQ(s.tiers[2].items.size(), 1u);
  EXPECT_EQ(s.tiers[2].items[0].label, "the birch canoe, slid");
  EXPECT_DOUBLE_EQ(s.tiers[2].items[0].end_s, 0.4);
}

TEST(TransTest, header_row_and_errors) {
  const Segmentation s =
      read_segmentation_bytes("start,end,phone,word,sentence,num\n0,0.1,a,x,y,1\n", "h.trans");
  ASSERT_EQ(s.tiers[0].items.size(), 1u);
  FormatError e = test::format_error_of(
      [] { read_segmentation_bytes("0,0.1,a,,,\n0.05,0.2,b,,,\n", "o.trans"); });
  EXPECT_EQ(e.line(), 2);
  e = test::format_error_of([] { read_segmentation_bytes("0,0.1,a,,,\nx,0.2,b,,,\n", "o.trans"); });
  EXPECT_EQ(e.line(), 2);
  e = test::format_error_of([] { read_segmentation_bytes("0,0.1\n", "o.trans"); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_THROW(write_segmentation_bytes(s, SegmentationFormat::mview_trans), InputError);
}

} // namespace
