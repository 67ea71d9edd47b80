#include "ik/targets.h"

#include "core/error.h"
#include "ema/filter.h"
#include "ema/recording.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace artimate::ik {

namespace {

const std::string kWho = "ik::targets_from_coils: ";

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string vec(const Eigen::Vector3d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

// The hinge angle is the angle of the coil axis about the hinge; once the axis is within
// ~6° of the hinge its projection is too short for that angle to mean anything.
constexpr double kMinProjection = 0.1;

Eigen::Vector3d nan3() {
  return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

// Mean of the first `count` finite samples of point c at or after `first` (positions, or
// axes when `axes`); NaN if none.
Eigen::Vector3d reference_of(const PointTrajectories& t, int c, int first, int count, bool axes) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int found = 0;
  for (std::int64_t f = first; f < t.num_frames() && found < count; ++f) {
    const Eigen::Vector3d p = axes ? Eigen::Vector3d(t.axis(f, c)) : Eigen::Vector3d(t.position(f, c));
    if (p.allFinite()) {
      sum += p;
      ++found;
    }
  }
  return found > 0 ? Eigen::Vector3d(sum / found) : nan3();
}

// Zero-phase low-pass of the targets and the jaw's translation over the frames. It goes
// through ema::smooth on a recording with one channel per target (and one for the jaw), so
// a missing target splits the signal into runs exactly as a missing coil sample does.
TargetSmoothing smooth_targets(CoilTargets& out, double cutoff_hz) {
  PointTrajectories& t = out.targets;
  const std::int64_t nf = t.num_frames();
  std::vector<std::string> names;
  for (const std::string& n : t.names()) {
    names.push_back("node:" + n);
  }
  const int jaw_channel = out.has_jaw ? static_cast<int>(names.size()) : -1;
  if (out.has_jaw) {
    names.push_back("jaw translation");
  }
  ema::Recording r(names, nf, t.rate_hz());
  for (std::int64_t f = 0; f < nf; ++f) {
    for (int k = 0; k < t.num_points(); ++k) {
      if (t.is_valid(f, k)) {
        r.position(f, k) = t.position(f, k);
        r.set_valid(f, k, true);
      }
    }
    if (jaw_channel >= 0) {
      r.position(f, jaw_channel) = out.jaw[static_cast<std::size_t>(f)].translation;
      r.set_valid(f, jaw_channel, true);
    }
  }
  const ema::SmoothResult smoothed = ema::smooth(std::move(r), cutoff_hz);
  for (std::int64_t f = 0; f < nf; ++f) {
    for (int k = 0; k < t.num_points(); ++k) {
      if (t.is_valid(f, k) && smoothed.recording.is_valid(f, k)) {
        t.position(f, k) = smoothed.recording.position(f, k);
      }
    }
    if (jaw_channel >= 0) {
      out.jaw[static_cast<std::size_t>(f)].translation = smoothed.recording.position(f, jaw_channel);
    }
  }
  return {cutoff_hz, smoothed.filter.order, smoothed.num_runs,
          static_cast<std::int64_t>(smoothed.short_runs.size())};
}

} // namespace

CoilTargets targets_from_coils(const PointTrajectories& coils,
                               const std::vector<mesh::Landmark>& seeds,
                               const TargetOptions& options) {
  // --- Validate.
  const auto num_coils = static_cast<std::size_t>(coils.num_points());
  const auto num_frames = static_cast<std::size_t>(coils.num_frames());
  if (num_coils == 0) {
    throw InputError(kWho + "no coils");
  }
  if (num_frames == 0) {
    throw InputError(kWho + "no frames");
  }
  const bool has_orientation = coils.has_axes();
  if (options.reference_frame < 0 ||
      static_cast<std::size_t>(options.reference_frame) >= num_frames) {
    throw InputError(kWho + "option reference_frame = " +
                     std::to_string(options.reference_frame) + " is outside the " +
                     std::to_string(num_frames) + " frames");
  }
  if (options.reference_frames < 1) {
    throw InputError(kWho + "option reference_frames = " +
                     std::to_string(options.reference_frames) + " (expected >= 1)");
  }
  if (!(std::isfinite(options.weight) && options.weight > 0.0)) {
    throw InputError(kWho + "option weight = " + num(options.weight) +
                     " (expected finite, > 0)");
  }
  if (!(options.smooth_hz >= 0.0) || !std::isfinite(options.smooth_hz) ||
      (options.smooth_hz > 0.0 && !(options.smooth_hz < coils.rate_hz() / 2))) {
    throw InputError(kWho + "option smooth_hz = " + num(options.smooth_hz) +
                     " Hz (expected 0 for off, or a cutoff below half the frame rate, " +
                     num(coils.rate_hz() / 2) + " Hz)");
  }
  if (options.jaw_node && coils.find(*options.jaw_node) < 0) {
    throw InputError(kWho + "the jaw node \"" + *options.jaw_node + "\" has no coil (coils: " + [&] {
      std::string l;
      for (const auto& n : coils.names()) {
        l += (l.empty() ? "" : ", ") + n;
      }
      return l;
    }() + ")");
  }
  std::vector<Eigen::Vector3d> seed(num_coils);
  int jaw = -1;
  for (std::size_t c = 0; c < num_coils; ++c) {
    const std::string& node = coils.names()[c];
    const std::string where = kWho + "coil " + std::to_string(c) + " (node \"" + node + "\"): ";
    const mesh::Landmark* found = nullptr;
    for (const mesh::Landmark& s : seeds) {
      if (s.name == node) {
        if (found) {
          throw InputError(where + "two seeds are named \"" + node + "\"");
        }
        found = &s;
      }
    }
    if (!found) {
      std::string names;
      for (const mesh::Landmark& s : seeds) {
        names += (names.empty() ? "" : ", ") + s.name;
      }
      throw InputError(where + "no seed of that name (seeds: " +
                       (names.empty() ? std::string("none") : names) + ")");
    }
    if (!found->position.allFinite()) {
      throw InputError(where + "its seed " + vec(found->position) + " is not finite");
    }
    seed[c] = found->position;
    if (options.jaw_node && node == *options.jaw_node) {
      jaw = static_cast<int>(c);
    }
  }
  Eigen::Vector3d hinge = Eigen::Vector3d::UnitY();
  if (jaw >= 0 && options.jaw_model == JawModel::hinge) {
    if (!options.hinge_axis.allFinite() || !(options.hinge_axis.norm() > 0.0)) {
      throw InputError(kWho + "option hinge_axis = " + vec(options.hinge_axis) +
                       " (expected a finite non-zero direction)");
    }
    if (!has_orientation) {
      throw InputError(kWho + "jaw_model hinge needs coil orientations; none were given");
    }
    hinge = options.hinge_axis.normalized();
  }

  // --- Reference positions and R_ref.
  CoilTargets out;
  out.reference.resize(num_coils);
  for (std::size_t c = 0; c < num_coils; ++c) {
    out.reference[c] = reference_of(coils, static_cast<int>(c), options.reference_frame,
                                    options.reference_frames, false);
  }
  if (options.fit_layout) {
    std::vector<std::size_t> used;
    for (std::size_t c = 0; c < num_coils; ++c) {
      if (out.reference[c].allFinite()) {
        used.push_back(c);
      }
    }
    if (used.size() < 3) {
      throw InputError(kWho + "fit_layout needs at least 3 coils with a valid reference sample, "
                       "found " + std::to_string(used.size()));
    }
    Eigen::MatrixX3d src(used.size(), 3), dst(used.size(), 3);
    for (std::size_t i = 0; i < used.size(); ++i) {
      src.row(static_cast<Eigen::Index>(i)) = out.reference[used[i]].transpose();
      dst.row(static_cast<Eigen::Index>(i)) = seed[used[i]].transpose();
    }
    RigidFit fit;
    try {
      fit = fit_rigid(src, dst);
    } catch (const InputError& e) {
      throw InputError(kWho + "fit_layout: the reference coil layout cannot be fitted to the "
                       "seeds: " + e.what());
    }
    LayoutFit layout;
    layout.transform = fit.transform;
    layout.residuals.assign(num_coils, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < used.size(); ++i) {
      layout.residuals[used[i]] = fit.residuals[i];
    }
    layout.rms = fit.rms;
    layout.max = fit.max;
    out.reference_rotation = fit.transform.rotation;
    out.layout_fit = std::move(layout);
  }
  const Eigen::Matrix3d& r_ref = out.reference_rotation;

  // Jaw orientation reference, projected onto the plane normal to the hinge.
  Eigen::Vector3d jaw_ref_axis = nan3();
  if (jaw >= 0 && options.jaw_model == JawModel::hinge) {
    const Eigen::Vector3d o =
        reference_of(coils, jaw, options.reference_frame, options.reference_frames, true);
    if (o.allFinite() && o.norm() > 0.0) {
      const Eigen::Vector3d u = r_ref * o.normalized();
      jaw_ref_axis = u - u.dot(hinge) * hinge;
    }
    if (!(jaw_ref_axis.norm() >= kMinProjection)) {
      throw InputError(kWho + "jaw_model hinge: the jaw coil (node \"" + *options.jaw_node +
                       "\") has no valid reference orientation, or its axis is nearly parallel "
                       "to the hinge axis " + vec(hinge) + "; the hinge angle is unobservable");
    }
  }

  // --- Per frame.
  out.has_jaw = jaw >= 0;
  out.weight = options.weight;
  std::vector<int> target_coils;
  std::vector<std::string> target_names;
  for (std::size_t c = 0; c < num_coils; ++c) {
    if (static_cast<int>(c) != jaw) {
      target_coils.push_back(static_cast<int>(c));
      target_names.push_back(coils.names()[c]);
    }
  }
  out.targets = PointTrajectories(target_names, coils.num_frames(), coils.rate_hz(),
                                  coils.start_time_s(), has_orientation);
  out.jaw.assign(num_frames, RigidTransform::identity());
  out.missing_per_coil.assign(num_coils, 0);
  RigidTransform held = RigidTransform::identity();
  for (std::size_t f = 0; f < num_frames; ++f) {
    const auto fi = static_cast<std::int64_t>(f);
    for (std::size_t c = 0; c < num_coils; ++c) {
      const Eigen::Vector3d p = coils.position(fi, static_cast<int>(c));
      if (!p.allFinite() || !out.reference[c].allFinite()) {
        ++out.missing_per_coil[c];
      }
    }
    for (std::size_t k = 0; k < target_coils.size(); ++k) {
      const int c = target_coils[k];
      const Eigen::Vector3d p = coils.position(fi, c);
      if (p.allFinite() && out.reference[static_cast<std::size_t>(c)].allFinite()) {
        const Eigen::Vector3d displacement = r_ref * (p - out.reference[static_cast<std::size_t>(c)]);
        out.targets.position(fi, static_cast<int>(k)) = seed[static_cast<std::size_t>(c)] + displacement;
        if (has_orientation) {
          const Eigen::Vector3d o = coils.axis(fi, c);
          if (o.allFinite() && o.norm() > 0.0) {
            out.targets.axis(fi, static_cast<int>(k)) = (r_ref * o).normalized();
          }
        }
      }
    }
    if (jaw < 0) {
      continue;
    }
    const Eigen::Vector3d p = coils.position(fi, jaw);
    bool ok = p.allFinite() && out.reference[jaw].allFinite();
    RigidTransform t;
    if (ok) {
      const Eigen::Vector3d d = r_ref * (p - out.reference[jaw]);
      t.translation = d;
      if (options.jaw_model == JawModel::hinge) {
        const Eigen::Vector3d o = coils.axis(fi, jaw);
        ok = o.allFinite() && o.norm() > 0.0;
        if (ok) {
          const Eigen::Vector3d u = r_ref * o.normalized();
          const Eigen::Vector3d axis = u - u.dot(hinge) * hinge;
          ok = axis.norm() >= kMinProjection;
          if (ok) {
            const double angle =
                std::atan2(hinge.dot(jaw_ref_axis.cross(axis)), jaw_ref_axis.dot(axis));
            t.rotation = Eigen::AngleAxisd(angle, hinge).toRotationMatrix();
            // Rotate about the jaw seed, then move the seed with its coil.
            t.translation = seed[jaw] + d - t.rotation * seed[jaw];
          }
        }
      }
    }
    if (ok) {
      held = t;
    } else {
      ++out.jaw_missing_frames;
    }
    out.jaw[f] = held;
  }
  for (std::int64_t m : out.missing_per_coil) {
    out.missing_samples += m;
  }
  if (options.smooth_hz > 0.0) {
    out.smoothing = smooth_targets(out, options.smooth_hz);
  }
  return out;
}

} // namespace artimate::ik
