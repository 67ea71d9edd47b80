// MVIEW / USC-TIMIT .trans segmentations: CSV rows start,end,phone,word,sentence,num.
#include "ema/segmentation.h"

#include "core/error.h"
#include "core/text.h"

#include <string>
#include <vector>

namespace artimate::ema {

namespace {

struct Row {
  double start = 0.0, end = 0.0;
  std::string phone, word, sentence, num;
};

/// Appends `row`'s interval to `tier`, merging with the last item when `key` equals the
/// last key and the intervals touch.
void add_merged(Tier& tier, std::string& last_key, const std::string& key, const std::string& label,
                const Row& row) {
  if (label.empty()) {
    last_key.clear();
    return;
  }
  if (!tier.items.empty() && key == last_key && tier.items.back().end_s == row.start) {
    tier.items.back().end_s = row.end;
    return;
  }
  tier.items.push_back({row.start, row.end, label});
  last_key = key;
}

/// Splits a CSV row at commas outside double quotes; quoted fields lose their quotes ("" is
/// one quote). Unquoted fields are kept as they are (trimmed later).
std::vector<std::string> split_csv(std::string_view line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"' && trim(out.back()).empty()) {
      out.back().clear();
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

} // namespace

Segmentation read_mview_trans(std::string_view bytes, const std::filesystem::path& file,
                              const SegmentationReadOptions& options) {
  (void)options;
  const std::string text = detail::decode_segmentation_text(bytes, file);
  const auto lines = split_lines(text);
  std::vector<Row> rows;
  std::vector<std::int64_t> row_line;
  bool has_words = false, has_sentences = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::int64_t line_no = static_cast<std::int64_t>(i) + 1;
    const std::string_view line = trim(lines[i]);
    if (line.empty()) {
      continue;
    }
    const std::vector<std::string> fields = split_csv(line);
    if (rows.empty() && fields.size() >= 2 && trim(fields[0]) == "start" && trim(fields[1]) == "end") {
      continue; // header row
    }
    if (fields.size() < 3) {
      throw FormatError::at_line(file, line_no,
                                 "expected 'start,end,phone[,word,sentence,num]', found " +
                                     std::to_string(fields.size()) + " field" +
                                     (fields.size() == 1 ? "" : "s") + ": '" + excerpt(line) + "'");
    }
    Row r;
    const auto start = parse_double(trim(fields[0]));
    const auto end = parse_double(trim(fields[1]));
    if (!start || !end) {
      throw FormatError::at_line(file, line_no,
                                 "start and end must be times in seconds, found '" +
                                     excerpt(trim(fields[0])) + "' and '" + excerpt(trim(fields[1])) + "'");
    }
    r.start = *start;
    r.end = *end;
    if (r.end < r.start) {
      throw FormatError::at_line(file, line_no,
                                 "end " + detail::format_shortest(r.end) + " s is before start " +
                                     detail::format_shortest(r.start) + " s");
    }
    if (!rows.empty() && r.start < rows.back().end) {
      throw FormatError::at_line(file, line_no,
                                 "starts at " + detail::format_shortest(r.start) +
                                     " s, before the previous row ends (" +
                                     detail::format_shortest(rows.back().end) + " s)");
    }
    r.phone = std::string(trim(fields[2]));
    if (fields.size() >= 4) {
      r.word = std::string(trim(fields[3]));
      has_words = true;
    }
    if (fields.size() >= 6) {
      // An unquoted sentence may hold commas: it is everything between word and num.
      r.num = std::string(trim(fields.back()));
      std::string sentence;
      for (std::size_t k = 4; k + 1 < fields.size(); ++k) {
        sentence += (k > 4 ? "," : "") + std::string(fields[k]);
      }
      r.sentence = std::string(trim(sentence));
      has_sentences = true;
    } else if (fields.size() == 5) {
      r.sentence = std::string(trim(fields[4]));
      has_sentences = true;
    }
    rows.push_back(std::move(r));
    row_line.push_back(line_no);
  }
  if (rows.empty()) {
    throw FormatError::at_line(file, 1, "no rows: expected 'start,end,phone,word,sentence,num' lines");
  }
  Segmentation s;
  Tier phones{"phones", true, {}};
  Tier words{"words", true, {}};
  Tier sentences{"sentences", true, {}};
  std::string word_key, sentence_key;
  for (const Row& r : rows) {
    phones.items.push_back({r.start, r.end, r.phone});
    add_merged(words, word_key, r.word + '\x1f' + r.num, r.word, r);
    add_merged(sentences, sentence_key, r.sentence, r.sentence, r);
  }
  s.tiers.push_back(std::move(phones));
  if (has_words) {
    s.tiers.push_back(std::move(words));
  }
  if (has_sentences) {
    s.tiers.push_back(std::move(sentences));
  }
  try {
    validate(s);
  } catch (const InputError& e) {
    throw FormatError(file, e.what());
  }
  return s;
}

} // namespace artimate::ema
