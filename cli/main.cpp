// offdyn: the command-line program. Thin: parses, dispatches, reports.
// Exit codes: 0 success, 2 invalid scene or arguments, 3 analysis failed.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <sstream>

#include "cli/setup.hpp"
#include "modules/rao_check.hpp"
#include "engine/compare.hpp"
#include "engine/plugin.hpp"
#include "engine/runner.hpp"
#include "engine/scene.hpp"
#include "post/launch.hpp"
#include "engine/stages.hpp"
#include "study/surrogate.hpp"
#include "study/sweep.hpp"

using namespace offdyn;

namespace {

constexpr int kOk = 0, kInvalid = 2;

struct Common {
  std::string scene;
  std::string case_name;
  std::vector<std::string> plugins;
  bool allow_plugins = false;
};

bool load_plugins(const std::vector<std::string>& paths, Registry& reg) {
  for (const auto& p : paths) {
    std::string err;
    if (!load_plugin(p, reg, err)) {
      std::cerr << "offdyn: " << err << '\n';
      return false;
    }
  }
  return true;
}

// Reads the scene and loads the plugins it needs (only if allowed).
bool open_scene(const Common& c, Registry& reg, SceneFile& scene) {
  Diagnostics diag;
  if (!load_scene_file(c.scene, scene, diag)) {
    std::cerr << diag.format(c.scene, scene.map);
    return false;
  }
  const auto wanted = scene_plugins(scene.doc, scene.path.parent_path());
  if (!wanted.empty() && !c.allow_plugins) {
    for (const auto& p : wanted)
      std::cerr << c.scene << ": error: /plugins: the scene asks to load plugin '" << p.string()
                << "'; a scene never loads code by itself: pass --allow-plugins to allow it\n";
    return false;
  }
  std::vector<std::string> paths;
  for (const auto& p : wanted) paths.push_back(p.string());
  return load_plugins(paths, reg);
}

// The model of one configuration (a case, or "" for the base scene); problems go to diag.
std::unique_ptr<Model> compile_case(const Registry& reg, const SceneFile& scene, const std::string& case_name,
                                    const Overrides& o, Diagnostics& diag) {
  diag.set_case(case_name);
  json doc;
  std::unique_ptr<Model> model;
  if (apply_case(scene.doc, case_name, doc, diag)) {
    apply_overrides(doc, o, reg, diag);
    if (diag.ok()) model = compile_scene(doc, reg, diag, scene.path.parent_path());
  }
  return diag.ok() ? std::move(model) : nullptr;
}

std::unique_ptr<Model> prepare(const Common& c, const Registry& reg, const SceneFile& scene,
                               const std::string& case_name, const Overrides& o) {
  Diagnostics diag;
  auto model = compile_case(reg, scene, case_name, o, diag);
  if (!diag.ok()) std::cerr << diag.format(c.scene, scene.map);
  return model;
}

// Every configuration of a scene compiled (the base scene and each case,
// or only `only_case` when given): the report of their problems, one line
// per cause, empty when all compile. `first` receives the first
// configuration's model (validate --channels lists it).
std::string check_cases(const Registry& reg, const SceneFile& scene, const std::string& file,
                        const std::string& only_case, std::size_t* count = nullptr,
                        std::unique_ptr<Model>* first = nullptr) {
  std::vector<std::string> cases = {only_case};
  if (only_case.empty() && scene.doc.contains("cases") && scene.doc["cases"].is_object())
    for (const auto& [k, v] : scene.doc["cases"].items()) cases.push_back(k);
  std::vector<std::pair<std::string, Diagnostics>> runs;
  for (const auto& c : cases) {
    runs.push_back({c, Diagnostics()});
    auto model = compile_case(reg, scene, c, {}, runs.back().second);
    if (first && c == cases.front()) *first = std::move(model);
  }
  if (count) *count = cases.size();
  // A problem of the base scene shows in every case: written once, naming where it occurs.
  return format_by_case(runs, file, scene.map);
}

// `validate --channels`: the channels grouped by the object that outputs them, with units.
void list_channels(const Model& model, std::ostream& out) {
  std::vector<std::string> objects;
  for (const auto& ch : model.channels)
    if (std::find(objects.begin(), objects.end(), ch.object) == objects.end()) objects.push_back(ch.object);
  std::size_t width = 0;
  for (const auto& ch : model.channels) width = std::max(width, ch.name.size() - ch.object.size());
  for (const auto& obj : objects) {
    const auto first = std::find_if(model.channels.begin(), model.channels.end(),
                                    [&](const Channel& c) { return c.object == obj; });
    out << obj << "  (" << first->object_type << ")\n";
    for (const auto& ch : model.channels) {
      if (ch.object != obj) continue;
      std::string q = ch.name.substr(obj.size() + 1), unit = "[" + ch.unit + "]";
      out << "  " << q << std::string(width + 1 - q.size(), ' ') << unit << std::string(unit.size() < 9 ? 9 - unit.size() : 1, ' ')
          << (ch.vector() ? "x y z  " : ch.size > 1 ? "[" + std::to_string(ch.size) + "]" + std::string(ch.size < 10 ? 4 : 3, ' ') : "       ") << ch.doc << '\n';
    }
  }
}

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("scene", c.scene, "scene file (JSON with comments)")->required();
  cmd->add_option("--case", c.case_name, "case of the scene to use (a merge patch in 'cases')");
  cmd->add_option("--plugin", c.plugins, "load element types from a shared library (repeatable)");
  cmd->add_flag("--allow-plugins", c.allow_plugins, "allow the plugins the scene names to be loaded");
}

// Ctrl-C and SIGTERM end a run cleanly (exit 130, results kept): the handler
// only sets the engine's stop flag. SA_RESETHAND: a second one ends it at once.
void on_stop_signal(int sig) { request_stop(sig); }
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int run_cli(int argc, char** argv);

int main(int argc, char** argv) {
  // Last line of defence: a bug must still end with a message and an exit code, not a crash.
  try {
    return run_cli(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "offdyn: internal error: " << e.what() << " (please report this with the scene)\n";
    return 3;
  }
}

int run_cli(int argc, char** argv) {
  CLI::App app{"offdyn: multibody dynamics with offshore modules"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "offdyn 0.1.0");

  Common run_c, val_c;
  std::string out_dir, solver;
  double dt = 0, t_end = -1;
  bool quiet = false, markdown = false, channels = false;
  std::vector<std::string> list_plugins;

  auto* run = app.add_subcommand("run", "run the analysis stages of a scene and write results");
  add_common(run, run_c);
  run->add_option("--out", out_dir, "output folder (default results/SCENE[-CASE])");
  run->add_option("--solver", solver, "override the solver of the dynamic stages, with settings as for compare: generalized_alpha:dt=0.01:newton_tolerance=1e-4");
  run->add_option("--dt", dt, "override the fixed time step")->check(CLI::PositiveNumber);
  run->add_option("--t-end", t_end, "override the duration of the dynamic stages (0: statics only)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet,-q", quiet, "no progress report");
  bool force = false;
  run->add_flag("--force", force, "run even if the fixed time step is above the stability limit");
  double max_wall = 0;
  run->add_option("--max-wall", max_wall, "stop after this many seconds of wall-clock time (exit 3, results kept)")
      ->check(CLI::PositiveNumber);
  bool vtk = false;
  run->add_flag("--vtk", vtk, "also write a ParaView series (animation.pvd, vtk/): bodies, lines, ropes, the sea");
  std::vector<std::string> formats;
  run->add_option("--format", formats, "result files: csv (default; timeseries.csv, ranges.csv), hdf5 (results.h5), "
                  "or both: csv,hdf5")->delimiter(',')->check(CLI::IsMember({"csv", "hdf5"}));
  std::string resume_dir;
  run->add_option("--resume", resume_dir, "go on from the checkpoint in this run folder (output.checkpoint_every), "
                  "with the scene, case and options that wrote it");
  bool strict = false;
  run->add_flag("--strict", strict, "fail (exit 3) where a stage ends with a warning: an unstable or "
                "unchecked static equilibrium, a part nothing holds");

  auto* validate = app.add_subcommand("validate", "check a scene and every case in it without running");
  add_common(validate, val_c);
  validate->add_flag("--channels", channels, "also list the output channels the scene offers, by object, with units");
  std::string expand_case;
  validate->add_option("--expand", expand_case, "print the scene CASE resolves to (patches applied, patterns "
                       "expanded; without CASE the base scene) and stop")->expected(0, 1);

  auto* compare = app.add_subcommand("compare", "run a scene with several solvers and compare cost and results");
  Common cmp_c;
  add_common(compare, cmp_c);
  std::string solvers_arg, reference_arg, cmp_out;
  std::vector<std::string> cmp_channels;
  compare->add_option("--solvers", solvers_arg, "comma-separated solvers with settings, e.g. rk4:dt=1e-3,dopri5:rtol=1e-6")
      ->required();
  compare->add_option("--reference", reference_arg, "the reference run (default dopri5:rtol=1e-10:atol=1e-12)");
  compare->add_option("--channel", cmp_channels,
                      "channel or column to compare (repeatable or comma-separated; default: the scene's outputs)");
  compare->add_option("--out", cmp_out, "folder for compare.csv (default results/SCENE-compare)");

  auto* list = app.add_subcommand("list", "list the registered element types and their parameters");
  list->add_flag("--markdown", markdown, "write the Markdown reference (docs/elements.md)");
  list->add_option("--plugin", list_plugins, "also load element types from a shared library");
  auto* rao = app.add_subcommand("rao", "check an RAO table: write rao_check.csv and rao_check.png");
  std::string rao_table, rao_conventions, rao_out = "results/rao_check";
  rao->add_option("TABLE", rao_table, "RAO table (.json or .csv)")->required();
  rao->add_option("--conventions", rao_conventions, "conventions as JSON, overriding the table's");
  rao->add_option("--out", rao_out, "output folder (default results/rao_check)");
  // plot, report: post/offdyn_post.py on the files of a finished run (docs/results.md).
  auto* plot = app.add_subcommand("plot", "PNG time histories and range graphs of a finished run");
  auto* report = app.add_subcommand("report", "RUN_DIR/report.html: settings, summary, statics, solver statistics, plots");
  std::string post_dir, post_out;
  std::vector<std::string> post_channels;
  bool post_ranges = false;
  for (auto* c : {plot, report}) c->add_option("RUN_DIR", post_dir, "results folder of `offdyn run`")->required();
  plot->add_option("--channels", post_channels, "channels or columns to plot (comma-separated; default all)")
      ->delimiter(',');
  plot->add_option("--out", post_out, "folder for the PNG files (default RUN_DIR/plots)");
  plot->add_flag("--ranges", post_ranges, "only the range graphs (ranges.csv)");
  auto* schema = app.add_subcommand("schema", "print a JSON Schema of the scene format for editors");
  schema->add_option("--plugin", list_plugins, "also load element types from a shared library");

  // sweep, limits: many runs of one scene (study/, docs/studies.md).
  auto* sweep = app.add_subcommand("sweep", "run a grid of cases of a scene on a pool of processes (or MPI ranks): "
                                   "a folder per case and DIR/sweep.csv");
  auto* limits = app.add_subcommand("limits", "the largest value of one variable (Hs) whose channel maximum stays "
                                    "under a limit, per grid point, by bisection: DIR/limits.csv and limits.png");
  Common st_c;
  study::StudyOptions st_o;
  study::LimitsOptions st_l;
  std::string st_cases, st_out;
  for (auto* c : {sweep, limits}) {
    c->add_option("scene", st_c.scene, "scene file (JSON with comments)")->required();
    c->add_option("--grid", st_o.grid, "KEY=LIST: a parameter, JSON pointer (/a/b) or dotted key (waves.seed) and "
                  "its values a:b:step or v1,v2,... (repeatable; KEY=LIST,KEY2=LIST2)")->allow_extra_args(false);
    c->add_option("--cases", st_cases, "named cases of the scene, comma-separated (times the grid)");
    c->add_option("-j,--jobs", st_o.jobs, "processes at a time (default: all cores)")->check(CLI::PositiveNumber);
    c->add_option("--out", st_out, "output folder (default results/SCENE-sweep or -limits)");
    c->add_flag("--gather", st_o.gather, "under MPI: send each case's results to rank 0 (no shared folder)");
    c->add_flag("--quiet,-q", st_o.quiet, "no progress report");
    c->add_option("--plugin", st_c.plugins, "load element types from a shared library (repeatable)");
    c->add_flag("--allow-plugins", st_c.allow_plugins, "allow the plugins the scene names to be loaded");
  }
  sweep->add_option("--channels", st_o.channels, "channels or columns in the table (comma-separated; default all)")
      ->delimiter(',');
  limits->add_option("--channel", st_l.channel, "the limited column (hoist.tension)")->required();
  limits->add_option("--max", st_l.max, "its limit: the largest maximum allowed")->required();
  limits->add_option("--over", st_l.over, "KEY=LO:HI: the variable searched and its range (hs=0.5:4)")->required();
  limits->add_option("--tol", st_l.tol, "bisection stops when the bracket is this narrow (default (HI-LO)/64)")
      ->check(CLI::PositiveNumber);

  // surrogate train: a network from static samples of the scene (study/surrogate.hpp, docs/surrogate.md).
  auto* surrogate = app.add_subcommand("surrogate", "neural-network surrogates of quasi-static forces");
  surrogate->require_subcommand(1);
  auto* train = surrogate->add_subcommand("train", "sample the scene's statics over its surrogate_training block and "
                                          "train a network: net.json and samples.csv beside it");
  Common sur_c;
  study::SurrogateOptions sur_o;
  add_common(train, sur_c);
  train->add_option("--out", sur_o.out, "the network file to write (samples.csv goes beside it)")->required();
  train->add_option("--samples", sur_o.samples, "static runs (default: the block's samples)")->check(CLI::PositiveNumber);
  train->add_option("--hidden", sur_o.hidden, "hidden layer widths, e.g. 16,16 (default: the block's)")
      ->delimiter(',')->check(CLI::Range(1, 128));
  train->add_option("--seed", sur_o.seed, "seed of the sampling and training (default: the block's)")->check(CLI::NonNegativeNumber);
  train->add_option("-j,--jobs", sur_o.jobs, "processes at a time (default: all cores)")->check(CLI::PositiveNumber);
  train->add_flag("--quiet,-q", sur_o.quiet, "no progress report");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kInvalid;
  }

  if (*plot || *report) {
    std::vector<std::string> args = {*plot ? "plot" : "report", post_dir};
    if (!post_channels.empty()) {
      std::string list;
      for (const auto& c : post_channels) list += (list.empty() ? "" : ",") + c;
      args.insert(args.end(), {"--channels", list});
    }
    if (!post_out.empty()) args.insert(args.end(), {"--out", post_out});
    if (post_ranges) args.push_back("--ranges");
    return run_post(args, std::cerr);
  }

  Registry reg;
  register_builtin_types(reg);

  if (*rao) {
    json conv;
    if (!rao_conventions.empty()) {
      try {
        conv = json::parse(rao_conventions);
      } catch (const json::parse_error& e) {
        std::cerr << "--conventions: not valid JSON: " << e.what() << '\n';
        return kInvalid;
      }
    }
    if (write_rao_check(rao_table, conv, rao_out, std::cerr) != 0) return kInvalid;
    const std::filesystem::path dir(rao_out);
    return run_post({"rao", (dir / "rao_check.csv").string(), (dir / "rao_check.png").string()}, std::cerr);
  }

  if (*list || *schema) {
    if (!load_plugins(list_plugins, reg)) return kInvalid;
    if (*schema) std::cout << scene_schema(reg).dump(2) << '\n';
    else std::cout << (markdown ? registry_markdown(reg) : registry_listing(reg));
    return kOk;
  }

  if (*validate) {
    if (!load_plugins(val_c.plugins, reg)) return kInvalid;
    SceneFile scene;
    if (!open_scene(val_c, reg, scene)) return kInvalid;
    if (validate->count("--expand")) {  // the resolved scene of one case, runnable as it is
      Diagnostics diag;
      diag.set_case(expand_case);
      json doc;
      if (!apply_case(scene.doc, expand_case, doc, diag)) {
        std::cerr << diag.format(val_c.scene, scene.map);
        return kInvalid;
      }
      doc.erase("cases");
      std::cout << doc.dump(2) << '\n';
      return kOk;
    }
    std::size_t count = 0;
    std::unique_ptr<Model> first;
    const std::string report = check_cases(reg, scene, val_c.scene, val_c.case_name, &count, &first);
    if (first && channels) list_channels(*first, std::cout);
    std::cerr << report;
    if (report.empty())
      std::cerr << "offdyn: " << val_c.scene << " is valid (" << count
                << (count == 1 ? " configuration" : " configurations, base and cases") << ")\n";
    return report.empty() ? kOk : kInvalid;
  }

  if (*compare) {
    if (!load_plugins(cmp_c.plugins, reg)) return kInvalid;
    SceneFile scene;
    if (!open_scene(cmp_c, reg, scene)) return kInvalid;
    Diagnostics diag;
    CompareOptions co;
    std::stringstream list_in(solvers_arg);
    for (std::string item; std::getline(list_in, item, ',');) {
      SolverSpec spec;
      if (parse_solver_spec(item, spec, diag)) co.solvers.push_back(spec);
    }
    if (!reference_arg.empty()) {
      co.reference = {};
      parse_solver_spec(reference_arg, co.reference, diag);
    }
    if (!diag.ok()) {  // the command line's fault, not the scene's: no scene position
      std::cerr << diag.format("--solvers", SourceMap());
      return kInvalid;
    }
    json doc;
    diag.set_case(cmp_c.case_name);
    if (!diag.ok() || !apply_case(scene.doc, cmp_c.case_name, doc, diag)) {
      std::cerr << diag.format(cmp_c.scene, scene.map);
      return kInvalid;
    }
    for (const auto& arg : cmp_channels) {  // --channel a,b as --channel a --channel b
      std::stringstream names(arg);
      for (std::string name; std::getline(names, name, ',');)
        if (!name.empty()) co.channels.push_back(name);
    }
    co.progress_bar = isatty(2);
    co.out_dir = cmp_out.empty() ? std::filesystem::path("results") / (scene.path.stem().string() + "-compare")
                                 : std::filesystem::path(cmp_out);
    const int rc = compare_solvers(doc, reg, scene.path.parent_path(), co, std::cout, std::cerr);
    return rc;
  }

  if (*sweep || *limits) {
    if (!load_plugins(st_c.plugins, reg)) return kInvalid;
    SceneFile scene;
    if (!open_scene(st_c, reg, scene)) return kInvalid;
    std::stringstream names(st_cases);
    for (std::string n; std::getline(names, n, ',');)
      if (!n.empty()) st_o.cases.push_back(n);
    st_o.scene_arg = st_c.scene;
    st_o.out_dir = st_out.empty() ? std::filesystem::path("results") /
                                        (scene.path.stem().string() + (*sweep ? "-sweep" : "-limits"))
                                  : std::filesystem::path(st_out);
    install_stop_handlers();
    return *sweep ? study::sweep_command(reg, scene, st_o) : study::limits_command(reg, scene, st_o, st_l);
  }

  if (*train) {
    if (!load_plugins(sur_c.plugins, reg)) return kInvalid;
    SceneFile scene;
    if (!open_scene(sur_c, reg, scene)) return kInvalid;
    sur_o.scene_arg = sur_c.scene, sur_o.case_name = sur_c.case_name;
    install_stop_handlers();
    return study::surrogate_train_command(reg, scene, sur_o, std::cout, std::cerr);
  }

  // run
  if (!load_plugins(run_c.plugins, reg)) return kInvalid;
  SceneFile scene;
  if (!open_scene(run_c, reg, scene)) return kInvalid;
  Overrides o;
  if (!solver.empty()) {  // "type" or "type:key=value:..." as for compare
    SolverSpec spec;
    Diagnostics diag;
    if (!parse_solver_spec(solver, spec, diag)) {
      std::cerr << diag.format("--solver", SourceMap());
      return kInvalid;
    }
    o.solver = spec.type;
    o.settings = spec.settings;
  }
  if (dt > 0) o.dt = dt;
  if (t_end >= 0) o.t_end = t_end;
  // A scene with a broken case is a broken scene, whichever case is run (as validate says).
  if (const std::string report = check_cases(reg, scene, run_c.scene, ""); !report.empty()) {
    std::cerr << report << "offdyn: the scene has problems (above); nothing was run\n";
    return kInvalid;
  }
  auto model = prepare(run_c, reg, scene, run_c.case_name, o);
  if (!model) return kInvalid;
  RunOptions opt;
  opt.quiet = quiet;
  opt.force = force;
  opt.strict = strict;
  opt.max_wall = max_wall;
  opt.vtk = vtk;
  if (!formats.empty()) {
    opt.csv = std::count(formats.begin(), formats.end(), "csv") > 0;
    opt.hdf5 = std::count(formats.begin(), formats.end(), "hdf5") > 0;
  }
  opt.scene_file = run_c.scene;
  opt.case_name = run_c.case_name;
  if (!resume_dir.empty()) {  // the run goes on in its own folder
    if (!out_dir.empty() && std::filesystem::weakly_canonical(out_dir) != std::filesystem::weakly_canonical(resume_dir)) {
      std::cerr << "offdyn: error: --resume " << resume_dir << " goes on in that folder; --out " << out_dir
                << " names another\n";
      return kInvalid;
    }
    out_dir = resume_dir, opt.resume = true;
  }
  opt.out_dir = out_dir.empty() ? std::filesystem::path("results") /
                                      (scene.path.stem().string() +
                                       (run_c.case_name.empty() ? "" : "-" + run_c.case_name))
                                : std::filesystem::path(out_dir);
  install_stop_handlers();
  return run_model(*model, opt);
}
