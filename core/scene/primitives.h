#pragma once
// Tessellated primitives for the default scene, tests and benchmarks.
#include "core/scene/scene.h"

namespace illum {

// A UV sphere of `radius` centred at the origin, `segments` around the Z axis
// and `rings` from pole to pole, with exact (analytic) vertex normals.
Mesh make_uv_sphere(int segments, int rings, float radius = 1.0f);
// A grid in the XY plane covering [-sx/2, sx/2] x [-sy/2, sy/2], facing +Z,
// split into nx x ny quads (two triangles each).
Mesh make_grid(int nx, int ny, float sx = 1.0f, float sy = 1.0f);
// An axis-aligned box [-h, h]^3 with outward faces and flat (per-face) normals.
Mesh make_box(float half_size = 1.0f);
// A torus around the Z axis.
Mesh make_torus(int segments, int sides, float major_radius, float minor_radius);

}  // namespace illum
