// SPDX-License-Identifier: GPL-3.0-or-later
// Files of a shell mesh: STL (ASCII or binary) for snappyHexMesh, VTK XML
// PolyData (.vtp) with the material fields for ParaView, and a .pvd
// collection to play a series of states.
#pragma once

#include "surface/ShellSurfaceMesh.hpp"

#include <string>
#include <vector>

namespace snapfoam::shell {

/// ASCII STL, "solid <solidName>" ... "endsolid <solidName>": the solid name
/// becomes the snappyHexMesh region name. Facet normals from the vertices.
/// Throws InputError when the file cannot be written or the name is empty
/// or contains white space.
void writeStlAscii(const std::string& path, const ShellMesh& mesh,
                   const std::string& solidName = "shell");

/// Binary STL (little endian, 84 + 50 * facets bytes). The name goes into
/// the 80-byte header, which deliberately does not start with "solid" (some
/// readers would take the file for ASCII).
void writeStlBinary(const std::string& path, const ShellMesh& mesh,
                    const std::string& solidName = "shell");

/// ASCII VTK PolyData. Point data: "material" (x, y), "normal" (unit normal
/// of the mid-surface at the material point, pointing out of the solid on
/// each face), "offset", "w_xx", "w_yy", "w_xy"; field data: "q" (one value
/// per coordinate) and "time". The state must be the one the mesh was built from.
void writeVtp(const std::string& path, const ShellMesh& mesh, const SurfaceState& state,
              double time = 0.0);

struct PvdEntry {
    double time;       ///< value shown as the time step (a time, a speed, ...)
    std::string file;  ///< path of the .vtp, best relative to the .pvd
};

/// A ParaView collection of the given entries, in the given order.
void writePvd(const std::string& path, const std::vector<PvdEntry>& entries);

}  // namespace snapfoam::shell
