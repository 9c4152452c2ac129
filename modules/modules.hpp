// Registration functions of the offshore module types.
#pragma once
#include <memory>

#include "engine/environment.hpp"
#include "engine/registry.hpp"

namespace offdyn {

void register_probe(Registry& reg);
void register_morison(Registry& reg);
void register_seabed(Registry& reg);
void register_wind(Registry& reg);
void register_rao_motion(Registry& reg);
void register_line(Registry& reg);
void register_beam(Registry& reg);
void register_surrogate(Registry& reg);  // surrogate/surrogate.cpp

// What a Morison cylinder needs (see morison.cpp); assemblies build them directly.
struct MorisonSpec {
  int body = 0;
  Vec3 from = Vec3::Zero(), to = Vec3::Zero();  // body frame
  double D = 1, area = 0, cdn = 1, cdt = 0, can = 1, cat = 0;
  bool buoyancy = true;
  int segments = 10;
  Vec3 gravity = Vec3(0, 0, -9.81);
  const Environment* env = nullptr;
};
std::unique_ptr<ForceElement> make_morison(const MorisonSpec& spec, std::string name);

// Seabed contact points of a body (see seabed.cpp).
struct SeabedSpec {
  int body = 0;
  std::vector<Vec3> points;   // body frame
  Vec3 axis = Vec3::UnitX();  // body frame, the line direction
  double length = 1, offset = 0, k = 0, c = 0, mu_a = 0, mu_l = 0, v_slip = 0.01, z_bed = 0;
};
std::unique_ptr<ForceElement> make_seabed(const SeabedSpec& spec, std::string name);

}  // namespace offdyn
