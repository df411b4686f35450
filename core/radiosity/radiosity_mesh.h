#pragma once
// The geometry-only part of a radiosity solution: patches (step 1), the
// cluster hierarchy over them, and the links with their form factors and
// visibility (step 2). Built once per geometry; material edits re-solve on it
// without casting a ray.
//
// Links are refined hierarchically (Hanrahan, Salzman & Aupperle 1991) from
// one link between every base patch and the root cluster: a link whose
// estimated transfer B_j F_ij A_i exceeds a threshold is replaced by links of
// the children of the larger side (patches split in four, clusters in two).
// Clusters (Smits, Arvo & Greenberg 1994) group base patches by a bounding
// volume hierarchy (by normal group first, then by position with each small
// object's patches kept together: an instance's lie under clusters of
// their own); a patch gathers from a far cluster as from a point
// source whose projected area in the patch's direction is the area-weighted
// sum of its patches' facing areas, behind visibility rays that stop at the
// cluster's box (occlusion inside the cluster already darkens its patches).
// The number of links grows about linearly with the number of patches.
//
// A leaf gathers its ancestors' links scaled by the ratio of its own factors
// to those links' sources to the links' averages (RadiosityHierarchy::
// push_scale; most leaves read their own factors off a quadratic
// interpolant of the kernel over the ancestor instead of integrating them),
// so a closed scene's row sums are 1 at every leaf; receivers
// are also split while the kernel varies much across them, and the outer
// quadrature's order grows as a receiver nears its source. Clusters are
// split by normal group first, so a cluster's patches face one way, and
// seen through 24 normal cones and a bounded kernel.
//
// A receiver takes a cluster within cluster_distance whole when its
// transfer is small (kNearClusterShare): a scanned mesh's own small
// triangles then gather from a few clusters instead of from every patch
// near them, and are not split further (min_area). The refinement oracle
// assumes one reflectance for every surface (not kd), so a kd edit keeps
// links a fresh render would build too.
//
// Known limits (tests/unit/radiosity/radiosity_furnace_test.cpp and
// radiosity_cycles_test.cpp give the figures): partly hidden links take
// their visibility from 4-16 rays; a cluster's brightness is not
// direction-dependent, and clusters do not receive (every base patch is a
// receiver with its own links, so link counts grow with the input mesh);
// against Cycles the Cornell box's indirectly lit ceiling reads about 3.5 %
// darker (4.5 % relative RMS over the image), and the contact shadow under
// the 20,480-triangle blob of tests/radiosity/cornell_blob.json up to 67 %
// brighter in its darkest blocks (5.9 % over the image).
//
// Receivers are also split where the direct light varies across them, the
// gathered emitters' included (shadow boundaries of area lights): the
// brightness estimate is E + rho (lamps + emitters) at each base patch.
#include <cstdint>
#include <vector>

#include "core/radiosity/patch_mesh.h"
#include "core/radiosity/radiosity_solver.h"
#include "core/raytrace/ray_scene.h"
#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

struct ClusterNode {
  glm::vec3 lo{0.0f}, hi{0.0f};
  float area = 0.0f;
  // Clusters of more than kExactFacing patches: their index in
  // RadiosityMesh::facing (smaller ones sum over their patches exactly).
  std::uint32_t facing = 0xffffffffu;
  std::uint32_t first = 0, count = 0;  // range in RadiosityMesh::bvh_order
  // Children: a cluster index, or a base patch index with kBaseFlag set.
  std::array<std::uint32_t, 2> child{};
  float brightness_estimate = 0.0f;  // area-weighted mean, for the oracle
};
inline constexpr std::uint32_t kBaseFlag = 0x80000000u;

// A large cluster's patches grouped by the direction of their normals into
// 24 cones (the dominant axis and its sign, then the signs of the other two
// components), each with the sum of A n over its patches. The projected
// area seen from direction d, sum over patches of A max(0, n . d), is then
// sum over cones of max(0, N_cone . d): exact except for the cones that
// straddle d's horizon (Sillion 1995's directional cluster sums, with cones
// instead of spherical harmonics).
inline constexpr int kFacingCones = 24;
inline constexpr std::uint32_t kExactFacing = 32;
using FacingTable = std::array<glm::vec3, kFacingCones>;
int facing_cone(const glm::vec3& normal);

struct RadiosityMeshStats {
  std::size_t base_patches = 0, clusters = 0, elements = 0, leaves = 0, links = 0;
  std::uint64_t rays = 0;
  std::size_t memory_bytes = 0;
};

struct RadiosityMesh {
  PatchMesh patches;
  std::vector<ClusterNode> clusters;      // clusters[0] is the top when any
  std::vector<std::uint32_t> bvh_order;   // base patch indices in cluster order
  std::vector<FacingTable> facing;         // of the clusters larger than kExactFacing
  RadiosityHierarchy hierarchy;
  // Per element: its cell (clusters: root = kNoIndex).
  std::vector<Cell> element_cell;
  std::vector<std::uint32_t> leaves;  // element ids of the patch leaves
  RadiosityMeshStats stats;
};

// Builds patches, clusters and links for `geometry`. `scene` gives the
// brightness estimate E + rho H the refinement is driven by (emission, kd and
// lamps; the links are kept when they change later) and the mesh's settings,
// scene.render.radiosity (max_patch_size, link_error, max_levels,
// cluster_distance, visibility_rays: tests/scenes/README.md gives their
// meaning and ranges); the refinement's other balances are fixed constants
// (radiosity_mesh.cpp says why each is). Rays go through `rays`. Throws
// Error(out_of_memory) against the memory cap and Error(cancelled).
RadiosityMesh build_radiosity_mesh(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays,
                                   Progress& progress);

// The centroids of the 4^depth descendants of a cell at `depth` levels below
// (depth 0: the cell's own centroid), in a fixed order; the points where
// visibility and lamp light are sampled.
void cell_sample_points(const PatchRoot& root, const Cell& cell, int depth, std::vector<glm::dvec3>& out);

}  // namespace illum
