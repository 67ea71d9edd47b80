// `artimate ema info|convert|plot`: thin wrappers over ema/ and viz/ — parse, call, print.
#include "apps/cli.h"
#include "apps/commands.h"

#include "core/error.h"
#include "core/units.h"
#include "ema/channel_map.h"
#include "ema/filter.h"
#include "ema/head_correct.h"
#include "ema/preprocess.h"
#include "pipeline/reports.h"
#include "ema/read.h"
#include "ema/repair.h"
#include "ema/segmentation.h"
#include "ema/write.h"
#include "viz/plot.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace artimate::cli {

namespace {

using nlohmann::json;

// ---- Options shared by the subcommands that read an EMA file ----------------------------

struct InputOptions {
  std::string file;
  std::string format;     ///< empty: detect from content
  std::string names;      ///< names file
  std::string sensor_map; ///< sensor-map CSV
  int ag500_channels = 12;
  double ag500_rate_hz = 200.0;
};

// Format names are checked while parsing so that a typo is a usage error (exit 2).
std::string check_format_name(const std::string& name) {
  return parse_error_of([](const std::string& n) { ema::parse_format(n); }, name);
}

void add_input_options(CLI::App* cmd, InputOptions& o) {
  cmd->add_option("--format", o.format,
                  "Input format instead of detecting it: ag500, ag501, est, ndi, csv")
      ->check(CLI::Validator(check_format_name, "FORMAT", "format"));
  auto* names = cmd->add_option("--names", o.names,
                                "Channel names: one per line, or 'index name' lines");
  auto* map = cmd->add_option("--sensor-map", o.sensor_map,
                              "Channel names from a sensor-map CSV (channel, sensor_location)");
  names->excludes(map);
  cmd->add_option("--ag500-channels", o.ag500_channels,
                  "Channels per frame of a headerless AG500 .pos")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--ag500-rate", o.ag500_rate_hz, "Sample rate of a headerless AG500 .pos, Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

ema::Recording load_recording(const InputOptions& o) {
  ema::ReadOptions read;
  if (!o.format.empty()) {
    read.format = ema::parse_format(o.format);
  }
  read.ag500.num_channels = o.ag500_channels;
  read.ag500.sample_rate_hz = o.ag500_rate_hz;
  ema::Recording rec = ema::read_recording(o.file, read);
  if (!o.names.empty()) {
    rec = ema::apply_channel_map(rec, ema::read_names_file(o.names));
  } else if (!o.sensor_map.empty()) {
    rec = ema::apply_channel_map(rec, ema::read_sensor_map_csv(o.sensor_map));
  }
  return rec;
}

std::string metadata_or(const ema::Recording& rec, const std::string& key,
                        const std::string& fallback) {
  const auto it = rec.metadata().find(key);
  return it == rec.metadata().end() ? fallback : it->second;
}

const char* quality_name(ema::QualityKind kind) {
  switch (kind) {
  case ema::QualityKind::rms: return "rms";
  case ema::QualityKind::ndi_status: return "ndi_status";
  case ema::QualityKind::none: break;
  }
  return "none";
}

std::string rate_text(double hz) {
  std::ostringstream s;
  s << hz;
  return s.str();
}

// ---- ema info ----------------------------------------------------------------------------

struct InfoOptions {
  InputOptions input;
  bool json = false;
  std::optional<double> max_rms;
};

struct ChannelSummary {
  std::string name;
  std::array<double, 3> min_mm{};
  std::array<double, 3> max_mm{};
  std::int64_t valid = 0;
  std::int64_t bad = 0;
  double bad_percent = 0.0;
};

// Bad samples are the ones the validity mask marks invalid: readers already mark NaN
// positions, dropped coils and NDI status codes; --max-rms adds mark_bad_samples' RMS check.
// (mark_bad_samples is not run unconditionally: it also rejects NaN orientations, which
// files without orientation data, e.g. AG501 written from a table, carry on every sample.)
struct BadSummary {
  std::int64_t invalid = 0;
  bool rms_checked = false;
};

ema::Recording apply_rms_check(const ema::Recording& rec, std::optional<double> max_rms,
                               BadSummary& summary) {
  if (!max_rms) {
    return rec;
  }
  ema::BadSampleOptions options;
  options.max_rms = max_rms;
  options.check_ndi_status = false; // the NDI reader has applied the status already
  ema::BadSampleReport report = ema::mark_bad_samples(rec, options);
  summary.rms_checked = report.rms_checked;
  return std::move(report.recording);
}

std::vector<ChannelSummary> summarise(const ema::Recording& rec, BadSummary& bad) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ChannelSummary> out;
  bad.invalid = 0;
  for (int c = 0; c < rec.num_channels(); ++c) {
    ChannelSummary s;
    s.name = rec.channel_names()[static_cast<std::size_t>(c)];
    s.min_mm.fill(std::numeric_limits<double>::infinity());
    s.max_mm.fill(-std::numeric_limits<double>::infinity());
    for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
      const Eigen::Vector3d& p = rec.position(f, c);
      if (!rec.is_valid(f, c) || !p.allFinite()) {
        ++s.bad;
        continue;
      }
      ++s.valid;
      for (int a = 0; a < 3; ++a) {
        s.min_mm[a] = std::min(s.min_mm[a], m_to_mm(p[a]));
        s.max_mm[a] = std::max(s.max_mm[a], m_to_mm(p[a]));
      }
    }
    if (s.valid == 0) {
      s.min_mm.fill(nan);
      s.max_mm.fill(nan);
    }
    s.bad_percent = rec.num_frames() > 0 ? 100.0 * double(s.bad) / double(rec.num_frames()) : 0.0;
    bad.invalid += s.bad;
    out.push_back(s);
  }
  return out;
}

json info_json(const ema::Recording& rec, const std::vector<ChannelSummary>& channels,
               const BadSummary& bad, const std::string& file) {
  json j;
  j["file"] = file;
  j["format"] = metadata_or(rec, "format", "");
  j["layout"] = metadata_or(rec, "layout", "");
  j["num_channels"] = rec.num_channels();
  j["num_frames"] = rec.num_frames();
  j["sample_rate_hz"] = rec.sample_rate_hz();
  j["time_origin_s"] = rec.time_origin_s();
  j["duration_s"] = rec.duration_s();
  j["has_orientation"] = rec.has_orientation();
  j["quality"] = quality_name(rec.quality_kind());
  j["bad_samples"] = bad.invalid;
  j["rms_checked"] = bad.rms_checked;
  j["metadata"] = json::object();
  for (const auto& [key, value] : rec.metadata()) {
    j["metadata"][key] = value;
  }
  j["channels"] = json::array();
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const ChannelSummary& s = channels[c];
    json ch;
    ch["index"] = c;
    ch["name"] = s.name;
    ch["valid_samples"] = s.valid;
    ch["bad_samples"] = s.bad;
    ch["bad_percent"] = s.bad_percent;
    // NaN (no valid sample) becomes null in nlohmann's output.
    ch["range_mm"] = {{"x", {s.min_mm[0], s.max_mm[0]}},
                      {"y", {s.min_mm[1], s.max_mm[1]}},
                      {"z", {s.min_mm[2], s.max_mm[2]}}};
    j["channels"].push_back(ch);
  }
  return j;
}

void print_table(std::ostream& out, const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows,
                 const std::vector<bool>& right_align) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    width[i] = header[i].size();
    for (const auto& row : rows) {
      width[i] = std::max(width[i], row[i].size());
    }
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text = " ";
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string pad(width[i] - cells[i].size(), ' ');
      text += "  ";
      text += right_align[i] ? pad + cells[i] : cells[i] + pad;
    }
    while (!text.empty() && text.back() == ' ') {
      text.pop_back();
    }
    out << text << '\n';
  };
  line(header);
  for (const auto& row : rows) {
    line(row);
  }
}

void print_info(std::ostream& out, const ema::Recording& rec,
                const std::vector<ChannelSummary>& channels, const BadSummary& bad,
                const std::string& file) {
  const std::string layout = metadata_or(rec, "layout", "");
  out << file << '\n';
  out << "  format       " << metadata_or(rec, "format", "?")
      << (layout.empty() ? "" : " (layout " + layout + ")") << '\n';
  out << "  channels     " << rec.num_channels() << '\n';
  out << "  rate         " << rate_text(rec.sample_rate_hz()) << " Hz\n";
  out << "  frames       " << rec.num_frames() << '\n';
  out << "  duration     " << fixed(rec.duration_s(), 3) << " s (from "
      << fixed(rec.time_origin_s(), 3) << " s)\n";
  out << "  orientation  " << (rec.has_orientation() ? "yes" : "no") << '\n';
  out << "  quality      " << quality_name(rec.quality_kind())
      << (bad.rms_checked ? " (RMS checked)" : "") << '\n';
  const std::int64_t samples = rec.num_frames() * rec.num_channels();
  out << "  bad samples  " << bad.invalid << " of " << samples << " ("
      << fixed(samples > 0 ? 100.0 * double(bad.invalid) / double(samples) : 0.0, 1)
      << "%)\n";
  if (!rec.metadata().empty()) {
    out << "  metadata\n";
    for (const auto& [key, value] : rec.metadata()) {
      out << "    " << key << " = " << value << '\n';
    }
  }
  out << '\n';
  std::vector<std::vector<std::string>> rows;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const ChannelSummary& s = channels[c];
    std::vector<std::string> row{std::to_string(c + 1), s.name};
    for (int a = 0; a < 3; ++a) {
      row.push_back(fixed(s.min_mm[a], 2));
      row.push_back(fixed(s.max_mm[a], 2));
    }
    row.push_back(fixed(s.bad_percent, 1));
    rows.push_back(row);
  }
  print_table(out,
              {"#", "name", "x min", "x max", "y min", "y max", "z min", "z max", "bad %"},
              rows, {true, false, true, true, true, true, true, true, true});
  out << "  (positions in mm, over valid samples)\n";
}

int run_info(const InfoOptions& o, const Context& context) {
  (void)context;
  BadSummary bad;
  const ema::Recording rec = apply_rms_check(load_recording(o.input), o.max_rms, bad);
  const std::vector<ChannelSummary> channels = summarise(rec, bad);
  if (o.json) {
    std::cout << info_json(rec, channels, bad, o.input.file).dump(2) << '\n';
  } else {
    print_info(std::cout, rec, channels, bad, o.input.file);
  }
  return kExitSuccess;
}

// ---- ema convert -------------------------------------------------------------------------

struct ConvertOptions {
  InputOptions input;
  std::string out;
  std::string output_format;
  bool est_ascii = false;
  bool big_endian = false;
  std::string head_correct; ///< comma-separated reference coils
  std::optional<std::int64_t> reference_frame;
  bool repair = false;
  double max_gap_ms = 50.0;
  std::optional<double> max_rms;
  std::optional<double> smooth_hz;
  std::optional<double> resample_hz;
  bool force = false;
  bool json = false;
};

std::string gap_summary(const std::vector<ema::Gap>& gaps) {
  // Unrepaired gaps by reason, e.g. "2 too_long, 1 at_start".
  std::map<std::string, int> reasons;
  for (const auto& g : gaps) {
    if (!g.is_repaired()) {
      ++reasons[ema::to_string(g.status)];
    }
  }
  std::string text;
  for (const auto& [reason, count] : reasons) {
    text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + reason;
  }
  return text;
}

int run_convert(const ConvertOptions& o, const Context& context) {
  const GlobalOptions& g = context.globals;
  // Cheap command-line checks first: nothing is read when the output cannot be written.
  ema::WriteOptions write;
  write.format = o.output_format.empty() ? ema::format_from_extension(o.out)
                                         : ema::parse_format(o.output_format);
  if ((o.est_ascii || o.big_endian) && *write.format != ema::Format::est_track) {
    throw UsageError("--est-ascii and --big-endian apply to EST output only (writing " +
                     ema::to_string(*write.format) + ")");
  }
  write.est.binary = !o.est_ascii;
  write.est.little_endian = !o.big_endian;
  std::vector<std::string> references;
  if (!o.head_correct.empty()) {
    references = split_list(o.head_correct, "--head-correct");
    if (references.size() < 3) {
      throw UsageError("--head-correct: needs at least 3 reference coils, got " +
                       std::to_string(references.size()) + " ('" + o.head_correct + "')");
    }
  }
  check_output_path(o.out, o.force);

  ProgressBar progress(g);
  json report;
  report["input"] = o.input.file;
  report["output"] = o.out;

  progress.update("reading", 0.0);
  ema::Recording rec = load_recording(o.input);
  report["format_in"] = metadata_or(rec, "format", "");
  report["num_channels"] = rec.num_channels();
  report["num_frames_in"] = rec.num_frames();
  report["sample_rate_hz_in"] = rec.sample_rate_hz();
  std::vector<std::string> notes;
  notes.push_back("read " + o.input.file + ": " + metadata_or(rec, "format", "?") + ", " +
                  std::to_string(rec.num_channels()) + " channels x " +
                  std::to_string(rec.num_frames()) + " frames at " +
                  rate_text(rec.sample_rate_hz()) + " Hz");

  progress.update("preprocessing", 0.15);
  // The chain `artimate compile` runs (ema/preprocess.h), each step as asked.
  ema::PreprocessOptions pre;
  pre.bad_samples.reset();
  if (o.max_rms) {
    pre.bad_samples = ema::BadSampleOptions{};
    pre.bad_samples->max_rms = o.max_rms;
    pre.bad_samples->check_ndi_status = false; // the NDI reader has applied the status already
  }
  pre.repair.reset();
  if (o.repair) {
    pre.repair = ema::RepairOptions{};
    pre.repair->interpolate = true;
    pre.repair->max_gap_s = o.max_gap_ms * 1e-3;
  }
  pre.reference_coils = references;
  if (o.reference_frame) {
    pre.head.reference = ema::HeadReference::frame;
    pre.head.reference_frame = *o.reference_frame;
  }
  pre.smooth_hz = o.smooth_hz.value_or(0.0);
  if (o.smooth_hz && !(*o.smooth_hz > 0.0)) {
    throw UsageError("--smooth: the cutoff must be > 0 Hz");
  }
  pre.resample_hz = o.resample_hz.value_or(0.0);
  if (o.resample_hz && !(*o.resample_hz > 0.0)) {
    throw UsageError("--resample: the rate must be > 0 Hz");
  }
  BadSummary bad;
  summarise(rec, bad); // invalid as read; with --max-rms, as marked (below)
  ema::PreprocessResult result = ema::preprocess(std::move(rec), pre, [&](std::string_view stage, double f) {
    progress.update(stage, 0.15 + 0.7 * f);
  });
  rec = std::move(result.recording);
  const ema::PreprocessReport& r = result.report;
  report["preprocessing"] = pipeline::to_json(r);
  if (r.bad_samples) {
    bad.invalid = r.bad_samples->invalid;
    bad.rms_checked = r.bad_samples->rms_checked;
  }
  report["bad_samples"] = bad.invalid;
  notes.push_back("bad samples: " + std::to_string(bad.invalid) +
                  (bad.rms_checked ? " (RMS over " + rate_text(*o.max_rms) + " included)" : ""));
  if (r.repair) {
    const ema::RepairCounts& t = r.repair->total;
    std::string note = "repair: " + std::to_string(t.repaired_gaps) + " gaps filled (" +
                       std::to_string(t.repaired_samples) + " samples), " +
                       std::to_string(t.gaps - t.repaired_gaps) + " gaps left (" +
                       std::to_string(t.unrepaired_samples) + " samples";
    const std::string why = gap_summary(r.repair->unrepaired);
    note += why.empty() ? ")" : "; " + why + ")";
    notes.push_back(note);
  }
  if (r.head_correction) {
    const auto& h = *r.head_correction;
    notes.push_back("head correction: " + std::to_string(references.size()) +
                    " reference coils, residual max " + fixed(m_to_mm(h.max_residual_m), 3) +
                    " mm, " + std::to_string(h.frames_without_fit()) + " frames not fitted");
  }
  if (r.smoothing) {
    notes.push_back("smoothing: zero-phase Butterworth order " + std::to_string(r.smoothing->order) +
                    ", cutoff " + rate_text(r.smoothing->cutoff_hz) + " Hz" +
                    (r.smoothing->short_runs == 0 ? "" : ", " + std::to_string(r.smoothing->short_runs) + " short runs"));
  }
  if (r.resampling) {
    const auto& rs = *r.resampling;
    notes.push_back("resampled: " + rate_text(rs.from_hz) + " Hz -> " + rate_text(rs.to_hz) + " Hz, " +
                    std::to_string(rs.num_frames) + " frames" +
                    (rs.anti_alias_cutoff_hz > 0 ? " (anti-alias " + fixed(rs.anti_alias_cutoff_hz, 1) + " Hz)" : ""));
  }

  progress.update("writing", 0.9);
  ema::write_recording(rec, o.out, write);
  progress.update("done", 1.0);
  progress.finish();
  report["format_out"] = ema::to_string(*write.format);
  report["num_frames_out"] = rec.num_frames();
  report["sample_rate_hz_out"] = rec.sample_rate_hz();
  notes.push_back("wrote " + o.out + ": " + ema::to_string(*write.format) + ", " +
                  std::to_string(rec.num_channels()) + " channels x " +
                  std::to_string(rec.num_frames()) + " frames at " +
                  rate_text(rec.sample_rate_hz()) + " Hz");
  if (o.json) {
    std::cout << report.dump(2) << '\n';
  }
  for (const auto& note : notes) {
    print_note(g, note);
  }
  return kExitSuccess;
}

// ---- ema plot ----------------------------------------------------------------------------

struct PlotCommandOptions {
  InputOptions input;
  std::string out;
  std::string channels;
  std::string axes = "x,y,z";
  std::string labels;
  std::string tier;
  std::string title;
  int width = 1200;
  int height = 800;
};

std::string parse_axes_option(const std::string& text) {
  std::string axes;
  for (const std::string& item : split_list(text, "--axes")) {
    if (item != "x" && item != "y" && item != "z") {
      throw UsageError("--axes: unknown axis '" + item + "' (expected x, y, z)");
    }
    if (axes.find(item) != std::string::npos) {
      throw UsageError("--axes: axis '" + item + "' given twice");
    }
    axes += item;
  }
  return axes;
}

int run_plot(const PlotCommandOptions& o, const Context& context) {
  viz::PlotOptions plot;
  plot.axes = parse_axes_option(o.axes);
  if (!o.channels.empty()) {
    plot.channels = split_list(o.channels, "--channels");
  }
  plot.width = o.width;
  plot.height = o.height;
  check_output_path(o.out, true);

  const ema::Recording rec = load_recording(o.input);
  plot.title = o.title.empty() ? std::filesystem::path(o.input.file).filename().string() : o.title;
  std::string tier_note;
  if (!o.labels.empty()) {
    const ema::Segmentation seg = ema::read_segmentation(o.labels);
    const ema::Tier* tier = nullptr;
    if (!o.tier.empty()) {
      tier = &seg.tier(o.tier);
    } else {
      for (const auto& t : seg.tiers) {
        if (t.is_interval) {
          tier = &t;
          break;
        }
      }
      if (tier == nullptr && !seg.tiers.empty()) {
        tier = &seg.tiers.front();
      }
    }
    if (tier != nullptr) {
      for (const auto& s : tier->items) {
        plot.segments.push_back({s.start_s, s.end_s, s.label});
      }
      tier_note = ", tier '" + tier->name + "' (" + std::to_string(tier->items.size()) + " items)";
    }
  }
  viz::plot_trajectories(rec, o.out, plot);
  print_note(context.globals,
             "wrote " + o.out + ": " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                 ", " +
                 std::to_string(plot.channels.empty() ? rec.num_channels()
                                                      : static_cast<int>(plot.channels.size())) +
                 " channels, axes " + plot.axes + tier_note);
  return kExitSuccess;
}

} // namespace

void register_ema_commands(CLI::App& app, Context& context) {
  CLI::App* ema = app.add_subcommand("ema", "EMA recordings: inspect, convert, plot");
  ema->require_subcommand(1);

  // info
  {
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = ema->add_subcommand(
        "info", "Print format, channels, rate, frames, position ranges and bad samples");
    cmd->add_option("FILE", o->input.file, "EMA file (.pos, .ema/.est, .tsv, .csv)")->required();
    add_input_options(cmd, o->input);
    cmd->add_flag("--json", o->json, "Print one JSON object instead of the table");
    cmd->add_option("--max-rms", o->max_rms,
                    "Count samples with Carstens RMS above this value (file units) as bad")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([o, &context] {
      context.set_action([o, &context] { return run_info(*o, context); });
    });
  }

  // convert
  {
    auto o = std::make_shared<ConvertOptions>();
    CLI::App* cmd = ema->add_subcommand(
        "convert", "Convert between EMA formats, optionally repairing, head-correcting, "
                   "smoothing and resampling");
    cmd->add_option("IN", o->input.file, "EMA file to read")->required();
    cmd->add_option("OUT", o->out, "File to write; format from the extension "
                                   "(.pos AG501, .ema/.est/.trk EST, .csv, .tsv)")
        ->required();
    add_input_options(cmd, o->input);
    cmd->add_option("--output-format", o->output_format,
                    "Output format instead of the extension's: ag501, est, csv")
        ->check(CLI::Validator(check_format_name, "FORMAT", "format"));
    auto* ascii = cmd->add_flag("--est-ascii", o->est_ascii, "EST output as ASCII (default binary)");
    cmd->add_flag("--big-endian", o->big_endian, "Binary EST output big-endian (ByteOrder 10)")
        ->excludes(ascii);
    auto* head = cmd->add_option("--head-correct", o->head_correct,
                                 "Remove head motion using these reference coils (REF1,REF2,REF3...)");
    cmd->add_option("--reference-frame", o->reference_frame,
                    "Fit the reference coils to their positions in this frame (0-based) "
                    "instead of their mean")
        ->check(CLI::NonNegativeNumber)
        ->needs(head);
    auto* repair = cmd->add_flag("--repair", o->repair,
                                 "Interpolate gaps of bad samples up to --max-gap");
    cmd->add_option("--max-gap", o->max_gap_ms, "Longest gap --repair fills, milliseconds")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->needs(repair);
    cmd->add_option("--max-rms", o->max_rms,
                    "Mark samples with Carstens RMS above this value (file units) bad")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--smooth", o->smooth_hz,
                    "Zero-phase Butterworth low-pass with this cutoff, Hz")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--resample", o->resample_hz, "Resample to this rate, Hz")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--force", o->force, "Overwrite OUT if it exists");
    cmd->add_flag("--json", o->json, "Print a JSON report of what was done on stdout");
    cmd->callback([o, &context] {
      context.set_action([o, &context] { return run_convert(*o, context); });
    });
  }

  // plot
  {
    auto o = std::make_shared<PlotCommandOptions>();
    CLI::App* cmd = ema->add_subcommand(
        "plot", "Plot trajectories (mm over s) to a PNG, one chart row per axis");
    cmd->add_option("FILE", o->input.file, "EMA file to plot")->required();
    add_input_options(cmd, o->input);
    cmd->add_option("-o,--output", o->out, "PNG file to write")->required();
    cmd->add_option("--channels", o->channels, "Channels to draw, by name (A,B,...); default all");
    cmd->add_option("--axes", o->axes, "Position components, one chart row each")
        ->capture_default_str();
    cmd->add_option("--labels", o->labels,
                    "Segmentation (.lab, .TextGrid) whose boundaries and labels to mark");
    cmd->add_option("--tier", o->tier, "Tier of --labels to use (default: the first interval tier)");
    cmd->add_option("--title", o->title, "Title above the charts (default: the file name)");
    cmd->add_option("--width", o->width, "Image width, pixels")
        ->check(CLI::Range(64, 8192))
        ->capture_default_str();
    cmd->add_option("--height", o->height, "Image height, pixels")
        ->check(CLI::Range(64, 8192))
        ->capture_default_str();
    cmd->callback([o, &context] {
      context.set_action([o, &context] { return run_plot(*o, context); });
    });
  }
}

} // namespace artimate::cli
