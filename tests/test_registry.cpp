// The registry is the one source of truth: docs/elements.md and the schema
// are generated from it, and every type is fully described.
#include <fstream>
#include <sstream>

#include "engine/scene.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

TEST(Registry, CommittedElementReferenceIsFresh) {
  std::ifstream in(std::string(OFFDYN_SOURCE_DIR) + "/docs/elements.md");
  ASSERT_TRUE(in) << "docs/elements.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_TRUE(ss.str() == registry_markdown(test::registry()))
      << "docs/elements.md is stale: regenerate it with\n  ./build/offdyn list --markdown > docs/elements.md";
}

TEST(Registry, EveryTypeAndParameterIsDocumented) {
  for (Category c : {Category::Body, Category::Motion, Category::Force, Category::Solver})
    for (const TypeInfo* t : test::registry().list(c)) {
      EXPECT_FALSE(t->summary.empty()) << t->name;
      EXPECT_TRUE(c == Category::Solver ? bool(t->make_solver) || bool(t->make_static) : bool(t->build)) << t->name;
      for (const auto& p : t->params) EXPECT_FALSE(p.doc.empty()) << t->name << "." << p.name;
      if (c == Category::Force) {
        EXPECT_FALSE(t->outputs.empty()) << t->name << " has no documented outputs";
      }
    }
}

TEST(Registry, ExpectedTypesAreRegistered) {
  const Registry& r = test::registry();
  for (const char* b : {"rigid", "point_mass", "kinematic", "ground"}) EXPECT_TRUE(r.find(Category::Body, b)) << b;
  for (const char* m : {"harmonic", "expr", "table"}) EXPECT_TRUE(r.find(Category::Motion, m)) << m;
  for (const char* f : {"spring_damper", "rope", "clearance", "bushing", "contact", "external", "shock_absorber"})
    EXPECT_TRUE(r.find(Category::Force, f)) << f;
  for (const char* s : {"rk4", "dopri5"}) EXPECT_TRUE(r.find(Category::Solver, s)) << s;
}

TEST(Registry, DuplicateRegistrationIsAProgrammingError) {
  Registry r;
  TypeInfo t;
  t.name = "x";
  r.add(t);
  EXPECT_THROW(r.add(t), std::logic_error);
}

TEST(Registry, SchemaDescribesEveryForceType) {
  const json s = scene_schema(test::registry());
  EXPECT_EQ(s["properties"]["forces"]["items"]["$ref"], "#/$defs/force");
  std::set<std::string> types;
  for (const auto& alt : s["$defs"]["force"]["anyOf"]) types.insert(alt["properties"]["type"]["const"]);
  EXPECT_EQ(types.size(), test::registry().list(Category::Force).size());
  const json& rope = *std::find_if(s["$defs"]["force"]["anyOf"].begin(), s["$defs"]["force"]["anyOf"].end(),
                                   [](const json& a) { return a["properties"]["type"]["const"] == "rope"; });
  EXPECT_EQ(rope["additionalProperties"], false);
  EXPECT_TRUE(rope["properties"].contains("EA"));
}
