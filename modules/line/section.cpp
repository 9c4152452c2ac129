#include "modules/line/section.hpp"

#include <algorithm>
#include <cmath>

namespace offdyn {

const std::vector<ParamSpec>& section_params() {
  static const std::vector<ParamSpec> p = {
      param("outer_diameter", PType::Number, "pipe: outer diameter (also the hydrodynamic diameter)").u("m").gt(0),
      param("wall_thickness", PType::Number, "pipe: wall thickness").u("m").gt(0),
      param("youngs_modulus", PType::Number, "pipe: Young's modulus E").u("Pa").gt(0),
      param("shear_modulus", PType::Number, "pipe: shear modulus G; default E / 2.6").u("Pa").gt(0),
      param("density", PType::Number, "pipe: density of the wall material").u("kg/m^3").gt(0),
      param("contents_density", PType::Number, "pipe: density of the contents (0: empty)").u("kg/m^3").ge(0).def(0.0),
      param("yield_stress", PType::Number, "pipe: yield stress (utilisation output)").u("Pa").gt(0),
      param("contents_pressure_factor", PType::Number, "pipe: inner pressure as a fraction of the water pressure outside (0: atmospheric, 1: equal), for the stresses").ge(0).def(0.0),
      param("mass_per_length", PType::Number, "direct: mass per length including contents").u("kg/m").gt(0),
      param("diameter", PType::Number, "direct: hydrodynamic and buoyancy diameter").u("m").gt(0),
      param("EA", PType::Number, "direct: axial stiffness").u("N").gt(0),
      param("EI", PType::Any, "direct: bending stiffness, a number or [EI_y, EI_z]").u("N m^2"),
      param("GJ", PType::Number, "direct: torsional stiffness; default EI / 1.3").u("N m^2").gt(0)};
  return p;
}

LineSection read_section(const ParamReader& s) {
  LineSection c;
  const bool geometry = s.has("outer_diameter") || s.has("wall_thickness");
  const bool direct = s.has("mass_per_length") || s.has("EA");
  if (geometry == direct) {
    s.error("", geometry ? "give pipe geometry or direct properties, not both" : "the section is empty", "",
            "outer_diameter, wall_thickness, youngs_modulus, density; or mass_per_length, diameter, EA, EI");
    return c;
  }
  auto need = [&](std::initializer_list<const char*> keys) {
    bool ok = true;
    for (const char* k : keys)
      if (!s.has(k)) {
        s.error(k, std::string("the section needs '") + k + "'");
        ok = false;
      }
    return ok;
  };
  if (geometry) {
    if (!need({"outer_diameter", "wall_thickness", "youngs_modulus", "density"})) return c;
    const double D = s.number("outer_diameter"), t = s.number("wall_thickness");
    if (2 * t >= D) {
      s.error("wall_thickness", "the wall is thicker than the radius", std::to_string(t), "< outer_diameter / 2");
      return c;
    }
    const double Di = D - 2 * t, E = s.number("youngs_modulus");
    const double G = s.has("shear_modulus") ? s.number("shear_modulus") : E / 2.6;
    const double A = M_PI / 4 * (D * D - Di * Di), I = M_PI / 64 * (std::pow(D, 4) - std::pow(Di, 4));
    const double ms = s.number("density") * A, mc = s.number("contents_density") * M_PI / 4 * Di * Di;
    c.mass_per_length = ms + mc;
    c.diameter = D;
    c.EA = E * A;
    c.EIy = c.EIz = E * I;
    c.GJ = G * 2 * I;
    c.GA = 0.5 * G * A;  // thin-walled tube: shear coefficient 1/2
    c.polar_radius2 = (ms * (D * D + Di * Di) / 8 + mc * Di * Di / 8) / c.mass_per_length;
    c.pipe = true;
    c.steel_area = A;
    c.second_moment = I;
    c.outer_radius = D / 2;
    c.yield_stress = s.has("yield_stress") ? s.number("yield_stress") : 0.0;
    c.inner_diameter = Di;
    c.wall = t;
    c.contents_pressure_factor = s.number("contents_pressure_factor");
  } else {
    if (!need({"mass_per_length", "diameter", "EA"})) return c;
    c.mass_per_length = s.number("mass_per_length");
    c.diameter = s.number("diameter");
    c.EA = s.number("EA");
    std::vector<double> ei{0.0};
    if (s.has("EI")) {
      const json& v = s.raw("EI");
      std::string err;
      double a = 0, b = 0;
      const bool one = !v.is_array() && s.parameters().to_number(v, a, err);
      const bool two = v.is_array() && v.size() == 2 && s.parameters().to_number(v[0], a, err) &&
                       s.parameters().to_number(v[1], b, err);
      if ((!one && !two) || a < 0 || b < 0) {
        s.error("EI", "expected a bending stiffness >= 0 or [EI_y, EI_z]", short_dump(v), "a number or [EI_y, EI_z]");
        return c;
      }
      ei = two ? std::vector<double>{a, b} : std::vector<double>{a};
    }
    c.EIy = ei[0];
    c.EIz = ei.size() > 1 ? ei[1] : ei[0];
    c.GJ = s.has("GJ") ? s.number("GJ") : std::max(c.EIy, c.EIz) / 1.3;
    c.GA = c.EA;  // stiff in shear
    c.polar_radius2 = c.diameter * c.diameter / 8;
  }
  return c;
}

double pipe_von_mises(const LineSection& sec, double T_eff, double M, double Mt, double z, double rho_g,
                      double water_level) {
  if (!sec.pipe) return 0.0;
  const double pe = z < water_level ? rho_g * (water_level - z) : 0.0;
  const double pi = sec.contents_pressure_factor * pe;
  const double Ae = sec.outer_area(), Ai = 0.25 * M_PI * sec.inner_diameter * sec.inner_diameter;
  const double Tw = T_eff + pe * Ae - pi * Ai;
  const double sb = M * sec.outer_radius / sec.second_moment;
  const double sh = (pi * sec.inner_diameter - pe * sec.diameter) / (2 * sec.wall);
  const double tau = std::abs(Mt) * sec.outer_radius / (2 * sec.second_moment);
  double worst = 0;
  for (double sign : {-1.0, 1.0}) {
    const double sa = Tw / sec.steel_area + sign * sb;
    worst = std::max(worst, std::sqrt(sa * sa + sh * sh - sa * sh + 3 * tau * tau));
  }
  return worst;
}

}  // namespace offdyn
