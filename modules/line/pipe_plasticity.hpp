// Elasto-plastic bending of a pipe section (issue 17, the reel-lay pipe that
// yields on the reel and the ramp's guide wheel): the wall as fibres, each
// elastic-plastic with linear kinematic hardening (Bauschinger effect),
// integrated over the section. Bending only: a fibre's strain is the bending
// strain eps = kappa_y z - kappa_z y of the SDE's curvature kappa = theta / l;
// the axial force stays elastic (EA) and is not coupled into the fibres (a
// stated limitation: yield under tension plus bending comes late by the
// fraction of sigma_y the wall tension takes).
//
// Fibre law (1-D return mapping, backward Euler from the committed state):
// the committed state is the plastic strain eps_p; the back stress is
// H eps_p with the plastic modulus H = E Et / (E - Et). Trial stress
// s = E (eps - eps_p); xi = s - H eps_p; if |xi| > sigma_y the fibre yields
// by dg = (|xi| - sigma_y) / (E + H), eps_p += dg sign(xi), and its
// consistent tangent is E H / (E + H) = Et; else it is E. For a monotonic
// strain increment the mapping is exact, so a step only needs to be short
// where the strain reverses within it.
//
// Quadrature: nf fibres equally spaced around the circumference (angles
// 2 pi j / nf, nf a multiple of 4, so the extreme fibres of bending about y
// and z are there) times nl Gauss-Lobatto radii through the wall (the outer
// and inner surface among them). With nl >= 3 the area and the second moment
// are exact (Lobatto is exact for r^3 dr), so the elastic slope is EI to
// round-off and the first yield comes at M_y = sigma_y I / R exactly; the
// plastic moment converges as O(1/nf^2): sum |sin| gives
// M_p (4 pi / nf) cot(pi / nf) / 4, -0.32 % at nf = 32 (tests/test_plasticity.cpp).
#pragma once
#include <Eigen/Dense>
#include <vector>

namespace offdyn {

struct PipePlasticity {
  double E = 0, sigma_y = 0, Et = 0, H = 0;  // H: plastic modulus of the kinematic rule
  std::vector<double> y, z, w;              // fibre coordinates in the section [m] and areas [m^2]

  // Lays out the fibres of a pipe of outer diameter D and wall t.
  void setup(double D, double t, double youngs, double yield, double hardening, int fibres, int layers);
  int fibres() const { return int(w.size()); }
  // Section moment m (the resisting moment, m = EI kappa while elastic) and
  // its consistent tangent dm/dkappa at curvature kappa = (kappa_y, kappa_z),
  // from the committed plastic strains ep (fibres() of them). ep_new, when
  // given, receives the plastic strains of this state (commit); smax the
  // largest |stress| of a fibre.
  void evaluate(const Eigen::Vector2d& kappa, const double* ep, Eigen::Vector2d& m, Eigen::Matrix2d& D,
                double* ep_new, double& smax) const;
  // Area and second moment that the fibres integrate (checks of the quadrature).
  double area() const;
  double second_moment() const;
};

}  // namespace offdyn
