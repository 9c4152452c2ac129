// Proves that a right-hand-side evaluation allocates nothing: global
// operator new is replaced by a counting one, and a model holding every
// element type is evaluated many times after a warm-up.
#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
bool g_counting = false;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace offdyn;

namespace {
// The allocations of `evaluations` right-hand sides of the model at its
// initial state (times 0, 0.01, ...), after one warm-up evaluation
// (muparser builds its stack on first use).
long rhs_allocations(const Model& m, int evaluations) {
  System sys(m);
  auto y = sys.initial_state();
  std::vector<double> yd(y.size());
  sys.rhs(0.0, y.data(), yd.data());
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < evaluations; ++i) sys.rhs(0.01 * i, y.data(), yd.data());
  g_counting = false;
  return g_allocations.load();
}
}  // namespace

TEST(NoAllocation, RhsOfAModelWithEveryElementTypeAndJoints) {
  auto m = test::compile_ok(R"({
    "environment": { "water": { "depth": 100 }, "current": { "profile": [[0, 1], [-100, 0.1]] },
                     "waves": { "type": "jonswap", "hs": 2, "tp": 8, "components": 50, "spreading_s": 2 },
                     "seabed": { "stiffness": 1e5, "friction": { "axial": 0.2, "lateral": 0.4 } },
                     "wind": { "speed": 10 } },
    "probes": [ { "name": "wp", "at": [0, 0, -5] } ],
    "motions": { "ship": { "type": "rao", "rao": "tests/data/rao_heave.json" },
                 "deck": { "type": "harmonic", "ramp": 2, "heave": [ { "amplitude": 0.5, "period": 8 } ],
                           "roll": [ { "amplitude": 0.02, "period": 10 } ] },
                 "pay": { "type": "expr", "value": "0.1*t" },
                 "tab": { "type": "table", "interpolation": "cubic", "points": [[0, 0], [1, 100], [2, 0], [3, 50]] } },
    "bodies": [ { "name": "vessel", "type": "kinematic", "motion": "deck", "markers": { "tip": [0, 0, 20] } },
                { "name": "barge", "type": "kinematic", "motion": "ship" },
                { "name": "load", "type": "rigid", "mass": 1000, "shape": { "box": [1, 1, 1] }, "position": [0, 0, 0.5] },
                { "name": "hook", "type": "point_mass", "mass": 50, "position": [0, 0, 5] },
                { "name": "arm", "type": "rigid", "mass": 10, "inertia": [1, 2, 3, 0.1, 0, 0], "position": [1, 0, 3] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["vessel.tip", "hook"], "EA": 1e7, "payout": "pay" },
                { "name": "sling", "type": "spring_damper", "from": "hook", "to": { "body": "load", "point": [0, 0, 0.5] },
                  "stiffness": 1e6, "damping": 1e3, "acts": "tension", "gap": 0.01 },
                { "name": "deck", "type": "contact", "body": "load", "points": [[0.5, 0.5, -0.5], [-0.5, -0.5, -0.5]],
                  "surface": { "body": "vessel" }, "stiffness": 1e8, "damping": 1e4, "friction": 0.3 },
                { "name": "guide", "type": "clearance", "from": "vessel", "to": "load", "gap": 0.03, "stiffness": 1e7 },
                { "name": "sde", "type": "bushing", "body1": "load", "body2": "arm", "stiffness": [1, 1, 1, 1, 1, 1] },
                { "name": "push", "type": "external", "body": "arm", "force": ["tab", 0, "pay"] },
                { "name": "absorber", "type": "shock_absorber", "from": "vessel", "to": "arm",
                  "S1": 1e3, "S2": 2e3, "delta1": 0.01, "delta2": 0.5 },
                { "name": "leg", "type": "morison", "body": "load", "from": [0, 0, -1], "to": [0, 0, 1], "diameter": 0.5 },
                { "name": "bed", "type": "seabed", "body": "hook", "points": [[0, 0, -105]] },
                { "name": "gust", "type": "wind", "body": "arm", "area": 2 } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "vessel", "body2": "arm", "at": [1, 0, 2.5], "axis": [0, 1, 0] },
                { "name": "slew", "type": "prescribed", "joint": "hinge", "motion": "pay" },
                { "name": "ball", "type": "spherical", "body1": "arm", "body2": "hook", "at": [0, 0, 5] },
                { "name": "travel", "type": "prescribed_point", "point": "load", "reference": "vessel", "motion": "pay" } ] })");
  ASSERT_TRUE(m);
  EXPECT_EQ(rhs_allocations(*m, 200), 0);
}

TEST(NoAllocation, SurrogateNetworkAndItsJacobian) {
  // A tanh network read from every kind of input (a hinge's angle and speed,
  // a body's pose, an expression in t) driving every kind of load: its
  // evaluation and its analytic Jacobian work in fixed-capacity buffers.
  auto m = test::compile_ok(R"({ "bodies": [
      { "name": "frame", "type": "rigid", "mass": 2, "inertia": [1, 2, 3] },
      { "name": "wheel", "type": "rigid", "mass": 1, "inertia": [1, 1, 2], "position": [0.5, 0, 0] },
      { "name": "hull", "type": "rigid", "mass": 3, "inertia": [2, 3, 4], "position": [0, 0, 1] } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "frame", "body2": "wheel", "at": [0.5, 0, 0], "axis": [0, 1, 0] } ],
    "forces": [ { "name": "net", "type": "surrogate", "network": "tests/data/surrogate/jacobian_net.json",
                  "inputs": [ { "joint": "hinge", "quantity": "angle" }, { "joint": "hinge", "quantity": "speed" },
                              { "body": "hull", "quantity": "x" }, { "body": "hull", "quantity": "y" },
                              { "body": "hull", "quantity": "z" }, { "body": "hull", "quantity": "roll" },
                              { "body": "hull", "quantity": "pitch" }, { "body": "hull", "quantity": "yaw" },
                              { "expr": "0.1*t" } ],
                  "loads": [ { "output": "torque", "joint": "hinge", "load": "torque" },
                             { "output": "push", "body": "hull", "load": "force", "direction": [1, 0, 0], "point": [0, 0, 1] },
                             { "output": "twist", "body": "frame", "load": "moment", "axis": [0, 0, 1] } ] } ] })");
  ASSERT_TRUE(m);
  EXPECT_EQ(rhs_allocations(*m, 200), 0);
  struct Null : JacobianSink {
    void add(int, int, const Mat6&, const Mat6&) override {}
  } sink;
  System sys(*m);
  auto y = sys.initial_state();
  std::vector<double> yd(y.size());
  sys.rhs(0.0, y.data(), yd.data());
  const EvalContext ctx = sys.context(0.0);
  m->forces[0]->jacobian(ctx, sink);
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i) m->forces[0]->jacobian(ctx, sink);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(NoAllocation, LargeJointedChainThroughCholmod) {
  // 60 links x 3 rows = 180 constraint rows: above the dense limit, so CHOLMOD.
  std::string bodies, joints;
  for (int i = 0; i < 60; ++i) {
    bodies += (i ? ", " : "") + std::string("{ \"name\": \"l") + std::to_string(i) +
              "\", \"type\": \"rigid\", \"mass\": 1, \"inertia\": [0.01, 0.1, 0.1], \"position\": [" +
              std::to_string(i + 0.5) + ", 0, 0] }";
    joints += (i ? ", " : "") + std::string("{ \"name\": \"j") + std::to_string(i) +
              "\", \"type\": \"spherical\", \"body1\": \"" + (i ? "l" + std::to_string(i - 1) : std::string("ground")) +
              "\", \"body2\": \"l" + std::to_string(i) + "\", \"at\": [" + std::to_string(i) + ", 0, 0] }";
  }
  auto m = test::compile_ok("{ \"bodies\": [" + bodies + "], \"joints\": [" + joints + "] }");
  ASSERT_TRUE(m);
  // CHOLMOD's own workspace comes from malloc inside the library and is not
  // counted here; what the engine itself allocates must be nothing.
  EXPECT_EQ(rhs_allocations(*m, 20), 0);
}

TEST(NoAllocation, RollersOnALine) {
  // Rollers that search a 60-element line for the element over them (one
  // pressing, with friction and damping, one clear), on a rigid frame.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "frame", "type": "rigid", "mass": 50, "inertia": [4, 5, 6], "position": [10, 0, -1] } ],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 60, "from": [0, 0, 0], "to": [30, 0, 0],
      "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e5, "EI": 2e3, "GJ": 1e3 } } ],
    "forces": [ { "name": "r1", "type": "roller", "body": "frame", "at": [10.2, 0, -0.16], "radius": 0.12,
                  "line": "pipe", "stiffness": 1e6, "damping": 1e3, "friction": 0.3 },
                { "name": "r2", "type": "roller", "body": "frame", "at": [20.2, 0, -1], "radius": 0.12,
                  "line": "pipe", "stiffness": 1e6 } ] })");
  ASSERT_TRUE(m);
  EXPECT_EQ(rhs_allocations(*m, 50), 0);
}
