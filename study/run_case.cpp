// One case of a study: run in this process (as `offdyn run` would run the
// scene the case resolves to), and the record its folder keeps, from which
// a rerun knows it is finished and the table is written.
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/runner.hpp"
#include "study/sweep.hpp"

namespace offdyn::study {
namespace fs = std::filesystem;

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return nullptr;  // cut short by a kill: not finished
  }
}

// The last line a run wrote to its log (its error message when it wrote no summary).
std::string last_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  if (last.rfind("offdyn: ", 0) == 0) last = last.substr(8);
  return last;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int run_case_here(const Registry& reg, const SceneFile& scene, const Case& c, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::fflush(stdout), std::fflush(stderr), std::cout.flush(), std::cerr.flush();
  // The run's messages go to its own log, not between the progress lines.
  const int log = ::open((dir / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  if (log >= 0) ::dup2(log, 1), ::dup2(log, 2);
  int rc = 2;
  try {
    Diagnostics diag;
    json doc;
    std::unique_ptr<Model> model;
    if (case_scene(scene, c, doc, diag)) model = compile_scene(doc, reg, diag, scene.path.parent_path());
    if (!model) {
      std::cerr << diag.format(scene.path.string(), scene.map);
    } else {
      RunOptions opt;
      opt.quiet = true;
      opt.out_dir = dir;
      opt.scene_file = scene.path.string();
      opt.case_name = c.label;
      rc = run_model(*model, opt);
    }
  } catch (const std::exception& e) {
    std::cerr << "offdyn: internal error: " << e.what() << '\n';
    rc = 3;
  }
  std::cout.flush(), std::cerr.flush(), std::fflush(stdout), std::fflush(stderr);
  if (log >= 0) ::dup2(saved_out, 1), ::dup2(saved_err, 2), ::close(log);
  ::close(saved_out), ::close(saved_err);
  return rc;
}

void write_case_start(const fs::path& dir, const Case& c) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::remove(dir / "result.json", ec);  // unfinished until the run ends
  json values = json::array();
  for (const auto& v : c.values) values.push_back(v);
  std::ofstream(dir / "case.json") << json{{"label", c.label}, {"case", c.case_name}, {"values", values},
                                           {"patch", c.patch}}.dump(2) << '\n';
}

void write_case_result(const fs::path& dir, int exit_code, double wall_s, const std::string& crash) {
  json r = {{"exit_code", exit_code}, {"wall_s", wall_s}};
  if (!crash.empty()) r["crash"] = crash;
  std::ofstream(dir / "result.json") << r.dump(2) << '\n';
}

CaseResult read_case(const fs::path& dir, const Case& c) {
  CaseResult out;
  const json start = read_json(dir / "case.json"), result = read_json(dir / "result.json");
  // A folder of another grid's case with the same label (a changed scene or
  // case) is not this case: it is run again.
  if (!start.is_object() || !result.is_object() || start.value("patch", json()) != c.patch ||
      start.value("case", std::string()) != c.case_name)
    return out;
  out.exit_code = result.value("exit_code", -1);
  out.wall_s = result.value("wall_s", 0.0);
  const json summary = read_json(dir / "summary.json");
  if (summary.is_object() && summary.value("case", std::string()) == c.label) {
    out.status = summary.value("status", std::string("failed"));
    out.message = summary.value("error", std::string());
    if (summary.contains("channels")) out.channels = summary["channels"];
  } else {
    out.status = out.exit_code == kExitInterrupted ? "interrupted" : "failed";
    if (out.exit_code == 0)  // ran, but its files are elsewhere: an MPI rank on another machine
      out.message = "the run ended well but its summary.json is not in " + dir.string() +
                    " (under MPI: is the output folder shared by the ranks? if not, use --gather)";
  }
  if (out.exit_code != 0 && out.status == "ok") out.status = "failed";
  if (out.message.empty() && out.status != "ok") {
    out.message = result.value("crash", std::string());
    if (out.message.empty()) out.message = last_line(dir / "log.txt");
  }
  return out;
}

// ------------------------------------------------------------ progress

namespace {
CaseProgress* g_progress = nullptr;

std::string duration_text(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, int(s) % 3600 / 60);
  return buf;
}
}  // namespace

void set_progress(CaseProgress* p) { g_progress = p; }
CaseProgress* progress() { return g_progress; }

CaseProgress::CaseProgress(bool quiet, std::size_t total, std::size_t already_done)
    : quiet_(quiet), tty_(isatty(2)), total_(total), skipped_(already_done), t0_(now_s()) {
  if (!quiet_ && skipped_ > 0)
    std::fprintf(stderr, "offdyn: %zu of %zu cases finished before: skipped\n", skipped_, total_);
}

void CaseProgress::started(const std::string&) {}

void CaseProgress::finished(const std::string& label, const std::string& status, double wall_s) {
  ++done_;
  if (status != "ok") ++failed_;
  if (quiet_) return;
  if (tty_) return draw();
  const std::size_t to_run = total_ - skipped_;
  const double elapsed = now_s() - t0_, left = elapsed / double(done_) * double(to_run - done_);
  std::fprintf(stderr, "case %zu/%zu %s: %s, %.2f s; about %s left\n", done_, to_run, label.c_str(), status.c_str(),
               wall_s, duration_text(left).c_str());
}

void CaseProgress::draw() {
  const std::size_t to_run = total_ - skipped_;
  const double f = to_run ? double(done_) / double(to_run) : 1;
  const int n = int(f * 30);
  const double elapsed = now_s() - t0_, left = done_ ? elapsed / double(done_) * double(to_run - done_) : 0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu cases", std::string(n, '#').c_str(), std::string(30 - n, ' ').c_str(), done_,
               to_run);
  if (failed_) std::fprintf(stderr, " (%zu not ok)", failed_);
  std::fprintf(stderr, "  elapsed %s  left ~%s   ", duration_text(elapsed).c_str(),
               done_ ? duration_text(left).c_str() : "?");
  drawn_ = true;
}

void CaseProgress::done() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace offdyn::study
