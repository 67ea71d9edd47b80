#pragma once
/// \file
/// \brief Phonetic segmentation: labelled time intervals and points in named tiers, read from
/// and written to Xwaves/ESPS `.lab`, HTK `.lab`, MOCHA `.lab` and Praat TextGrid files.
///
/// Times are seconds on the recording's clock (the audio's time axis). Labels are UTF-8 and
/// kept byte for byte (IPA such as "ʃ", "aː", "ə" included). Readers parse bytes in memory
/// and name `file` in their errors; writers return bytes, and `write_segmentation` writes
/// them atomically.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace artimate::ema {

/// \brief One labelled interval [start_s, end_s] in seconds, or a point (start_s == end_s).
struct Segment {
  double start_s = 0.0; ///< start time, seconds
  double end_s = 0.0;   ///< end time, seconds (== start_s for points)
  std::string label;    ///< UTF-8, may be empty
};

/// \brief A named sequence of segments (an interval tier) or of points (a point tier,
/// Praat's TextTier, where every item has start_s == end_s).
struct Tier {
  std::string name;
  bool is_interval = true;    ///< false for a point tier
  std::vector<Segment> items; ///< sorted by time, non-overlapping (see validate())

  /// \brief Index of the item covering time `t` (seconds), or nullopt.
  ///
  /// Interval tiers: the interval with start_s <= t < end_s (half-open, so a shared boundary
  /// belongs to the later interval); t equal to the end of the last interval belongs to that
  /// interval. Zero-length intervals are never returned. Point tiers: the point at exactly t.
  /// \pre items sorted and non-overlapping (validate()); O(log n).
  std::optional<std::size_t> index_at(double t) const;
  /// \brief The item covering `t` (see index_at()), or nullptr.
  const Segment* segment_at(double t) const;
};

/// \brief All tiers of one utterance.
struct Segmentation {
  std::vector<Tier> tiers;
  /// Time domain in seconds (TextGrid xmin/xmax). Set by the TextGrid reader; when unset
  /// the TextGrid writer uses min(0, earliest start) and the latest end.
  std::optional<double> start_s;
  std::optional<double> end_s;
  /// Xwaves header lines before "#" as (key, value) in file order, e.g. ("separator", ";"),
  /// ("nfields", "1"). Written back by the Xwaves writer; ignored by the other formats.
  std::vector<std::pair<std::string, std::string>> xwaves_header;

  /// First tier with this exact name, or nullptr.
  const Tier* find_tier(std::string_view name) const;
  Tier* find_tier(std::string_view name);
  /// First tier with this exact name. \throws InputError listing the tier names.
  const Tier& tier(std::string_view name) const;
  std::vector<std::string> tier_names() const;
};

bool operator==(const Segment& a, const Segment& b);
bool operator!=(const Segment& a, const Segment& b);
bool operator==(const Tier& a, const Tier& b);
bool operator!=(const Tier& a, const Tier& b);
bool operator==(const Segmentation& a, const Segmentation& b);
bool operator!=(const Segmentation& a, const Segmentation& b);

/// \brief Checks one tier: finite times, start_s <= end_s, points have start_s == end_s,
/// items sorted by start and non-overlapping (an item may start where the previous ends;
/// points may share a time), labels and name valid UTF-8.
/// \throws InputError naming the tier, the item index and the offending times.
void validate(const Tier& tier);
/// \brief Checks every tier (see above), and that the domain, when set, is finite,
/// ordered and contains every item.
/// \throws InputError naming the tier and item.
void validate(const Segmentation& segmentation);

/// \brief The segmentation file formats.
enum class SegmentationFormat {
  xwaves_lab,     ///< Xwaves/ESPS: header, "#", then "end_time colour label" lines
  htk_lab,        ///< HTK: "start end label" with integer times in 100 ns units
  mocha_lab,      ///< MOCHA-TIMIT: "start end label" with times in seconds
  textgrid_long,  ///< Praat TextGrid, (long) text form: "xmin = 0" ...
  textgrid_short, ///< Praat TextGrid, short text form: bare values
  mview_trans,    ///< MVIEW/USC-TIMIT .trans: CSV start,end,phone,word,sentence,num (read)
};

/// "xwaves", "htk", "mocha", "textgrid", "textgrid-short", "trans".
std::string to_string(SegmentationFormat format);
/// Parses the names above (also "lab" → xwaves, "textgrid-long" → textgrid_long).
/// \throws InputError listing the accepted names.
SegmentationFormat parse_segmentation_format(std::string_view name);

struct SegmentationReadOptions {
  /// Force a format instead of detecting it; also the override between HTK (100 ns) and
  /// MOCHA (seconds) when the times alone cannot tell them apart.
  std::optional<SegmentationFormat> format;
  /// Name of the tier read from the one-tier formats (the .lab flavours).
  std::string tier_name = "phones";
  /// Use the file name's stem ("artimate-test") as tier name instead of `tier_name`.
  bool tier_name_from_file = false;
};

struct SegmentationWriteOptions {
  /// Format to write; when unset, write_segmentation() picks it from the extension:
  /// ".TextGrid" → textgrid_long, ".lab" → xwaves_lab.
  std::optional<SegmentationFormat> format;
  /// Tier written to the one-tier formats; may be unset only when there is exactly one tier.
  std::optional<std::string> tier;
  /// Xwaves colour written on every line (26 as in the files Artimate ships).
  int xwaves_colour = 26;
};

/// \brief Detects the format from content, with the extension as tie-break.
///
/// A file opening with `File type = "ooTextFile"` and class "TextGrid" is a TextGrid (long
/// or short by its first value line); a file with a line "#" is Xwaves; a file whose first
/// line starts with two numbers is HTK when every time is an integer and the largest is at
/// least 10000 (1 ms in 100 ns units), MOCHA when a time has a decimal point or exponent.
/// Other content is Xwaves when the extension is ".lab" (so that the missing "#" is
/// reported); a ".TextGrid" file must open like a TextGrid.
/// \throws FormatError when the text is not UTF-8 (or UTF-16 with a byte-order mark), is
/// empty, matches no format, or has only small integer times (HTK/MOCHA ambiguous: set
/// SegmentationReadOptions::format).
SegmentationFormat detect_segmentation_format(std::string_view bytes,
                                              const std::filesystem::path& file);

/// \brief Reads a segmentation file.
/// \throws IoError if the file cannot be read, FormatError (file and line) if its content is
/// malformed: not UTF-8, empty, non-numeric or backwards times, no "#" in an Xwaves file,
/// TextGrid counts that do not match, unterminated strings.
Segmentation read_segmentation(const std::filesystem::path& file,
                               const SegmentationReadOptions& options = {});

/// \brief The same on bytes in memory; `file` is only used in messages and for the tier name.
Segmentation read_segmentation_bytes(std::string_view bytes, const std::filesystem::path& file,
                                     const SegmentationReadOptions& options = {});

/// \brief Serialises a segmentation in the given format (UTF-8, LF line ends);
/// `options.format` is not consulted here, `format` decides.
/// \throws InputError when validate() fails, when a one-tier format gets several tiers and
/// no SegmentationWriteOptions::tier (or an unknown one), or when a label cannot be carried
/// by the format (line breaks in .lab labels; white space in HTK labels; leading or
/// trailing white space in Xwaves/MOCHA labels).
std::string write_segmentation_bytes(const Segmentation& segmentation, SegmentationFormat format,
                                     const SegmentationWriteOptions& options = {});

/// \brief Writes a segmentation atomically (temporary file + rename); nothing is written when
/// it throws.
/// \throws InputError as write_segmentation_bytes(), or when the format is unset and the
/// extension is neither ".lab" nor ".TextGrid"; IoError on operating-system failure.
void write_segmentation(const Segmentation& segmentation, const std::filesystem::path& file,
                        const SegmentationWriteOptions& options = {});

// ---- Per-format readers and writers --------------------------------------------------

/// \brief MVIEW / USC-TIMIT .trans (ema/segmentation_trans.cpp): one CSV row per phone,
/// `start,end,phone,word,sentence,num` with times in seconds (an optional header row starting
/// "start" is skipped; the sentence may contain commas, the last field is num). Three tiers:
/// "phones" (one interval per row), "words" (consecutive rows with the same word and num
/// merged; rows without a word left out) and "sentences" (consecutive rows with the same
/// sentence merged). Fewer than 6 fields leave the later tiers without those rows.
/// \throws FormatError at the line: fewer than 3 fields, non-numeric or backwards times, a
/// row starting before the previous one ends.
Segmentation read_mview_trans(std::string_view bytes, const std::filesystem::path& file,
                              const SegmentationReadOptions& options = {});
// Readers take the raw bytes (UTF-8, or UTF-16 with a byte-order mark) and build one fresh
// Segmentation; writers validate first and return UTF-8 bytes.

/// \brief Xwaves/ESPS .lab (ema/segmentation_lab.cpp).
///
/// Header lines ("key value") up to a line "#" are kept in xwaves_header. Each later line is
/// "end_time colour label": the segment starts at the previous line's end time, the first at
/// 0. The label is the rest of the line after the colour (inner spaces kept, outer white space
/// trimmed, may be empty; with nfields > 1 the separator-joined fields stay one label).
/// Blank lines are skipped. Equal successive times give zero-length segments.
/// \throws FormatError at the line: no "#" line, non-numeric time or colour, time before the
/// previous one.
Segmentation read_xwaves_lab(std::string_view bytes, const std::filesystem::path& file,
                             const SegmentationReadOptions& options = {});
/// Header from xwaves_header (default "separator ;" and "nfields 1"), "#", then
/// "\t<end> <colour>\t<label>" lines, times with 6 decimals when that reads back exactly
/// (else the shortest exact text). Gaps (and a first start after 0) become empty-label
/// segments, since the format stores end times only; point tiers write each point's time.
std::string write_xwaves_lab(const Segmentation& segmentation,
                             const SegmentationWriteOptions& options = {});

/// \brief HTK .lab: "start end label [score ...]" with integer times in 100 ns units.
/// Extra columns (scores, higher-level labels) are ignored; a line "start end" has an empty
/// label; reading stops at a "///" line (only the first alternative transcription is read).
/// \throws FormatError at the line: non-integer times, end before start, start before the
/// previous end.
Segmentation read_htk_lab(std::string_view bytes, const std::filesystem::path& file,
                          const SegmentationReadOptions& options = {});
/// Times rounded to the nearest 100 ns.
std::string write_htk_lab(const Segmentation& segmentation,
                          const SegmentationWriteOptions& options = {});

/// \brief MOCHA .lab: "start end label" with times in seconds; the label is the rest of
/// the line (inner spaces kept, may be empty).
/// \throws FormatError at the line: non-numeric times, end before start, start before the
/// previous end.
Segmentation read_mocha_lab(std::string_view bytes, const std::filesystem::path& file,
                            const SegmentationReadOptions& options = {});
/// Times as for write_xwaves_lab(), which always carry a '.', so detection reads them back
/// as MOCHA.
std::string write_mocha_lab(const Segmentation& segmentation,
                            const SegmentationWriteOptions& options = {});

/// \brief Praat TextGrid in the long or the short text form (ema/segmentation_textgrid.cpp).
///
/// Follows Praat's rules: the data are the free-standing numbers, "texts" (a doubled ""
/// inside stands for one ", line breaks allowed) and <flags>; "!" starts a comment to the
/// end of the line; in the long form the words before values ("xmin =", "intervals [1]:")
/// are skipped. Stricter than Praat where it finds errors: a value after "=" must be a
/// number or text, and the short form may hold nothing but values. IntervalTier and
/// TextTier are read with their names; tier domains are not kept; the grid's domain is
/// widened to cover every item.
/// \throws FormatError at the line: counts ("size") that do not match the items, values of
/// the wrong kind, unterminated texts, intervals with xmin > xmax, times going backwards.
/// `options` is accepted for symmetry; tier names come from the file.
Segmentation read_textgrid(std::string_view bytes, const std::filesystem::path& file,
                           const SegmentationReadOptions& options = {});
/// \brief TextGrid bytes (UTF-8, no byte-order mark) in Praat's layout for the long form,
/// or the short form when `short_form`. Interval tiers must tile the grid's domain in Praat,
/// so gaps, and the stretches before the first and after the last interval, are written as
/// empty intervals (an empty interval tier becomes one empty interval).
std::string write_textgrid(const Segmentation& segmentation, bool short_form = false);

namespace detail {
// Shared by ema/segmentation*.cpp; not a stable API.

/// Decodes a label file to UTF-8: strips a UTF-8 byte-order mark, converts UTF-16 (LE or BE,
/// with a byte-order mark), rejects invalid UTF-8 and NUL bytes with FormatError naming the
/// line and the byte offset in `bytes`.
std::string decode_segmentation_text(std::string_view bytes, const std::filesystem::path& file);
/// Seconds as text: "%.6f" when it reads back to the same double, else the shortest text
/// that does.
std::string format_label_time(double seconds);
/// Shortest text that reads back to the same double.
std::string format_shortest(double value);
/// The tier a one-tier format writes (see SegmentationWriteOptions::tier).
const Tier& select_tier_for_writing(const Segmentation& segmentation,
                                    const SegmentationWriteOptions& options,
                                    std::string_view format_name);
/// The tier name a one-tier reader uses for `file`.
std::string single_tier_name(const std::filesystem::path& file,
                             const SegmentationReadOptions& options);

} // namespace detail

} // namespace artimate::ema
