// `offdyn surrogate train` (study/surrogate.hpp): the samples are static
// runs of the scene through the same stage loop as `offdyn run --t-end 0`,
// one per Latin-hypercube point, each with the block's parameters patched
// into the scene's `parameters` as a case would patch them.
#include "study/surrogate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

#include "engine/runner.hpp"
#include "post/launch.hpp"
#include "study/sweep.hpp"

namespace offdyn::study {
namespace fs = std::filesystem;

namespace {

// Samples that fail to converge are skipped; more than this fraction fails the command.
constexpr double kMaxFailed = 0.10;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Reads and checks the block against the compiled scene (the statics of
// `model`): every problem into diag, at its pointer under /surrogate_training.
void read_plan(const json& doc, const Model& model, const SurrogateOptions& opt, TrainingPlan& plan, Diagnostics& diag) {
  const std::string bp = "/surrogate_training";
  if (!doc.contains("surrogate_training")) {
    diag.error("", "the scene has no surrogate_training block", "",
               "\"surrogate_training\": {\"inputs\": [...], \"outputs\": [...]} (docs/surrogate.md)");
    return;
  }
  Parameters params;
  Diagnostics quiet;  // the scene compiled: its parameters and the block's keys are already checked
  params.load(doc.contains("parameters") ? doc["parameters"] : json(), "/parameters", quiet);
  const ParamReader br(doc["surrogate_training"], bp, surrogate_training_fields(), params, quiet, "surrogate_training");
  std::vector<std::string> names;
  if (doc.contains("parameters") && doc["parameters"].is_object())
    for (const auto& [k, v] : doc["parameters"].items()) names.push_back(k);
  std::vector<std::string> seen_names, seen_params;
  for (const auto& r : br.items("inputs")) {
    TrainingPlan::Input in{r.str("name"), r.str("parameter"), r.number("min"), r.number("max")};
    if (std::find(names.begin(), names.end(), in.parameter) == names.end()) {
      const std::string g = did_you_mean(in.parameter, names);
      diag.error(r.ptr("parameter"), "the scene has no such parameter", "\"" + in.parameter + "\"",
                 g.empty() ? (names.empty() ? std::string("a name in the scene's top-level \"parameters\" (it has none)")
                                            : "one of " + join(names))
                           : "\"" + g + "\"");
    }
    if (!(in.min < in.max))
      diag.error(r.ptr("max"), "the sampled range is empty", short_dump(r.raw("max")), "> min " + short_dump(r.raw("min")));
    if (std::find(seen_names.begin(), seen_names.end(), in.name) != seen_names.end())
      diag.error(r.ptr("name"), "two inputs have this name", "\"" + in.name + "\"", "unique names");
    if (std::find(seen_params.begin(), seen_params.end(), in.parameter) != seen_params.end())
      diag.error(r.ptr("parameter"), "two inputs set this parameter", "\"" + in.parameter + "\"", "each parameter once");
    seen_names.push_back(in.name), seen_params.push_back(in.parameter);
    plan.inputs.push_back(in);
  }
  std::vector<std::string> columns;
  for (const auto& c : model.channels)
    for (const auto& n : column_names(c)) columns.push_back(n);
  for (const auto& r : br.items("outputs")) {
    TrainingPlan::Output o{r.str("name"), r.str("channel")};
    if (std::find(columns.begin(), columns.end(), o.column) == columns.end()) {
      const std::string g = did_you_mean(o.column, columns);
      diag.error(r.ptr("channel"), "the static result has no such column", "\"" + o.column + "\"",
                 g.empty() ? "a column of static.json (offdyn validate --channels lists them)" : "\"" + g + "\"");
    }
    if (std::find(seen_names.begin(), seen_names.end(), o.name) != seen_names.end())
      diag.error(r.ptr("name"), "an input or output already has this name", "\"" + o.name + "\"", "unique names");
    seen_names.push_back(o.name);
    plan.outputs.push_back(o);
  }
  bool has_static = false;
  for (const auto& st : model.stages) has_static = has_static || st.kind == Stage::Kind::Static;
  if (!has_static)
    diag.error("/analysis", "the samples are static equilibria, and the scene has no static stage", "",
               "{\"type\": \"static\"} in analysis");
  plan.samples = opt.samples > 0 ? opt.samples : br.integer("samples");
  plan.seed = opt.seed >= 0 ? opt.seed : br.integer("seed");
  plan.validation = br.number("validation");
  if (!opt.hidden.empty()) {
    plan.hidden = opt.hidden;
  } else {
    plan.hidden.clear();
    const auto widths = br.numbers("hidden");
    for (std::size_t i = 0; i < widths.size(); ++i) {
      if (!(widths[i] >= 1) || widths[i] != std::floor(widths[i]) || widths[i] > 128)
        diag.error(bp + "/hidden/" + std::to_string(i), "a layer width is a whole number from 1 to 128",
                   short_dump(doc["surrogate_training"]["hidden"][i]), "1 to 128");
      plan.hidden.push_back(int(widths[i]));
    }
  }
  if (plan.inputs.size() > 16) diag.error(bp + "/inputs", "a network takes at most 16 inputs", std::to_string(plan.inputs.size()), "1 to 16");
}

// A uniform number in [0, 1) from the top 53 bits (the same on every platform,
// unlike std::uniform_real_distribution).
double uniform(std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<std::vector<double>> latin_hypercube(const TrainingPlan& plan, int n, unsigned long long seed) {
  std::mt19937_64 gen(seed);
  std::vector<std::vector<double>> pts(std::size_t(n), std::vector<double>(plan.inputs.size()));
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < plan.inputs.size(); ++k) {
    for (int i = 0; i < n; ++i) perm[std::size_t(i)] = i;
    for (int i = n - 1; i > 0; --i) std::swap(perm[std::size_t(i)], perm[std::size_t(gen() % std::uint64_t(i + 1))]);
    const auto& in = plan.inputs[k];
    for (int i = 0; i < n; ++i)
      pts[std::size_t(i)][k] = in.min + (in.max - in.min) * (perm[std::size_t(i)] + uniform(gen)) / n;
  }
  return pts;
}

int surrogate_train_command(const Registry& reg, const SceneFile& scene, const SurrogateOptions& opt,
                            std::ostream& out, std::ostream& err) {
  Diagnostics diag;
  diag.set_case(opt.case_name);
  json doc;
  std::unique_ptr<Model> model;
  if (apply_case(scene.doc, opt.case_name, doc, diag)) {
    Overrides statics;
    statics.t_end = 0;  // the static stages only, as --t-end 0
    apply_overrides(doc, statics, reg, diag);
    if (diag.ok()) model = compile_scene(doc, reg, diag, scene.path.parent_path());
  }
  TrainingPlan plan;
  if (model) read_plan(doc, *model, opt, plan, diag);
  if (opt.samples != 0 && opt.samples < 4) diag.error("", "--samples: too few to train and validate", std::to_string(opt.samples), ">= 4");
  if (!diag.ok()) {
    err << diag.format(opt.scene_arg, scene.map);
    return 2;
  }
  fs::path out_dir = opt.out.parent_path();
  std::error_code ec;
  if (!out_dir.empty()) fs::create_directories(out_dir, ec);
  const fs::path csv_path = out_dir / "samples.csv";

  const auto pts = latin_hypercube(plan, plan.samples, std::uint64_t(plan.seed));
  SampleTable table;
  const auto t0 = std::chrono::steady_clock::now();
  // Each sample a case of the study machinery (`offdyn sweep`'s local pool:
  // a child process per sample, opt.jobs at a time) on the scene resolved
  // here (the case applied, statics only): it writes static.json into its
  // folder, which is read back and removed (kept where the sample failed).
  SceneFile resolved = scene;
  resolved.doc = doc;
  resolved.doc.erase("cases");
  std::vector<Case> cases(pts.size());
  std::vector<std::size_t> todo(pts.size());
  std::vector<std::string> where(pts.size());
  const int digits = int(std::to_string(pts.size()).size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::ostringstream label, w;
    label << "sample-" << std::setw(digits) << std::setfill('0') << i;
    cases[i].label = label.str();
    cases[i].patch = {{"parameters", json::object()}};
    w << "sample " << i << " (" << std::setprecision(6);
    for (std::size_t k = 0; k < plan.inputs.size(); ++k) {
      cases[i].patch["parameters"][plan.inputs[k].parameter] = pts[i][k];
      w << (k ? ", " : "") << plan.inputs[k].parameter << " = " << pts[i][k];
    }
    w << ")";
    where[i] = w.str(), todo[i] = i;
  }
  const fs::path runs = out_dir / "samples";
  fs::remove_all(runs, ec);
  CaseProgress bar(opt.quiet, pts.size(), 0);
  set_progress(&bar);
  const bool whole = local_pool(reg, resolved, opt.jobs)->run(cases, todo, runs);
  set_progress(nullptr);
  bar.done();
  if (!whole) {
    err << "offdyn: surrogate: interrupted; the samples so far are in " << runs.string() << '\n';
    return kExitInterrupted;
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const fs::path dir = runs / cases[i].label;
    const CaseResult cr = read_case(dir, cases[i]);
    json st;
    if (cr.status == "ok") {
      std::ifstream in(dir / "static.json");
      try {
        st = json::parse(in);
      } catch (const json::exception&) {
        st = nullptr;
      }
    }
    std::vector<double> r = pts[i];
    bool finite = st.is_object();
    for (const auto& o : plan.outputs) {
      const double v = finite && st.contains(o.column) && st[o.column].is_number() ? st[o.column].get<double>() : NAN;
      finite = finite && std::isfinite(v);
      r.push_back(v);
    }
    if (cr.status != "ok") {
      table.failures.push_back(where[i] + ": " + (cr.message.empty() ? cr.status : cr.message) + " (" +
                               (dir / "log.txt").string() + ")");
    } else if (!finite) {
      table.failures.push_back(where[i] + ": an output column is missing or not finite at the equilibrium");
    } else {
      table.rows.push_back(std::move(r));
      fs::remove_all(dir, ec);
    }
  }
  if (table.failures.empty()) fs::remove_all(runs, ec);
  table.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::ofstream csv(csv_path);
    for (const auto& in : plan.inputs) csv << in.name << ',';
    for (std::size_t j = 0; j < plan.outputs.size(); ++j) csv << plan.outputs[j].name << (j + 1 < plan.outputs.size() ? "," : "\n");
    csv << std::setprecision(17);
    for (const auto& r : table.rows)
      for (std::size_t j = 0; j < r.size(); ++j) csv << r[j] << (j + 1 < r.size() ? "," : "\n");
    if (!csv) {
      err << "offdyn: error: cannot write " << csv_path.string() << '\n';
      return 3;
    }
  }
  const std::size_t failed = table.failures.size();
  out << "offdyn: surrogate: " << table.rows.size() << " of " << pts.size() << " static samples converged in "
      << std::fixed << std::setprecision(2) << table.wall_seconds << " s; wrote " << csv_path.string() << '\n'
      << std::defaultfloat;
  for (std::size_t i = 0; i < failed && i < 5; ++i) err << "offdyn: surrogate: skipped " << table.failures[i] << '\n';
  if (failed > 5) err << "offdyn: surrogate: ... and " << failed - 5 << " more skipped\n";
  if (double(failed) > kMaxFailed * double(pts.size())) {
    err << "offdyn: error: " << failed << " of " << pts.size() << " samples failed (more than "
        << int(100 * kMaxFailed) << " %): narrow the ranges of surrogate_training or make the statics converge there; "
        << "first: " << table.failures.front() << '\n';
    return 3;
  }
  std::string names, range, hidden;
  for (const auto& in : plan.inputs) {
    names += (names.empty() ? "" : ",") + in.name;
    std::ostringstream r;
    r << std::setprecision(17) << in.min << ':' << in.max;
    range += (range.empty() ? "" : ",") + r.str();
  }
  for (int h : plan.hidden) hidden += (hidden.empty() ? "" : ",") + std::to_string(h);
  const json provenance = {{"scene", opt.scene_arg}, {"case", opt.case_name},
                           {"samples_requested", plan.samples}, {"samples_failed", failed},
                           {"sampling", "latin_hypercube"}, {"sampling_seconds", table.wall_seconds},
                           {"parameters", [&] { json p = json::object(); for (const auto& in : plan.inputs) p[in.name] = in.parameter; return p; }()},
                           {"channels", [&] { json c = json::object(); for (const auto& o : plan.outputs) c[o.name] = o.column; return c; }()}};
  std::ostringstream val;
  val << plan.validation;
  out.flush();
  // KEY=VALUE: a value may start with '-' (a range, a name), which argparse would take for an option.
  return run_python_script(train_script_path(),
                           {csv_path.string(), "--out=" + opt.out.string(), "--inputs=" + names, "--hidden=" + hidden,
                            "--seed=" + std::to_string(plan.seed), "--validation=" + val.str(),
                            "--input-range=" + range, "--provenance=" + provenance.dump()},
                           err, "the training script");
}

}  // namespace offdyn::study
