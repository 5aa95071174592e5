#pragma once
// The spatial mesh as the HoloLens updates it: surface by surface. A patch (the surfaces that
// changed, or the mesh near the device) replaces what the accumulated mesh had where the patch
// now lies: the floor-plan footprint of the patch (world x, y cells of `cell_m` holding a patch
// triangle's centroid, grown by one cell) is cleared of old triangles at every height, then the
// patch is added. So a re-meshed surface that moved a few centimetres (drift) replaces its old
// self, never doubles it (a doubled wall, half of it with the old drift, pulls re-anchoring off
// by centimetres); where the patch has nothing (the rest of the building) the old mesh stays.
// The price: old triangles up to one cell beyond a patch's edge go too. Vertices no triangle
// uses are dropped. Cost: linear in the two meshes.

#include "geometry/triangle_mesh.h"

namespace holonav::geometry {

/// Merges `patch` into `accumulated` (both in the same frame). cell_m > 0.
void MergeMeshPatch(TriangleMesh* accumulated, const TriangleMesh& patch, double cell_m = 0.25);

}  // namespace holonav::geometry
