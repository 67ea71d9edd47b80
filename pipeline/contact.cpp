#include "pipeline/contact.h"

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/tongue_tets.h"
#include "rig/poser.h"
#include "viz/audit_plots.h"

#include <memory>

namespace artimate::pipeline {

compare::ContactMeter bundle_contact_meter(const Bundle& b, const compare::ContactOptions& options) {
  require_skinned_tongue(b);
  std::vector<compare::RigidPart> parts;
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (static_cast<int>(i) == b.tongue_part) {
      continue;
    }
    const mesh::SurfaceMesh& m = b.model.parts[i];
    compare::RigidPart p;
    p.name = m.name;
    p.vertices = m.vertices;
    p.faces = m.faces;
    p.follows_jaw = i < b.bindings.size() && b.bindings[i] == PartBinding::jaw;
    parts.push_back(std::move(p));
  }
  const mesh::SurfaceMesh& tongue = b.tongue();
  return compare::ContactMeter(tongue.vertices, tongue.faces, std::move(parts), options);
}

compare::ContactSeries skinned_contact(const Bundle& b, const compare::ContactMeter& meter,
                                       const std::vector<std::int64_t>& frames, int threads,
                                       const ProgressCallback& progress) {
  compare::ContactSeries s;
  for (std::size_t i = 0; i < meter.num_parts(); ++i) {
    s.parts.push_back(meter.part(i).name);
  }
  for (const std::int64_t f : frames) {
    if (f < 0 || f >= b.num_frames()) {
      throw InputError(b.where() + ": frame " + std::to_string(f) + " is out of range 0.." +
                       std::to_string(b.num_frames() - 1));
    }
    s.frames.push_back(f);
    s.times_s.push_back(b.time_s(f));
  }
  s.contact.resize(frames.size());
  ParallelOptions po;
  po.threads = threads;
  po.chunk = 4;
  rig::SkinningOptions so;
  so.method = b.skinning;
  std::vector<std::unique_ptr<rig::Poser>> posers(parallel_workers(frames.size(), po));
  const auto tongue = static_cast<std::size_t>(b.tongue_part);
  parallel_for(
      frames.size(), po,
      [&](std::size_t w, std::size_t begin, std::size_t end) {
        if (!posers[w]) {
          posers[w] = std::make_unique<rig::Poser>(b.model, so);
        }
        Eigen::MatrixX3d v;
        for (std::size_t k = begin; k < end; ++k) {
          const auto f = static_cast<std::size_t>(frames[k]);
          posers[w]->pose(tongue, f, v);
          s.contact[k] = meter.measure(v, b.model.animation.frames[f].jaw);
        }
      },
      [&](std::size_t done) { report(progress, "contact", frames.empty() ? 1.0 : double(done) / double(frames.size())); });
  compare::summarise(s);
  return s;
}

std::vector<viz::PlotSegment> plot_segments(const Bundle& b) {
  std::vector<viz::PlotSegment> out;
  if (b.segmentation && !b.segmentation->tiers.empty()) {
    for (const ema::Segment& seg : b.segmentation->tiers.front().items) {
      if (seg.end_s > seg.start_s) {
        out.push_back({seg.start_s, seg.end_s, seg.label});
      }
    }
  }
  return out;
}

void plot_penetration(const compare::ContactSeries& s, const Bundle& b, const std::filesystem::path& png,
                      const std::string& title) {
  // The plot wants non-decreasing times.
  std::vector<std::size_t> order(s.frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return s.frames[x] < s.frames[y]; });
  std::vector<double> times;
  for (const std::size_t k : order) {
    times.push_back(s.times_s[k]);
  }
  std::vector<viz::TimeSeries> series;
  for (std::size_t i = 0; i < s.parts.size(); ++i) {
    viz::TimeSeries t;
    t.name = s.parts[i];
    for (const std::size_t k : order) {
      t.values.push_back(s.contact[k][i].depth_m * 1e3);
    }
    series.push_back(std::move(t));
  }
  viz::TimeSeriesPlotOptions po;
  po.segments = plot_segments(b);
  po.lines = {{0.0, false}, {0.1, true}};
  po.y_label = "penetration (mm)";
  po.title = title;
  po.what = "penetration plot";
  viz::plot_time_series(times, series, png, po);
}

} // namespace artimate::pipeline
