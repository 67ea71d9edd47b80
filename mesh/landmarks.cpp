// Landmark-pair CSV and registration (see mesh/landmarks.h).
#include "mesh/landmarks.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

#include <cmath>
#include <cstdio>
#include <set>

namespace artimate::mesh {

namespace {

/// Column of one coordinate: set 0 = source, 1 = target; axis 0..2.
struct CoordColumn {
  int set = -1;
  int axis = -1;
  std::optional<LengthUnit> unit;
};

/// "source_x", "src_x_mm", "target_z_m", ... → CoordColumn; nullopt if not a coordinate.
std::optional<CoordColumn> parse_coord_header(const std::string& h, const std::filesystem::path& file,
                                              std::int64_t line) {
  CoordColumn c;
  std::string rest;
  for (const auto& [prefix, set] : {std::pair<const char*, int>{"source_", 0}, {"src_", 0},
                                    {"target_", 1}, {"dst_", 1}}) {
    const std::string p(prefix);
    if (h.compare(0, p.size(), p) == 0) {
      c.set = set;
      rest = h.substr(p.size());
      break;
    }
  }
  if (c.set < 0 || rest.empty() || (rest[0] != 'x' && rest[0] != 'y' && rest[0] != 'z')) {
    return std::nullopt;
  }
  c.axis = rest[0] - 'x';
  if (rest.size() > 1) {
    if (rest[1] != '_' || rest.size() == 2) {
      return std::nullopt;
    }
    try {
      c.unit = parse_length_unit(rest.substr(2));
    } catch (const InputError&) {
      throw FormatError::at_line(file, line,
                                 "column '" + h + "': unknown unit suffix (use _m, _cm, _mm)");
    }
  }
  return c;
}

} // namespace

std::vector<LandmarkPair> parse_landmark_pairs_csv(std::string_view text,
                                                   const std::filesystem::path& file,
                                                   const ReadLandmarkPairsOptions& options) {
  if (auto bad = find_invalid_utf8(text)) {
    throw FormatError::at_byte(file, static_cast<std::int64_t>(*bad), "invalid UTF-8");
  }
  text = strip_utf8_bom(text);
  const auto lines = split_lines(text);
  std::size_t i = 0;
  while (i < lines.size() && is_blank_or_comment(lines[i])) {
    ++i;
  }
  const std::string expected =
      "expected columns name,source_x,source_y,source_z,target_x,target_y,target_z[,weight]";
  if (i == lines.size()) {
    throw FormatError(file, "no header row: " + expected);
  }
  const auto header_line = static_cast<std::int64_t>(i + 1);
  const char sep = detect_csv_separator(lines[i]);
  const auto header = split(lines[i], sep);
  int col_name = -1;
  int col_weight = -1;
  int col[2][3] = {{-1, -1, -1}, {-1, -1, -1}};
  std::optional<LengthUnit> unit[2];
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string h = ascii_lower(trim(header[k]));
    const int c = static_cast<int>(k);
    auto set_once = [&](int& slot) {
      if (slot >= 0) {
        throw FormatError::at_line(file, header_line, "column '" + h + "' appears twice");
      }
      slot = c;
    };
    if (h == "name") {
      set_once(col_name);
    } else if (h == "weight") {
      set_once(col_weight);
    } else if (auto cc = parse_coord_header(h, file, header_line)) {
      set_once(col[cc->set][cc->axis]);
      if (cc->unit) {
        if (unit[cc->set] && *unit[cc->set] != *cc->unit) {
          throw FormatError::at_line(file, header_line,
                                     "column '" + h + "': a different unit than the other " +
                                         (cc->set == 0 ? "source" : "target") + " columns");
        }
        unit[cc->set] = cc->unit;
      }
    }
  }
  if (col_name < 0) {
    throw FormatError::at_line(file, header_line, "no 'name' column: " + expected);
  }
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 3; ++a) {
      if (col[s][a] < 0) {
        throw FormatError::at_line(file, header_line,
                                   std::string("no '") + (s == 0 ? "source_" : "target_") +
                                       char('x' + a) + "' column: " + expected);
      }
    }
  }
  double scale[2];
  for (int s = 0; s < 2; ++s) {
    const LengthUnit u = options.unit ? *options.unit : unit[s] ? *unit[s] : LengthUnit::millimetre;
    scale[s] = metres_per(u);
  }

  std::vector<LandmarkPair> pairs;
  std::set<std::string> names;
  for (++i; i < lines.size(); ++i) {
    if (is_blank_or_comment(lines[i])) {
      continue;
    }
    const auto line = static_cast<std::int64_t>(i + 1);
    const auto fields = split(lines[i], sep);
    if (fields.size() != header.size()) {
      throw FormatError::at_line(file, line,
                                 std::to_string(fields.size()) + " fields, expected " +
                                     std::to_string(header.size()) + " as in the header");
    }
    LandmarkPair p;
    p.name = std::string(trim(fields[static_cast<std::size_t>(col_name)]));
    if (p.name.empty()) {
      throw FormatError::at_line(file, line, "empty landmark name");
    }
    if (!names.insert(p.name).second) {
      throw FormatError::at_line(file, line, "landmark '" + p.name + "' appears twice");
    }
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d& v = s == 0 ? p.source : p.target;
      for (int a = 0; a < 3; ++a) {
        const std::string what =
            std::string(s == 0 ? "source_" : "target_") + char('x' + a) + " of '" + p.name + "'";
        const double x = parse_double_or_throw(trim(fields[static_cast<std::size_t>(col[s][a])]),
                                               file, line, what);
        if (!std::isfinite(x)) {
          throw FormatError::at_line(file, line, what + " is not finite");
        }
        v[a] = scale[s] * x;
      }
    }
    if (col_weight >= 0) {
      p.weight = parse_double_or_throw(trim(fields[static_cast<std::size_t>(col_weight)]), file,
                                       line, "weight of '" + p.name + "'");
      if (!std::isfinite(p.weight) || p.weight < 0) {
        throw FormatError::at_line(file, line, "weight of '" + p.name + "' must be finite and non-negative");
      }
    }
    pairs.push_back(std::move(p));
  }
  if (pairs.empty()) {
    throw FormatError(file, "no landmark pairs after the header");
  }
  return pairs;
}

std::vector<LandmarkPair> read_landmark_pairs_csv(const std::filesystem::path& file,
                                                  const ReadLandmarkPairsOptions& options) {
  return parse_landmark_pairs_csv(read_file(file), file, options);
}

LandmarkRegistration fit_landmark_pairs(const std::vector<LandmarkPair>& pairs,
                                        const RegisterOptions& options) {
  const auto n = static_cast<Eigen::Index>(pairs.size());
  if (n < 3) {
    throw InputError("registration needs at least 3 landmark pairs, got " + std::to_string(n));
  }
  Eigen::MatrixX3d src(n, 3);
  Eigen::MatrixX3d dst(n, 3);
  FitOptions fit;
  fit.allow_scale = options.allow_scale;
  bool weighted = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    const LandmarkPair& p = pairs[static_cast<std::size_t>(i)];
    src.row(i) = p.source.transpose();
    dst.row(i) = p.target.transpose();
    fit.weights.push_back(p.weight);
    weighted = weighted || p.weight != 1.0;
  }
  if (!weighted) {
    fit.weights.clear();
  }
  const RigidFit r = fit_rigid(src, dst, fit);
  LandmarkRegistration out;
  out.transform = r.transform;
  out.residuals = r.residuals;
  out.rms = r.rms;
  out.max = r.max;
  for (const LandmarkPair& p : pairs) {
    out.names.push_back(p.name);
  }
  return out;
}

SurfaceMesh transform_mesh(const SurfaceMesh& mesh, const RigidTransform& transform) {
  if (!(std::isfinite(transform.scale) && transform.scale > 0) ||
      !transform.rotation.allFinite() || !transform.translation.allFinite()) {
    throw InputError("transform must be finite with a positive scale");
  }
  SurfaceMesh out = mesh;
  for (Eigen::Index v = 0; v < out.num_vertices(); ++v) {
    out.vertices.row(v) = transform.apply(mesh.vertices.row(v).transpose()).transpose();
  }
  out.landmarks = transform_landmarks(mesh.landmarks, transform);
  return out;
}

std::vector<Landmark> transform_landmarks(const std::vector<Landmark>& landmarks,
                                          const RigidTransform& transform) {
  std::vector<Landmark> out = landmarks;
  for (Landmark& l : out) {
    l.position = transform.apply(l.position);
  }
  return out;
}

} // namespace artimate::mesh
