// Every error path of the scene loader: each bad scene is rejected with a
// message naming the JSON path and the offending value, never a crash.
#include <fstream>
#include <functional>

#include "engine/scene.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;
using offdyn::test::compile_errors;
using offdyn::test::compile_ok;

namespace {

std::string load_file_errors(const std::string& text) {
  const std::string path = testing::TempDir() + "/loader_case.json";
  std::ofstream(path) << text;
  SceneFile scene;
  Diagnostics diag;
  EXPECT_FALSE(load_scene_file(path, scene, diag));
  return diag.format("s.json", scene.map);
}

const char* kGood = R"({
  "format": "offdyn/1",
  // comments are allowed
  "parameters": { "k": "=EA/L", "EA": 2e6, "L": 2, "m": 10 },
  /* block comment */
  "bodies": [ { "name": "b", "type": "point_mass", "mass": "=m", "position": [0, 0, "=-L"] } ],
  "forces": [ { "name": "s", "type": "spring_damper", "from": [0, 0, 0], "to": "b",
                "stiffness": "=k", "free_length": "=L" } ],
  "analysis": [ { "type": "dynamic", "t_end": 0.1, "solver": { "type": "rk4", "dt": 1e-3 } } ],
  "cases": { "heavy": { "parameters": { "m": 20 } }, "drop": { "forces": null } }
})";

}  // namespace

TEST(Loader, GoodSceneWithExpressionsAndComments) {
  auto m = compile_ok(kGood);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->bodies.at(1).mass, 10);
  EXPECT_DOUBLE_EQ(m->bodies.at(1).position.z(), -2);
  EXPECT_EQ(m->forces.size(), 1u);
}

TEST(Loader, CasesAreMergePatches) {
  Diagnostics diag;
  auto heavy = test::compile(kGood, diag, "heavy");
  ASSERT_TRUE(heavy) << diag.format("s", SourceMap());
  EXPECT_DOUBLE_EQ(heavy->bodies.at(1).mass, 20);
  auto drop = test::compile(kGood, diag, "drop");  // null removes the key (RFC 7386)
  ASSERT_TRUE(drop);
  EXPECT_TRUE(drop->forces.empty());
  Diagnostics bad;
  EXPECT_FALSE(test::compile(kGood, bad, "heavvy"));
  EXPECT_NE(bad.format("s", SourceMap()).find("did you mean 'heavy'"), std::string::npos);
}

TEST(Loader, EmptyFileAndSyntaxErrorsGiveLineAndColumn) {
  EXPECT_NE(load_file_errors("").find("not valid JSON"), std::string::npos);
  const std::string e = load_file_errors("{\n  \"bodies\": [\n    { \"name\": 1, }\n  ]\n}");
  EXPECT_NE(e.find("s.json:3:"), std::string::npos) << e;
  EXPECT_NE(load_file_errors("[1, 2]").find("must be a JSON object"), std::string::npos);
  // A number no double holds is the scene's error (exit 2 at its place), not an internal one.
  const std::string big = load_file_errors("{\n  \"bodies\": [ { \"mass\": 1e400 } ]\n}");
  EXPECT_NE(big.find("s.json:2:25: error: not a usable number: '1e400' is beyond the range of a double"),
            std::string::npos) << big;
}

TEST(Loader, UnknownKeyWithSuggestionAndPosition) {
  const std::string text = "{\n \"bodies\": [ { \"name\": \"b\", \"type\": \"point_mass\", \"mass\": 1,\n   \"positon\": [0, 0, 0] } ] }";
  const std::string e = compile_errors(text);
  EXPECT_NE(e.find("scene:3:15: error: /bodies/0/positon: unknown key 'positon'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'position'"), std::string::npos) << e;
}

TEST(Loader, ReportsEveryProblemAtOnce) {
  const std::string e = compile_errors(R"({
    "bodies": [ { "name": "a", "type": "rigid", "mass": -5, "inertia": [1, 1, 1] },
                { "name": "a", "type": "point_mass", "mass": 1 },
                { "name": "c", "type": "rigidd", "mass": 1 } ],
    "forces": [ { "name": "s", "type": "spring_damper", "from": "a.nope", "to": "zz", "stiffness": "abc" } ],
    "gravity": [0, 0],
    "output": { "dt": 0, "channels": ["a.positon"] } })");
  for (const char* want : {"/bodies/0/mass: value out of range (found -5; expected number > 0)",
                           "/bodies/1/name: duplicate body name 'a'",
                           "/bodies/2/type: unknown body type 'rigidd'", "did you mean 'rigid'",
                           "/forces/0/from: body 'a' has no marker 'nope'",
                           "/forces/0/to: no body named 'zz'",
                           "/forces/0/stiffness: a string that is not an \"=expression\" (found \"abc\"",
                           "/gravity: wrong type or length", "/output/dt: value out of range",
                           "/output/channels/0: no channel named 'a.positon'"})
    EXPECT_NE(e.find(want), std::string::npos) << "missing: " << want << "\n" << e;
}

TEST(Loader, WrongTypes) {
  const std::string e = compile_errors(R"({ "bodies": { "name": "x" },
    "forces": [ 5, { "type": 3 } ], "motions": { "m": { "type": "expr" } } })");
  EXPECT_NE(e.find("/bodies: bodies must be an array"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/0: a force must be an object"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/1: a force needs a \"type\""), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/m: expr 'm' needs 'value'"), std::string::npos) << e;
}

TEST(Loader, BadExpressionsAndCircularParameters) {
  const std::string e = compile_errors(R"({ "parameters": { "a": "=b+1", "b": "=a", "c": "=sqrt(", "d": "=nope*2" },
    "bodies": [ { "name": "p", "type": "point_mass", "mass": "=1/0" } ],
    "motions": { "m": { "type": "expr", "value": "sin(" } } })");
  EXPECT_NE(e.find("/parameters/a: parameter 'a' depends on itself"), std::string::npos) << e;
  EXPECT_NE(e.find("/parameters/c: bad expression 'sqrt('"), std::string::npos) << e;
  EXPECT_NE(e.find("/parameters/d: bad expression 'nope*2'"), std::string::npos) << e;
  EXPECT_NE(e.find("/bodies/0/mass: expression '1/0' is not finite"), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/m/value: bad expression 'sin('"), std::string::npos) << e;
}

TEST(Loader, ZeroLengthsAndNonPhysicalValues) {
  const std::string e = compile_errors(R"({
    "bodies": [ { "name": "r", "type": "rigid", "mass": 1, "inertia": [1, 1, 5] },
                { "name": "s", "type": "rigid", "mass": 1, "shape": { "box": [1, 0, 1] } },
                { "name": "q", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "quaternion": [0, 0, 0, 0] } } ],
    "forces": [ { "name": "rope", "type": "rope", "path": ["ground", "ground"], "EA": 1 },
                { "name": "c", "type": "clearance", "from": "ground", "to": "q", "axis": [0, 0, 0],
                  "gap": 0.1, "stiffness": 1 },
                { "name": "k", "type": "spring_damper", "from": "ground", "to": "q", "stiffness": 1,
                  "free_length": -1 } ] })");
  EXPECT_NE(e.find("/bodies/0/inertia: inertia is not physical"), std::string::npos) << e;
  EXPECT_NE(e.find("/bodies/1/shape/box/1: value out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("/bodies/2/orientation/quaternion: quaternion of zero length"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/0/path: the initial path has zero length"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/1/axis: axis has zero length"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/2/free_length: value out of range"), std::string::npos) << e;
}

TEST(Loader, DanglingMotionsAndKinds) {
  const std::string e = compile_errors(R"({
    "motions": { "deck": { "type": "harmonic", "heave": [ { "amplitude": 1, "period": 8 } ] },
                 "pay": { "type": "expr", "value": "t" } },
    "bodies": [ { "name": "v", "type": "kinematic", "motion": "pay" },
                { "name": "w", "type": "kinematic", "motion": "dek" },
                { "name": "p", "type": "point_mass", "mass": 1 } ],
    "forces": [ { "name": "r", "type": "rope", "path": ["ground", "p"], "EA": 1, "length": 1, "payout": "deck" } ] })");
  EXPECT_NE(e.find("/bodies/0/motion: motion 'pay' is a scalar motion"), std::string::npos) << e;
  EXPECT_NE(e.find("/bodies/1/motion: no motion named 'dek'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'deck'"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/0/payout: motion 'deck' is a 6-DOF motion"), std::string::npos) << e;
}

TEST(Loader, HarmonicTermNeedsExactlyOneFrequency) {
  const std::string e = compile_errors(R"({ "motions": { "d": { "type": "harmonic",
      "roll": [ { "amplitude": 1 }, { "amplitude": 1, "omega": 1, "period": 2 } ] } } })");
  EXPECT_NE(e.find("/motions/d/roll/0: give exactly one of 'omega' and 'period'"), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/d/roll/1: give exactly one of 'omega' and 'period'"), std::string::npos) << e;
}

TEST(Loader, UnknownKeysAndTypesAreErrorsNotIgnored) {
  const std::string e = compile_errors(R"({ "environment": { "water": { "depht": 100 } },
    "joints": [ { "name": "j", "type": "universal" } ], "analysis": [ { "type": "static", "load_step": 2 } ],
    "outptu": {} })");
  EXPECT_NE(e.find("/environment/water/depht: unknown key 'depht'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'depth'"), std::string::npos) << e;
  EXPECT_NE(e.find("/joints/0/type: unknown joint type 'universal'"), std::string::npos) << e;
  EXPECT_NE(e.find("/analysis/0/load_step: unknown key 'load_step'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'load_steps'"), std::string::npos) << e;
  EXPECT_NE(e.find("/outptu: unknown key 'outptu'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'output'"), std::string::npos) << e;
}

TEST(Loader, SolverSettingsAreValidated) {
  const std::string e = compile_errors(R"({ "analysis": [
      { "type": "dynamic", "solver": { "type": "rk4", "dt": -1, "rtol": 1e-6 } },
      { "type": "dynamic", "solver": { "type": "rk5" } } ] })");
  EXPECT_NE(e.find("/analysis/0/solver/dt: value out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("/analysis/0/solver/rtol: unknown key 'rtol' in solver rk4"), std::string::npos) << e;
  EXPECT_NE(e.find("/analysis/1/solver/type: unknown solver 'rk5'"), std::string::npos) << e;
}

TEST(Loader, ErrorsInsideACasePointIntoTheCase) {
  const std::string text = "{ \"bodies\": [ { \"name\": \"p\", \"type\": \"point_mass\", \"mass\": 1 } ],\n"
                           "  \"cases\": { \"neg\": { \"bodies\": [ { \"name\": \"p\", \"type\": \"point_mass\",\n"
                           "     \"mass\": -1 } ] } } }";
  Diagnostics diag;
  EXPECT_FALSE(test::compile(text, diag, "neg"));
  const std::string e = diag.format("s", SourceMap::build(text));
  EXPECT_NE(e.find("s:3:14: error: [case neg] /bodies/0/mass: value out of range"), std::string::npos) << e;
}

TEST(Loader, MarkersPointsAndGroundAliases) {
  auto m = compile_ok(R"({
    "bodies": [ { "name": "ground", "type": "ground", "markers": { "A": [1, 2, 3] } },
                { "name": "frame", "type": "ground", "position": [10, 0, 0],
                  "orientation": { "euler_zyx_deg": [90, 0, 0] }, "markers": { "B": [1, 0, 0] } },
                { "name": "p", "type": "point_mass", "mass": 1 } ],
    "forces": [ { "name": "s1", "type": "spring_damper", "from": "ground.A", "to": "p", "stiffness": 1 },
                { "name": "s2", "type": "spring_damper", "from": "frame.B", "to": "p", "stiffness": 1 },
                { "name": "s3", "type": "spring_damper", "from": { "body": "frame", "point": [0, 1, 0] },
                  "to": "p", "stiffness": 1 } ] })");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->bodies[0].markers.at("A"), Vec3(1, 2, 3));
  System sys(*m);
  const auto y = sys.initial_state();
  // Free lengths default to the initial distances: frame.B is at (10, 1, 0) in the world.
  auto len = [&](const char* n) { return test::channel_value(sys, std::string(n) + ".length", 0, y)[0]; };
  EXPECT_NEAR(len("s1"), std::sqrt(14.0), 1e-12);
  EXPECT_NEAR(len("s2"), std::sqrt(101.0), 1e-12);
  EXPECT_NEAR(len("s3"), 9.0, 1e-12);  // (10,0,0) + Rz(90) (0,1,0) = (9, 0, 0)
}

TEST(Loader, OverridesChangeTheDynamicStages) {
  json doc = json::parse(kGood, nullptr, true, true);
  Diagnostics diag;
  Overrides o;
  o.solver = "dopri5";
  o.t_end = 2.0;
  apply_overrides(doc, o, test::registry(), diag);
  EXPECT_TRUE(diag.ok());
  EXPECT_EQ(doc["analysis"][0]["solver"], json({{"type", "dopri5"}}));  // rk4's dt is dropped
  EXPECT_EQ(doc["analysis"][0]["t_end"], 2.0);
  Overrides bad;
  bad.dt = 1e-3;
  apply_overrides(doc, bad, test::registry(), diag);
  EXPECT_NE(diag.format("", SourceMap()).find("--dt: solver 'dopri5' has no fixed step"), std::string::npos);
}

TEST(Loader, DuplicateKeysAreReportedAtTheSecondOne) {
  const std::string e = load_file_errors("{ \"bodies\": [ { \"name\": \"b\", \"type\": \"point_mass\",\n"
                                         "    \"mass\": 1, \"mass\": 2 } ] }");
  EXPECT_NE(e.find("s.json:2:16: error: /bodies/0/mass: key 'mass' is written twice"), std::string::npos) << e;
}

namespace {
// Every value of the scene (containers too) replaced, one at a time, by values of every other kind.
void pointers(const json& v, const std::string& at, std::vector<std::string>& out) {
  if (!at.empty()) out.push_back(at);
  if (v.is_object())
    for (const auto& [k, e] : v.items()) pointers(e, at + "/" + pointer_token(k), out);
  if (v.is_array())
    for (std::size_t i = 0; i < v.size(); ++i) pointers(v[i], at + "/" + std::to_string(i), out);
}
void mutate_everywhere(const json& scene, const std::function<void(const json&, const std::string&)>& check) {
  std::vector<std::string> ptrs;
  pointers(scene, "", ptrs);
  const json alternates = json::array({nullptr, -1.5, 0, "x", "=1/0", json::array(), json::array({1, 2}),
                                       json::object(), true});
  for (const auto& ptr : ptrs)
    for (const auto& alt : alternates) {
      json copy = scene;
      copy[json::json_pointer(ptr)] = alt;
      check(copy, ptr);
    }
}
}  // namespace

TEST(Loader, NoInputCrashesTheLoader) {
  const json scene = json::parse(R"({
    "parameters": { "m": 10, "k": "=m*2" },
    "motions": { "deck": { "type": "harmonic", "ramp": 1, "heave": [ { "amplitude": 1, "period": 8, "phase_deg": 3 } ] },
                 "pay": { "type": "expr", "value": "0.1*t" },
                 "tab": { "type": "table", "points": [[0, 0], [1, 1]] } },
    "bodies": [ { "name": "v", "type": "kinematic", "motion": "deck", "markers": { "tip": [0, 0, 20] } },
                { "name": "b", "type": "rigid", "mass": "=m", "shape": { "cylinder": { "diameter": 1, "length": 2 } },
                  "orientation": { "euler_zyx_deg": [1, 2, 3] }, "position": [0, 0, 1] },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [0, 0, 5] } ],
    "forces": [ { "name": "r", "type": "rope", "path": ["v.tip", "p"], "EA": 1e6, "payout": "pay", "parts": [2] },
                { "name": "s", "type": "spring_damper", "from": "p", "to": { "body": "b", "point": [0, 0, 1] }, "stiffness": "=k", "gap": 0.1 },
                { "name": "c", "type": "contact", "body": "b", "points": [[0, 0, -1]], "surface": { "body": "v" }, "stiffness": 1e6 },
                { "name": "g", "type": "clearance", "from": "v", "to": "b", "gap": 0.1, "stiffness": 1 },
                { "name": "u", "type": "bushing", "body1": "b", "body2": "p", "stiffness": [1, 1, 1, 1, 1, 1] },
                { "name": "e", "type": "external", "body": "b", "force": ["tab", 0, 1], "frame": "body" },
                { "name": "a", "type": "shock_absorber", "from": "v", "to": "b", "S1": 1, "S2": 2, "delta1": 0.1, "delta2": 1 } ],
    "joints": [ { "name": "h", "type": "revolute", "body1": "v", "body2": "b", "at": "v.tip", "axis": [0, 1, 0] },
                { "name": "d", "type": "prescribed", "joint": "h", "motion": "pay" },
                { "name": "s", "type": "spherical", "body1": "b", "body2": "p", "at": [0, 0, 5] },
                { "name": "pp", "type": "prescribed_point", "point": "p", "reference": "v", "axis": [1, 0, 0], "motion": "pay" } ],
    "constraints": { "baumgarte_alpha": 1, "projection": true },
    "analysis": [ { "type": "static", "load_steps": 2, "time": 0.5 },
                  { "type": "dynamic", "t_end": 1, "solver": { "type": "rk4", "dt": 0.1 } } ],
    "output": { "dt": 0.1, "channels": ["r.tension"] },
    "cases": { "x": { "parameters": { "m": 5 } } } })");
  ASSERT_TRUE(test::compile_ok(scene.dump()));
  int rejected = 0, total = 0;
  mutate_everywhere(scene, [&](const json& s, const std::string& ptr) {
    Diagnostics diag;
    try {
      json merged;
      if (apply_case(s, "", merged, diag)) compile_scene(merged, test::registry(), diag, OFFDYN_SOURCE_DIR);
      if (s.contains("cases") && s["cases"].is_object())
        for (const auto& [name, patch] : s["cases"].items())
          if (apply_case(s, name, merged, diag)) compile_scene(merged, test::registry(), diag, OFFDYN_SOURCE_DIR);
      json o = s;
      Overrides ov;
      ov.solver = "dopri5";
      ov.t_end = 1;
      apply_overrides(o, ov, test::registry(), diag);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "exception for " << ptr << " = " << s[json::json_pointer(ptr)].dump() << ": " << e.what();
    }
    rejected += !diag.ok();
    ++total;
  });
  // Most mutations must be caught; the rest are valid alternatives (e.g. 0 damping).
  EXPECT_GT(rejected, total / 2) << rejected << " of " << total;
}
