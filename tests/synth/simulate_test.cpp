#include "synth/simulate.h"

#include "core/error.h"
#include "core/rigid.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

namespace artimate::synth {
namespace {

using ema::QualityKind;
using ema::Recording;

constexpr double kPi = 3.14159265358979323846;

std::vector<PhoneSegment> sentence(double duration_s = 4.0, std::uint64_t seed = 7) {
  CorpusOptions o;
  o.duration_s = duration_s;
  o.seed = seed;
  return corpus_phones(o);
}

SimulateOptions clean(double rate_hz = 200.0) {
  SimulateOptions o;
  o.sample_rate_hz = rate_hz;
  o.noise_sigma_m = 0.0;
  return o;
}

// Bitwise equality that treats NaN == NaN.
bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

bool same_recording(const Recording& a, const Recording& b) {
  if (a.num_frames() != b.num_frames() || a.channel_names() != b.channel_names() ||
      a.metadata() != b.metadata() || a.has_orientation() != b.has_orientation()) {
    return false;
  }
  for (std::int64_t f = 0; f < a.num_frames(); ++f) {
    for (int c = 0; c < a.num_channels(); ++c) {
      if (!same_bits(a.position(f, c), b.position(f, c)) || a.is_valid(f, c) != b.is_valid(f, c) ||
          !same_bits(a.quality(f, c), b.quality(f, c))) {
        return false;
      }
      if (a.has_orientation() && !same_bits(a.orientation(f, c), b.orientation(f, c))) {
        return false;
      }
    }
  }
  return true;
}

// The jaw angle recovered from the Jaw coil's position (rotation about y through the pivot).
double jaw_angle(const Recording& rec, std::int64_t f, const CoilLayout& layout) {
  const int c = rec.channel_index("Jaw");
  const Eigen::Vector3d r0 = layout.rest[std::size_t(c)] - layout.jaw_pivot;
  const Eigen::Vector3d r = rec.position(f, c) - layout.jaw_pivot;
  // R_y(θ) maps (x, z) to (x cos θ + z sin θ, −x sin θ + z cos θ), so
  // r.x r0.z − r.z r0.x = |r0|² sin θ and r.x r0.x + r.z r0.z = |r0|² cos θ.
  return std::atan2(r.x() * r0.z() - r.z() * r0.x(), r.x() * r0.x() + r.z() * r0.z());
}

TEST(SimulateTest, same_seed_gives_identical_recording) {
  const auto phones = sentence();
  const auto layout = standard_coil_layout({true, true});
  SimulateOptions o;
  o.noise_sigma_m = 3e-4;
  o.head_motion.enabled = true;
  o.dropouts.rate_per_s = 1.0;
  o.seed = 42;
  const Recording a = simulate(phones, layout, o);
  const Recording b = simulate(phones, layout, o);
  EXPECT_TRUE(same_recording(a, b));
  o.seed = 43;
  const Recording c = simulate(phones, layout, o);
  EXPECT_FALSE(same_recording(a, c));
  EXPECT_EQ(c.metadata().at("seed"), "43");
  // The same corpus options give the same phones.
  const auto again = sentence();
  ASSERT_EQ(again.size(), phones.size());
  for (std::size_t i = 0; i < phones.size(); ++i) {
    EXPECT_EQ(again[i].label, phones[i].label);
    EXPECT_EQ(again[i].start_s, phones[i].start_s);
    EXPECT_EQ(again[i].end_s, phones[i].end_s);
  }
}

TEST(SimulateTest, labels_every_output_as_simulated) {
  const std::vector<PhoneSegment> phones = {{0.0, 0.2, "_"}, {0.2, 0.3, "t"}, {0.3, 0.5, "aI"}};
  const auto layout = standard_coil_layout();
  const Recording r = simulate(phones, layout, {});
  EXPECT_EQ(r.metadata().at("simulated"), "true");
  EXPECT_EQ(r.metadata().at("simulator"), kSimulatorName);
  EXPECT_EQ(r.metadata().at("seed"), "1");
  EXPECT_EQ(r.metadata().at("phones"), "_ t aI");
  EXPECT_EQ(r.channel_names(), layout.names);
  EXPECT_EQ(r.num_frames(), 100);  // 0.5 s at 200 Hz
  EXPECT_DOUBLE_EQ(r.duration_s(), 0.5);
  EXPECT_EQ(r.quality_kind(), QualityKind::rms);
  ASSERT_TRUE(r.has_orientation());
  for (std::int64_t f = 0; f < r.num_frames(); ++f) {
    for (int c = 0; c < r.num_channels(); ++c) {
      EXPECT_TRUE(r.is_valid(f, c));
      EXPECT_NEAR(r.orientation(f, c).norm(), 1.0, 1e-12);
      // rms_base · (1 + 0.3 |N(0,1)|): at least the base, far below the dropout value.
      EXPECT_GE(r.quality(f, c), 3.0f);
      EXPECT_LT(r.quality(f, c), 10.0f);
    }
  }
  // Tongue normals point up-ish at rest; the mastoids' point outward.
  EXPECT_GT(r.orientation(0, r.channel_index("TMidC")).z(), 0.8);
  EXPECT_GT(r.orientation(0, r.channel_index("TMidL")).y(), 0.2);
  EXPECT_LT(r.orientation(0, r.channel_index("TMidR")).y(), -0.2);
  EXPECT_DOUBLE_EQ(r.orientation(0, r.channel_index("RefLeftMastoid")).y(), 1.0);
  EXPECT_DOUBLE_EQ(r.orientation(0, r.channel_index("RefRightMastoid")).y(), -1.0);
}

TEST(SimulateTest, static_posture_matches_hand_computed_jaw_rotation) {
  // A single segment has no neighbours to blend with and starts on its target, so the
  // coils sit still at the /A:/ posture: jaw 7°, body x −4, body z −4, tip x −1, tip z −2 mm.
  const auto layout = standard_coil_layout();
  const Recording r = simulate({{0.0, 1.0, "A:"}}, layout, clean());
  const double th = 7.0 * kPi / 180.0;
  const Eigen::Vector3d pivot(-0.09, 0.0, 0.0);
  auto rotate = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - pivot;
    return Eigen::Vector3d(pivot.x() + std::cos(th) * q.x() + std::sin(th) * q.z(), q.y(),
                           pivot.z() - std::sin(th) * q.x() + std::cos(th) * q.z());
  };
  const Eigen::Vector3d jaw = rotate(Eigen::Vector3d(-0.001, 0.0, -0.012));
  // Tip: x += 0.3 (−4) + (−1) = −2.2 mm, z += 0.25 (−4) + (−2) = −3.0 mm, then the jaw.
  const Eigen::Vector3d tip = rotate(Eigen::Vector3d(-0.008 - 0.0022, 0.0, -0.012 - 0.0030));
  for (std::int64_t f : {std::int64_t(0), r.num_frames() - 1}) {
    EXPECT_LT((r.position(f, r.channel_index("Jaw")) - jaw).norm(), 1e-12);
    EXPECT_LT((r.position(f, r.channel_index("TTipC")) - tip).norm(), 1e-12);
    EXPECT_LT((r.position(f, r.channel_index("RefNasion")) -
               Eigen::Vector3d(0.010, 0.0, 0.080)).norm(), 1e-15);
  }
  // Opening 7° about a pivot 89.8 mm behind the coil lowers it by about 11 mm.
  EXPECT_NEAR(jaw.z() - (-0.012), -0.0109, 0.0003);
}

TEST(SimulateTest, jaw_follows_closed_form_critically_damped_step) {
  // Without blending and lead the jaw angle steps from the pause's 1° to /t/'s 1.5° at
  // t = 1 s: θ(t) = θ1 + (θ0 − θ1)(1 + ω τ) e^(−ω τ), ω = kJawOmega × 1.25, τ = t − 1.
  const auto layout = standard_coil_layout();
  SimulateOptions o = clean(250.0);
  o.coarticulation = 0.0;
  o.anticipation_s = 0.0;
  const Recording r = simulate({{0.0, 1.0, "_"}, {1.0, 2.0, "t"}}, layout, o);
  const double th0 = 1.0 * kPi / 180.0, th1 = 1.5 * kPi / 180.0, w = kJawOmega * 1.25;
  for (std::int64_t f = 0; f < r.num_frames(); f += 5) {
    const double tau = r.time_s(f) - 1.0;
    const double expected = tau <= 0 ? th0 : th1 + (th0 - th1) * (1 + w * tau) * std::exp(-w * tau);
    EXPECT_NEAR(jaw_angle(r, f, layout), expected, 1e-10) << "frame " << f;
  }
}

TEST(SimulateTest, tongue_speed_and_displacement_are_plausible) {
  const auto layout = standard_coil_layout();
  const Recording r = simulate(sentence(), layout, clean());
  const double fs = r.sample_rate_hz();
  for (int c = 0; c < r.num_channels(); ++c) {
    if (!is_tongue_role(layout.roles[std::size_t(c)])) {
      continue;
    }
    double max_disp = 0.0, max_speed = 0.0;
    for (std::int64_t f = 0; f < r.num_frames(); ++f) {
      max_disp = std::max(max_disp, (r.position(f, c) - layout.rest[std::size_t(c)]).norm());
      if (f > 0) {
        max_speed = std::max(max_speed, (r.position(f, c) - r.position(f - 1, c)).norm() * fs);
      }
    }
    SCOPED_TRACE(layout.names[std::size_t(c)]);
    EXPECT_GE(max_disp, 0.005);
    EXPECT_LE(max_disp, 0.020);
    if (layout.names[std::size_t(c)] == "TTipC") {
      EXPECT_GE(max_speed, 0.050);
      EXPECT_LE(max_speed, 0.600);
    }
  }
}

TEST(SimulateTest, velocity_is_continuous) {
  const auto layout = standard_coil_layout();
  const auto phones = sentence();
  // Finite-difference velocity jumps |v(f+1) − v(f)| = |p(f+2) − 2 p(f+1) + p(f)| / dt are at
  // most dt · max|a|. For each posture coordinate a = ω²(u − x) − 2ω x', so
  // |a| ≤ ω_max² D + 2 ω_max V with D the largest coil-to-target distance and V the largest
  // speed; 20 % covers the jaw rotation's centripetal terms. A velocity discontinuity would
  // instead give jumps that do not shrink with dt: compare 200 Hz with 2 kHz.
  const double w_max = kTipOmega * kMaxStiffnessScale;
  double max_jump[2] = {0.0, 0.0};
  const double rates[2] = {200.0, 2000.0};
  for (int k = 0; k < 2; ++k) {
    const SimulateOptions o = clean(rates[k]);
    const Recording r = simulate(phones, layout, o);
    const auto plan = plan_targets(phones, layout, o);
    const double dt = 1.0 / rates[k];
    for (int c = 0; c < r.num_channels(); ++c) {
      if (!is_tongue_role(layout.roles[std::size_t(c)])) {
        continue;
      }
      double dist = 0.0, speed = 0.0, jump = 0.0;
      std::size_t iv = 0;
      for (std::int64_t f = 0; f + 2 < r.num_frames(); ++f) {
        while (iv + 1 < plan.size() && plan[iv].end_s < r.time_s(f)) {
          ++iv;
        }
        dist = std::max(dist, (r.position(f, c) - plan[iv].coil_target[std::size_t(c)]).norm());
        const Eigen::Vector3d v0 = (r.position(f + 1, c) - r.position(f, c)) / dt;
        const Eigen::Vector3d v1 = (r.position(f + 2, c) - r.position(f + 1, c)) / dt;
        speed = std::max(speed, v0.norm());
        jump = std::max(jump, (v1 - v0).norm());
      }
      const double bound = 1.2 * dt * (w_max * w_max * dist + 2.0 * w_max * speed);
      EXPECT_LE(jump, bound) << layout.names[std::size_t(c)] << " at " << rates[k] << " Hz";
      max_jump[k] = std::max(max_jump[k], jump);
    }
  }
  // C¹ trajectories: ten times the rate, about a tenth of the jump.
  EXPECT_LT(max_jump[1], 0.25 * max_jump[0]);  // measured 0.16
  EXPECT_GT(max_jump[0], 0.0);
}

TEST(SimulateTest, each_target_is_approached_within_its_interval) {
  const auto layout = standard_coil_layout({true, true});
  const auto phones = sentence(8.0, 3);
  const SimulateOptions o = clean(1000.0);
  const Recording r = simulate(phones, layout, o);
  const auto plan = plan_targets(phones, layout, o);
  int checked = 0;
  for (const PlannedTarget& p : plan) {
    if (p.end_s - p.start_s < 0.060) {
      continue;
    }
    const auto f0 = static_cast<std::int64_t>(std::ceil(p.start_s * 1000.0 - 1e-9));
    const auto f1 = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(p.end_s * 1000.0)),
                                           r.num_frames() - 1);
    for (int c = 0; c < r.num_channels(); ++c) {
      if (layout.roles[std::size_t(c)] == CoilRole::reference) {
        continue;
      }
      const double d0 = (r.position(f0, c) - p.coil_target[std::size_t(c)]).norm();
      const double d1 = (r.position(f1, c) - p.coil_target[std::size_t(c)]).norm();
      EXPECT_TRUE(d1 < d0 || d1 < 0.001)
          << p.phone << " at " << p.start_s << " s, " << layout.names[std::size_t(c)]
          << ": " << d0 << " m → " << d1 << " m";
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(SimulateTest, noise_sigma_matches_request_on_static_recording) {
  const auto layout = standard_coil_layout({true, true});
  SimulateOptions o;
  o.noise_sigma_m = 5e-4;
  o.seed = 11;
  const Recording quiet = simulate({{0.0, 10.0, "_"}}, layout, clean());
  const Recording r = simulate({{0.0, 10.0, "_"}}, layout, o);
  double sum = 0.0, sum2 = 0.0;
  std::int64_t n = 0;
  for (std::int64_t f = 0; f < r.num_frames(); ++f) {
    for (int c = 0; c < r.num_channels(); ++c) {
      ASSERT_TRUE(same_bits(quiet.position(f, c), quiet.position(0, c)));  // static
      const Eigen::Vector3d e = r.position(f, c) - quiet.position(f, c);
      for (int k = 0; k < 3; ++k) {
        sum += e[k];
        sum2 += e[k] * e[k];
        ++n;
      }
    }
  }
  const double mean = sum / double(n);
  const double sd = std::sqrt(sum2 / double(n) - mean * mean);
  EXPECT_NEAR(sd, 5e-4, 0.1 * 5e-4);
  EXPECT_NEAR(mean, 0.0, 5.0 * 5e-4 / std::sqrt(double(n)));
}

TEST(SimulateTest, head_motion_is_shared_by_all_coils) {
  const auto layout = standard_coil_layout({true, true});
  const auto phones = sentence(20.0);
  SimulateOptions o = clean();
  o.head_motion.enabled = true;
  o.head_motion.max_rotation_deg = 3.0;
  o.head_motion.max_translation_m = 0.005;
  const Recording still = simulate(phones, layout, clean());
  const Recording moved = simulate(phones, layout, o);
  const std::vector<int> refs = {moved.channel_index("RefNasion"),
                                 moved.channel_index("RefLeftMastoid"),
                                 moved.channel_index("RefRightMastoid")};
  double max_angle = 0.0, max_residual = 0.0;
  for (std::int64_t f = 0; f < moved.num_frames(); f += 7) {
    Eigen::MatrixX3d src(3, 3), dst(3, 3);
    for (int k = 0; k < 3; ++k) {
      src.row(k) = moved.position(f, refs[std::size_t(k)]).transpose();
      dst.row(k) = still.position(f, refs[std::size_t(k)]).transpose();
    }
    // Head correction from the reference coils alone undoes the motion of every coil.
    const RigidFit fit = fit_rigid(src, dst);
    EXPECT_LT(fit.max, 1e-12);
    for (int c = 0; c < moved.num_channels(); ++c) {
      const Eigen::Vector3d back = fit.transform.apply(moved.position(f, c));
      max_residual = std::max(max_residual, (back - still.position(f, c)).norm());
      const Eigen::Vector3d n = fit.transform.apply_vector(moved.orientation(f, c));
      max_residual = std::max(max_residual, (n - still.orientation(f, c)).norm());
    }
    max_angle = std::max(max_angle, Eigen::AngleAxisd(fit.transform.rotation).angle());
  }
  EXPECT_LT(max_residual, 1e-10);
  EXPECT_LE(max_angle, 3.0 * kPi / 180.0 + 1e-12);
  EXPECT_GT(max_angle, 0.3 * kPi / 180.0);  // it really moved
  // Translation bound: the rotation centre moves by at most max_translation_m.
  for (std::int64_t f = 0; f < moved.num_frames(); f += 50) {
    // Reference coils are rigid with the skull; the mean of their displacement minus the
    // rotation part is the translation of the centre.
    Eigen::MatrixX3d src(3, 3), dst(3, 3);
    for (int k = 0; k < 3; ++k) {
      src.row(k) = still.position(f, refs[std::size_t(k)]).transpose();
      dst.row(k) = moved.position(f, refs[std::size_t(k)]).transpose();
    }
    const RigidFit fit = fit_rigid(src, dst);
    const Eigen::Vector3d centre = o.head_motion.centre;
    EXPECT_LE((fit.transform.apply(centre) - centre).norm(), 0.005 + 1e-12);
  }
}

TEST(SimulateTest, dropouts_are_nan_gaps_of_requested_length) {
  const auto layout = standard_coil_layout();
  SimulateOptions o;
  o.dropouts.rate_per_s = 0.5;
  o.dropouts.min_length_s = 0.05;
  o.dropouts.max_length_s = 0.20;
  o.dropouts.channels = {"TTipC", "TMidL"};
  const Recording r = simulate(sentence(60.0), layout, o);
  int gaps = 0;
  for (int c = 0; c < r.num_channels(); ++c) {
    const std::string& name = r.channel_names()[std::size_t(c)];
    const bool listed = name == "TTipC" || name == "TMidL";
    int channel_gaps = 0;
    std::int64_t run = 0;
    for (std::int64_t f = 0; f <= r.num_frames(); ++f) {
      const bool bad = f < r.num_frames() && !r.is_valid(f, c);
      if (f < r.num_frames()) {
        EXPECT_EQ(bad, !r.position(f, c).allFinite());
        EXPECT_EQ(bad, !r.orientation(f, c).allFinite());
        if (bad) {
          EXPECT_TRUE(std::isnan(r.position(f, c).x()));
          EXPECT_EQ(r.quality(f, c), kDropoutRms);
        }
      }
      if (bad) {
        ++run;
      } else if (run > 0) {
        ++channel_gaps;
        if (f < r.num_frames()) {  // a gap cut by the end may be shorter
          EXPECT_GE(run, 10) << name << " gap ending at frame " << f;
        }
        EXPECT_LE(run, 40) << name << " gap ending at frame " << f;
        run = 0;
      }
    }
    if (!listed) {
      EXPECT_EQ(channel_gaps, 0) << name;
      EXPECT_EQ(r.invalid_fraction(c), 0.0);
    } else {
      // 0.5 per second over 60 s: about 30 (Poisson; 12–50 is beyond 3.5 σ).
      EXPECT_GE(channel_gaps, 12) << name;
      EXPECT_LE(channel_gaps, 50) << name;
    }
    gaps += channel_gaps;
  }
  EXPECT_EQ(r.metadata().at("dropouts"), std::to_string(gaps));
}

TEST(SimulateTest, thirty_minute_corpus_has_exact_length) {
  CorpusOptions co;
  co.duration_s = 1800.0;
  const auto phones = corpus_phones(co);
  ASSERT_FALSE(phones.empty());
  EXPECT_EQ(phones.front().label, "_");
  EXPECT_EQ(phones.front().start_s, 0.0);
  EXPECT_EQ(phones.back().end_s, 1800.0);
  std::size_t pauses = 0;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    EXPECT_GT(phones[i].end_s, phones[i].start_s);
    if (i > 0) {
      EXPECT_EQ(phones[i].start_s, phones[i - 1].end_s);
    }
    ASSERT_TRUE(is_known_phone(phones[i].label)) << phones[i].label;
    pauses += phones[i].label == "_";
  }
  // Speech runs at 8–16 phones per second; every sentence ends in a pause.
  const double per_s = double(phones.size() - pauses) / 1800.0;
  EXPECT_GT(per_s, 8.0);
  EXPECT_LT(per_s, 16.0);
  EXPECT_GT(pauses, 1800 / 4);

  const CoilLayout small = make_coil_layout(
      {"TTipC", "Jaw", "RefNasion"},
      {Eigen::Vector3d(-0.008, 0, -0.012), Eigen::Vector3d(-0.001, 0, -0.012),
       Eigen::Vector3d(0.01, 0, 0.08)});
  SimulateOptions o;
  o.with_orientation = false;
  const Recording r = simulate(phones, small, o);
  EXPECT_EQ(r.num_frames(), 360000);
  EXPECT_DOUBLE_EQ(r.duration_s(), 1800.0);
  EXPECT_FALSE(r.has_orientation());
  EXPECT_TRUE(r.position(r.num_frames() - 1, 0).allFinite());
}

TEST(SimulateTest, target_table_covers_espeak_english_and_is_plausible) {
  // The en / en-us phoneme inventory of espeak-ng 1.51 (from its compiled phontab), as
  // emitted in phoneme events.
  const char* espeak_names[] = {
      "_", "_:", "_!", "||", "_^_", "_|", "_::", "_;_", "@", "@-", "a", "e", "i", "o", "u",
      "m-", "n-", "N-", "l-", "3", "I2", "@2", "@5", "U", "@L", "a#", "a2", "aa", "A:", "E",
      "E#", "E2", "I", "I#", "I2#", "0", "0#", "02", "O2", "V", "A@", "A#", "3:", "i:", "O:",
      "O", "O@", "o@", "u:", "aU", "oU", "oU#", "aI", "eI", "OI", "e@", "i@", "i@3", "U@",
      "aI@", "aI3", "aU@", "IR", "VR", "o:", "A~", "O~", "e:", "e#", "a#2", "@#", "*", "t#",
      "b", "d", "d[", "dZ", "dZ;", "J", "g", "t2", "h", "f", "T", "s", "S", "s.", "s;", "S;",
      "C", "x", "l#", "X", "z#", "w#", "?", "t", "p", "k", "t[", "tS", "tS;", "c", "q", "d#",
      "r", ";", "r-", "r/", "R", "R2", "R3", "l", "l/", "j", "w", "l/2", "l/3", "l^", "l.",
      "L/", "L", "**", "r.", "n", "m", "n.", "n^", "N", "r\"", "B", "v", "v#", "D", "z", "Z",
      "z.", "z;", "Z;", "J^", "Q", "Q^", "Q\"", "z/2", "'t", ",aI", "sil", "sp", ""};
  for (const char* name : espeak_names) {
    EXPECT_TRUE(is_known_phone(name)) << "'" << name << "'";
  }
  EXPECT_FALSE(is_known_phone("xyz"));
  EXPECT_THROW(phone_target("xyz"), InputError);

  auto tongue = [](const char* phone, CoilRole role) {
    return phone_target(phone).target.tongue_m[std::size_t(role)];
  };
  // /i:/ raises and fronts the body; /A:/ lowers and backs it and opens the jaw most.
  EXPECT_GT(tongue("i:", CoilRole::tongue_back).z(), 0.005);
  EXPECT_GT(tongue("i:", CoilRole::tongue_mid).x(), 0.003);
  EXPECT_LT(tongue("A:", CoilRole::tongue_back).z(), -0.002);
  EXPECT_GT(phone_target("A:").target.jaw_opening_rad, phone_target("i:").target.jaw_opening_rad);
  // /u:/ backs and raises the dorsum and protrudes the lips.
  EXPECT_LT(tongue("u:", CoilRole::tongue_back).x(), -0.005);
  EXPECT_GT(tongue("u:", CoilRole::tongue_back).z(), 0.004);
  EXPECT_GT(phone_target("u:").target.upper_lip_m.x(), 0.004);
  // Alveolars raise the tip to the ridge; velars raise the dorsum to the velum.
  for (const char* p : {"t", "d", "n", "s", "z", "l"}) {
    EXPECT_GE(tongue(p, CoilRole::tongue_tip).z(), 0.010) << p;
    EXPECT_EQ(phone_target(p).dominance.tip, 1.0) << p;
  }
  for (const char* p : {"k", "g", "N"}) {
    EXPECT_GE(tongue(p, CoilRole::tongue_back).z(), 0.009) << p;
    EXPECT_LT(tongue(p, CoilRole::tongue_tip).z(), tongue(p, CoilRole::tongue_back).z()) << p;
  }
  // Bilabials close the lips; /s/ grooves (margins above the midline), /l/ lowers the sides.
  EXPECT_GT(phone_target("p").target.lower_lip_m.z(), 0.005);
  EXPECT_GT(tongue("s", CoilRole::tongue_mid_left).z(),
            tongue("s", CoilRole::tongue_mid).z() + 0.003);
  EXPECT_LT(tongue("l", CoilRole::tongue_mid_left).z(), tongue("l", CoilRole::tongue_mid).z());
  // Laterals are slightly asymmetric.
  EXPECT_NE(tongue("s", CoilRole::tongue_mid_left).z(),
            tongue("s", CoilRole::tongue_mid_right).z());
  // Diphthongs have an offglide; pauses are flagged.
  ASSERT_TRUE(phone_target("aI").offglide.has_value());
  EXPECT_GT(phone_target("aI").offglide->tongue_m[std::size_t(CoilRole::tongue_back)].z(),
            phone_target("aI").target.tongue_m[std::size_t(CoilRole::tongue_back)].z());
  EXPECT_TRUE(phone_target("_:").is_pause);
  EXPECT_EQ(phone_target("'t").phone, "t");
  EXPECT_EQ(phone_target("l/2").phone, "L");
  // Every entry: displacements up to 20 mm, jaw up to 10°, dominances in (0, 1].
  for (const std::string& name : known_phones()) {
    const PhoneTarget t = phone_target(name);
    SCOPED_TRACE(name);
    for (const auto& d : t.target.tongue_m) {
      EXPECT_LE(d.norm(), 0.020);
    }
    EXPECT_GE(t.target.jaw_opening_rad, 0.0);
    EXPECT_LE(t.target.jaw_opening_rad, 10.0 * kPi / 180.0);
    for (double d : {t.dominance.jaw, t.dominance.body, t.dominance.tip, t.dominance.lips}) {
      EXPECT_GT(d, 0.0);
      EXPECT_LE(d, 1.0);
    }
    EXPECT_LE(t.stiffness_scale, kMaxStiffnessScale);
  }
}

TEST(SimulateTest, coil_layout_helpers) {
  EXPECT_EQ(coil_role_from_name("TTipC"), CoilRole::tongue_tip);
  EXPECT_EQ(coil_role_from_name("RefLeftMastoid"), CoilRole::reference);
  EXPECT_EQ(to_string(CoilRole::tongue_blade_right), "tongue_blade_right");
  EXPECT_THROW(coil_role_from_name("ttipc"), InputError);
  EXPECT_THROW(make_coil_layout({"TTipC", "Jaw"}, {Eigen::Vector3d::Zero()}), InputError);
  const CoilLayout l = standard_coil_layout({true, false});
  EXPECT_EQ(l.names.size(), 11u);
  EXPECT_EQ(l.names.back(), "LLip");
  const CoilLayout full = standard_coil_layout();
  EXPECT_EQ(full.names.size(), 12u);
  EXPECT_EQ(full.names.back(), "RefRightMastoid");
  EXPECT_EQ(full.rest[3], Eigen::Vector3d(-0.008, 0.0, -0.012));
  EXPECT_EQ(builtin_sentences().size(), 20u);
}

TEST(SimulateTest, rejects_bad_input_and_leaves_it_unchanged) {
  const CoilLayout layout = standard_coil_layout();
  const std::vector<PhoneSegment> good = {{0.0, 0.1, "_"}, {0.1, 0.2, "t"}};
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  auto expect_throw = [&](std::vector<PhoneSegment> phones, CoilLayout l, SimulateOptions o,
                          bool plan_throws = true) {
    const auto phones_copy = phones;
    const auto names_copy = l.names;
    const auto rest_copy = l.rest;
    EXPECT_THROW(simulate(phones, l, o), InputError);
    if (plan_throws) {
      EXPECT_THROW(plan_targets(phones, l, o), InputError);
    }
    ASSERT_EQ(phones.size(), phones_copy.size());
    for (std::size_t i = 0; i < phones.size(); ++i) {
      EXPECT_EQ(phones[i].label, phones_copy[i].label);
      EXPECT_TRUE(same(phones[i].start_s, phones_copy[i].start_s));
      EXPECT_TRUE(same(phones[i].end_s, phones_copy[i].end_s));
    }
    EXPECT_EQ(l.names, names_copy);
    ASSERT_EQ(l.rest.size(), rest_copy.size());
    for (std::size_t i = 0; i < l.rest.size(); ++i) {
      EXPECT_TRUE(same_bits(l.rest[i], rest_copy[i]));
    }
  };
  expect_throw({}, layout, {});
  expect_throw({{0.2, 0.1, "t"}}, layout, {});                     // end before start
  expect_throw({{-0.1, 0.1, "t"}}, layout, {});                    // negative start
  expect_throw({{0.0, 0.2, "t"}, {0.1, 0.3, "d"}}, layout, {});    // overlap
  expect_throw({{0.0, std::nan(""), "t"}}, layout, {});            // NaN
  expect_throw({{0.0, 0.1, "t"}, {0.1, 0.2, "blorp"}}, layout, {}); // unknown phone
  expect_throw({{0.0, 0.001, "t"}}, layout, {}, false);            // shorter than a frame

  CoilLayout bad = layout;
  bad.rest.pop_back();
  expect_throw(good, bad, {});
  bad = layout;
  bad.names[1] = bad.names[0];
  expect_throw(good, bad, {});
  bad = layout;
  bad.rest[2].x() = std::nan("");
  expect_throw(good, bad, {});
  bad = layout;
  bad.names[0].clear();
  expect_throw(good, bad, {});
  expect_throw(good, CoilLayout{}, {});

  SimulateOptions o;
  o.sample_rate_hz = 0.0;
  expect_throw(good, layout, o);
  o = {};
  o.noise_sigma_m = -1e-3;
  expect_throw(good, layout, o);
  o = {};
  o.head_motion.max_rotation_deg = 45.0;
  expect_throw(good, layout, o);
  o = {};
  o.dropouts.rate_per_s = 1.0;
  o.dropouts.channels = {"Tongue"};
  expect_throw(good, layout, o);
  o = {};
  o.dropouts.rate_per_s = 1.0;
  o.dropouts.min_length_s = 0.3;
  o.dropouts.max_length_s = 0.1;
  expect_throw(good, layout, o);
  o = {};
  o.coarticulation = 2.0;
  expect_throw(good, layout, o);

  CorpusOptions co;
  co.duration_s = 0.0;
  EXPECT_THROW(corpus_phones(co), InputError);
  co = {};
  co.rate = 5.0;
  EXPECT_THROW(corpus_phones(co), InputError);
  co = {};
  co.pause_max_s = 0.1;  // below pause_min_s
  EXPECT_THROW(corpus_phones(co), InputError);
}

} // namespace
} // namespace artimate::synth
