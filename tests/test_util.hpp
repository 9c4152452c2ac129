// Helpers shared by the tests: compile a scene from text, integrate it and
// record the state at the output times.
#pragma once
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/integrator.hpp"
#include "engine/model.hpp"
#include "engine/registry.hpp"
#include "engine/system.hpp"

namespace offdyn::test {

const Registry& registry();

// Compiles a scene given as JSON text (comments allowed). Diagnostics go to `diag`.
std::unique_ptr<Model> compile(const std::string& text, Diagnostics& diag,
                               const std::string& case_name = "");
// Compiles and fails the test with the formatted diagnostics if there are any.
std::unique_ptr<Model> compile_ok(const std::string& text);
// The formatted diagnostics of a scene that must not compile.
std::string compile_errors(const std::string& text);

struct Recorder : OutputSink {
  std::vector<double> t;
  std::vector<std::vector<double>> y;
  void sample(double time, const double* state) override;
  std::vector<double> y_dim;
  int n = 0;
};

struct RunOutcome {
  Recorder rec;
  IntegrationResult result;
  SolverStats stats;
};
// Runs the model's first dynamic stage from its initial state.
RunOutcome integrate(const Model& m, double dt_out);

// Runs the model's first static stage from y (in place); fails the test if there is none.
StaticResult solve_static(const Model& m, System& sys, std::vector<double>& y);

// Runs every stage as `offdyn run` does (release/engage switches, statics,
// dynamics without output), leaving y and t at the end. Returns the first
// failure's message, or an empty string.
std::string run_stages(const Model& m, System& sys, std::vector<double>& y, double& t);

// Value of an element channel (by full name) after evaluating f at (t, y).
std::vector<double> channel_value(System& sys, const std::string& name, double t,
                                  const std::vector<double>& y);

// The whole text of a file ("" if it cannot be read).
std::string read_text(const std::string& path);

// The offdyn program run with `args` (a shell command line): its exit code,
// stdout and stderr.
struct CliRun {
  int code = -1;
  std::string out, err;
};
CliRun run_offdyn_cli(const std::string& args);
// offdyn started with `args` (the arguments after the program), stdout and
// stderr into the file `log`, without waiting: the child's pid, or -1.
int spawn_offdyn_cli(const std::vector<std::string>& args, const std::string& log);
// The exit status of a child started so, once it ends (1000 + the signal
// when a signal ended it).
int wait_exit_code(int pid);

// A CSV file (timeseries.csv, ranges.csv, sweep.csv): the header, each row's
// cells as text (rows whose number of cells differs from the header's are
// skipped) and each column parsed with strtod.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> cells;
  std::map<std::string, std::vector<double>> col;
};
CsvTable read_csv(const std::string& path);

// A compiled scene evaluated at its initial state (velocities may be set
// after, each re-evaluating): its channels and the loads on its bodies.
struct Probe {
  std::unique_ptr<Model> model;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  explicit Probe(const std::string& scene);
  void eval();
  std::vector<double> ch(const std::string& name, double t = 0) { return channel_value(*sys, name, t, y); }
  const BodyLoad& load(const std::string& body);
  void set_velocity(const std::string& body, const Vec3& v);
  // Resultant of all element loads (without gravity): zero for internal forces.
  Vec3 net_force();
  Vec3 net_moment_about_origin();
};

// VERIFICATION.md V2, the physical pendulum: a rigid bob (m = 1 kg,
// I = 0.01 kg m^2) on a revolute joint L = 2 m above its centre, released at
// rest at theta0 (degrees), with the given solver object (JSON text).
std::string pendulum(double theta0_deg, const std::string& solver, double t_end);
// Its period 4 sqrt(Leq/g) K(sin(theta0/2)), Leq = (I + m L^2)/(m L), exact
// for any amplitude.
double pendulum_period(double theta0_deg);

}  // namespace offdyn::test
