// The ParaView animation of a run (output.vtk in the scene, or `offdyn run
// --vtk`): OUT/animation.pvd, a collection of time steps, each a multiblock
// file OUT/vtk/frame_NNNNNN.vtm with the blocks
//   bodies  every body but ground as its shape (box, cylinder, sphere;
//           BodyDef::shape) or, without one, a marker (one vertex) at its
//           origin; point data velocity, cell data body_id (field data
//           names: the body names);
//   lines   each drawn element of group "lines" (ForceElement::draw): a
//           line's nodes as segments, point data tension, bending_moment,
//           curvature, torque, von_mises, arc_length;
//   ropes   the ropes' paths, cell data tension per segment;
//   sea     the sea surface as a structured grid at the still water level
//           plus the elevation, point data elevation (only with waves).
// Written with VTK's own XML writers (Debian's libvtk9-dev); a build
// without VTK still compiles this interface, and open() says so.
#pragma once
#include <filesystem>
#include <memory>
#include <string>

#include "engine/model.hpp"

namespace offdyn {

class System;

class VtkSeries {
 public:
  static bool available();  // built with VTK
  // nullptr and a message in `err` if VTK is not built in or the folder cannot be created.
  static std::unique_ptr<VtkSeries> open(const Model& model, const std::filesystem::path& out_dir, std::string& err);
  virtual ~VtkSeries() = default;
  // After System::sample at t (its workspace holds the kinematics and the
  // element outputs there): a frame if one is due (every vtk.dt, else every
  // output.dt; the first sample at or after each multiple).
  virtual void sample(double t, const System& sys) = 0;
  // Writes animation.pvd (also rewritten at most every second during the run).
  virtual void close() = 0;
  virtual int frames() const = 0;
};

}  // namespace offdyn
