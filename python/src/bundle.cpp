// Bundles: compile (in memory or to a folder), load, the posed tongue per frame as a NumPy
// view of memory the Bundle owns, trajectories, the report, and the volume audit.
#include "common.h"

#include "compare/audit.h"
#include "core/error.h"
#include "core/file_io.h"
#include "pipeline/audit.h"
#include "pipeline/bundle.h"
#include "pipeline/compile.h"
#include "pipeline/config.h"
#include "pipeline/example.h"
#include "pipeline/reports.h"
#include "pipeline/tongue_tets.h"
#include "rig/poser.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <toml++/toml.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

namespace artimate::python {

namespace {

namespace fs = std::filesystem;

/// A bundle and what the Python API derives from it once: the posed tongue per frame.
struct BundleHandle {
  pipeline::Bundle bundle;
  std::optional<nlohmann::json> report;
  std::vector<double> tongue_frames; // frames × V × 3, metres, model frame (C order)
  bool is_posed = false;
  std::mutex pose_mutex;

  /// Poses the tongue at every frame (once), with the bundle's analysis method.
  void pose_tongue() {
    std::lock_guard<std::mutex> lock(pose_mutex);
    if (is_posed) {
      return;
    }
    const mesh::SurfaceMesh& tongue = bundle.tongue();
    const std::size_t V = static_cast<std::size_t>(tongue.num_vertices());
    const std::size_t F = static_cast<std::size_t>(bundle.num_frames());
    std::vector<double> out(F * V * 3);
    rig::SkinningOptions options;
    options.method = bundle.skinning;
    rig::Poser poser(bundle.model, options);
    Eigen::MatrixX3d posed;
    for (std::size_t f = 0; f < F; ++f) {
      poser.pose(static_cast<std::size_t>(bundle.tongue_part), f, posed);
      double* o = out.data() + f * V * 3;
      for (std::size_t v = 0; v < V; ++v) {
        o[3 * v] = posed(Eigen::Index(v), 0);
        o[3 * v + 1] = posed(Eigen::Index(v), 1);
        o[3 * v + 2] = posed(Eigen::Index(v), 2);
      }
    }
    tongue_frames = std::move(out);
    is_posed = true;
  }
};

using BundlePtr = std::shared_ptr<BundleHandle>;

std::optional<nlohmann::json> report_of(const pipeline::Bundle& b, bool with_vtk) {
  if (b.production) {
    return pipeline::report_json(b, with_vtk);
  }
  if (!b.dir.empty()) {
    const fs::path file = b.dir / "validation" / "report.json";
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      try {
        return nlohmann::json::parse(read_file(file));
      } catch (const nlohmann::json::exception& e) {
        throw FormatError(file, std::string("not valid JSON: ") + e.what());
      }
    }
  }
  return std::nullopt;
}

// ---- configurations from Python dictionaries ----------------------------------------

toml::table to_toml_table(const py::dict& d, const std::string& where);

/// Where a converted value goes: a table under a key, or the end of an array.
struct TableSink {
  toml::table& table;
  const std::string& key;
  template <class T>
  void operator()(T&& v) const { table.insert(key, std::forward<T>(v)); }
};
struct ArraySink {
  toml::array& array;
  template <class T>
  void operator()(T&& v) const { array.push_back(std::forward<T>(v)); }
};

/// Converts `value` and hands it to `add`.
template <class Sink>
void add_toml_value(py::handle value, const std::string& where, const Sink& add) {
  // Never freed: a static py::object would be released after the interpreter is gone.
  static const py::handle pathlike =
      py::object(py::module_::import("os").attr("PathLike")).release();
  if (py::isinstance<py::bool_>(value)) {
    add(value.cast<bool>());
  } else if (py::isinstance<py::int_>(value)) {
    add(value.cast<std::int64_t>());
  } else if (py::isinstance<py::float_>(value)) {
    add(value.cast<double>());
  } else if (py::isinstance<py::str>(value)) {
    add(value.cast<std::string>());
  } else if (py::isinstance(value, pathlike)) {
    add(py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>());
  } else if (py::isinstance<py::dict>(value)) {
    add(to_toml_table(value.cast<py::dict>(), where));
  } else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    toml::array a;
    std::size_t i = 0;
    for (auto item : value) {
      add_toml_value(item, where + "[" + std::to_string(i++) + "]", ArraySink{a});
    }
    add(std::move(a));
  } else {
    throw py::type_error("config" + where + ": cannot be " +
                         py::str(py::type::of(value).attr("__name__")).cast<std::string>() +
                         " (expected bool, int, float, str, path, dict or list)");
  }
}

toml::table to_toml_table(const py::dict& d, const std::string& where) {
  toml::table t;
  for (auto item : d) {
    if (!py::isinstance<py::str>(item.first)) {
      throw py::type_error("config" + where + ": keys must be str, got " +
                           py::repr(item.first).cast<std::string>());
    }
    const std::string key = item.first.cast<std::string>();
    if (item.second.is_none()) {
      continue; // "not set": the key's default
    }
    add_toml_value(item.second, where + "." + key, TableSink{t, key});
  }
  return t;
}

pipeline::Config config_of(py::object config, const std::optional<fs::path>& base) {
  // Never freed: a static py::object would be released after the interpreter is gone.
  static const py::handle pathlike =
      py::object(py::module_::import("os").attr("PathLike")).release();
  if (py::isinstance<py::dict>(config)) {
    const toml::table t = to_toml_table(config.cast<py::dict>(), "");
    std::ostringstream text;
    text << t;
    // Relative paths resolve against `base` (default: the working folder), as they resolve
    // against a configuration file's folder.
    const fs::path folder = base ? *base : fs::current_path();
    return pipeline::parse_config(text.str(), folder / "<dict>");
  }
  if (py::isinstance<py::str>(config) || py::isinstance(config, pathlike)) {
    const fs::path file = config.cast<fs::path>();
    return pipeline::read_config(file);
  }
  throw py::type_error("config: expected a path to a .toml file or a dict, got " +
                       py::str(py::type::of(config).attr("__name__")).cast<std::string>());
}

std::vector<compare::AuditMode> modes_of(py::object modes) {
  if (py::isinstance<py::str>(modes)) {
    return compare::parse_modes(modes.cast<std::string>());
  }
  std::string list;
  for (auto m : modes) {
    if (!py::isinstance<py::str>(m)) {
      throw py::type_error("modes: expected a str or a list of str");
    }
    list += (list.empty() ? "" : ",") + m.cast<std::string>();
  }
  if (list.empty()) {
    bad_argument("modes", "no deformation mode given");
  }
  return compare::parse_modes(list);
}

pipeline::FrameSelection frames_of(py::object frames) {
  if (frames.is_none()) {
    return pipeline::FrameSelection::every_frame();
  }
  std::vector<std::int64_t> list;
  if (py::isinstance<py::int_>(frames)) {
    list.push_back(frames.cast<std::int64_t>());
  } else {
    for (auto f : frames) {
      if (!PyIndex_Check(f.ptr()) || py::isinstance<py::bool_>(f)) {
        throw py::type_error("frames: expected None, an int or an iterable of int, found " +
                             py::repr(f).cast<std::string>());
      }
      list.push_back(py::reinterpret_steal<py::object>(PyNumber_Index(f.ptr())).cast<std::int64_t>());
    }
  }
  pipeline::FrameSelection s = pipeline::FrameSelection::of(std::move(list));
  s.what = "frames";
  return s;
}

py::dict audit_columns(const compare::VolumeAudit& a) {
  const std::size_t rows = a.frames.size() * a.modes.size();
  auto column = [rows](auto type_tag) { return py::array_t<decltype(type_tag)>(py::ssize_t(rows)); };
  py::array_t<std::int64_t> frame = column(std::int64_t{}), inverted = column(std::int64_t{});
  py::dict out;
  const char* names[] = {"time_s", "volume_ratio", "surface_volume_ratio", "j_min", "j_p1",
                         "j_p5", "j_median", "j_p95", "j_p99", "j_max", "max_stretch",
                         "min_stretch", "correction_alpha_mm"};
  std::vector<py::array_t<double>> num;
  for (std::size_t i = 0; i < std::size(names); ++i) {
    num.push_back(column(double{}));
  }
  std::vector<py::array_t<double>> regions;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    regions.push_back(column(double{}));
  }
  py::list mode;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t row = 0;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    for (const compare::ModeAudit& m : a.modes) {
      const compare::FrameAudit& f = m.frames[i];
      frame.mutable_data()[row] = static_cast<std::int64_t>(f.frame);
      inverted.mutable_data()[row] = static_cast<std::int64_t>(f.num_inverted);
      mode.append(m.name);
      const double values[] = {f.time_s, f.ratio, f.surface_ratio, f.j.min, f.j.p1, f.j.p5,
                               f.j.median, f.j.p95, f.j.p99, f.j.max, f.max_stretch,
                               f.min_stretch, m.mode.corrected ? f.correction_alpha_m * 1e3 : nan};
      for (std::size_t k = 0; k < num.size(); ++k) {
        num[k].mutable_data()[row] = values[k];
      }
      for (std::size_t r = 0; r < regions.size(); ++r) {
        regions[r].mutable_data()[row] = r < f.region_ratios.size() ? f.region_ratios[r] : nan;
      }
      ++row;
    }
  }
  out["frame"] = frame;
  out["time_s"] = num[0];
  out["mode"] = mode;
  for (std::size_t k = 1; k < num.size(); ++k) {
    out[names[k]] = num[k];
    if (std::string(names[k]) == "j_max") {
      out["inverted_tets"] = inverted;
    }
  }
  for (std::size_t r = 0; r < regions.size(); ++r) {
    out[py::str("region_" + a.regions[r].name)] = regions[r];
  }
  return out;
}

py::object segmentation_of(const pipeline::Bundle& b) {
  if (!b.segmentation || b.segmentation->tiers.empty()) {
    return py::none();
  }
  py::list out;
  for (const auto& s : b.segmentation->tiers.front().items) {
    out.append(py::make_tuple(s.start_s, s.end_s, s.label));
  }
  return std::move(out);
}

BundlePtr wrap(pipeline::Bundle b, bool with_vtk = false) {
  auto h = std::make_shared<BundleHandle>();
  h->bundle = std::move(b);
  h->report = report_of(h->bundle, with_vtk);
  return h;
}

} // namespace

void bind_bundle(py::module_& m) {
  py::class_<PointTrajectories>(m, "Trajectories", R"doc(
Named points over frames at a fixed rate (metres, the bundle's model frame; NaN = no sample).
positions is a read-only (frames, points, 3) view into the bundle, not a copy.)doc")
      .def_property_readonly("names", &PointTrajectories::names)
      .def_property_readonly("rate_hz", &PointTrajectories::rate_hz)
      .def_property_readonly("start_time_s", &PointTrajectories::start_time_s)
      .def_property_readonly("num_frames", &PointTrajectories::num_frames)
      .def_property_readonly(
          "positions",
          [](py::object self) {
            const auto& t = self.cast<const PointTrajectories&>();
            static const double empty = 0.0;
            const double* data =
                t.num_frames() > 0 && t.num_points() > 0 ? t.position(0, 0).data() : &empty;
            return readonly_view(data, {py::ssize_t(t.num_frames()), py::ssize_t(t.num_points()), 3},
                                 self);
          },
          "(frames, points, 3) float64, metres (read-only view).")
      .def(
          "__getitem__",
          [](py::object self, const std::string& name) {
            const auto& t = self.cast<const PointTrajectories&>();
            const int p = t.index(name);
            py::array all = self.attr("positions");
            const py::object every = py::module_::import("builtins").attr("slice")(py::none());
            return all[py::make_tuple(every, p)].cast<py::object>();
          },
          "The (frames, 3) positions of the named point (a view).")
      .def("__len__", &PointTrajectories::num_points)
      .def("__repr__", [](const PointTrajectories& t) {
        return "<artimate.Trajectories " + std::to_string(t.num_points()) + " points × " +
               std::to_string(t.num_frames()) + " frames>";
      });

  py::class_<BundleHandle, BundlePtr>(m, "Bundle", R"doc(
A bundle in memory: the rigged model, its animation, the coil trajectories and how it was
made. compile() returns one; load_bundle() reads one from a bundle folder.

Lengths are metres in the model frame (the bundle's unit; its reports are in mm). The
tongue posed at every frame, tongue_vertices, is computed once on first access and owned by
the Bundle: the arrays it and frame() return are read-only views of that memory.)doc")
      .def_property_readonly("name", [](const BundleHandle& h) { return h.bundle.name; })
      .def_property_readonly(
          "dir",
          [](const BundleHandle& h) -> py::object {
            if (h.bundle.dir.empty()) {
              return py::none();
            }
            return py::cast(h.bundle.dir);
          },
          "The bundle folder (pathlib.Path), or None for a bundle only in memory.")
      .def_property_readonly("num_frames", [](const BundleHandle& h) { return h.bundle.num_frames(); })
      .def_property_readonly("rate_hz", [](const BundleHandle& h) { return h.bundle.frame_rate_hz(); },
                             "Frame rate of the animation, Hz.")
      .def_property_readonly(
          "times",
          [](const BundleHandle& h) {
            py::array_t<double> out(py::ssize_t(h.bundle.num_frames()));
            for (std::int64_t f = 0; f < h.bundle.num_frames(); ++f) {
              out.mutable_data()[f] = h.bundle.time_s(f);
            }
            return out;
          },
          "(frames,) seconds on the recording's clock.")
      .def_property_readonly(
          "skinning",
          [](const BundleHandle& h) { return std::string(rig::to_string(h.bundle.skinning)); },
          "Skinning method of the analysis outputs ('lbs' or 'dqs'); exports are LBS.")
      .def_property_readonly(
          "tongue", [](const BundleHandle& h) -> const mesh::SurfaceMesh& { return h.bundle.tongue(); },
          py::return_value_policy::reference_internal, "The rest tongue (Mesh, metres).")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            const auto& h = self.cast<const BundleHandle&>();
            const Eigen::MatrixX3i& f = h.bundle.tongue().faces;
            // Column-major storage as an (F, 3) array with Fortran strides: still a view.
            py::array a(py::dtype::of<int>(), {py::ssize_t(f.rows()), py::ssize_t(3)},
                        {py::ssize_t(sizeof(int)), py::ssize_t(sizeof(int) * f.rows())}, f.data(), self);
            a.attr("flags").attr("writeable") = false;
            return a;
          },
          "(F, 3) int32 vertex indices of the tongue (read-only view).")
      .def_property_readonly(
          "parts",
          [](py::object self) {
            auto& h = self.cast<BundleHandle&>();
            py::list out;
            for (auto& part : h.bundle.model.parts) {
              out.append(py::cast(&part, py::return_value_policy::reference_internal, self));
            }
            return out;
          },
          "Every part at rest (Mesh, metres): tongue, mandible, teeth, maxilla, ...")
      .def_property_readonly(
          "tongue_vertices",
          [](py::object self) {
            auto& h = self.cast<BundleHandle&>();
            {
              py::gil_scoped_release release;
              h.pose_tongue();
            }
            const py::ssize_t V = h.bundle.tongue().num_vertices();
            static const double empty = 0.0;
            return readonly_view(h.tongue_frames.empty() ? &empty : h.tongue_frames.data(),
                                 {py::ssize_t(h.bundle.num_frames()), V, 3}, self);
          },
          "(frames, V, 3) float64: the tongue posed at every frame (metres, the bundle's "
          "skinning method); a read-only view of memory the Bundle owns.")
      .def(
          "frame",
          [](py::object self, std::int64_t f) {
            auto& h = self.cast<BundleHandle&>();
            if (f < 0) {
              f += h.bundle.num_frames();
            }
            if (f < 0 || f >= h.bundle.num_frames()) {
              throw py::index_error("frame: " + std::to_string(f) + " is outside 0.." +
                                    std::to_string(h.bundle.num_frames() - 1));
            }
            py::array all = self.attr("tongue_vertices");
            return all[py::int_(f)].cast<py::object>();
          },
          py::arg("f"), "The (V, 3) posed tongue at frame f (a view into tongue_vertices).")
      .def_property_readonly(
          "coils", [](const BundleHandle& h) -> const PointTrajectories& { return h.bundle.coils; },
          py::return_value_policy::reference_internal,
          "Measured coils (repaired gaps left out), model frame, at the animation's frames.")
      .def_property_readonly(
          "targets", [](const BundleHandle& h) -> const PointTrajectories& { return h.bundle.targets; },
          py::return_value_policy::reference_internal, "IK targets.")
      .def_property_readonly(
          "virtual_coils",
          [](const BundleHandle& h) -> const PointTrajectories& { return h.bundle.virtual_coils; },
          py::return_value_policy::reference_internal,
          "The coils' seeds carried by the skinning (virtual coils).")
      .def_property_readonly(
          "coil_roles",
          [](const BundleHandle& h) {
            py::list out;
            for (const auto& c : h.bundle.coils_info) {
              py::dict d;
              d["channel"] = c.channel;
              d["node"] = c.node;
              d["role"] = pipeline::to_string(c.role);
              out.append(d);
            }
            return out;
          },
          "Every coil of the recording: channel, armature node and role.")
      .def_property_readonly(
          "segmentation", [](const BundleHandle& h) { return segmentation_of(h.bundle); },
          "[(start_s, end_s, label), ...] of the first tier, or None.")
      .def_property_readonly(
          "audio",
          [](const BundleHandle& h) -> py::object {
            if (h.bundle.audio.empty()) {
              return py::none();
            }
            return py::cast(h.bundle.audio);
          },
          "The audio file (pathlib.Path), or None.")
      .def_property_readonly(
          "report",
          [](const BundleHandle& h) -> py::object {
            return h.report ? to_python(*h.report) : py::none();
          },
          "validation/report.json as a dict (fidelity, IK, volume, preprocessing), or None.")
      .def_property_readonly("warnings", [](const BundleHandle& h) { return h.bundle.warnings; })
      .def(
          "write",
          [](BundleHandle& h, const fs::path& dir, bool replace) {
            pipeline::BundleWriteOptions options;
            options.replace = replace;
            std::vector<std::string> files;
            {
              py::gil_scoped_release release;
              files = pipeline::write_bundle(h.bundle, dir, options);
            }
            return files;
          },
          py::arg("dir"), py::kw_only(), py::arg("replace") = false,
          "Writes the bundle folder atomically; returns the files written.")
      .def("__repr__", [](const BundleHandle& h) {
        return "<artimate.Bundle '" + h.bundle.name + "' " + std::to_string(h.bundle.num_frames()) +
               " frames at " + py::repr(py::float_(h.bundle.frame_rate_hz())).cast<std::string>() + " Hz>";
      });

  m.def(
      "compile",
      [](py::object config, std::optional<fs::path> out, bool replace,
         std::optional<fs::path> base, py::object progress) {
        pipeline::Config c = config_of(config, base);
        PythonProgress p(progress);
        if (!out) {
          pipeline::Bundle b = p.run([&] { return pipeline::produce(c, p.callback()); });
          return wrap(std::move(b));
        }
        c.output.dir = *out;
        pipeline::CompileOptions options;
        options.replace = replace;
        pipeline::CompileResult r = p.run([&] { return pipeline::compile(c, options, p.callback()); });
        r.bundle.dir = r.bundle_dir;
        r.bundle.files = r.files;
        return wrap(std::move(r.bundle), c.output.vtk);
      },
      py::arg("config"), py::arg("out") = py::none(), py::kw_only(), py::arg("replace") = false,
      py::arg("base") = py::none(), py::arg("progress") = py::none(),
      R"doc(
Runs the production path (`artimate compile`) and returns the Bundle.

config: a compile configuration file (.toml) or a dict with the same tables and keys
(docs/configuration.md); relative paths in a dict resolve against base (default: the
working folder). out: also write the bundle to <out>/<name>/ (replace: overwrite it);
None keeps it in memory only. progress: callable(stage: str, fraction: float), called
while the work runs (the GIL is released otherwise).)doc");

  m.def(
      "load_bundle",
      [](const fs::path& path, bool validation, bool segmentation) {
        pipeline::LoadBundleOptions options;
        options.read_validation = validation;
        options.read_segmentation = segmentation;
        pipeline::Bundle b;
        {
          py::gil_scoped_release release;
          b = pipeline::load_bundle(path, options);
        }
        return wrap(std::move(b));
      },
      py::arg("path"), py::kw_only(), py::arg("validation") = true, py::arg("segmentation") = true,
      R"doc(
Loads a bundle folder (manifest.json, model.glb, validation/*.pos, segmentation.lab).
validation: read the coil trajectories of validation/ (False leaves them empty).)doc");

  m.def(
      "_audit",
      [](py::object bundle, py::object modes, py::object frames, std::optional<fs::path> out,
         bool replace, int threads, bool plots, bool vtk, py::object progress) {
        const std::vector<compare::AuditMode> mode_list = modes_of(modes);
        const pipeline::FrameSelection selection = frames_of(frames);
        PythonProgress p(progress);
        BundlePtr handle;
        if (py::isinstance<BundleHandle>(bundle)) {
          handle = bundle.cast<BundlePtr>();
        } else {
          const fs::path path = bundle.cast<fs::path>();
          handle = wrap(p.run([&] { return pipeline::load_bundle_or_config(path, p.callback()); }));
        }
        const pipeline::Bundle& b = handle->bundle;
        py::object job_report = py::none();
        compare::VolumeAudit a;
        if (out) {
          pipeline::AuditJobOptions options;
          options.out_dir = *out;
          options.replace = replace;
          options.frames = selection;
          options.modes = mode_list;
          options.plots = plots;
          options.num_threads = threads;
          if (!vtk) {
            options.vtk.mode = pipeline::VtkFrameChoice::Mode::none;
          }
          pipeline::AuditJobResult r = p.run([&] { return pipeline::audit(b, options, p.callback()); });
          a = std::move(r.audit);
          job_report = to_python(r.report);
        } else {
          a = p.run([&] {
            compare::AuditOptions ao;
            ao.modes = mode_list;
            const std::vector<std::int64_t> fr = selection.resolve(b.num_frames());
            ao.frames.assign(fr.begin(), fr.end());
            ao.num_threads = threads;
            ao.correction_anchors = b.virtual_coil_binding.rest;
            artimate::report(p.callback(), "tetrahedralize", 0.0);
            const pipeline::TongueTets t = pipeline::tetrahedralize_tongue(b);
            const compare::VolumeAuditor auditor(t.tets, b.model.armature, t.weights, ao);
            return auditor.audit(b.model.animation, p.callback());
          });
        }
        return py::make_tuple(audit_columns(a), to_python(compare::to_json(a)), job_report);
      },
      py::arg("bundle"), py::arg("modes"), py::arg("frames"), py::arg("out"), py::arg("replace"),
      py::arg("threads"), py::arg("plots"), py::arg("vtk"), py::arg("progress"));

  m.def(
      "write_example",
      [](const fs::path& dir, const std::string& sentence, int tongue_vertices,
         double sample_rate_hz, std::uint64_t seed, bool replace, py::object progress) {
        pipeline::ExampleOptions options;
        options.sentence = sentence;
        options.tongue_vertices = tongue_vertices;
        options.sample_rate_hz = sample_rate_hz;
        options.seed = seed;
        options.replace = replace;
        PythonProgress p(progress);
        const pipeline::ExampleResult r =
            p.run([&] { return pipeline::write_example(dir, options, p.callback()); });
        return r.config_file;
      },
      py::arg("dir"), py::kw_only(),
      py::arg("sentence") = pipeline::ExampleOptions{}.sentence,
      py::arg("tongue_vertices") = pipeline::ExampleOptions{}.tongue_vertices,
      py::arg("sample_rate_hz") = pipeline::ExampleOptions{}.sample_rate_hz,
      py::arg("seed") = pipeline::ExampleOptions{}.seed, py::arg("replace") = false,
      py::arg("progress") = py::none(),
      R"doc(
Writes the embedded default (`artimate example DIR`): the project's model, a simulated
session spoken by espeak-ng and artimate.toml. Returns the configuration's path.)doc");
}

} // namespace artimate::python
