#include "synth/simulate.h"

#include "core/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>

namespace artimate::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMm = 1e-3;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------
// Random numbers. std::normal_distribution is not specified bit-for-bit across standard
// libraries, so the generator and the Gaussian transform are our own: the same seed gives
// the same recording everywhere.

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
public:
  // Independent streams per purpose so that switching noise on or off does not change the
  // head motion or the dropouts of the same seed.
  Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
    for (auto& s : s_) {
      s = splitmix64(x);
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Marsaglia's polar method, the spare value cached).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }
  /// Exponential with the given rate (mean 1 / rate).
  double exponential(double rate) { return -std::log1p(-uniform()) / rate; }

private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

enum Stream : std::uint64_t { kNoiseStream = 1, kHeadStream, kDropoutStream, kRmsStream,
                              kCorpusStream };

// ---------------------------------------------------------------------------------------
// Articulatory parameters: jaw angle (rad) and eight displacements (m).

enum Param { kJaw, kBodyX, kBodyZ, kRootX, kTipX, kTipZ, kLateralZ, kLipClose, kLipProtrude,
             kParamCount };
using Posture = std::array<double, kParamCount>;

enum Group { kGroupJaw, kGroupBody, kGroupTip, kGroupLips, kGroupCount };
constexpr Group kParamGroup[kParamCount] = {kGroupJaw,  kGroupBody, kGroupBody,
                                            kGroupBody, kGroupTip,  kGroupTip,
                                            kGroupTip,  kGroupLips, kGroupLips};
constexpr double kGroupOmega[kGroupCount] = {kJawOmega, kBodyOmega, kTipOmega, kLipOmega};

// Displacement of each role per unit of the eight displacement parameters (columns:
// body x, body z, root x, tip x, tip z, lateral z, lip close, lip protrude). Weights fall off
// along the tongue from where each parameter acts; right-hand coils get slightly less
// lateral and blade motion than left-hand ones.
using RoleMatrix = std::array<std::array<double, 8>, 3>;
constexpr int kRoleCount = 12;
const RoleMatrix kRoleMatrix[kRoleCount] = {
    // tongue_root
    {{{0.30, 0, 1.00, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0.30, 0.20, 0, 0, 0, 0, 0}}},
    // tongue_back
    {{{0.85, 0, 0.30, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 1.00, 0, 0, 0, 0, 0, 0}}},
    // tongue_mid
    {{{0.80, 0, 0.10, 0.15, 0, 0, 0, 0},
      {0, 0, 0, 0, 0, 0, 0, 0},
      {0, 0.75, 0, 0, 0.20, 0, 0, 0}}},
    // tongue_tip
    {{{0.30, 0, 0, 1.00, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0.25, 0, 0, 1.00, 0, 0, 0}}},
    // tongue_mid_left (raising the margins also draws them slightly toward the midline)
    {{{0.80, 0, 0.10, 0.15, 0, 0, 0, 0},
      {0, 0, 0, 0, 0, -0.15, 0, 0},
      {0, 0.75, 0, 0, 0.20, 1.00, 0, 0}}},
    // tongue_mid_right
    {{{0.78, 0, 0.10, 0.14, 0, 0, 0, 0},
      {0, 0, 0, 0, 0, 0.12, 0, 0},
      {0, 0.72, 0, 0, 0.19, 0.85, 0, 0}}},
    // tongue_blade_left
    {{{0.55, 0, 0, 0.70, 0, 0, 0, 0},
      {0, 0, 0, 0, 0, -0.10, 0, 0},
      {0, 0.50, 0, 0, 0.70, 0.80, 0, 0}}},
    // tongue_blade_right
    {{{0.53, 0, 0, 0.68, 0, 0, 0, 0},
      {0, 0, 0, 0, 0, 0.08, 0, 0},
      {0, 0.48, 0, 0, 0.66, 0.68, 0, 0}}},
    // jaw
    {{{0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}}},
    // upper_lip
    {{{0, 0, 0, 0, 0, 0, 0, 1.0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, -0.25, 0}}},
    // lower_lip
    {{{0, 0, 0, 0, 0, 0, 0, 1.0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0.75, 0}}},
    // reference
    {{{0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}}},
};

bool is_jaw_carried(CoilRole role) {
  return is_tongue_role(role) || role == CoilRole::jaw || role == CoilRole::lower_lip;
}

Eigen::Vector3d role_displacement(CoilRole role, const Posture& x) {
  const RoleMatrix& m = kRoleMatrix[static_cast<int>(role)];
  Eigen::Vector3d d;
  for (int r = 0; r < 3; ++r) {
    double s = 0.0;
    for (int k = 0; k < 8; ++k) {
      s += m[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)] *
           x[static_cast<std::size_t>(k + 1)];
    }
    d[r] = s;
  }
  return d;
}

// ---------------------------------------------------------------------------------------
// The target table. Values in degrees (jaw) and millimetres, relative to the layout's rest
// (jaw closed, tongue at rest); converted to SI on use.

enum class Kind { pause, vowel_long, vowel_short, vowel_reduced, diphthong, stop, affricate,
                  fricative, nasal, liquid, glide, flap, glottal };

struct Row {
  const char* name;
  const char* description;
  Kind kind;
  // jaw°, body x, body z, root x, tip x, tip z, lateral z, lip close, lip protrude (mm)
  std::array<double, kParamCount> value;
  Dominance dominance;  // jaw, body, tip, lips
  double stiffness;
  double duration_ms;  // intrinsic duration at normal rate (corpus builder)
};

constexpr Dominance kVowelDom{0.7, 1.0, 0.5, 0.3};
constexpr Dominance kRoundDom{0.7, 1.0, 0.5, 0.85};
constexpr Dominance kReducedDom{0.4, 0.35, 0.3, 0.2};

const Row kRows[] = {
    {"_", "pause / silence", Kind::pause, {1, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5, 0.5, 0.5, 0.5}, 0.6,
     300},
    // Vowels.
    {"i:", "close front unrounded vowel", Kind::vowel_long, {2, 6, 8, 5, 2, 1, 3, 0, -1},
     kVowelDom, 1.0, 120},
    {"i", "close front unrounded vowel (unstressed)", Kind::vowel_reduced,
     {2.5, 5, 7, 4, 2, 1, 2.5, 0, -1}, {0.6, 0.8, 0.4, 0.3}, 1.0, 60},
    {"I", "near-close front unrounded vowel", Kind::vowel_short, {3, 4, 6, 3, 1, 0, 2, 0, -0.5},
     kVowelDom, 1.0, 80},
    {"I2", "reduced near-close vowel", Kind::vowel_reduced, {3, 3, 4.5, 2, 1, 0, 1.5, 0, 0},
     {0.5, 0.6, 0.4, 0.2}, 1.0, 55},
    {"e", "close-mid front unrounded vowel", Kind::vowel_short,
     {4, 4, 4, 2, 1, -0.5, 1.5, 0, -0.5}, kVowelDom, 1.0, 85},
    {"E", "open-mid front unrounded vowel", Kind::vowel_short, {5, 3, 1.5, 0, 0.5, -1, 1, 0, 0},
     kVowelDom, 1.0, 90},
    {"a", "near-open front unrounded vowel", Kind::vowel_long, {7, 1, -4, -3, 0, -2, 0, 0, 0},
     kVowelDom, 1.0, 120},
    {"a#", "reduced open vowel", Kind::vowel_reduced, {4.5, 0, -2, -1.5, 0, -1, 0, 0, 0},
     {0.5, 0.6, 0.3, 0.2}, 1.0, 55},
    {"A:", "open back unrounded vowel", Kind::vowel_long, {7, -4, -4, -6, -1, -2, 0, 0, 0},
     kVowelDom, 1.0, 130},
    {"0", "open back rounded vowel", Kind::vowel_short, {6, -5, -3, -6, -1, -2, 0, 2, 2},
     {0.7, 1.0, 0.5, 0.7}, 1.0, 90},
    {"O:", "open-mid back rounded vowel", Kind::vowel_long, {5, -6, -1, -5, -1, -1.5, 0, 3, 4},
     kRoundDom, 1.0, 130},
    {"V", "open-mid back unrounded vowel", Kind::vowel_short, {5, -2, -2, -3, 0, -1.5, 0, 0, 0},
     kVowelDom, 1.0, 80},
    {"o", "close-mid back rounded vowel", Kind::vowel_short, {4, -5, 1, -3, -1, -1, 0, 3, 3},
     kRoundDom, 1.0, 90},
    {"U", "near-close back rounded vowel", Kind::vowel_short, {3, -6, 4, -2, -1, -0.5, 0.5, 3, 3},
     kRoundDom, 1.0, 80},
    {"u:", "close back rounded vowel", Kind::vowel_long, {2.5, -8, 6, -1, -1.5, 0, 1, 5, 6},
     {0.7, 1.0, 0.5, 0.9}, 1.0, 120},
    {"3:", "r-coloured mid central vowel", Kind::vowel_long, {3.5, -2, 4, -4, -3, 3, 2, 1, 2},
     {0.6, 0.9, 0.7, 0.4}, 1.0, 130},
    {"3", "r-coloured schwa", Kind::vowel_reduced, {3, -1.5, 3, -3, -2, 2, 1.5, 1, 1.5},
     {0.5, 0.6, 0.5, 0.3}, 1.0, 65},
    {"@", "mid central vowel (schwa)", Kind::vowel_reduced, {3, 0, 0, 0, 0, 0, 0, 0, 0},
     kReducedDom, 1.0, 50},
    // Diphthongs: the values are unused; kDiphthongs gives onset and offglide rows.
    {"aI", "diphthong a-I", Kind::diphthong, {}, kVowelDom, 1.0, 150},
    {"aI@", "triphthong a-I-@", Kind::diphthong, {}, kVowelDom, 1.0, 170},
    {"aI3", "diphthong a-r", Kind::diphthong, {}, kVowelDom, 1.0, 170},
    {"aU", "diphthong a-U", Kind::diphthong, {}, kVowelDom, 1.0, 150},
    {"aU@", "triphthong a-U-@", Kind::diphthong, {}, kVowelDom, 1.0, 170},
    {"oU", "diphthong o-U", Kind::diphthong, {}, kRoundDom, 1.0, 140},
    {"eI", "diphthong e-I", Kind::diphthong, {}, kVowelDom, 1.0, 140},
    {"OI", "diphthong O-I", Kind::diphthong, {}, kVowelDom, 1.0, 160},
    {"e@", "diphthong E-@", Kind::diphthong, {}, kVowelDom, 1.0, 150},
    {"i@", "diphthong I-@", Kind::diphthong, {}, kVowelDom, 1.0, 150},
    {"i@3", "diphthong i-r", Kind::diphthong, {}, kVowelDom, 1.0, 160},
    {"U@", "diphthong U-@", Kind::diphthong, {}, kRoundDom, 1.0, 150},
    {"A@", "diphthong A-r", Kind::diphthong, {}, kVowelDom, 1.0, 160},
    {"o@", "diphthong o-r", Kind::diphthong, {}, kRoundDom, 1.0, 160},
    {"O@", "diphthong O-r", Kind::diphthong, {}, kRoundDom, 1.0, 160},
    // Bilabial.
    {"p", "voiceless bilabial stop", Kind::stop, {1.5, 0, 0, 0, 0, 0, 0, 8, 1},
     {0.6, 0.1, 0.15, 1.0}, 1.25, 80},
    {"b", "voiced bilabial stop", Kind::stop, {1.5, 0, 0, 0, 0, 0, 0, 8, 1},
     {0.6, 0.1, 0.15, 1.0}, 1.25, 70},
    {"m", "bilabial nasal", Kind::nasal, {1.5, 0, 0, 0, 0, 0, 0, 7, 1}, {0.5, 0.1, 0.15, 1.0},
     1.0, 65},
    {"B", "voiced bilabial fricative", Kind::fricative, {1.5, 0, 0, 0, 0, 0, 0, 6, 1},
     {0.6, 0.1, 0.15, 1.0}, 1.15, 75},
    // Labiodental: lower lip up and back against the upper incisors.
    {"f", "voiceless labiodental fricative", Kind::fricative, {1.5, 0, 0, 0, 0, 0, 0, 5, -3},
     {0.7, 0.1, 0.15, 1.0}, 1.15, 90},
    {"v", "voiced labiodental fricative", Kind::fricative, {1.5, 0, 0, 0, 0, 0, 0, 5, -3},
     {0.7, 0.1, 0.15, 1.0}, 1.15, 65},
    // Dental: tip forward to the incisors.
    {"T", "voiceless dental fricative", Kind::fricative, {2, 0, 0, 0, 7, 8, 2, 0, 0},
     {0.7, 0.2, 1.0, 0.1}, 1.15, 90},
    {"D", "voiced dental fricative", Kind::fricative, {2, 0, 0, 0, 7, 8, 2, 0, 0},
     {0.7, 0.2, 1.0, 0.1}, 1.15, 45},
    // Alveolar: tip up to the alveolar ridge; sides sealed (stops), grooved (s z), lowered (l).
    {"t", "voiceless alveolar stop", Kind::stop, {1.5, 0, 1, 0, 2, 13, 3, 0, 0},
     {0.8, 0.3, 1.0, 0.1}, 1.25, 75},
    {"d", "voiced alveolar stop", Kind::stop, {1.5, 0, 1, 0, 2, 13, 3, 0, 0},
     {0.8, 0.3, 1.0, 0.1}, 1.25, 65},
    {"n", "alveolar nasal", Kind::nasal, {2, 0, 1, 0, 2, 13, 3, 0, 0}, {0.6, 0.3, 1.0, 0.1}, 1.1,
     60},
    {"s", "voiceless alveolar fricative", Kind::fricative, {1, 0, 1, 0, 2, 11, 5, 0, 0},
     {0.9, 0.3, 1.0, 0.1}, 1.15, 100},
    {"z", "voiced alveolar fricative", Kind::fricative, {1, 0, 1, 0, 2, 11, 5, 0, 0},
     {0.9, 0.3, 1.0, 0.1}, 1.15, 75},
    {"l", "alveolar lateral approximant", Kind::liquid, {2.5, -2, -1, -1, 1, 12, -4, 0, 0},
     {0.5, 0.4, 1.0, 0.1}, 1.0, 60},
    {"L", "velarised alveolar lateral (dark l)", Kind::liquid, {2.5, -4, -2, -3, 0, 10, -4, 0, 0},
     {0.5, 0.6, 1.0, 0.1}, 1.0, 70},
    {"t#", "alveolar flap", Kind::flap, {3, 0, 0, 0, 1, 9, 2, 0, 0}, {0.3, 0.2, 0.8, 0.1}, 1.25,
     30},
    {"r", "alveolar approximant (bunched)", Kind::liquid, {2.5, -2, 3, -4, -4, 7, 2, 2, 3},
     {0.5, 0.5, 0.9, 0.5}, 1.0, 60},
    // Postalveolar: blade raised behind the ridge, body raised, lips protruded.
    {"S", "voiceless postalveolar fricative", Kind::fricative, {1.5, 1, 4, 1, -1, 10, 3, 1, 4},
     {0.8, 0.6, 1.0, 0.7}, 1.15, 100},
    {"Z", "voiced postalveolar fricative", Kind::fricative, {1.5, 1, 4, 1, -1, 10, 3, 1, 4},
     {0.8, 0.6, 1.0, 0.7}, 1.15, 80},
    {"tS", "voiceless postalveolar affricate", Kind::affricate, {1.5, 1, 4, 1, -1, 11, 3, 1, 4},
     {0.8, 0.6, 1.0, 0.7}, 1.25, 100},
    {"dZ", "voiced postalveolar affricate", Kind::affricate, {1.5, 1, 4, 1, -1, 11, 3, 1, 4},
     {0.8, 0.6, 1.0, 0.7}, 1.25, 90},
    // Palatal: body raised and fronted toward the hard palate.
    {"j", "palatal approximant", Kind::glide, {2, 5, 9, 4, 1, 1, 3, 0, 0}, {0.5, 1.0, 0.3, 0.1},
     1.0, 50},
    {"C", "voiceless palatal fricative", Kind::fricative, {2, 5, 9, 4, 1, 1, 3, 0, 0},
     {0.6, 1.0, 0.3, 0.1}, 1.15, 90},
    {"c", "voiceless palatal stop", Kind::stop, {2, 5, 10, 4, 1, 1, 3, 0, 0},
     {0.6, 1.0, 0.3, 0.1}, 1.25, 75},
    {"J", "voiced palatal stop", Kind::stop, {2, 5, 10, 4, 1, 1, 3, 0, 0}, {0.6, 1.0, 0.3, 0.1},
     1.25, 65},
    // Velar: dorsum raised to the velum.
    {"k", "voiceless velar stop", Kind::stop, {2.5, -3, 10, -1, -1, -1, 1, 0, 0},
     {0.4, 1.0, 0.2, 0.1}, 1.25, 80},
    {"g", "voiced velar stop", Kind::stop, {2.5, -3, 10, -1, -1, -1, 1, 0, 0},
     {0.4, 1.0, 0.2, 0.1}, 1.25, 70},
    {"N", "velar nasal", Kind::nasal, {2.5, -3, 10, -1, -1, -1, 1, 0, 0}, {0.4, 1.0, 0.2, 0.1},
     1.0, 70},
    {"x", "voiceless velar fricative", Kind::fricative, {2.5, -3, 9, -1, -1, -1, 1, 0, 0},
     {0.4, 1.0, 0.2, 0.1}, 1.15, 90},
    // Uvular.
    {"q", "voiceless uvular stop", Kind::stop, {3, -6, 7, -3, -1, -1, 0, 0, 0},
     {0.4, 1.0, 0.2, 0.1}, 1.25, 80},
    {"X", "uvular fricative", Kind::fricative, {3, -6, 6, -3, -1, -1, 0, 0, 0},
     {0.4, 1.0, 0.2, 0.1}, 1.15, 90},
    // Labial-velar.
    {"w", "labial-velar approximant", Kind::glide, {2, -6, 6, -2, -1, -1, 0, 6, 6},
     {0.5, 0.8, 0.2, 1.0}, 1.0, 55},
    // Glottal: no oral target of their own; almost pure coarticulation.
    {"h", "voiceless glottal fricative", Kind::glottal, {3, 0, 0, 0, 0, 0, 0, 0, 0},
     {0.2, 0.1, 0.1, 0.1}, 1.0, 55},
    {"?", "glottal stop", Kind::glottal, {2, 0, 0, 0, 0, 0, 0, 0, 0}, {0.2, 0.1, 0.1, 0.1}, 1.0,
     40},
};

struct Diphthong {
  const char* name;
  const char* onset;
  const char* offglide;
};
const Diphthong kDiphthongs[] = {
    {"aI", "a", "I"},   {"aI@", "a", "I"},  {"aI3", "a", "3"},  {"aU", "a", "U"},
    {"aU@", "a", "U"},  {"oU", "o", "U"},   {"eI", "e", "I"},   {"OI", "O:", "I"},
    {"e@", "E", "@"},   {"i@", "I", "@"},   {"i@3", "i:", "3"}, {"U@", "U", "@"},
    {"A@", "A:", "3"},  {"o@", "o", "3"},   {"O@", "O:", "3"},
};

// espeak-ng names (en, en-us phoneme tables) and common labels that are not table rows.
const std::pair<const char*, const char*> kAliases[] = {
    {"", "_"},      {"sil", "_"},   {"SIL", "_"},   {"sp", "_"},   {"pau", "_"},  {"#", "_"},
    {"||", "_"},    {"u", "u:"},    {"I#", "I2"},   {"I2#", "I2"}, {"aa", "a"},   {"a2", "a"},
    {"A", "A:"},    {"O", "O:"},    {"IR", "3:"},   {"VR", "3:"},  {"@L", "L"},   {"l/", "L"},
    {"R", "r"},     {"**", "r"},    {"*", "t#"},    {"d#", "t#"},  {"t[", "T"},   {"d[", "D"},
    {";", "j"},     {"s.", "S"},    {"z.", "Z"},    {"n^", "n"},   {"Q", "X"},    {"#@", "@"},
    {"#a", "a#"},   {"#e", "E"},    {"#i", "I2"},   {"#o", "0"},   {"#u", "U"},   {"oU#", "oU"},
};

struct Table {
  std::unordered_map<std::string, int> index;  // canonical row name → row
  std::unordered_map<std::string, std::string> alias;
  std::unordered_map<std::string, std::pair<int, int>> diphthong;  // onset, offglide rows

  Table() {
    for (int i = 0; i < int(std::size(kRows)); ++i) {
      index.emplace(kRows[i].name, i);
    }
    for (const auto& [from, to] : kAliases) {
      alias.emplace(from, to);
    }
    for (const auto& d : kDiphthongs) {
      diphthong.emplace(d.name, std::make_pair(index.at(d.onset), index.at(d.offglide)));
    }
  }
  static const Table& get() {
    static const Table table;
    return table;
  }
  int find_exact(const std::string& name) const {
    if (const auto it = index.find(name); it != index.end()) {
      return it->second;
    }
    if (const auto it = alias.find(name); it != alias.end()) {
      return index.at(it->second);
    }
    return -1;
  }
  // Resolves stress marks, silence labels and espeak's modifier suffixes; -1 if unknown.
  int resolve(std::string_view phone) const {
    std::string name(phone);
    while (!name.empty() && std::string_view("',%=").find(name.front()) != std::string::npos) {
      name.erase(name.begin());
    }
    if (!name.empty() && name.front() == '_') {
      return index.at("_");
    }
    while (true) {
      if (const int r = find_exact(name); r >= 0) {
        return r;
      }
      if (name.size() <= 1 ||
          std::string_view("#:;/.^[]\"2345~-").find(name.back()) == std::string::npos) {
        return -1;
      }
      name.pop_back();
    }
  }
};

Posture to_si(const std::array<double, kParamCount>& v) {
  Posture p;
  p[kJaw] = v[kJaw] * kDeg;
  for (int k = 1; k < kParamCount; ++k) {
    p[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(k)] * kMm;
  }
  return p;
}

ArticulatoryPosture to_public(const Posture& x) {
  ArticulatoryPosture a;
  a.jaw_opening_rad = x[kJaw];
  for (int r = 0; r < kTongueRoleCount; ++r) {
    a.tongue_m[static_cast<std::size_t>(r)] = role_displacement(static_cast<CoilRole>(r), x);
  }
  a.upper_lip_m = role_displacement(CoilRole::upper_lip, x);
  a.lower_lip_m = role_displacement(CoilRole::lower_lip, x);
  return a;
}

std::string unknown_phone_message(std::string_view phone) {
  return "simulate: phone '" + std::string(phone) +
         "' is not in the articulatory target table (espeak-ng English phoneme names such as "
         "'t', 'aI', 'i:', '_:' or silence labels '_', 'sil', 'sp' are expected)";
}

// ---------------------------------------------------------------------------------------
// Planning: phones → constant-target intervals with blended targets and stiffness.

struct Interval {
  std::string phone;
  double start = 0.0;
  double end = 0.0;
  Posture own{};    // the phone's own target
  Posture target{}; // after coarticulation
  Dominance dominance;
  double stiffness = 1.0;
};

double dominance_of(const Dominance& d, int group) {
  switch (group) {
  case kGroupJaw: return d.jaw;
  case kGroupBody: return d.body;
  case kGroupTip: return d.tip;
  default: return d.lips;
  }
}

std::string segment_place(const std::vector<PhoneSegment>& phones, std::size_t i) {
  std::ostringstream s;
  s << "segment " << i << " ('" << phones[i].label << "', " << phones[i].start_s << "–"
    << phones[i].end_s << " s)";
  return s.str();
}

void check_phones(const std::vector<PhoneSegment>& phones) {
  if (phones.empty()) {
    throw InputError("simulate: the phone sequence is empty (at least one segment expected)");
  }
  const Table& table = Table::get();
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const PhoneSegment& s = phones[i];
    if (!std::isfinite(s.start_s) || !std::isfinite(s.end_s) || s.start_s < 0.0 ||
        !(s.end_s > s.start_s)) {
      throw InputError("simulate: " + segment_place(phones, i) +
                       ": times must be finite with 0 ≤ start < end");
    }
    if (i > 0 && s.start_s < phones[i - 1].end_s - 1e-9) {
      throw InputError("simulate: " + segment_place(phones, i) + " starts before " +
                       segment_place(phones, i - 1) + " ends (sorted, non-overlapping " +
                       "segments expected)");
    }
    if (table.resolve(s.label) < 0) {
      throw InputError(unknown_phone_message(s.label) + " at " + segment_place(phones, i));
    }
  }
}

void check_layout(const CoilLayout& layout) {
  const std::size_t n = layout.names.size();
  if (n == 0) {
    throw InputError("simulate: the coil layout has no coils");
  }
  if (layout.rest.size() != n || layout.roles.size() != n) {
    throw InputError("simulate: the coil layout has " + std::to_string(n) + " names but " +
                     std::to_string(layout.rest.size()) + " rest positions and " +
                     std::to_string(layout.roles.size()) + " roles (equal counts expected)");
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (layout.names[i].empty()) {
      throw InputError("simulate: coil " + std::to_string(i) + " has an empty name");
    }
    if (!seen.insert(layout.names[i]).second) {
      throw InputError("simulate: coil name '" + layout.names[i] + "' appears twice");
    }
    if (!layout.rest[i].allFinite()) {
      throw InputError("simulate: coil '" + layout.names[i] + "' has a non-finite rest position");
    }
    const int role = static_cast<int>(layout.roles[i]);
    if (role < 0 || role >= kRoleCount) {
      throw InputError("simulate: coil '" + layout.names[i] + "' has an invalid role " +
                       std::to_string(role));
    }
  }
  if (!layout.jaw_pivot.allFinite()) {
    throw InputError("simulate: the jaw pivot is not finite");
  }
}

void check_range(const char* what, double value, double lo, double hi, const char* unit) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream s;
    s << "simulate: " << what << " is " << value << " " << unit << "; expected a value in ["
      << lo << ", " << hi << "] " << unit;
    throw InputError(s.str());
  }
}

void check_options(const SimulateOptions& o, const CoilLayout& layout) {
  check_range("sample_rate_hz", o.sample_rate_hz, 1.0, 10000.0, "Hz");
  check_range("noise_sigma_m", o.noise_sigma_m, 0.0, 0.01, "m");
  check_range("anticipation_s", o.anticipation_s, 0.0, 0.1, "s");
  check_range("coarticulation", o.coarticulation, 0.0, 1.0, "");
  check_range("rms_base", o.rms_base, 0.0, 1e6, "");
  check_range("head_motion.max_rotation_deg", o.head_motion.max_rotation_deg, 0.0, 10.0, "deg");
  check_range("head_motion.max_translation_m", o.head_motion.max_translation_m, 0.0, 0.02, "m");
  if (!o.head_motion.centre.allFinite()) {
    throw InputError("simulate: head_motion.centre is not finite");
  }
  const DropoutOptions& d = o.dropouts;
  check_range("dropouts.rate_per_s", d.rate_per_s, 0.0, 100.0, "1/s");
  if (d.rate_per_s > 0.0) {
    check_range("dropouts.min_length_s", d.min_length_s, 1e-9, 60.0, "s");
    check_range("dropouts.max_length_s", d.max_length_s, d.min_length_s, 60.0, "s");
  }
  for (const auto& name : d.channels) {
    if (std::find(layout.names.begin(), layout.names.end(), name) == layout.names.end()) {
      std::string list;
      for (const auto& n : layout.names) {
        list += (list.empty() ? "" : ", ") + n;
      }
      throw InputError("simulate: dropouts.channels names '" + name +
                       "', which is not a coil of the layout (" + list + ")");
    }
  }
}

Interval make_interval(const std::string& phone, double start, double end,
                       const Posture& posture, const Row& style) {
  Interval iv;
  iv.phone = phone;
  iv.start = start;
  iv.end = end;
  iv.own = posture;
  iv.dominance = style.dominance;
  iv.stiffness = style.stiffness;
  return iv;
}

std::vector<Interval> build_plan(const std::vector<PhoneSegment>& phones,
                                 const SimulateOptions& options) {
  const Table& table = Table::get();
  const Row& pause = kRows[table.index.at("_")];
  std::vector<Interval> plan;
  plan.reserve(phones.size() * 5 / 4 + 2);
  double t = 0.0;
  for (const PhoneSegment& s : phones) {
    if (s.start_s > t + 1e-9) {  // unlabelled time is silence
      plan.push_back(make_interval("_", t, s.start_s, to_si(pause.value), pause));
    }
    const int r = table.resolve(s.label);
    const Row& row = kRows[r];
    const double start = std::max(s.start_s, t);
    if (const auto d = table.diphthong.find(row.name); d != table.diphthong.end()) {
      const double mid = 0.5 * (start + s.end_s);
      plan.push_back(make_interval(s.label, start, mid, to_si(kRows[d->second.first].value), row));
      plan.push_back(
          make_interval(s.label, mid, s.end_s, to_si(kRows[d->second.second].value), row));
    } else {
      plan.push_back(make_interval(s.label, start, s.end_s, to_si(row.value), row));
    }
    t = s.end_s;
  }
  // Coarticulation: blend each group's target with the neighbours' by dominance.
  const double c = options.coarticulation;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    for (int k = 0; k < kParamCount; ++k) {
      const int g = kParamGroup[k];
      const auto ks = static_cast<std::size_t>(k);
      const double di = dominance_of(plan[i].dominance, g);
      double num = di * plan[i].own[ks];
      double den = di;
      for (const std::size_t j : {i - 1, i + 1}) {
        if (j < plan.size()) {  // i - 1 wraps to a huge value at i = 0
          const double dj = c * dominance_of(plan[j].dominance, g);
          num += dj * plan[j].own[ks];
          den += dj;
        }
      }
      plan[i].target[ks] = num / den;
    }
  }
  // Anticipation: every boundary moves earlier (clamped at 0); the last end stays.
  const double lead = options.anticipation_s;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (i > 0) {
      plan[i].start = std::max(0.0, plan[i].start - lead);
    }
    if (i + 1 < plan.size()) {
      plan[i].end = std::max(0.0, plan[i].end - lead);
    }
  }
  return plan;
}

// ---------------------------------------------------------------------------------------
// Geometry.

struct Geometry {
  const CoilLayout& layout;
  std::vector<int> chain;       // midline tongue coils, root → tip by rest x
  std::vector<int> nearest;     // per coil: chain position nearest in rest x (lateral coils)
  std::vector<double> tilt;     // per lateral coil: outward tilt angle (rad), signed

  explicit Geometry(const CoilLayout& l) : layout(l) {
    const std::size_t n = l.names.size();
    for (std::size_t i = 0; i < n; ++i) {
      const CoilRole r = l.roles[i];
      if (r == CoilRole::tongue_root || r == CoilRole::tongue_back || r == CoilRole::tongue_mid ||
          r == CoilRole::tongue_tip) {
        chain.push_back(int(i));
      }
    }
    std::sort(chain.begin(), chain.end(),
              [&](int a, int b) {
                return l.rest[std::size_t(a)].x() < l.rest[std::size_t(b)].x();
              });
    nearest.assign(n, -1);
    tilt.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const CoilRole r = l.roles[i];
      const bool lateral = r == CoilRole::tongue_mid_left || r == CoilRole::tongue_mid_right ||
                           r == CoilRole::tongue_blade_left || r == CoilRole::tongue_blade_right;
      if (!lateral || chain.empty()) {
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < chain.size(); ++k) {
        const double dx = std::abs(l.rest[std::size_t(chain[k])].x() - l.rest[i].x());
        if (dx < best) {
          best = dx;
          nearest[i] = int(k);
        }
      }
      // The tongue surface curves down toward the margins: tilt the normal outward.
      const bool left = r == CoilRole::tongue_mid_left || r == CoilRole::tongue_blade_left;
      tilt[i] = (left ? -20.0 : 20.0) * kDeg;
    }
  }

  // Coil positions (model frame, no head motion) for posture x.
  void positions(const Posture& x, std::vector<Eigen::Vector3d>& out) const {
    const double c = std::cos(x[kJaw]);
    const double s = std::sin(x[kJaw]);
    const Eigen::Vector3d& pv = layout.jaw_pivot;
    const std::size_t n = layout.names.size();
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const CoilRole role = layout.roles[i];
      Eigen::Vector3d q = layout.rest[i];
      if (role != CoilRole::jaw && role != CoilRole::reference) {
        q += role_displacement(role, x);
      }
      if (is_jaw_carried(role)) {
        const Eigen::Vector3d r = q - pv;
        q = pv + Eigen::Vector3d(c * r.x() + s * r.z(), r.y(), -s * r.x() + c * r.z());
      }
      out[i] = q;
    }
  }

  // Unit orientation vectors for the positions p (model frame) at jaw angle theta.
  void orientations(const std::vector<Eigen::Vector3d>& p, double theta,
                    std::vector<Eigen::Vector3d>& out,
                    std::vector<Eigen::Vector3d>& tangents) const {
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    const Eigen::Vector3d jaw_up(s, 0.0, c);
    const Eigen::Vector3d jaw_forward(c, 0.0, -s);
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const std::size_t n = layout.names.size();
    out.resize(n);
    tangents.resize(chain.size());
    for (std::size_t k = 0; k < chain.size(); ++k) {
      Eigen::Vector3d t = Eigen::Vector3d(c, 0.0, -s);
      if (chain.size() >= 2) {
        const std::size_t a = k == 0 ? 0 : k - 1;
        const std::size_t b = k + 1 < chain.size() ? k + 1 : k;
        t = p[std::size_t(chain[b])] - p[std::size_t(chain[a])];
      }
      Eigen::Vector3d normal = t.cross(y);  // forward × left = up
      const double len = normal.norm();
      if (len > 1e-9) {
        normal /= len;
        tangents[k] = y.cross(normal);
      } else {
        normal = jaw_up;
        tangents[k] = jaw_forward;
      }
      out[std::size_t(chain[k])] = normal;
    }
    for (std::size_t i = 0; i < n; ++i) {
      switch (layout.roles[i]) {
      case CoilRole::tongue_root:
      case CoilRole::tongue_back:
      case CoilRole::tongue_mid:
      case CoilRole::tongue_tip:
        break;  // set above
      case CoilRole::tongue_mid_left:
      case CoilRole::tongue_mid_right:
      case CoilRole::tongue_blade_left:
      case CoilRole::tongue_blade_right:
        if (nearest[i] >= 0) {
          const Eigen::Vector3d& nn = out[std::size_t(chain[std::size_t(nearest[i])])];
          const Eigen::Vector3d& t = tangents[std::size_t(nearest[i])];
          out[i] = nn * std::cos(tilt[i]) + t.cross(nn) * std::sin(tilt[i]);
        } else {
          out[i] = jaw_up;
        }
        break;
      case CoilRole::jaw:
      case CoilRole::lower_lip:
        out[i] = jaw_forward;
        break;
      case CoilRole::upper_lip:
        out[i] = Eigen::Vector3d::UnitX();
        break;
      case CoilRole::reference:
        if (std::abs(layout.rest[i].y()) > 0.02) {
          out[i] = Eigen::Vector3d(0.0, layout.rest[i].y() > 0 ? 1.0 : -1.0, 0.0);
        } else {
          out[i] = Eigen::Vector3d::UnitX();
        }
        break;
      }
    }
  }
};

// Slow rigid head motion: per component two sinusoids, bounded so that the rotation angle
// and translation length stay under the requested maxima.
class HeadMotion {
public:
  HeadMotion(const HeadMotionOptions& o, std::uint64_t seed) : centre_(o.centre) {
    Rng rng(seed, kHeadStream);
    const double rot = o.max_rotation_deg * kDeg / std::sqrt(3.0);
    const double tr = o.max_translation_m / std::sqrt(3.0);
    for (int k = 0; k < 6; ++k) {
      const double bound = k < 3 ? rot : tr;
      const double w = rng.uniform(0.3, 0.7);
      Component& cpt = comp_[std::size_t(k)];
      cpt.amp = {bound * w, bound * (1.0 - w)};
      cpt.freq = {2.0 * kPi * rng.uniform(0.03, 0.10), 2.0 * kPi * rng.uniform(0.10, 0.25)};
      cpt.phase = {rng.uniform(0.0, 2.0 * kPi), rng.uniform(0.0, 2.0 * kPi)};
    }
  }
  void at(double t, Eigen::Matrix3d& rotation, Eigen::Vector3d& translation) const {
    Eigen::Vector3d r, tr;
    for (int k = 0; k < 6; ++k) {
      const Component& c = comp_[std::size_t(k)];
      const double v = c.amp[0] * std::sin(c.freq[0] * t + c.phase[0]) +
                       c.amp[1] * std::sin(c.freq[1] * t + c.phase[1]);
      (k < 3 ? r : tr)[k % 3] = v;
    }
    const double angle = r.norm();
    rotation = Eigen::Matrix3d::Identity();
    if (angle > 0.0) {
      const Eigen::Vector3d a = r / angle;
      Eigen::Matrix3d K;
      K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
      rotation += std::sin(angle) * K + (1.0 - std::cos(angle)) * K * K;
    }
    // p ↦ R (p − c) + c + t  ==  R p + (c − R c + t)
    translation = centre_ - rotation * centre_ + tr;
  }

private:
  struct Component {
    std::array<double, 2> amp, freq, phase;
  };
  std::array<Component, 6> comp_;
  Eigen::Vector3d centre_;
};

// Critically damped second-order step of length h for all parameters.
void advance(Posture& x, Posture& v, const Interval& iv, double h) {
  for (int k = 0; k < kParamCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double w = kGroupOmega[kParamGroup[k]] * iv.stiffness;
    const double e = x[ks] - iv.target[ks];
    const double E = std::exp(-w * h);
    const double wh = w * h;
    x[ks] = iv.target[ks] + E * (e * (1.0 + wh) + v[ks] * h);
    v[ks] = E * (v[ks] * (1.0 - wh) - w * w * h * e);
  }
}

// The same step with the 2×2 transition matrix precomputed for a fixed h.
struct Transition {
  std::array<double, kParamCount> a{}, b{}, c{}, d{};  // [e v]' = [a b; c d] [e v]
  void set(const Interval& iv, double h) {
    for (int k = 0; k < kParamCount; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const double w = kGroupOmega[kParamGroup[k]] * iv.stiffness;
      const double E = std::exp(-w * h);
      a[ks] = E * (1.0 + w * h);
      b[ks] = E * h;
      c[ks] = -E * w * w * h;
      d[ks] = E * (1.0 - w * h);
    }
  }
  void apply(Posture& x, Posture& v, const Posture& u) const {
    for (std::size_t k = 0; k < kParamCount; ++k) {
      const double e = x[k] - u[k];
      const double vk = v[k];
      x[k] = u[k] + a[k] * e + b[k] * vk;
      v[k] = c[k] * e + d[k] * vk;
    }
  }
};

std::string join_labels(const std::vector<PhoneSegment>& phones) {
  std::string s;
  s.reserve(phones.size() * 3);
  for (const auto& p : phones) {
    if (!s.empty()) {
      s += ' ';
    }
    s += p.label;
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// Built-in corpus: Harvard sentences (IEEE 1969), lists 1 and 2, transcribed with
// espeak-ng 1.51 en-us (pauses removed).

struct Sentence {
  const char* text;
  const char* phones;
};
const Sentence kSentences[] = {
    {"The birch canoe slid on the smooth planks.",
     "D @2 b 3: tS k @ n u: s l I d O2 n D @2 s m u: D p l a N k s"},
    {"Glue the sheet to the dark blue background.",
     "g l u: D @2 S i: t t @ D @2 d A@ k b l u: b a k g r aU n d"},
    {"It's easy to tell the depth of a well.",
     "I t s i: z i t @ t E l D @2 d E p T @ v @ w E l"},
    {"These days a chicken leg is a rare dish.",
     "D i: z d eI z a# tS I k I n l E g I z a# r e@ d I S"},
    {"Rice is often served in round bowls.",
     "r aI s I z O2 f @ n s 3: v d I n r aU n d b oU l z"},
    {"The juice of lemons makes fine punch.",
     "D @2 dZ u: s V v l E m @ n z m eI k s f aI n p V n tS"},
    {"The box was thrown beside the parked truck.",
     "D @2 b 0 k s w V z T r oU n b I# s aI d D @2 p A@ k t t r V k"},
    {"The hogs were fed chopped corn and garbage.",
     "D @2 h 0 g z w 3: f E d tS 0 p t k O@ n a n d g A@ b I2 dZ"},
    {"Four hours of steady work faced us.",
     "f o@ r aU 3 z V v s t E d i w 3: k f eI s d V s"},
    {"A large size in stockings is hard to sell.",
     "a# l A@ dZ s aI z I n s t 0 k I N z I z h A@ d t @ s E l"},
    {"The boy was there when the sun rose.",
     "D @2 b OI w V z D e@ w E n D @2 s V n r oU z"},
    {"A rod is used to catch pink salmon.",
     "a# r 0 d I z j u: z d t @ k a tS p I N k s a m @ n"},
    {"The source of the huge river is the clear spring.",
     "D @2 s o@ s V v D @2 h j u: dZ r I v 3 r- I z D @2 k l i@3 s p r I N"},
    {"Kick the ball straight and follow through.",
     "k I k D @2 b O: l s t r eI t a n d f 0 l oU T r u:"},
    {"Help the woman get back to her feet.",
     "h E l p D @2 w U m @ n g E t b a k t @ h 3: f i: t"},
    {"A pot of tea helps to pass the evening.",
     "a# p 0 t V v t i: h E l p s t @ p aa s D I2 ; i: v n I N"},
    {"Smoky fires lack flame and heat.",
     "s m oU k i f aI3 z l a k f l eI m a n d h i: t"},
    {"The soft cushion broke the man's fall.",
     "D @2 s O2 f t k U S @ n b r oU k D @2 m a n z f O: l"},
    {"The salt breeze came across from the sea.",
     "D @2 s O2 l t b r i: z k eI m @ k r 0 s f r V m D @2 s i:"},
    {"The girl at the booth sold fifty bonds.",
     "D @2 g 3: l a t D @2 b u: T s oU l d f I f t i b 0 n d z"},
};

std::vector<std::string> split_spaces(const char* s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) {
    out.push_back(w);
  }
  return out;
}

} // namespace

// -----------------------------------------------------------------------------------------

std::string_view to_string(CoilRole role) {
  switch (role) {
  case CoilRole::tongue_root: return "tongue_root";
  case CoilRole::tongue_back: return "tongue_back";
  case CoilRole::tongue_mid: return "tongue_mid";
  case CoilRole::tongue_tip: return "tongue_tip";
  case CoilRole::tongue_mid_left: return "tongue_mid_left";
  case CoilRole::tongue_mid_right: return "tongue_mid_right";
  case CoilRole::tongue_blade_left: return "tongue_blade_left";
  case CoilRole::tongue_blade_right: return "tongue_blade_right";
  case CoilRole::jaw: return "jaw";
  case CoilRole::upper_lip: return "upper_lip";
  case CoilRole::lower_lip: return "lower_lip";
  case CoilRole::reference: return "reference";
  }
  return "unknown";
}

bool is_tongue_role(CoilRole role) {
  return static_cast<int>(role) >= 0 && static_cast<int>(role) < kTongueRoleCount;
}

namespace {
const std::pair<const char*, CoilRole> kStandardNames[] = {
    {"TRoot", CoilRole::tongue_root},
    {"TBackC", CoilRole::tongue_back},
    {"TMidC", CoilRole::tongue_mid},
    {"TTipC", CoilRole::tongue_tip},
    {"TMidL", CoilRole::tongue_mid_left},
    {"TMidR", CoilRole::tongue_mid_right},
    {"TBladeL", CoilRole::tongue_blade_left},
    {"TBladeR", CoilRole::tongue_blade_right},
    {"Jaw", CoilRole::jaw},
    {"ULip", CoilRole::upper_lip},
    {"LLip", CoilRole::lower_lip},
    {"RefNasion", CoilRole::reference},
    {"RefLeftMastoid", CoilRole::reference},
    {"RefRightMastoid", CoilRole::reference},
};
} // namespace

CoilRole coil_role_from_name(std::string_view name) {
  std::string list;
  for (const auto& [n, role] : kStandardNames) {
    if (name == n) {
      return role;
    }
    list += (list.empty() ? "" : ", ") + std::string(n);
  }
  throw InputError("simulate: coil name '" + std::string(name) +
                   "' has no standard role (known names: " + list + ")");
}

CoilLayout make_coil_layout(std::vector<std::string> names, std::vector<Eigen::Vector3d> rest) {
  if (names.size() != rest.size()) {
    throw InputError("make_coil_layout: " + std::to_string(names.size()) + " names but " +
                     std::to_string(rest.size()) + " rest positions (equal counts expected)");
  }
  CoilLayout layout;
  layout.roles.reserve(names.size());
  for (const auto& n : names) {
    layout.roles.push_back(coil_role_from_name(n));
  }
  layout.names = std::move(names);
  layout.rest = std::move(rest);
  return layout;
}

CoilLayout standard_coil_layout(const StandardLayoutOptions& options) {
  std::vector<std::string> names = {"TRoot", "TBackC", "TMidC",   "TTipC",   "TMidL",
                                    "TMidR", "TBladeL", "TBladeR", "Jaw"};
  std::vector<Eigen::Vector3d> rest = {
      {-0.075, 0.0, -0.040},  {-0.055, 0.0, -0.016},  {-0.035, 0.0, -0.010},
      {-0.008, 0.0, -0.012},  {-0.035, 0.018, -0.014}, {-0.035, -0.018, -0.014},
      {-0.018, 0.012, -0.014}, {-0.018, -0.012, -0.014}, {-0.001, 0.0, -0.012}};
  if (options.with_lips) {
    names.insert(names.end(), {"ULip", "LLip"});
    rest.insert(rest.end(), {Eigen::Vector3d(0.013, 0.0, 0.006),
                             Eigen::Vector3d(0.011, 0.0, -0.019)});
  }
  if (options.with_references) {
    names.insert(names.end(), {"RefNasion", "RefLeftMastoid", "RefRightMastoid"});
    rest.insert(rest.end(), {Eigen::Vector3d(0.010, 0.0, 0.080),
                             Eigen::Vector3d(-0.090, 0.070, 0.0),
                             Eigen::Vector3d(-0.090, -0.070, 0.0)});
  }
  return make_coil_layout(std::move(names), std::move(rest));
}

bool is_known_phone(std::string_view phone) { return Table::get().resolve(phone) >= 0; }

PhoneTarget phone_target(std::string_view phone) {
  const Table& table = Table::get();
  const int r = table.resolve(phone);
  if (r < 0) {
    throw InputError(unknown_phone_message(phone));
  }
  const Row& row = kRows[r];
  PhoneTarget t;
  t.phone = row.name;
  t.description = row.description;
  t.is_pause = row.kind == Kind::pause;
  t.dominance = row.dominance;
  t.stiffness_scale = row.stiffness;
  if (const auto d = table.diphthong.find(row.name); d != table.diphthong.end()) {
    t.target = to_public(to_si(kRows[d->second.first].value));
    t.offglide = to_public(to_si(kRows[d->second.second].value));
  } else {
    t.target = to_public(to_si(row.value));
  }
  return t;
}

std::vector<std::string> known_phones() {
  std::vector<std::string> out;
  for (const Row& r : kRows) {
    out.emplace_back(r.name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<PlannedTarget> plan_targets(const std::vector<PhoneSegment>& phones,
                                        const CoilLayout& layout,
                                        const SimulateOptions& options) {
  check_phones(phones);
  check_layout(layout);
  check_options(options, layout);
  const std::vector<Interval> plan = build_plan(phones, options);
  const Geometry geometry(layout);
  std::vector<PlannedTarget> out;
  out.reserve(plan.size());
  for (const Interval& iv : plan) {
    PlannedTarget p;
    p.phone = iv.phone;
    p.start_s = iv.start;
    p.end_s = iv.end;
    geometry.positions(iv.target, p.coil_target);
    out.push_back(std::move(p));
  }
  return out;
}

ema::Recording simulate(const std::vector<PhoneSegment>& phones, const CoilLayout& layout,
                   const SimulateOptions& options) {
  check_phones(phones);
  check_layout(layout);
  check_options(options, layout);

  const double fs = options.sample_rate_hz;
  const double total_s = phones.back().end_s;
  const auto num_frames = static_cast<std::int64_t>(std::llround(total_s * fs));
  if (num_frames < 1) {
    throw InputError("simulate: the phones last " + std::to_string(total_s) +
                     " s, shorter than one frame at " + std::to_string(fs) + " Hz");
  }
  const std::vector<Interval> plan = build_plan(phones, options);
  const Geometry geometry(layout);
  const int nc = static_cast<int>(layout.names.size());

  ema::Recording rec(layout.names, num_frames, fs);
  rec.set_quality_kind(ema::QualityKind::rms);
  if (options.with_orientation) {
    rec.enable_orientation();
  }

  // Start at rest on the target of the interval containing t = 0.
  std::size_t iv = 0;
  while (iv + 1 < plan.size() && plan[iv].end <= 0.0) {
    ++iv;
  }
  Posture x = plan[iv].target;
  Posture v{};
  const double dt = 1.0 / fs;
  Transition step;
  step.set(plan[iv], dt);
  double t_state = 0.0;

  const bool has_noise = options.noise_sigma_m > 0.0;
  const bool has_head = options.head_motion.enabled && (options.head_motion.max_rotation_deg > 0 ||
                                                        options.head_motion.max_translation_m > 0);
  Rng noise(options.seed, kNoiseStream);
  Rng rms_rng(options.seed, kRmsStream);
  const HeadMotion head(options.head_motion, options.seed);
  Eigen::Matrix3d head_r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d head_t = Eigen::Vector3d::Zero();
  const double sigma = options.noise_sigma_m;
  const double rms_base = options.rms_base;

  std::vector<Eigen::Vector3d> pos, ori, tangents;
  for (std::int64_t f = 0; f < num_frames; ++f) {
    const double t = double(f) * dt;
    // Cross every interval boundary between the previous frame and this one exactly.
    bool switched = false;
    while (iv + 1 < plan.size() && plan[iv].end < t) {
      advance(x, v, plan[iv], plan[iv].end - t_state);
      t_state = plan[iv].end;
      ++iv;
      switched = true;
    }
    const double h = t - t_state;
    if (switched || std::abs(h - dt) > 1e-12) {
      if (h > 0.0) {
        advance(x, v, plan[iv], h);
      }
      if (switched) {
        step.set(plan[iv], dt);
      }
    } else {
      step.apply(x, v, plan[iv].target);
    }
    t_state = t;

    geometry.positions(x, pos);
    if (options.with_orientation) {
      geometry.orientations(pos, x[kJaw], ori, tangents);
    }
    if (has_head) {
      head.at(t, head_r, head_t);
    }
    for (int c = 0; c < nc; ++c) {
      Eigen::Vector3d p = pos[std::size_t(c)];
      if (has_head) {
        p = head_r * p + head_t;
      }
      if (has_noise) {
        p.x() += sigma * noise.normal();
        p.y() += sigma * noise.normal();
        p.z() += sigma * noise.normal();
      }
      rec.position(f, c) = p;
      if (options.with_orientation) {
        rec.orientation(f, c) = has_head ? Eigen::Vector3d(head_r * ori[std::size_t(c)])
                                         : ori[std::size_t(c)];
      }
      rec.quality(f, c) = static_cast<float>(rms_base * (1.0 + 0.3 * std::abs(rms_rng.normal())));
      rec.set_valid(f, c, true);
    }
  }

  // Dropouts: a Poisson process of gaps per listed coil; gaps never overlap.
  std::int64_t dropout_count = 0;
  if (options.dropouts.rate_per_s > 0.0) {
    const DropoutOptions& d = options.dropouts;
    std::vector<int> channels;
    if (d.channels.empty()) {
      for (int c = 0; c < nc; ++c) {
        if (is_tongue_role(layout.roles[std::size_t(c)])) {
          channels.push_back(c);
        }
      }
    } else {
      for (const auto& name : d.channels) {
        channels.push_back(rec.channel_index(name));
      }
    }
    Rng rng(options.seed, kDropoutStream);
    const std::int64_t min_len = std::max<std::int64_t>(1, std::llround(d.min_length_s * fs));
    const std::int64_t max_len = std::max(min_len, std::int64_t(std::llround(d.max_length_s * fs)));
    for (const int c : channels) {
      std::int64_t f0 = std::llround(rng.exponential(d.rate_per_s) * fs);
      while (f0 < num_frames) {
        const std::int64_t len =
            min_len + static_cast<std::int64_t>(rng.uniform() * double(max_len - min_len + 1));
        const std::int64_t f1 = std::min(num_frames, f0 + std::min(len, max_len));
        for (std::int64_t f = f0; f < f1; ++f) {
          rec.position(f, c) = Eigen::Vector3d::Constant(kNaN);
          if (options.with_orientation) {
            rec.orientation(f, c) = Eigen::Vector3d::Constant(kNaN);
          }
          rec.quality(f, c) = kDropoutRms;
          rec.set_valid(f, c, false);
        }
        ++dropout_count;
        // At least one valid frame separates two gaps, so each gap keeps its drawn length.
        f0 = f1 + std::max<std::int64_t>(1, std::llround(rng.exponential(d.rate_per_s) * fs));
      }
    }
  }

  auto& meta = rec.metadata();
  meta["simulated"] = "true";
  meta["simulator"] = kSimulatorName;
  meta["seed"] = std::to_string(options.seed);
  meta["phones"] = join_labels(phones);
  meta["source_unit"] = "m";
  meta["frame"] = "model (metres; x anterior, y left, z up; origin upper incisor tip)";
  {
    std::ostringstream s;
    s << options.noise_sigma_m;
    meta["noise_sigma_m"] = s.str();
  }
  meta["head_motion"] = has_head ? "true" : "false";
  meta["dropouts"] = std::to_string(dropout_count);
  return rec;
}

std::vector<PhoneSegment> corpus_phones(const CorpusOptions& o) {
  auto check = [](const char* what, double value, double lo, double hi, const char* unit) {
    if (!(value >= lo && value <= hi)) {
      std::ostringstream s;
      s << "corpus_phones: " << what << " is " << value << " " << unit
        << "; expected a value in [" << lo << ", " << hi << "] " << unit;
      throw InputError(s.str());
    }
  };
  check("duration_s", o.duration_s, 1e-3, 86400.0, "s");
  check("rate", o.rate, 0.5, 2.0, "");
  check("pause_min_s", o.pause_min_s, 0.01, 10.0, "s");
  check("pause_max_s", o.pause_max_s, o.pause_min_s, 10.0, "s");
  check("duration_jitter", o.duration_jitter, 0.0, 0.5, "");

  const Table& table = Table::get();
  Rng rng(o.seed, kCorpusStream);
  std::vector<PhoneSegment> out;
  out.reserve(static_cast<std::size_t>(o.duration_s * 12.0) + 4);
  double t = 0.0;
  bool done = false;
  // Appends a segment, cutting it at duration_s; sets `done` once the corpus is full.
  auto push = [&](const std::string& phone, double length) {
    double end = t + length;
    if (end >= o.duration_s) {
      end = o.duration_s;
      done = true;
      if (end - t < 1e-3 && !out.empty()) {  // too short to keep: extend the previous one
        out.back().end_s = end;
        t = end;
        return;
      }
    }
    out.push_back({t, end, phone});
    t = end;
  };
  push("_", rng.uniform(o.pause_min_s, o.pause_max_s));
  // Split the sentences once; the loop then only draws durations.
  std::vector<std::vector<std::string>> sentences;
  for (const auto& sentence : kSentences) {
    sentences.push_back(split_spaces(sentence.phones));
  }
  std::size_t s = 0;
  while (!done) {
    const std::vector<std::string>& phones = sentences[s];
    s = (s + 1) % sentences.size();
    for (std::size_t i = 0; i < phones.size() && !done; ++i) {
      const Row& row = kRows[table.resolve(phones[i])];
      double ms = row.duration_ms;
      if (i + 3 >= phones.size()) {
        ms *= 1.4;  // phrase-final lengthening
      }
      const double jitter = std::clamp(std::exp(o.duration_jitter * rng.normal()), 0.5, 2.0);
      push(phones[i], std::max(0.02, ms * 1e-3 * jitter / o.rate));
    }
    if (!done) {
      push("_", rng.uniform(o.pause_min_s, o.pause_max_s));
    }
  }
  return out;
}

const std::vector<std::string>& builtin_sentences() {
  static const std::vector<std::string> list = [] {
    std::vector<std::string> v;
    for (const auto& s : kSentences) {
      v.emplace_back(s.text);
    }
    return v;
  }();
  return list;
}

} // namespace artimate::synth
