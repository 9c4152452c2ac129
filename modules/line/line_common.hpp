// Parts that the slender assemblies `line` (rigid finite elements) and
// `beam` (corotational finite elements) share: the initial geometry, node
// frames, end joints, and the keys of their fluid loads.
#pragma once
#include <string>
#include <vector>

#include "engine/model_builder.hpp"
#include "modules/line/section.hpp"
#include "modules/modules.hpp"

namespace offdyn {

// A frame with x along t and z as close to world up as possible.
Quat frame_along(const Vec3& t);

// N + 1 nodes at equal arc length along a polyline.
std::vector<Vec3> resample(const std::vector<Vec3>& path, int N);

// The initial geometry of `from`/`to` or `path` as a polyline, and its
// length; false (reported) when it is missing, ambiguous or degenerate.
bool read_polyline(const ParamReader& r, std::vector<Vec3>& path, double& length);

// The keys of an end (`ends.first`, `ends.last`): free, spherical or fixed to a body.
const std::vector<ParamSpec>& end_fields();

// The joint of an end (none when free), named `name`, between the end's
// body and `elem` at its body-frame point `local`, which starts at `where`.
void add_end(const ParamReader& e, ModelBuilder& b, const std::string& name, int elem, const Vec3& local,
             const Vec3& where);

// The keys of `hydro` (Morison coefficients).
std::vector<ParamSpec> hydro_fields();

// A piece of the assembly read by `r` as a Morison cylinder on `body` from
// `from` to `to` (body frame): the section's diameter and area, the
// coefficients of `hydro`, the assembly's `buoyancy`, in `gravity`.
MorisonSpec piece_morison(const ParamReader& r, const Vec3& gravity, const Environment& env, const LineSection& sec,
                          int body, const Vec3& from, const Vec3& to);

// `seabed_contact` of the assembly read by `r`, checked against the
// environment (errors on r); z_bed: the height at which the axis touches
// (seabed plus `seabed_offset`; -inf without contact).
bool read_seabed_contact(const ParamReader& r, const Environment& env, double& z_bed);

// Seabed contact points of `body` (body frame), each for `length` of the assembly.
SeabedSpec piece_seabed(const ParamReader& r, const Environment& env, int body, std::vector<Vec3> points,
                        double length);

}  // namespace offdyn
