// Authoring: cases that patch named objects by name, patterns, errors that
// name one cause once and point at the text as written, channels a body can
// have, and the CLI's validate --expand and --channels.
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "engine/scene.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

json resolve(const std::string& text, const std::string& case_name, Diagnostics& diag) {
  json out;
  apply_case(json::parse(text, nullptr, true, true), case_name, out, diag);
  return out;
}

json resolve_ok(const std::string& text, const std::string& case_name = "") {
  Diagnostics diag;
  diag.set_case(case_name);
  json out = resolve(text, case_name, diag);
  EXPECT_TRUE(diag.ok()) << diag.format("scene", SourceMap::build(text));
  return out;
}

std::string errors_of(const std::string& text, const std::string& case_name) {
  Diagnostics diag;
  diag.set_case(case_name);
  auto m = test::compile(text, diag, case_name);
  EXPECT_EQ(m, nullptr);
  return diag.format("scene", SourceMap::build(text));
}

const json* item(const json& scene, const std::string& section, const std::string& name) {
  for (const auto& i : scene[section])
    if (i.value("name", "") == name) return &i;
  return nullptr;
}

// A deck, three point masses from one pattern, springs from another.
const char* kScene = R"({
  "parameters": { "n": 3, "k": 1e5 },
  "bodies": [
    { "name": "deck", "type": "kinematic" },
    { "pattern": { "i": "1:n" },
      "template": { "name": "m${i}", "type": "point_mass", "mass": "=100*${i}",
                    "position": ["${2*i}", 0, "${-i}"] } } ],
  "forces": [
    { "pattern": { "i": [1, 2, 3] },
      "template": { "name": "s${i}", "type": "spring_damper", "from": "deck", "to": "m${i}",
                    "stiffness": "=k", "free_length": 1 } } ],
  "analysis": [ { "type": "static" } ],
  "cases": {
    "stiff_s2": { "forces": { "s2": { "stiffness": 2e5 } } },
    "no_s1":    { "forces": { "s1": null }, "bodies": { "m1": null } },
    "more":     { "forces": { "+": [ { "name": "s4", "type": "spring_damper", "from": "m1", "to": "m2",
                                       "stiffness": 10 } ] } },
    "plain":    { "forces": [ { "name": "only", "type": "spring_damper", "from": "deck", "to": "m1",
                                "stiffness": 1 } ] },
    "five":     { "parameters": { "n": 5 } }
  }
})";

}  // namespace

TEST(Patterns, ExpandRangesListsAndExpressionsInOrder) {
  const json s = resolve_ok(kScene);
  ASSERT_EQ(s["bodies"].size(), 4u);
  for (int i = 1; i <= 3; ++i) {
    const json& b = s["bodies"][i];
    EXPECT_EQ(b["name"], std::string("m").append(std::to_string(i)));
    EXPECT_EQ(b["mass"], std::string("=100*").append(std::to_string(i)));  // text substituted, evaluated by the loader
    EXPECT_EQ(b["position"][0], 2.0 * i);               // "${2*i}" alone keeps the number's type
    EXPECT_EQ(b["position"][2], -1.0 * i);
  }
  ASSERT_EQ(s["forces"].size(), 3u);
  EXPECT_EQ(s["forces"][2]["to"], "m3");
  auto m = test::compile_ok(kScene);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->bodies[m->body_index.at("m2")].mass, 200);
}

TEST(Patterns, ProductOfVariablesRowsAndKeys) {
  const json s = resolve_ok(R"({
    "bodies": [
      { "pattern": { "side": ["port", "stbd"], "j": "0:1:0.5" },
        "template": { "name": "b_${side}_${j*2}", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                      "markers": { "M${j*2}": [0, 0, "${j}"] } } },
      { "pattern": [ { "leg": "P1", "x": 12.5 }, { "leg": "P2", "x": -12.5 } ],
        "template": [ { "name": "${leg}", "type": "point_mass", "mass": 1, "position": ["${x}", 0, 0] },
                      { "name": "${leg}_twin", "type": "point_mass", "mass": 1, "position": ["${-x}", 0, 0] } ] },
      { "pattern": { "q": 1 }, "template": { "name": "lit$${q}", "type": "point_mass", "mass": 1 } } ] })");
  std::vector<std::string> names;
  for (const auto& b : s["bodies"]) names.push_back(b["name"]);
  // JSON objects have no order: the variables vary in the alphabetical order of their
  // names, the last fastest (j before side); rows in order; "$${" is a literal.
  const std::vector<std::string> expected = {"b_port_0", "b_stbd_0", "b_port_1", "b_stbd_1", "b_port_2", "b_stbd_2",
                                             "P1", "P1_twin", "P2", "P2_twin", "lit${q}"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(s["bodies"][4]["markers"]["M2"][2], 1.0);
  EXPECT_EQ(s["bodies"][9]["position"][0], 12.5);
}

TEST(Patterns, ErrorsPointAtTheTemplateAndNameTheInstances) {
  const std::string text = R"({
  "bodies": [
    { "name": "deck", "type": "kinematic" },
    { "pattern": { "i": "1:3" },
      "template": { "name": "m${i}", "type": "point_mass",
                    "mass": "=2 - ${i}" } } ]
})";
  const std::string e = errors_of(text, "");
  // Instances 2 and 3 have mass 0 and -1: each at the template's "mass" (line 6), naming its instance.
  EXPECT_NE(e.find("scene:6:29: error: /bodies/1/template/mass: (pattern instance i=2)"), std::string::npos) << e;
  EXPECT_NE(e.find("scene:6:29: error: /bodies/1/template/mass: (pattern instance i=3)"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 2) << e;
  // The same problem in every instance is one line naming them.
  const std::string typo = errors_of(R"({ "bodies": [ { "pattern": { "i": "1:3" },
      "template": { "name": "m${i}", "type": "point_mass", "mass": 1, "colour": "red" } } ] })", "");
  EXPECT_NE(typo.find("/bodies/0/template/colour: (pattern instances i=1; i=2; i=3)"), std::string::npos) << typo;
  EXPECT_EQ(std::count(typo.begin(), typo.end(), '\n'), 1) << typo;
  const std::string bad = errors_of(R"({
  "bodies": [ { "pattern": { "i": "1:2" },
                "template": { "name": "m${j}", "type": "point_mass", "mass": 1 } } ] })", "");
  EXPECT_NE(bad.find("scene:3:39: error: /bodies/0/template/name: (pattern instance i=1)"), std::string::npos) << bad;
  EXPECT_EQ(std::count(bad.begin(), bad.end(), '\n'), 1) << bad;  // once, not once per instance
  const std::string same = errors_of(R"({ "bodies": [ { "pattern": { "i": "1:2" },
      "template": { "name": "m", "type": "point_mass", "mass": 1 } } ] })", "");
  EXPECT_NE(same.find("every instance of the pattern would have this name"), std::string::npos) << same;
  for (const char* p : {R"({"i": "1:5:-1"})", R"({"i": "1:2:3:4"})", R"({"i": []})", R"({"i": {"a": 1}})",
                        R"([{"a": [1]}])", R"({"1i": [1]})"}) {
    const std::string t = std::string(R"({ "bodies": [ { "pattern": )") + p +
                          R"(, "template": { "name": "m${i}", "type": "point_mass", "mass": 1 } } ] })";
    EXPECT_NE(errors_of(t, "").find("/bodies/0/pattern"), std::string::npos) << p;
  }
}

TEST(CasePatches, ByNameRemovePatchAppendAndPlainArrays) {
  const json stiff = resolve_ok(kScene, "stiff_s2");
  EXPECT_EQ((*item(stiff, "forces", "s2"))["stiffness"], 2e5);
  EXPECT_EQ((*item(stiff, "forces", "s1"))["stiffness"], "=k");  // the others as they were
  const json no = resolve_ok(kScene, "no_s1");
  EXPECT_EQ(item(no, "forces", "s1"), nullptr);
  EXPECT_EQ(item(no, "bodies", "m1"), nullptr);
  EXPECT_EQ(no["forces"].size(), 2u);
  const json more = resolve_ok(kScene, "more");
  ASSERT_EQ(more["forces"].size(), 4u);
  EXPECT_EQ(more["forces"][3]["name"], "s4");
  const json plain = resolve_ok(kScene, "plain");  // RFC 7386: an array replaces the array
  ASSERT_EQ(plain["forces"].size(), 1u);
  EXPECT_EQ(plain["forces"][0]["name"], "only");
  const json five = resolve_ok(kScene, "five");  // a case's parameters reach the patterns
  EXPECT_EQ(five["bodies"].size(), 6u);
  for (const char* c : {"stiff_s2", "no_s1", "more", "plain"}) {
    Diagnostics diag;
    EXPECT_TRUE(test::compile(kScene, diag, c)) << c << ": " << diag.format("scene", SourceMap::build(kScene));
  }
}

TEST(CasePatches, ErrorsPointAtTheCaseOrTheItem) {
  const std::string text = R"({
  "bodies": [ { "name": "deck", "type": "kinematic" },
              { "name": "hook", "type": "point_mass", "mass": 10 } ],
  "forces": [ { "name": "a", "type": "spring_damper", "from": "deck", "to": "hook", "stiffness": 1 },
              { "name": "hoist", "type": "spring_damper", "from": "deck", "to": "hook", "stiffness": 1 } ],
  "cases": {
    "typo":  { "forces": { "hoisst": { "stiffness": 2 } } },
    "neg":   { "forces": { "a": null, "hoist": { "stiffness": -2 } } },
    "bad":   { "forces": { "hoist": 7 } }
  }
})";
  const std::string typo = errors_of(text, "typo");
  EXPECT_NE(typo.find("scene:7:38: error: [case typo] /cases/typo/forces/hoisst: no item named 'hoisst' in forces"),
            std::string::npos) << typo;
  EXPECT_NE(typo.find("did you mean 'hoist'?"), std::string::npos) << typo;
  // hoist is /forces/0 once 'a' is removed; the bad value is the case's, on line 8.
  const std::string neg = errors_of(text, "neg");
  EXPECT_NE(neg.find("scene:8:63: error: [case neg] /forces/0/stiffness:"), std::string::npos) << neg;
  EXPECT_NE(errors_of(text, "bad").find("a patch by name is null"), std::string::npos);
}

TEST(OneErrorPerCause, ABrokenElementDoesNotAlsoBreakWhatRefersToIt) {
  const std::string text = R"({
  "bodies": [ { "name": "deck", "type": "kinematic" },
              { "name": "hook", "type": "point_mass", "mass": 10 },
              { "name": "boom", "type": "rigidd", "mass": 10, "inertia": [1, 1, 1] } ],
  "joints": [ { "name": "foot", "type": "spherical", "body1": "ground", "body2": "boom" } ],
  "forces": [ { "name": "hoist", "type": "rope", "path": ["deck", "hok"], "EA": 1e6, "length": 1 } ],
  "output": { "channels": ["hoist.tension", "boom.position", "hook.positon"] }
})";
  const std::string e = errors_of(text, "");
  EXPECT_NE(e.find("/forces/0/path"), std::string::npos) << e;      // the rope's cause
  EXPECT_NE(e.find("/bodies/2/type"), std::string::npos) << e;      // the boom's cause
  EXPECT_EQ(e.find("'hoist.tension'"), std::string::npos) << e;     // consequences of the bad rope
  EXPECT_EQ(e.find("'boom.position'"), std::string::npos) << e;     // and of the bad body:
  EXPECT_EQ(e.find("/joints/0"), std::string::npos) << e;           // the joint on it too
  EXPECT_NE(e.find("did you mean 'hook.position'?"), std::string::npos) << e;  // a cause of its own
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3) << e;
}

TEST(Channels, APointMassHasNoAttitude) {
  auto m = test::compile_ok(R"({ "bodies": [
      { "name": "hook", "type": "point_mass", "mass": 1 },
      { "name": "box", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] } ] })");
  ASSERT_TRUE(m);
  std::vector<std::string> hook, box;
  for (const auto& c : m->channels) (c.object == "hook" ? hook : box).push_back(c.name);
  EXPECT_EQ(hook, (std::vector<std::string>{"hook.position", "hook.velocity", "hook.acceleration"}));
  EXPECT_EQ(box.size(), 5u);
  EXPECT_EQ(m->channels.front().object_type, "point_mass");
}

namespace {

using Cli = test::CliRun;

Cli offdyn_cli(const std::string& args) { return test::run_offdyn_cli(args); }

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(CliAuthoring, ValidateExpandPrintsARunnableResolvedScene) {
  const std::string path = write_scene("authoring_expand.json", kScene);
  const Cli r = offdyn_cli("validate " + path + " --expand no_s1");
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_FALSE(s.contains("cases"));
  EXPECT_EQ(s["bodies"].size(), 3u);
  EXPECT_EQ(s["forces"].size(), 2u);
  const std::string resolved = write_scene("authoring_resolved.json", r.out);
  EXPECT_EQ(offdyn_cli("validate " + resolved).code, 0);
  EXPECT_EQ(json::parse(offdyn_cli("validate " + path + " --expand").out)["bodies"].size(), 4u);
  const Cli typo = offdyn_cli("validate " + path + " --expand no_s2");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("did you mean 'no_s1'?"), std::string::npos) << typo.err;
}

TEST(CliAuthoring, AnErrorOfEveryCaseIsWrittenOnceNamingThem) {
  const std::string path = write_scene("authoring_cases.json", R"({
  "bodies": [ { "name": "hook", "type": "point_mass", "mass": -1 } ],
  "cases": { "A": { "gravity": [0, 0, -9] }, "B": { "gravity": [0, 0, -8] },
             "C": { "bodies": { "hook": { "mass": 1 } }, "gravity": "down" } }
})");
  const Cli r = offdyn_cli("validate " + path);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
  EXPECT_NE(r.err.find(":2:63: error: [the base scene, cases A, B] /bodies/0/mass"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error: [case C] /gravity"), std::string::npos) << r.err;
}

TEST(CliAuthoring, ChannelsAreListedByObjectWithUnits) {
  const std::string path = write_scene("authoring_channels.json", R"({
  "bodies": [ { "name": "hook", "type": "point_mass", "mass": 1 } ],
  "forces": [ { "name": "hoist", "type": "rope", "path": ["ground", "hook"], "EA": 1e6, "length": 1 } ] })");
  const Cli r = offdyn_cli("validate " + path + " --channels");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("hook  (point_mass)\n  position", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\nhoist  (rope)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  tension "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[N]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("euler"), std::string::npos) << r.out;
}
