#pragma once
// The display surface straight from an installation's true geometry (the room's six faces and
// every object that does not walk, at its placement), as the mesh the renderer takes. Stands in
// for the scanned surface model in tests and in the simulated unit until the model is ready: the
// scan should converge to this mesh, so figures measured with it are the display's best case.
// Walking objects (the person) are left out: they move every frame and are no display surface.
#include <expected>
#include <string>

#include "hw/sim/installation.hpp"
#include "render/mesh.hpp"

namespace procam::unit {

struct TrueSurfaceOptions {
  int quad_subdivisions = 4;    // each quad or box face as n x n cells (two triangles each)
  int round_segments = 32;      // cylinders and spheres: segments around
  bool include_movable = true;  // the board at its placed pose
};

// Fails (naming the object and part) only on a degenerate shape (zero-area quad, empty box,
// non-positive radius).
std::expected<render::Mesh, std::string> trueSurfaceMesh(const hw::sim::Installation& inst,
                                                         const TrueSurfaceOptions& options = {});

}  // namespace procam::unit
