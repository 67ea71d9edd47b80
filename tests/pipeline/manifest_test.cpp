// manifest.json parsing (pipeline/manifest.h): a damaged manifest is a FormatError naming
// the file and the member or byte, never a nlohmann::json exception (issue 17; these were
// type_error 302/306 reaching `artimate audit` as bare library text).

#include "core/error.h"
#include "pipeline/manifest.h"

#include <gtest/gtest.h>

#include <string>

namespace artimate::pipeline {
namespace {

const std::string kHead = R"({"format": "artimate-bundle", "format_version": 2,
  "units": {"length": "m", "time": "s"}, "frame_rate_hz": 100)";

std::string error_of(const std::string& text) {
  try {
    (void)parse_manifest(text, "b/manifest.json");
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a FormatError: ") + e.what();
  }
  return "no error";
}

TEST(ManifestTest, reads_a_version_2_manifest) {
  const Manifest m = parse_manifest(kHead + R"(, "name": "d", "num_frames": 3,
    "skinning": {"virtual_coils": "dqs"},
    "parts": [{"name": "tongue", "binding": "skinned", "vertices": 8, "faces": 12, "tongue": true}],
    "coils": [{"coil": "tt", "role": "tongue", "node": "tip", "seed_m": [0.01, 0, 0.02]}],
    "tongue": {"midsagittal_plane": {"point_m": [0, 0, 0], "normal": [0, 1, 0]},
               "plane_fit_rms_mm": 0.5, "long_axis": [1, 0, 0]}})", "m.json");
  EXPECT_EQ(m.name, "d");
  EXPECT_EQ(*m.num_frames, 3);
  EXPECT_EQ(*m.virtual_coils_skinning, "dqs");
  ASSERT_EQ(m.parts->size(), 1u);
  EXPECT_TRUE((*m.parts)[0].is_tongue);
  EXPECT_EQ(*(*m.parts)[0].num_faces, 12);
  ASSERT_EQ(m.coils.size(), 1u);
  EXPECT_DOUBLE_EQ((*m.coils[0].seed)[2], 0.02);
  EXPECT_DOUBLE_EQ(m.tongue_frame->plane_fit_rms_m, 0.5e-3);
}

TEST(ManifestTest, syntax_errors_name_the_file_and_byte) {
  const std::string e = error_of(kHead + ", \"name\": }");
  EXPECT_NE(e.find("b/manifest.json: byte "), std::string::npos) << e;
  EXPECT_NE(error_of("").find("b/manifest.json"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("not a JSON object"), std::string::npos);
}

TEST(ManifestTest, wrong_member_types_are_format_errors_naming_the_member) {
  const std::pair<std::string, std::string> cases[] = {
      {R"(, "parts": [{"name": "t", "binding": "skinned", "tongue": "yes"}]})", "parts[0].tongue"},
      {R"(, "skinning": {"virtual_coils": 3}})", "skinning.virtual_coils"},
      {R"(, "tongue": {"midsagittal_plane": 5}})", "midsagittal_plane"},
      {R"(, "tongue": {"midsagittal_plane": {"point_m": [0, 0], "normal": [0, 1, 0]}}})", "point_m"},
      {R"(, "coils": [{"coil": "a", "role": "tongue", "node": 7}]})", "coils[0].node"},
      {R"(, "coils": [{"coil": "a", "role": "tongue", "seed_m": [1e999, 0, 0]}]})", "manifest.json"},
      {R"(, "name": ["x"]})", "\"name\""},
      {R"(, "num_frames": 18446744073709551615})", "\"num_frames\""},
      {R"(, "num_frames": 2.5})", "\"num_frames\""},
      {R"(, "parts": [{"name": "t", "binding": "wobbly"}]})", "part 't'"},
      {R"(, "parts": {"name": "t"}})", "\"parts\""},
  };
  for (const auto& [tail, member] : cases) {
    const std::string e = error_of(kHead + tail);
    EXPECT_EQ(e.rfind("b/manifest.json: ", 0), 0u) << tail << " → " << e;
    EXPECT_NE(e.find(member), std::string::npos) << tail << " → " << e;
  }
}

TEST(ManifestTest, the_required_members_are_checked) {
  EXPECT_NE(error_of(R"({"format": "x"})").find("\"format\""), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "artimate-bundle", "format_version": 3})").find("versions 1 and 2"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "artimate-bundle", "format_version": 1, "units": {"length": "mm", "time": "s"}})")
                .find("\"units\".\"length\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "artimate-bundle", "format_version": 1, "units": {"length": "m", "time": "s"}, "frame_rate_hz": -1})")
                .find("frame_rate_hz"),
            std::string::npos);
}

} // namespace
} // namespace artimate::pipeline
