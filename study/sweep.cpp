// `offdyn sweep`: the grid's cases checked, run (skipping the finished
// ones) and tabulated in sweep.csv from what each case's folder records, so
// that the table is the same whoever ran the cases.
#include "study/plan.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <set>

#include "engine/integrator.hpp"
#include "engine/runner.hpp"
#include "engine/stages.hpp"

namespace offdyn::study {
namespace fs = std::filesystem;

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : ch == '\n' || ch == '\r' ? std::string(" ") : std::string(1, ch);
  return q + "\"";
}

std::string csv_number(const json& v) {
  if (!v.is_number()) return "";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());  // round-trips: the table holds the run's doubles
  return buf;
}

void check_case_names(const SceneFile& scene, const std::vector<std::string>& names, std::vector<std::string>& errors) {
  std::vector<std::string> have;
  if (scene.doc.contains("cases") && scene.doc["cases"].is_object())
    for (const auto& [k, v] : scene.doc["cases"].items()) have.push_back(k);
  for (const auto& n : names) {
    if (std::find(have.begin(), have.end(), n) != have.end()) continue;
    const std::string g = did_you_mean(n, have);
    errors.push_back("--cases: the scene has no case '" + n + "'" +
                     (g.empty() ? (have.empty() ? " (it defines no cases)" : "") : "; did you mean '" + g + "'?"));
  }
}

bool check_cases(const Registry& reg, const SceneFile& scene, const std::string& scene_arg, std::vector<Case>& cases,
                 const std::vector<std::string>& channels, std::ostream& err, std::vector<std::string>* columns) {
  std::vector<std::pair<std::string, Diagnostics>> bad;
  bool channels_checked = false, ok = true;
  for (auto& c : cases) {
    Diagnostics diag;
    json doc;
    std::unique_ptr<Model> model;
    if (case_scene(scene, c, doc, diag)) model = compile_scene(doc, reg, diag, scene.path.parent_path());
    if (!model) {
      bad.push_back({c.label, diag});
      continue;
    }
    // The cost: simulated steps (fixed step, else output samples) times the size of the state.
    double steps = 0;
    for (const auto& st : model->stages) {
      if (st.kind != Stage::Kind::Dynamic || st.t_end <= 0) continue;
      const double h = st.solver && st.solver->fixed_step() > 0 ? st.solver->fixed_step() : model->output_dt;
      steps += st.t_end / std::max(h, 1e-12);
    }
    c.cost = std::max(steps, 1.0) * std::max(model->state_size, 1);
    if (channels_checked) continue;
    channels_checked = true;
    std::vector<std::string> names;
    for (const auto& ch : model->channels) {
      names.push_back(ch.name);
      if (ch.size > 1)
        for (const auto& col : column_names(ch)) names.push_back(col);
    }
    if (columns) *columns = names;
    for (const auto& want : channels) {
      if (std::find(names.begin(), names.end(), want) != names.end()) continue;
      const std::string g = did_you_mean(want, names);
      err << "offdyn: error: --channels: the scene has no channel or column '" << want << "'"
          << (g.empty() ? " (offdyn validate SCENE --channels lists them)" : "; did you mean '" + g + "'?") << '\n';
      ok = false;
    }
  }
  if (!bad.empty()) {
    for (std::size_t i = 0; i < bad.size() && i < 20; ++i)
      err << "offdyn: error: case " << bad[i].first << ":\n" << bad[i].second.format(scene_arg, scene.map);
    if (bad.size() > 20) err << "offdyn: ... and " << bad.size() - 20 << " more cases with problems\n";
    err << "offdyn: " << bad.size() << " of " << cases.size() << " cases do not compile; nothing was run\n";
    ok = false;
  }
  return ok;
}

std::unique_ptr<Dispatcher> make_dispatcher(const Registry& reg, const SceneFile& scene, const StudyOptions& opt,
                                            bool& worker_done) {
  worker_done = false;
  if (auto d = mpi_dispatcher(reg, scene, opt.gather, worker_done); d || worker_done) return d;
  return local_pool(reg, scene, opt.jobs);
}

bool run_unfinished(Dispatcher& d, const std::vector<Case>& cases, const fs::path& out_dir, bool quiet,
                    std::vector<CaseResult>& results) {
  std::vector<std::size_t> todo;
  results.assign(cases.size(), CaseResult());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    results[i] = read_case(out_dir / cases[i].label, cases[i]);
    if (results[i].status == "pending" || results[i].status == "interrupted") todo.push_back(i);
  }
  // The largest first: the long cases do not end up alone at the end.
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) { return cases[a].cost > cases[b].cost; });
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  CaseProgress bar(quiet, cases.size(), cases.size() - todo.size());
  set_progress(&bar);
  const bool complete = todo.empty() || d.run(cases, todo, out_dir);
  bar.done();
  set_progress(nullptr);
  for (std::size_t i : todo) results[i] = read_case(out_dir / cases[i].label, cases[i]);
  return complete;
}

namespace {

// sweep.csv: a row per case in the grid's order; per column its min and max.
void write_table(const fs::path& path, const std::vector<Case>& cases, const std::vector<Axis>& axes,
                 bool named_cases, const std::vector<CaseResult>& results, const std::vector<std::string>& channels) {
  std::vector<std::string> columns;
  std::set<std::string> all;
  for (const auto& r : results)
    if (r.channels.is_object())
      for (const auto& [k, v] : r.channels.items()) all.insert(k);
  if (channels.empty()) columns.assign(all.begin(), all.end());
  for (const auto& want : channels)  // a channel's columns, or the column itself
    for (const auto& k : all)
      if ((k == want || k.rfind(want + ".", 0) == 0) && std::find(columns.begin(), columns.end(), k) == columns.end())
        columns.push_back(k);
  std::ofstream out(path);
  out << "case";
  if (named_cases) out << ",case_name";
  for (const auto& a : axes) out << ',' << csv_cell(a.label);
  out << ",status,exit_code,wall_s";
  for (const auto& c : columns) out << ',' << csv_cell(c + ".min") << ',' << csv_cell(c + ".max");
  out << ",message\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const CaseResult& r = results[i];
    out << csv_cell(c.label);
    if (named_cases) out << ',' << csv_cell(c.case_name);
    for (const auto& v : c.values) out << ',' << csv_cell(value_text(v));
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.3f", r.wall_s);
    out << ',' << r.status << ',' << (r.exit_code >= 0 ? std::to_string(r.exit_code) : "") << ','
        << (r.status == "pending" ? "" : wall);
    for (const auto& col : columns) {
      const json s = r.channels.is_object() && r.channels.contains(col) ? r.channels[col] : json();
      out << ',' << (s.is_object() ? csv_number(s["min"]) : "") << ',' << (s.is_object() ? csv_number(s["max"]) : "");
    }
    out << ',' << csv_cell(r.message) << '\n';
  }
}

}  // namespace

int sweep_command(const Registry& reg, const SceneFile& scene, const StudyOptions& opt) {
  bool worker_done = false;
  auto disp = make_dispatcher(reg, scene, opt, worker_done);
  if (worker_done) return 0;  // an MPI rank that served cases
  std::vector<std::string> errors;
  std::vector<Axis> axes;
  for (const auto& g : opt.grid) parse_grid_arg(g, axes, errors);
  check_case_names(scene, opt.cases, errors);
  if (opt.grid.empty() && opt.cases.empty()) errors.push_back("nothing to sweep: give --grid KEY=LIST or --cases A,B");
  if (errors.empty()) resolve_axes(scene, opt.cases, axes, errors);
  std::vector<Case> cases;
  if (errors.empty()) cases = expand(scene, opt.cases, axes, errors);
  for (const auto& e : errors) std::cerr << "offdyn: error: " << e << '\n';
  if (!errors.empty()) return 2;
  if (!check_cases(reg, scene, opt.scene_arg, cases, opt.channels, std::cerr)) return 2;

  std::vector<CaseResult> results;
  const bool complete = run_unfinished(*disp, cases, opt.out_dir, opt.quiet, results);
  write_table(opt.out_dir / "sweep.csv", cases, axes, !opt.cases.empty(), results, opt.channels);
  std::size_t ok = 0, failed = 0, unfinished = 0;
  for (const auto& r : results)
    (r.status == "ok" ? ok : r.status == "failed" ? failed : unfinished)++;
  std::fprintf(stderr, "offdyn: %zu cases: %zu ok, %zu failed, %zu unfinished; table %s\n", cases.size(), ok, failed,
               unfinished, (opt.out_dir / "sweep.csv").c_str());
  if (!complete) {
    std::fprintf(stderr, "offdyn: sweep interrupted; finished cases are kept, and a rerun of the same command runs "
                         "only the others\n");
    return kExitInterrupted;
  }
  return 0;
}

}  // namespace offdyn::study
