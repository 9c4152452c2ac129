// Cross-section of a line: from pipe geometry and material, or given
// directly as line properties (mass per length, diameter, EA, EI, GJ).
#pragma once
#include "engine/params.hpp"

namespace offdyn {

struct LineSection {
  double mass_per_length = 0;   // structure plus contents [kg/m]
  double diameter = 0;          // hydrodynamic and buoyancy diameter [m]
  double EA = 0, EIy = 0, EIz = 0, GJ = 0, GA = 0;  // GA: shear stiffness (kappa G A) [N]
  double polar_radius2 = 0;     // axial moment of inertia per mass [m^2]
  bool pipe = false;            // stresses available (geometry given)
  double steel_area = 0, second_moment = 0, outer_radius = 0, yield_stress = 0;
  double inner_diameter = 0, wall = 0;
  double contents_pressure_factor = 0;  // inner pressure / outer water pressure (1: the seed's filled pipe)

  double outer_area() const { return 0.25 * M_PI * diameter * diameter; }
};

// Reads `section` (a ParamReader over the section object); errors go to it.
LineSection read_section(const ParamReader& s);
const std::vector<ParamSpec>& section_params();

// HMH stress at the worse outer fibre of a pipe section (0 for direct
// properties) at height z, under effective tension T_eff, bending moment M
// and torque Mt: wall tension T_eff + p_e A_e - p_i A_i (effective to true
// wall force), bending, the thin-wall hoop stress (p_i D_i - p_e D_e) / (2 t)
// and torsion; the radial stress is neglected. p_e = rho_g (water_level - z)
// below the still water level, p_i = contents_pressure_factor p_e.
double pipe_von_mises(const LineSection& sec, double T_eff, double M, double Mt, double z, double rho_g,
                      double water_level);

}  // namespace offdyn
