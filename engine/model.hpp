// The compiled, immutable model (after MuJoCo's mjModel/mjData split: the
// Model never changes during a run; State and Workspace hold what does).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/body.hpp"
#include "engine/constraint.hpp"
#include "engine/environment.hpp"
#include "engine/force_element.hpp"
#include "engine/motion.hpp"

namespace offdyn {

class Integrator;
class StaticSolver;

// One output channel: a body quantity or a slot of an element's outputs.
struct Channel {
  enum class Source { BodyPosition, BodyVelocity, BodyAcceleration, BodyAngularVelocity,
                      BodyEuler, Element, Sum };
  std::string name;  // "hoist.tension", "load.position"
  int size = 1;
  std::string unit;
  Source source = Source::Element;
  int index = 0;     // body index, offset into the element output buffer, or (Sum) index into Model::sum_terms
  std::string object, object_type;  // what outputs it ("hook", "point_mass"), for listings
  std::string doc;                  // one line, where the element gives one
  bool indexed = false;             // components .0 .1 ... even for 3 of them (values along a line, per segment)
  bool vector() const { return size == 3 && !indexed; }  // columns .x .y .z
};

struct Stage {
  enum class Kind { Dynamic, Static } kind = Kind::Dynamic;
  double t_end = 0;
  std::string solver_type;
  std::shared_ptr<Integrator> solver;          // dynamic stages
  std::shared_ptr<StaticSolver> static_solver;  // static stages
  std::string pointer;
  std::vector<int> release, engage;  // constraints switched off / back on at the stage's start
};

// How the explicit solvers keep joints closed (see docs/scene-format.md).
struct ConstraintSettings {
  double baumgarte_alpha = 0;   // gamma - 2 alpha Phi' - beta^2 Phi  [1/s]
  double baumgarte_beta = 0;
  bool projection = true;       // project q and u back onto the constraints after each step
  double tolerance = 1e-11;     // |Phi| after projection [m, rad]
  int max_iterations = 10;
};

// Another start for a static stage, offered by an assembly (a slack line
// laid straight at the user's request offers its catenary): the static
// solver tries it when the equilibrium it found from the scene's start is
// unstable, before it leaves that equilibrium by continuation.
struct StaticStart {
  std::string source;           // what it is, for the notes: "line 'pipe': its catenary"
  std::vector<int> bodies;      // dynamic bodies it places
  std::vector<Vec3> positions;
  std::vector<Quat> orientations;  // rigid bodies; identity for point masses
};

// The ParaView series (output.vtk in the scene, or `offdyn run --vtk`).
struct VtkSettings {
  bool enabled = false;
  double dt = 0;            // between frames; 0: output.dt
  bool sea = true;          // the sea surface, when there are waves
  bool sea_extent = false;  // x, y given; else around the model at the start
  double x[2] = {0, 0}, y[2] = {0, 0};
  int points[2] = {41, 41};  // grid points along x and y
};

// One threshold detector of output.events (engine/events.hpp): an episode
// begins where the column crosses `threshold` and ends where it is back past
// `clear` (hysteresis); `rate`: the condition is on the column's time
// derivative estimated from consecutive output samples.
struct EventSpec {
  enum class Kind { Below, Above } kind = Kind::Below;
  bool rate = false;
  std::string name, column;  // the detector's name; the output column it watches
  int channel = -1;          // into Model::channels
  int component = 0;         // of that channel
  double threshold = 0, clear = 0, min_duration = 0;
};

struct Model {
  std::string name;
  Vec3 gravity{0, 0, -9.81};
  // The sea, wind and seabed (calm water with default density unless the scene has "environment").
  std::shared_ptr<const Environment> environment = std::make_shared<Environment>();
  std::vector<BodyDef> bodies;  // index 0 is always ground
  std::map<std::string, int> body_index;
  std::vector<std::unique_ptr<Motion>> motions;
  std::map<std::string, const Motion*> motion_by_name;
  std::vector<std::unique_ptr<ForceElement>> forces;
  std::vector<int> force_output_offset;  // into Workspace::outputs
  std::vector<std::unique_ptr<Constraint>> constraints;  // joints and drivers
  std::vector<int> constraint_output_offset;
  ConstraintSettings constraint_settings;
  int output_size = 0;
  int state_size = 0;
  int history_size = 0;  // the elements' history variables (ForceElement::history_size), all together
  std::vector<Channel> channels;  // every channel the model can output
  // Per channel of kind Sum (output.sums): the offsets into the element
  // output buffer of the channels it adds up.
  std::vector<std::vector<int>> sum_terms;
  std::vector<Stage> stages;
  double output_dt = 0.01;
  double checkpoint_every = 0;  // output.checkpoint_every (simulated s); 0: no checkpoints
  std::string fingerprint;      // of the scene compiled (engine/checkpoint.hpp), for resumed runs
  std::vector<std::string> output_channels;  // selected names; empty: all
  double divergence_limit = 1e8;
  std::vector<double> range_times;  // snapshots in ranges.csv (see ForceElement::range_abscissa)
  VtkSettings vtk;
  std::vector<EventSpec> events;  // output.events
  // What the build chose for the user where the scene left it open (a slack
  // line's sagging start, ...): printed on stderr and kept in summary.json.
  std::vector<std::string> notes;
  std::vector<StaticStart> static_starts;

  const Channel* find_channel(const std::string& name) const;
  const Constraint* find_constraint(const std::string& name) const;
};

// Column names of a channel: "x" for scalars, "x.x|y|z" for vectors, "x.0.." otherwise.
std::vector<std::string> column_names(const Channel& c);

}  // namespace offdyn
