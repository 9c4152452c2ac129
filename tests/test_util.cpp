#include "tests/test_util.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <cstdio>

#include "cli/setup.hpp"
#include "engine/scene.hpp"
#include "engine/stages.hpp"

extern char** environ;

namespace offdyn::test {

const Registry& registry() {
  static const Registry reg = [] {
    Registry r;
    register_builtin_types(r);
    return r;
  }();
  return reg;
}

std::unique_ptr<Model> compile(const std::string& text, Diagnostics& diag, const std::string& case_name) {
  json doc;
  try {
    doc = json::parse(text, nullptr, true, true);
  } catch (const std::exception& e) {
    diag.error("", std::string("test scene is not JSON: ") + e.what());
    return nullptr;
  }
  diag.set_case(case_name);
  json merged;
  if (!apply_case(doc, case_name, merged, diag)) return nullptr;
  return compile_scene(merged, registry(), diag, OFFDYN_SOURCE_DIR);
}

std::unique_ptr<Model> compile_ok(const std::string& text) {
  Diagnostics diag;
  auto m = compile(text, diag);
  EXPECT_TRUE(diag.ok()) << diag.format("scene", SourceMap::build(text));
  return m;
}

std::string compile_errors(const std::string& text) {
  Diagnostics diag;
  auto m = compile(text, diag);
  EXPECT_FALSE(diag.ok()) << "the scene compiled but should not have";
  EXPECT_EQ(m, nullptr);
  return diag.format("scene", SourceMap::build(text));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun run_offdyn_cli(const std::string& args) {
  static int calls = 0;  // ctest runs tests in parallel processes: files per process and call
  const std::string base = testing::TempDir() + "/offdyn_run_" + std::to_string(getpid()) + "_" + std::to_string(++calls);
  const int status = std::system((std::string(OFFDYN_BIN) + " " + args + " > " + base + ".out 2> " + base + ".err").c_str());
  return {WEXITSTATUS(status), read_text(base + ".out"), read_text(base + ".err")};
}

int spawn_offdyn_cli(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {OFFDYN_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, OFFDYN_BIN, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? int(pid) : -1;
}

int wait_exit_code(int pid) {
  int status = 0;
  if (waitpid(pid_t(pid), &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

CsvTable read_csv(const std::string& path) {
  CsvTable c;
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  for (std::stringstream h(line); std::getline(h, cell, ',');) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    for (std::stringstream r(line); std::getline(r, cell, ',');) row.push_back(cell);
    if (!line.empty() && line.back() == ',') row.push_back("");  // an empty last cell
    if (row.size() != c.header.size()) continue;
    for (std::size_t j = 0; j < row.size(); ++j) c.col[c.header[j]].push_back(std::strtod(row[j].c_str(), nullptr));
    c.cells.push_back(row);
  }
  return c;
}

Probe::Probe(const std::string& scene) : model(compile_ok(scene)) {
  if (!model) return;
  sys = std::make_unique<System>(*model);
  y = sys->initial_state();
  eval();
}

void Probe::eval() {
  std::vector<double> yd(y.size());
  sys->rhs(0, y.data(), yd.data());
}

const BodyLoad& Probe::load(const std::string& body) { return sys->workspace().loads[model->body_index.at(body)]; }

void Probe::set_velocity(const std::string& body, const Vec3& v) {
  const BodyDef& b = model->bodies[model->body_index.at(body)];
  const int off = b.state_offset + (b.kind == BodyKind::Rigid ? rigid_layout::v : point_layout::v);
  for (int i = 0; i < 3; ++i) y[off + i] = v[i];
  eval();
}

Vec3 Probe::net_force() {
  Vec3 f = Vec3::Zero();
  for (const auto& l : sys->workspace().loads) f += l.force;
  return f;
}

Vec3 Probe::net_moment_about_origin() {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < model->bodies.size(); ++i)
    m += sys->workspace().loads[i].moment + sys->workspace().kin[i].r.cross(sys->workspace().loads[i].force);
  return m;
}

void Recorder::sample(double time, const double* state) {
  t.push_back(time);
  y.emplace_back(state, state + n);
}

RunOutcome integrate(const Model& m, double dt_out) {
  RunOutcome out;
  System sys(m);
  std::vector<double> y = sys.initial_state();
  out.rec.n = int(y.size());
  const Stage& st = m.stages.at(0);
  out.result = st.solver->integrate(sys, y, 0.0, st.t_end, dt_out, out.rec, out.stats);
  return out;
}

StaticResult solve_static(const Model& m, System& sys, std::vector<double>& y) {
  double t = 0;
  for (const auto& st : m.stages)
    if (st.static_solver) return st.static_solver->solve(sys, y, t);
  ADD_FAILURE() << "no static stage";
  return {};
}

std::string run_stages(const Model& m, System& sys, std::vector<double>& y, double& t) {
  Recorder sink;
  return offdyn::run_stages(m, sys, y, t, sink);
}

std::vector<double> channel_value(System& sys, const std::string& name, double t,
                                  const std::vector<double>& y) {
  const Channel* c = sys.model().find_channel(name);
  EXPECT_NE(c, nullptr) << "no channel " << name;
  if (!c) return {};
  std::vector<double> row(c->size);
  sys.sample(t, y.data(), {c}, row.data());
  return row;
}

std::string pendulum(double theta0_deg, const std::string& solver, double t_end) {
  char s[1024];
  std::snprintf(s, sizeof s, R"JSON({ "parameters": { "L": 2.0, "th": "=%.17g*pi/180" },
    "bodies": [ { "name": "bob", "type": "rigid", "mass": 1, "inertia": [0.01, 0.01, 0.01],
                  "position": ["=L*sin(th)", 0, "=-L*cos(th)"] } ],
    "joints": [ { "name": "pin", "type": "revolute", "body1": "ground", "body2": "bob", "at": [0, 0, 0], "axis": [0, 1, 0] } ],
    "analysis": [ { "type": "dynamic", "t_end": %.17g, "solver": %s } ] })JSON",
                theta0_deg, t_end, solver.c_str());
  return s;
}

double pendulum_period(double theta0_deg) {
  const double L = 2, I = 0.01, m = 1, g = 9.81, Leq = (I + m * L * L) / (m * L);
  return 4 * std::sqrt(Leq / g) * std::comp_ellint_1(std::sin(theta0_deg * M_PI / 360));
}

}  // namespace offdyn::test
