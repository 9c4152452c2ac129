// models/slay/slay.json (issue 16): fast checks of the shipped scene's
// statics, P (air-filled) and N (water-filled): the static stage converges;
// the forces on the pipe balance (supports at S and H, rollers, seabed,
// buoyancy against its weight); the issue's channels exist; the pipe
// follows the stinger's curve (curvature 1/R over the rollers in contact);
// the two stress peaks of S-lay (overbend above the sagbend) with a low
// between them; and the stinger built as a line instead of a beam carries
// the pipe alike.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

struct Slay {
  std::unique_ptr<Model> m;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  double t = 0;
  std::string failure;
  double ch(const std::string& c, int i = 0) { return test::channel_value(*sys, c, t, y)[i]; }
  Vec3 vec(const std::string& c) { return Vec3(test::channel_value(*sys, c, t, y).data()); }
};

Slay statics(const std::string& case_name) {
  Slay s;
  const std::string text = test::read_text(std::string(OFFDYN_SOURCE_DIR) + "/models/slay/slay.json");
  Diagnostics diag;
  s.m = test::compile(text, diag, case_name);
  EXPECT_TRUE(s.m) << diag.format("slay.json", SourceMap::build(text));
  if (!s.m) return s;
  s.sys = std::make_unique<System>(*s.m);
  s.y = s.sys->initial_state();
  s.failure = test::run_stages(*s.m, *s.sys, s.y, s.t);
  return s;
}

constexpr double kG = 9.81, kOD = 0.1135;

}  // namespace

TEST(Slay, StaticsOfPAndNBalanceAndFollowTheStinger) {
  for (const char* c : {"4in-P", "4in-N"}) {
    Slay s = statics(c);
    ASSERT_TRUE(s.m);
    ASSERT_EQ(s.failure, "") << c;
    const bool filled = std::string(c) == "4in-N";
    int nel = 0;
    while (s.m->find_channel("pipe." + std::to_string(nel) + ".position")) ++nel;
    ASSERT_EQ(nel, 220);
    // The pipe: its weight (steel and contents) against the supports at S
    // and H, the rollers, the seabed and the water's buoyancy. Tolerance:
    // the static stage converges each body's residual to 1e-6 of the
    // largest load; their sum over 220 bodies stays below 1e-6 of the
    // pipe's weight (measured: 2e-8 and 1e-9).
    double weight = 0;  // the elements' masses: steel and contents
    for (int k = 0; k < nel; ++k) weight += s.m->bodies[s.m->body_index.at("pipe." + std::to_string(k))].mass * kG;
    Vec3 sum = s.vec("pipe.end_last.reaction") + s.vec("pipe.end_first.reaction");
    for (int k = 0; k < nel; ++k) {
      sum += s.vec("pipe.hydro." + std::to_string(k) + ".force") + s.vec("pipe.seabed." + std::to_string(k) + ".force");
    }
    Vec3 rollers = Vec3::Zero();
    for (int i = 1; i <= 4; ++i) rollers += s.vec("D" + std::to_string(i) + ".force");
    for (int i = 1; i <= 8; ++i) rollers += s.vec("R" + std::to_string(i) + ".force");
    sum += rollers;
    sum.z() -= weight;
    std::printf("%s: pipe weight %.1f N, unbalanced %.3g %.3g %.3g N; S %.1f N; rollers %.1f N up\n", c, weight,
                sum.x(), sum.y(), sum.z(), s.ch("pipe.end_last.reaction"), rollers.z());
    EXPECT_LT(sum.norm(), 1e-6 * weight) << c;
    // The symmetric ropes carry equal tension; the hinge turns freely.
    EXPECT_NEAR(s.ch("rope_S.tension"), s.ch("rope_P.tension"), 1e-6 * s.ch("rope_S.tension"));
    EXPECT_GT(s.ch("rope_S.tension"), 0);
    EXPECT_NEAR(s.vec("hinge.moment").norm(), 0, 1e-3);
    // The issue's channels.
    for (const char* name : {"pipe.end_last.reaction", "hinge.reaction", "hinge.moment", "rope_S.tension", "rope_P.tension",
                             "pipe.von_mises", "pipe.bending_moment", "pipe.tension", "pipe.curvature", "R1.force", "D1.force"})
      EXPECT_TRUE(s.m->find_channel(name)) << name;
    // Over the stinger the pipe's curvature is 1/R of its axis (R = 50 m
    // + r_p), on average over the joints between the first and last roller
    // in contact: within 3 % (the pipe spans 4 m between rollers as a beam,
    // sagging between them and peaking over them).
    const std::vector<double> kap = test::channel_value(*s.sys, "pipe.curvature", s.t, s.y);
    const std::vector<double> vm = test::channel_value(*s.sys, "pipe.von_mises", s.t, s.y);
    int lo = nel, hi = 0;
    for (int i = 1; i <= 8; ++i)
      if (s.ch("R" + std::to_string(i) + ".contact") > 0) {
        lo = std::min(lo, int(s.ch("R" + std::to_string(i) + ".segment")));
        hi = std::max(hi, int(s.ch("R" + std::to_string(i) + ".segment")));
      }
    ASSERT_LT(lo, hi);
    double mean = 0;
    for (int k = lo; k < hi; ++k) mean += kap[k] / (hi - lo);
    std::printf("%s: curvature over the stinger %.5f 1/m, 1/R %.5f\n", c, mean, 1 / (50 + kOD / 2));
    EXPECT_NEAR(mean * (50 + kOD / 2), 1, 0.03);
    // Two stress peaks: the overbend (on the stinger) above the sagbend (near
    // the seabed), with a minimum between.
    int ko = 0, ks = 0;
    for (int k = 0; k + 1 < nel; ++k) {
      const double z = s.ch("pipe." + std::to_string(k) + ".position", 2);
      if (vm[k] > vm[ko]) ko = k;
      if (z < -90 && vm[k] > vm[ks]) ks = k;
    }
    double between = vm[ks];
    for (int k = ks; k < ko; ++k) between = std::min(between, vm[k]);
    std::printf("%s: overbend %.1f MPa at joint %d, sagbend %.1f MPa at joint %d, between %.1f MPa\n", c, vm[ko] / 1e6,
                ko, vm[ks] / 1e6, ks, between / 1e6);
    EXPECT_GT(ko, ks);
    EXPECT_GT(vm[ko], 3 * vm[ks]);
    EXPECT_LT(between, 0.9 * vm[ks]);
  }
}

TEST(Slay, TheStingerAsALineCarriesThePipeAlike) {
  // The shipped stinger is a curved beam; case 4in-P-line-stinger builds it
  // as a straight line of rigid elements with the rollers on posts up to the
  // same curve. The pipe sees the same rollers, so its statics agree to the
  // stinger's own small deflection (EI 5e9 N m^2): the force at S and the
  // rope tension within 3 %, the overbend's peak stress within 1 %.
  Slay b = statics("4in-P"), l = statics("4in-P-line-stinger");
  ASSERT_TRUE(b.m && l.m);
  ASSERT_EQ(b.failure, "");
  ASSERT_EQ(l.failure, "");
  EXPECT_NE(b.m->find_channel("stinger.16.position"), nullptr);  // beam: nodes 0 ... 16
  EXPECT_EQ(l.m->find_channel("stinger.8.position"), nullptr);   // line: elements 0 ... 7
  const double Sb = b.ch("pipe.end_last.reaction"), Sl = l.ch("pipe.end_last.reaction");
  const std::vector<double> vb = test::channel_value(*b.sys, "pipe.von_mises", b.t, b.y),
                            vl = test::channel_value(*l.sys, "pipe.von_mises", l.t, l.y);
  const double mb = *std::max_element(vb.begin(), vb.end()), ml = *std::max_element(vl.begin(), vl.end());
  std::printf("P_X(S) beam %.2f N, line %.2f N; ropes %.1f, %.1f N; overbend %.2f, %.2f MPa\n", Sb, Sl,
              b.ch("rope_S.tension"), l.ch("rope_S.tension"), mb / 1e6, ml / 1e6);
  EXPECT_NEAR(Sl / Sb, 1, 1e-3);
  EXPECT_NEAR(l.ch("rope_S.tension") / b.ch("rope_S.tension"), 1, 0.03);
  EXPECT_NEAR(ml / mb, 1, 0.01);
}
