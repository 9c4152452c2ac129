// offdyn._core: the engine seen from Python (pybind11). Thin, like the CLI:
// every step is the engine function the CLI calls (load_scene_file or
// load_scene_text, apply_case, apply_overrides, compile_scene, run_model);
// the Python package (python/offdyn/) builds its API on top. Nothing here
// is physics: a second implementation would be a second thing to verify.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <csignal>
#include <sstream>

#include "cli/setup.hpp"
#include "engine/compare.hpp"
#include "engine/plugin.hpp"
#include "engine/runner.hpp"
#include "engine/scene.hpp"
#include "engine/stages.hpp"
#include "python/src/convert.hpp"

namespace py = pybind11;
using namespace offdyn;

namespace {

// A scene as read: the text, its parse, where its keys are, and the registry
// it is compiled against (built-in types and the plugins it was loaded with).
struct CoreScene {
  std::shared_ptr<Registry> reg;
  SceneFile file;
  std::filesystem::path base_dir;  // relative paths in the scene are resolved from here
  std::string display;             // the name messages give it ("models/crane/crane.json")
};

// Raised as offdyn.SceneError (python/offdyn/_errors.py) by the translator below.
struct SceneFailure {
  std::vector<Diagnostics::Reported> items;
};

[[noreturn]] void fail(const Diagnostics& diag, const CoreScene& s) {
  throw SceneFailure{diag.reported(s.display, s.file.map)};
}

[[noreturn]] void fail_at(const std::string& display, const Diagnostics& diag) {
  throw SceneFailure{diag.reported(display, SourceMap())};
}

std::shared_ptr<Registry> make_registry(const std::vector<std::string>& plugins) {
  auto reg = std::make_shared<Registry>();
  register_builtin_types(*reg);
  for (const auto& p : plugins) {
    std::string err;
    if (!load_plugin(p, *reg, err)) throw std::invalid_argument(err);
  }
  return reg;
}

// The plugins a scene asks for: loaded only when the caller allows it, as the CLI's --allow-plugins.
void load_scene_plugins(CoreScene& s, bool allow) {
  const auto wanted = scene_plugins(s.file.doc, s.base_dir);
  if (wanted.empty()) return;
  if (!allow) {
    Diagnostics diag;
    for (const auto& p : wanted)
      diag.error("/plugins", "the scene asks to load plugin '" + p.string() +
                                 "'; a scene never loads code by itself: pass allow_plugins=True to allow it");
    fail(diag, s);
  }
  for (const auto& p : wanted) {
    std::string err;
    if (!load_plugin(p.string(), *s.reg, err)) throw std::invalid_argument(err);
  }
}

std::shared_ptr<CoreScene> finish_load(std::shared_ptr<CoreScene> s, bool ok, const Diagnostics& diag,
                                       bool allow_plugins) {
  if (!ok || !diag.ok()) fail(diag, *s);
  load_scene_plugins(*s, allow_plugins);
  return s;
}

std::shared_ptr<CoreScene> load_file(const std::filesystem::path& path, const std::vector<std::string>& plugins,
                                     bool allow_plugins) {
  auto s = std::make_shared<CoreScene>();
  s->reg = make_registry(plugins);
  s->display = path.string();
  s->base_dir = path.parent_path();
  Diagnostics diag;
  const bool ok = load_scene_file(path, s->file, diag);
  return finish_load(s, ok, diag, allow_plugins);
}

std::shared_ptr<CoreScene> load_text(std::string text, const std::string& display,
                                     const std::filesystem::path& base_dir, const std::vector<std::string>& plugins,
                                     bool allow_plugins) {
  auto s = std::make_shared<CoreScene>();
  s->reg = make_registry(plugins);
  s->display = display;
  s->base_dir = base_dir;
  Diagnostics diag;
  const bool ok = load_scene_text(std::move(text), base_dir / display, s->file, diag);
  return finish_load(s, ok, diag, allow_plugins);
}

// The scene a case resolves to (`offdyn validate --expand CASE`), as JSON text.
std::string expand(const CoreScene& s, const std::string& case_name) {
  Diagnostics diag;
  diag.set_case(case_name);
  json doc;
  if (!apply_case(s.file.doc, case_name, doc, diag)) fail(diag, s);
  return doc.dump();
}

// scene.patch: the patch applied with the case machinery (named-object
// patches, "+" appends, patterns), on the scene as `case_name` leaves it.
// Problems point into the patch ("/forces/hoist/EA"). The "cases" of a
// patch are merged into the scene's (apply_patch keeps those as written).
std::shared_ptr<CoreScene> patched(const CoreScene& s, const std::string& case_name, const std::string& patch_text,
                                   const std::string& display) {
  json patch = json::parse(patch_text);
  json base = s.file.doc;
  if (!case_name.empty()) {
    Diagnostics diag;
    diag.set_case(case_name);
    if (!apply_case(s.file.doc, case_name, base, diag)) fail(diag, s);
  }
  json cases = base.contains("cases") ? base["cases"] : json();
  if (patch.is_object() && patch.contains("cases")) {
    cases.merge_patch(patch["cases"]);
    patch.erase("cases");
  }
  Diagnostics diag;
  json out;
  if (!apply_patch(base, patch, "", out, diag)) fail_at("patch", diag);
  out.erase("cases");
  if (!cases.is_null()) out["cases"] = cases;
  auto r = std::make_shared<CoreScene>();
  r->reg = s.reg;
  r->display = display;
  r->base_dir = s.base_dir;
  const bool ok = load_scene_text(out.dump(2), s.base_dir / display, r->file, diag);
  if (!ok || !diag.ok()) fail(diag, *r);
  return r;
}

// The model of one configuration, as the CLI's compile_case; raises on a problem.
std::unique_ptr<Model> compile(const CoreScene& s, const std::string& case_name, const Overrides& o) {
  Diagnostics diag;
  diag.set_case(case_name);
  json doc;
  std::unique_ptr<Model> model;
  if (apply_case(s.file.doc, case_name, doc, diag)) {
    apply_overrides(doc, o, *s.reg, diag);
    if (diag.ok()) model = compile_scene(doc, *s.reg, diag, s.base_dir);
  }
  if (!diag.ok() || !model) fail(diag, s);
  return model;
}

py::list channels(const CoreScene& s, const std::string& case_name) {
  const auto model = compile(s, case_name, {});
  py::list out;
  for (const auto& c : model->channels) {
    py::dict d;
    d["name"] = c.name, d["unit"] = c.unit, d["size"] = c.size, d["doc"] = c.doc;
    d["object"] = c.object, d["object_type"] = c.object_type, d["columns"] = column_names(c);
    out.append(d);
  }
  return out;
}

Overrides overrides(const py::object& solver, const py::object& dt, const py::object& t_end) {
  Overrides o;
  if (!solver.is_none()) {  // "rk4:dt=1e-3", as `offdyn run --solver`
    SolverSpec spec;
    Diagnostics diag;
    if (!parse_solver_spec(solver.cast<std::string>(), spec, diag)) fail_at("solver", diag);
    o.solver = spec.type;
    o.settings = spec.settings;
  }
  if (!dt.is_none()) o.dt = dt.cast<double>();
  if (!t_end.is_none()) o.t_end = t_end.cast<double>();
  return o;
}

// Keeps the rows in memory, a contiguous array per column, and looks for
// Ctrl-C: Python's own handler only sets a flag while the GIL is released,
// so every 50 ms of wall time the GIL is taken for PyErr_CheckSignals; an
// exception it raises (KeyboardInterrupt) stops the run at this sample
// through the engine's stop flag, and is raised again when run_model returns.
class Collector : public RowObserver {
 public:
  void columns(const std::vector<std::string>& names) override {
    names_ = names;
    cols_.assign(names.size(), {});
  }
  void row(double t, const double* v) override {
    time_.push_back(t);
    for (std::size_t j = 0; j < cols_.size(); ++j) cols_[j].push_back(v[j]);
    const auto now = std::chrono::steady_clock::now();
    if (pending_type_ || now - last_check_ < std::chrono::milliseconds(50)) return;
    last_check_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Fetch(&pending_type_, &pending_value_, &pending_tb_);
      request_stop(SIGINT);
    }
  }
  // The exception of a Ctrl-C (or None); with the GIL held.
  py::object pending() {
    if (!pending_type_) return py::none();
    PyErr_NormalizeException(&pending_type_, &pending_value_, &pending_tb_);
    if (pending_tb_) PyException_SetTraceback(pending_value_, pending_tb_);
    py::object e = py::reinterpret_steal<py::object>(pending_value_);
    Py_XDECREF(pending_type_);
    Py_XDECREF(pending_tb_);
    pending_type_ = pending_value_ = pending_tb_ = nullptr;
    return e;
  }
  // Moves a column into a numpy array that owns it (no copy).
  static py::array to_numpy(std::vector<double>&& v) {
    auto* owned = new std::vector<double>(std::move(v));
    py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
    return py::array_t<double>(static_cast<py::ssize_t>(owned->size()), owned->data(), free_it);
  }
  py::dict take() {
    py::dict d;
    d["time"] = to_numpy(std::move(time_));
    py::list cols;
    for (auto& c : cols_) cols.append(to_numpy(std::move(c)));
    d["names"] = names_;
    d["columns"] = cols;
    return d;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> time_;
  std::vector<std::vector<double>> cols_;
  std::chrono::steady_clock::time_point last_check_ = std::chrono::steady_clock::now();
  PyObject *pending_type_ = nullptr, *pending_value_ = nullptr, *pending_tb_ = nullptr;
};

// One run through run_model, the CLI's runner: results on disk in `out_dir`
// as `offdyn run` writes them, and the rows in memory as well.
py::dict run(const CoreScene& s, const std::string& case_name, const py::object& solver, const py::object& dt,
             const py::object& t_end, const std::filesystem::path& out_dir, bool force, bool strict, bool progress) {
  const auto model = compile(s, case_name, overrides(solver, dt, t_end));
  Collector rows;
  std::ostringstream log;
  RunOptions opt;
  opt.out_dir = out_dir;
  opt.quiet = !progress;
  opt.force = force;
  opt.strict = strict;
  opt.scene_file = s.display;
  opt.case_name = case_name;
  opt.observer = &rows;
  opt.log = &log;
  int code = 0;
  {
    py::gil_scoped_release nogil;
    clear_stop();  // a stop left over from an earlier run must not end this one
    code = run_model(*model, opt);
    clear_stop();
  }
  py::dict out = rows.take();
  out["code"] = code;
  out["log"] = log.str();
  out["interrupt"] = rows.pending();
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "offdyn's engine, bound with pybind11 (use the offdyn package, not this module)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneFailure& f) {
      py::list items;
      for (const auto& r : f.items) {
        py::dict d;
        d["case"] = r.case_name, d["pointer"] = r.pointer, d["line"] = r.pos.line, d["column"] = r.pos.column;
        d["message"] = r.message, d["note"] = r.note, d["text"] = r.text;
        items.append(d);
      }
      py::object raise = py::module_::import("offdyn._errors").attr("_scene_error");
      py::object e = raise(items);
      PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
    } catch (const json::exception& e) {  // JSON text the package made: a bug, not the user's input
      PyErr_SetString(PyExc_RuntimeError, (std::string("offdyn: internal JSON error: ") + e.what()).c_str());
    }
  });

  py::class_<CoreScene, std::shared_ptr<CoreScene>>(m, "Scene")
      .def_property_readonly("text", [](const CoreScene& s) { return s.file.text; })
      .def_property_readonly("json", [](const CoreScene& s) { return s.file.doc.dump(); })
      .def_property_readonly("display", [](const CoreScene& s) { return s.display; })
      .def_property_readonly("base_dir", [](const CoreScene& s) { return s.base_dir; })
      .def("expand", &expand)
      .def("patched", &patched)
      .def("channels", &channels)
      .def("run", &run);
  m.def("load_file", &load_file);
  m.def("load_text", &load_text);
  m.def("types", [](const std::vector<std::string>& plugins) { return registry_to_python(*make_registry(plugins)); });
  m.def("did_you_mean", &did_you_mean);
  m.def("solver_spec_ok", [](const std::string& text) {
    SolverSpec spec;
    Diagnostics diag;
    return parse_solver_spec(text, spec, diag);
  });
}
