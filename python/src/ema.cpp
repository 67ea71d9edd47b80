// EMA recordings and segmentations: ema::Recording as `artimate.Recording` with NumPy
// properties in millimetres, the format-detecting reader, the writers, and the
// segmentation readers.
#include "common.h"

#include "core/units.h"
#include "ema/read.h"
#include "ema/recording.h"
#include "ema/segmentation.h"
#include "ema/write.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <limits>

namespace artimate::python {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string quality_name(ema::QualityKind kind) {
  switch (kind) {
  case ema::QualityKind::none:
    return "none";
  case ema::QualityKind::rms:
    return "rms";
  case ema::QualityKind::ndi_status:
    return "ndi_status";
  }
  return "none";
}

ema::QualityKind parse_quality(const std::string& name) {
  if (name == "none") {
    return ema::QualityKind::none;
  }
  if (name == "rms") {
    return ema::QualityKind::rms;
  }
  if (name == "ndi_status") {
    return ema::QualityKind::ndi_status;
  }
  bad_argument("quality_kind", "'" + name + "' is not one of 'none', 'rms', 'ndi_status'");
}

/// frames × channels × 3 of `values` (3 × N, frame-major), scaled, NaN where invalid.
py::array_t<double> sample_array(const ema::Recording& rec, const double* values, double scale) {
  const py::ssize_t F = rec.num_frames(), C = rec.num_channels();
  py::array_t<double> out({F, C, py::ssize_t(3)});
  double* o = out.mutable_data();
  const std::uint8_t* valid = rec.valid_mask().data();
  const std::size_t n = static_cast<std::size_t>(F * C);
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < n; ++i) {
      if (valid[i]) {
        o[3 * i] = values[3 * i] * scale;
        o[3 * i + 1] = values[3 * i + 1] * scale;
        o[3 * i + 2] = values[3 * i + 2] * scale;
      } else {
        o[3 * i] = o[3 * i + 1] = o[3 * i + 2] = kNaN;
      }
    }
  }
  return out;
}

using Samples = py::array_t<double, py::array::c_style | py::array::forcecast>;

void check_samples(const Samples& a, const char* argument, py::ssize_t channels) {
  if (a.ndim() != 3 || a.shape(2) != 3) {
    bad_argument(argument, "expected an array of shape (frames, channels, 3), got " +
                               std::to_string(a.ndim()) + " dimensions" +
                               (a.ndim() == 3 ? " with last size " + std::to_string(a.shape(2)) : ""));
  }
  if (a.shape(1) != channels) {
    bad_argument(argument, "has " + std::to_string(a.shape(1)) + " channels but " +
                               std::to_string(channels) + " names were given");
  }
}

ema::Recording make_recording(std::vector<std::string> names, const Samples& positions,
                              double rate_hz, std::optional<Samples> orientations,
                              double start_time_s, std::map<std::string, std::string> metadata,
                              std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> quality,
                              const std::string& quality_kind) {
  const py::ssize_t C = static_cast<py::ssize_t>(names.size());
  check_samples(positions, "positions", C);
  const py::ssize_t F = positions.shape(0);
  if (orientations) {
    check_samples(*orientations, "orientations", C);
    if (orientations->shape(0) != F) {
      bad_argument("orientations", "has " + std::to_string(orientations->shape(0)) +
                                       " frames, positions " + std::to_string(F));
    }
  }
  const ema::QualityKind kind = parse_quality(quality_kind);
  if (quality) {
    if (quality->ndim() != 2 || quality->shape(0) != F || quality->shape(1) != C) {
      bad_argument("quality", "expected shape (frames, channels) = (" + std::to_string(F) + ", " +
                                  std::to_string(C) + ")");
    }
    if (kind == ema::QualityKind::none) {
      bad_argument("quality_kind", "is 'none' but quality values were given");
    }
  }
  if (!std::isfinite(start_time_s)) {
    bad_argument("start_time_s", "must be finite");
  }
  ema::RecordingParts parts;
  parts.orientation = orientations.has_value();
  parts.quality = quality ? kind : ema::QualityKind::none;
  ema::Recording rec(std::move(names), F, rate_hz, parts);
  rec.set_time_origin_s(start_time_s);
  const double* p = positions.data();
  for (py::ssize_t f = 0; f < F; ++f) {
    for (int c = 0; c < rec.num_channels(); ++c) {
      const double* s = p + 3 * (f * C + c);
      const Eigen::Vector3d v(s[0], s[1], s[2]);
      const bool ok = v.allFinite();
      rec.position(f, c) = ok ? Eigen::Vector3d(mm_to_m(v[0]), mm_to_m(v[1]), mm_to_m(v[2]))
                              : Eigen::Vector3d::Constant(kNaN);
      rec.set_valid(f, c, ok);
      if (orientations) {
        const double* o = orientations->data() + 3 * (f * C + c);
        rec.orientation(f, c) = Eigen::Vector3d(o[0], o[1], o[2]);
      }
      if (quality) {
        rec.quality(f, c) = static_cast<float>(quality->at(f, c));
      }
    }
  }
  rec.metadata() = std::move(metadata);
  return rec;
}

py::list segments_of(const ema::Tier& tier) {
  py::list out;
  for (const auto& s : tier.items) {
    out.append(py::make_tuple(s.start_s, s.end_s, s.label));
  }
  return out;
}

} // namespace

void bind_ema(py::module_& m) {
  py::class_<ema::Recording>(m, "Recording", R"doc(
An EMA recording: channels (coils) × frames of positions, optional orientations and
quality values, a validity mask, a sample rate and the file's metadata.

Array properties are computed from the C++ recording on each access (new arrays):
positions in millimetres with NaN where a sample is missing, in the device frame as read.

Build one from arrays with ``Recording(names, positions, rate_hz, ...)``; positions with
a NaN coordinate become missing samples.)doc")
      .def(py::init(&make_recording), py::arg("names"), py::arg("positions"), py::arg("rate_hz"),
           py::kw_only(), py::arg("orientations") = py::none(), py::arg("start_time_s") = 0.0,
           py::arg("metadata") = std::map<std::string, std::string>{},
           py::arg("quality") = py::none(), py::arg("quality_kind") = "rms",
           R"doc(
Builds a recording.

names: channel (coil) names, one per channel.
positions: (frames, channels, 3) float, millimetres; NaN marks a missing sample.
rate_hz: sample rate, Hz (> 0).
orientations: (frames, channels, 3) unit vectors, or None.
start_time_s: time of frame 0, seconds.
metadata: str → str, kept with the recording (some writers store it).
quality: (frames, channels) quality values (Carstens RMS or NDI status) or None.
quality_kind: 'rms' or 'ndi_status' (what quality holds).)doc")
      .def_property_readonly(
          "positions",
          [](const ema::Recording& r) { return sample_array(r, r.positions().data(), 1e3); },
          "(frames, channels, 3) float64, millimetres, NaN where missing (a new array).")
      .def_property_readonly(
          "orientations",
          [](const ema::Recording& r) -> py::object {
            if (!r.has_orientation()) {
              return py::none();
            }
            return sample_array(r, r.orientations().data(), 1.0);
          },
          "(frames, channels, 3) float64 unit vectors (NaN where missing), or None.")
      .def_property_readonly(
          "valid",
          [](const ema::Recording& r) {
            py::array_t<bool> out({py::ssize_t(r.num_frames()), py::ssize_t(r.num_channels())});
            const auto mask = r.valid_mask();
            bool* o = out.mutable_data();
            for (Eigen::Index i = 0; i < mask.size(); ++i) {
              o[i] = mask[i] != 0;
            }
            return out;
          },
          "(frames, channels) bool: True where the sample is valid.")
      .def_property_readonly(
          "quality",
          [](const ema::Recording& r) -> py::object {
            if (r.quality_kind() == ema::QualityKind::none) {
              return py::none();
            }
            py::array_t<double> out({py::ssize_t(r.num_frames()), py::ssize_t(r.num_channels())});
            const auto q = r.qualities();
            double* o = out.mutable_data();
            for (Eigen::Index i = 0; i < q.size(); ++i) {
              o[i] = q[i];
            }
            return std::move(out);
          },
          "(frames, channels) float64 quality values (see quality_kind), or None.")
      .def_property_readonly(
          "quality_kind", [](const ema::Recording& r) { return quality_name(r.quality_kind()); },
          "'none', 'rms' (Carstens RMS, device units) or 'ndi_status' (55 valid, 119 missing).")
      .def_property_readonly(
          "times",
          [](const ema::Recording& r) {
            py::array_t<double> out(py::ssize_t(r.num_frames()));
            double* o = out.mutable_data();
            for (std::int64_t f = 0; f < r.num_frames(); ++f) {
              o[f] = r.time_s(f);
            }
            return out;
          },
          "(frames,) float64: time of each frame, seconds (start_time_s + f / rate_hz).")
      .def_property_readonly("rate_hz", &ema::Recording::sample_rate_hz, "Sample rate, Hz.")
      .def_property_readonly("start_time_s", &ema::Recording::time_origin_s,
                             "Time of frame 0, seconds.")
      .def_property_readonly("duration_s", &ema::Recording::duration_s,
                             "frames / rate_hz, seconds.")
      .def_property_readonly("names", &ema::Recording::channel_names, "Channel (coil) names.")
      .def_property_readonly(
          "metadata",
          [](const ema::Recording& r) { return r.metadata(); },
          "dict str → str: the file's header keys and 'format', 'layout', 'source_unit', ... "
          "(a copy).")
      .def_property_readonly("num_frames", &ema::Recording::num_frames)
      .def_property_readonly("num_channels", &ema::Recording::num_channels)
      .def("__len__", &ema::Recording::num_frames)
      .def("__repr__", [](const ema::Recording& r) {
        const auto it = r.metadata().find("format");
        return "<artimate.Recording " + std::to_string(r.num_channels()) + " channels × " +
               std::to_string(r.num_frames()) + " frames at " + py::repr(py::float_(r.sample_rate_hz())).cast<std::string>() +
               " Hz" + (it != r.metadata().end() ? ", format " + it->second : "") + ">";
      });

  m.def(
      "read_ema",
      [](const fs::path& path, std::optional<std::string> format, int ag500_channels,
         double ag500_rate_hz) {
        ema::ReadOptions options;
        if (format) {
          options.format = ema::parse_format(*format);
        }
        options.ag500.num_channels = ag500_channels;
        options.ag500.sample_rate_hz = ag500_rate_hz;
        py::gil_scoped_release release;
        return ema::read_recording(path, options);
      },
      py::arg("path"), py::kw_only(), py::arg("format") = py::none(),
      py::arg("ag500_channels") = 12, py::arg("ag500_rate_hz") = 200.0,
      R"doc(
Reads an EMA recording, its format detected from the content (Carstens AG500/AG501 .pos,
EST track, NDI Wave TSV, CSV/TSV table, MVIEW .mat).

format: force a format ('ag500', 'ag501', 'est', 'ndi', 'csv') instead of detecting it.
ag500_channels, ag500_rate_hz: layout of headerless AG500 files.
Raises FormatError (with file, line or byte_offset) for malformed content, IoError when the
file cannot be read.)doc");

  m.def(
      "write_ema",
      [](const ema::Recording& rec, const fs::path& path, std::optional<std::string> format,
         bool binary, bool little_endian) {
        ema::WriteOptions options;
        if (format) {
          options.format = ema::parse_format(*format);
        }
        options.est.binary = binary;
        options.est.little_endian = little_endian;
        py::gil_scoped_release release;
        ema::write_recording(rec, path, options);
      },
      py::arg("recording"), py::arg("path"), py::kw_only(), py::arg("format") = py::none(),
      py::arg("binary") = true, py::arg("little_endian") = true,
      R"doc(
Writes a recording atomically (nothing is left at path on failure). The format comes from
the extension (.pos → AG501, .ema/.est/.trk → EST, .csv/.tsv → table) unless given.
binary, little_endian: EST data type and byte order.)doc");

  m.def(
      "read_segmentation",
      [](const fs::path& path, std::optional<std::string> tier, bool all_tiers,
         std::optional<std::string> format) -> py::object {
        ema::SegmentationReadOptions options;
        if (format) {
          options.format = ema::parse_segmentation_format(*format);
        }
        ema::Segmentation s;
        {
          py::gil_scoped_release release;
          s = ema::read_segmentation(path, options);
        }
        if (all_tiers) {
          py::dict out;
          for (const auto& t : s.tiers) {
            out[py::str(t.name)] = segments_of(t);
          }
          return std::move(out);
        }
        if (tier) {
          return segments_of(s.tier(*tier));
        }
        if (s.tiers.empty()) {
          return py::list();
        }
        return segments_of(s.tiers.front());
      },
      py::arg("path"), py::kw_only(), py::arg("tier") = py::none(), py::arg("all_tiers") = false,
      py::arg("format") = py::none(),
      R"doc(
Reads a segmentation (Xwaves/HTK/MOCHA .lab, Praat TextGrid, MVIEW .trans) as a list of
(start_s, end_s, label) tuples, seconds on the recording's clock.

tier: the tier to return (default: the first; .lab files have one, 'phones').
all_tiers: return {tier name: [(start_s, end_s, label), ...]} instead.
format: force 'xwaves', 'htk', 'mocha', 'textgrid', 'textgrid-short'.)doc");
}

} // namespace artimate::python
