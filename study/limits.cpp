// `offdyn limits`: per grid point the largest value of one variable (Hs)
// for which a channel's maximum stays under a limit, by bisection on whole
// runs. Each run is a case of the sweep machinery (its own folder under
// DIR/runs, resumable, seeds fixed by the scene), and each bisection round
// runs the open points together on the pool or the MPI ranks.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "engine/runner.hpp"
#include "post/launch.hpp"
#include "study/plan.hpp"

namespace offdyn::study {
namespace fs = std::filesystem;

namespace {

struct Point {
  std::string case_name;
  std::vector<json> values;  // of the grid axes
  double lo = 0, hi = 0;     // lo passes (or is the range's end), hi exceeds
  bool lo_ok = false, hi_exceeds = false;
  double max_at_lo = NAN;
  std::string status = "open";  // open, ok, above_range, below_range, failed
  std::string message;
  int runs = 0, failed_runs = 0;
};

// A run's maximum of the limited column (NaN when the run wrote none).
double column_max(const CaseResult& r, const std::string& column) {
  if (!r.channels.is_object() || !r.channels.contains(column) || !r.channels[column].is_object()) return NAN;
  const json& m = r.channels[column]["max"];
  return m.is_number() ? m.get<double>() : NAN;
}

}  // namespace

int limits_command(const Registry& reg, const SceneFile& scene, const StudyOptions& opt, const LimitsOptions& lim) {
  bool worker_done = false;
  auto disp = make_dispatcher(reg, scene, opt, worker_done);
  if (worker_done) return 0;
  std::vector<std::string> errors;
  std::vector<Axis> axes;
  for (const auto& g : opt.grid) parse_grid_arg(g, axes, errors);
  check_case_names(scene, opt.cases, errors);
  // --over KEY=LO:HI
  Axis over;
  double lo = 0, hi = 0;
  {
    const std::size_t eq = lim.over.find('='), colon = lim.over.find(':', eq == std::string::npos ? 0 : eq);
    char* end = nullptr;
    bool ok = eq != std::string::npos && eq > 0 && colon != std::string::npos;
    if (ok) {
      const std::string a = lim.over.substr(eq + 1, colon - eq - 1), b = lim.over.substr(colon + 1);
      lo = std::strtod(a.c_str(), &end);
      ok = !a.empty() && *end == 0;
      hi = std::strtod(b.c_str(), &end);
      ok = ok && !b.empty() && *end == 0 && std::isfinite(lo) && std::isfinite(hi);
    }
    if (!ok) errors.push_back("--over " + lim.over + ": expected KEY=LO:HI with numbers (hs=0.5:4)");
    else if (!(lo < hi)) errors.push_back("--over " + lim.over + ": the range is empty (LO must be below HI)");
    over.key = over.label = lim.over.substr(0, eq == std::string::npos ? 0 : eq);
    for (const auto& a : axes)
      if (a.key == over.key) errors.push_back("--over " + over.key + ": the key is also on the --grid");
  }
  if (!std::isfinite(lim.max)) errors.push_back("--max: expected a finite number");
  const double tol = lim.tol > 0 ? lim.tol : (hi - lo) / 64;
  std::vector<Axis> all = axes;
  all.push_back(over);
  if (errors.empty()) resolve_axes(scene, opt.cases, all, errors);
  std::vector<Case> grid;
  if (errors.empty()) grid = expand(scene, opt.cases, axes, errors);
  for (const auto& e : errors) std::cerr << "offdyn: error: " << e << '\n';
  if (!errors.empty()) return 2;

  // The case of point p at value v of the --over variable. The limited
  // column is added to the outputs where the scene selects others.
  auto make_case = [&](const Point& p, double v) {
    Case c;
    c.case_name = p.case_name;
    c.values = p.values;
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    const double shown = std::strtod(buf, nullptr);  // the value run is the value the label shows
    c.values.push_back(shown == std::floor(shown) && std::fabs(shown) < 1e15 ? json((long long)shown) : json(shown));
    c.label = case_label(c.case_name, all, c.values);
    std::vector<std::string> ignore;
    c.patch = compose_patch(scene, c.case_name, all, c.values, ignore);
    json resolved;
    Diagnostics quiet;
    if (case_scene(scene, c, resolved, quiet) && resolved.contains("output") && resolved["output"].is_object() &&
        resolved["output"].contains("channels") && resolved["output"]["channels"].is_array()) {
      json list = resolved["output"]["channels"];
      std::string channel = lim.channel;
      bool listed = false;
      for (const auto& x : list)
        if (x.is_string() && (x == lim.channel || lim.channel.rfind(x.get<std::string>() + ".", 0) == 0)) listed = true;
      if (!listed) {
        list.push_back(lim.channel);
        c.patch["output"]["channels"] = list;
      }
    }
    return c;
  };
  std::vector<Point> points;
  for (const auto& g : grid) {
    Point p;
    p.case_name = g.case_name, p.values = g.values, p.lo = lo, p.hi = hi;
    points.push_back(p);
  }
  // Before anything runs: every point compiles at both ends, and the channel is a column of the scene.
  {
    std::vector<Case> ends;
    for (const auto& p : points) ends.push_back(make_case(p, lo)), ends.push_back(make_case(p, hi));
    std::vector<std::string> columns;
    if (!check_cases(reg, scene, opt.scene_arg, ends, {}, std::cerr, &columns)) return 2;
    if (std::find(columns.begin(), columns.end(), lim.channel) == columns.end()) {
      const std::string g = did_you_mean(lim.channel, columns);
      std::cerr << "offdyn: error: --channel: the scene has no channel or column '" << lim.channel << "'"
                << (g.empty() ? " (offdyn validate SCENE --channels lists them)" : "; did you mean '" + g + "'?") << '\n';
      return 2;
    }
    for (const char* suffix : {".x", ".0"})  // a vector channel has several columns: one must be named
      if (std::find(columns.begin(), columns.end(), lim.channel + suffix) != columns.end()) {
        std::cerr << "offdyn: error: --channel: '" << lim.channel << "' has several columns; name one ("
                  << lim.channel << suffix << ", ...)\n";
        return 2;
      }
  }
  const fs::path runs_dir = opt.out_dir / "runs";
  // One batch: the points' cases at the given values, run together; their maxima.
  auto batch = [&](const std::vector<std::size_t>& which, const std::vector<double>& at, std::vector<double>& maxima,
                   std::vector<CaseResult>& res) {
    std::vector<Case> cs;
    for (std::size_t k = 0; k < which.size(); ++k) cs.push_back(make_case(points[which[k]], at[k]));
    check_cases(reg, scene, opt.scene_arg, cs, {}, std::cerr);  // (the costs; the ends compiled already)
    const bool complete = run_unfinished(*disp, cs, runs_dir, opt.quiet, res);
    maxima.clear();
    for (std::size_t k = 0; k < which.size(); ++k) {
      maxima.push_back(column_max(res[k], lim.channel));
      points[which[k]].runs++;
      if (res[k].status != "ok") points[which[k]].failed_runs++;
    }
    return complete;
  };
  auto exceeds = [&](double m, const CaseResult& r) { return r.status != "ok" || !(m <= lim.max); };
  std::vector<std::size_t> open;
  for (std::size_t i = 0; i < points.size(); ++i) open.push_back(i);
  std::vector<double> maxima;
  std::vector<CaseResult> res;
  // 1. The lower end.
  if (!batch(open, std::vector<double>(open.size(), lo), maxima, res)) return kExitInterrupted;
  std::size_t below = 0;
  std::string example;
  for (std::size_t k = 0; k < open.size(); ++k) {
    Point& p = points[open[k]];
    p.max_at_lo = maxima[k];
    if (res[k].status != "ok") {
      p.status = "failed", p.message = "the run at the lower end failed: " + res[k].message;
    } else if (exceeds(maxima[k], res[k])) {
      p.status = "below_range", ++below;
      char buf[160];
      std::snprintf(buf, sizeof buf, "max %s = %.6g > %.6g already at %s = %.6g", lim.channel.c_str(), maxima[k],
                    lim.max, over.key.c_str(), lo);
      p.message = buf;
      if (example.empty()) example = buf;
    } else {
      p.lo_ok = true;
    }
  }
  if (below == points.size()) {
    std::cerr << "offdyn: error: --over " << lim.over << ": the lower end already exceeds the limit" << (points.size() > 1 ? " at every grid point" : "")
              << " (" << example << "); lower the range's lower end or raise --max. The runs are in "
              << runs_dir.string() << "/\n";
    return 2;
  }
  // 2. The upper end, 3. bisection of [lo, hi] until narrower than tol.
  auto still_open = [&] {
    std::vector<std::size_t> o;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (points[i].status == "open") o.push_back(i);
    return o;
  };
  open = still_open();
  if (!open.empty()) {
    if (!batch(open, std::vector<double>(open.size(), hi), maxima, res)) return kExitInterrupted;
    for (std::size_t k = 0; k < open.size(); ++k)
      if (!exceeds(maxima[k], res[k])) points[open[k]].status = "above_range", points[open[k]].lo = hi;
  }
  while (!(open = still_open()).empty()) {
    std::vector<double> mids;
    for (std::size_t i : open) {
      if (points[i].hi - points[i].lo <= tol) points[i].status = "ok";
    }
    open = still_open();
    if (open.empty()) break;
    for (std::size_t i : open) mids.push_back(0.5 * (points[i].lo + points[i].hi));
    if (!batch(open, mids, maxima, res)) return kExitInterrupted;
    for (std::size_t k = 0; k < open.size(); ++k) {
      const double v = std::strtod(value_text(json(mids[k])).c_str(), nullptr);
      (exceeds(maxima[k], res[k]) ? points[open[k]].hi : points[open[k]].lo) = v;
    }
  }
  // limits.csv
  const fs::path table = opt.out_dir / "limits.csv";
  {
    std::ofstream out(table);
    if (!opt.cases.empty()) out << "case_name,";
    for (const auto& a : axes) out << csv_cell(a.label) << ',';
    out << csv_cell(over.label + "_limit") << ',' << csv_cell(over.label + "_exceeds") << ','
        << csv_cell(lim.channel + ".max_at_limit") << ",status,runs,failed_runs,message\n";
    for (auto& p : points) {
      if (!opt.cases.empty()) out << csv_cell(p.case_name) << ',';
      for (const auto& v : p.values) out << csv_cell(value_text(v)) << ',';
      const bool has_limit = p.status == "ok" || p.status == "above_range";
      double at_limit = NAN;
      if (has_limit) {  // the passing run nearest the limit
        const Case c = make_case(p, p.lo);
        at_limit = column_max(read_case(runs_dir / c.label, c), lim.channel);
      }
      out << (has_limit ? csv_number(json(p.lo)) : "") << ','
          << (p.status == "ok" || p.status == "open" ? csv_number(json(p.hi)) : p.status == "below_range" ? csv_number(json(lo)) : "")
          << ',' << (std::isfinite(at_limit) ? csv_number(json(at_limit)) : "") << ',' << p.status << ',' << p.runs
          << ',' << p.failed_runs << ',' << csv_cell(p.message) << '\n';
    }
  }
  std::fprintf(stderr, "offdyn: limits of %s <= %g over %s in [%g, %g] (to %g): %s\n", lim.channel.c_str(), lim.max,
               over.key.c_str(), lo, hi, tol, table.c_str());
  // The operability chart (post/offdyn_post.py): the first grid axis down, the second across.
  std::vector<std::string> args = {"limits", table.string(), (opt.out_dir / "limits.png").string(), "--value",
                                   over.label + "_limit"};
  std::string keys;
  for (const auto& a : axes) keys += (keys.empty() ? "" : ",") + a.label;
  if (!keys.empty()) args.insert(args.end(), {"--axes", keys});
  if (run_post(args, std::cerr) != 0)
    std::cerr << "offdyn: warning: no operability chart (limits.png); the table is complete\n";
  return 0;
}

}  // namespace offdyn::study
