#include "core/radiosity/radiosity_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <limits>
#include <span>
#include <string>
#include <utility>

#include "core/film/tile_loop.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/sample_grid.h"
#include "core/radiosity/direct_light.h"
#include "core/util/progress_stages.h"
#include "core/raytrace/ray_scene.h"
#include "core/raytrace/ray_tracer.h"
#include "core/shading/illumination.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Shadow feelers per emitting patch and sample of the two-pass display.
constexpr int kEmitterFeelers = 16;

// Gathers after the first in the two-pass display (indirect_brightness).
constexpr int kFinalGatherBounces = 2;
// The final gather's nodes at one input vertex pool their values when their
// roots' normals are within 30 degrees (indirect_brightness).
constexpr float kGatherPoolCos = 0.8660254f;

std::vector<Rgb> material_emissions(const Scene& scene) {
  std::vector<Rgb> out;
  out.reserve(scene.materials.size());
  for (const Material& m : scene.materials) out.push_back(m.emission);
  return out;
}

bool has_eye_space_lights(const Scene& scene) {
  return std::any_of(scene.lights.begin(), scene.lights.end(), [](const Light& l) { return l.eye_space; });
}

}  // namespace

RadiosityRenderer::RadiosityRenderer() = default;
RadiosityRenderer::~RadiosityRenderer() = default;

void RadiosityRenderer::invalidate(SceneChange change) {
  if (has_change(change, SceneChange::camera | SceneChange::settings | SceneChange::geometry)) views_.clear();
  // The hierarchy is refined on a brightness-times-form-factor bound that
  // depends on the lamps, so a light edit rebuilds it: otherwise the kept
  // links would be refined for the old lighting, unlike a fresh render's.
  // The Embree scene and the primary hits depend on the geometry only.
  if (has_change(change, SceneChange::geometry)) rays_.reset();
  if (has_change(change, SceneChange::geometry) || has_change(change, SceneChange::lights)) {
    mesh_.reset();
    irradiance_.clear();
    brightness_.clear();
    lit_ = false;
    solved_ = false;
    vertex_brightness_ = VertexBrightness();
    vertex_layout_ = indirect_valid_ = gather_valid_ = false;
    gather_ = FinalGather();
    return;
  }
  // A material edit re-solves only when a reflectance or an emission changed
  // (solve compares them): the solution depends on nothing else of a
  // material, so a ks or n slider leaves it, and the image, as they are.
}

void RadiosityRenderer::solve(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
  ProgressStages stages(progress);
  stats_.remeshed = stats_.relit = stats_.resolved = stats_.regathered = false;
  // Steps 1 and 2: geometry only.
  stages.enter(0.0, 0.7);
  if (!mesh_ || !(mesh_key_ == mesh_key(scene.render.radiosity))) build_mesh(scene, geometry, progress);
  // The lamps' irradiance H of the leaves.
  stages.enter(0.7, 0.85);
  if (!lit_ || (has_eye_space_lights(scene) && lit_camera_ != scene.camera.world_from_camera) ||
      lit_emission_ != material_emissions(scene))
    light_leaves(scene, progress);
  // Step 3.
  stages.enter(0.85, 1.0);
  std::vector<std::pair<Rgb, Rgb>> radiosity_materials;  // (rho, E) per material
  radiosity_materials.reserve(scene.materials.size());
  for (const Material& m : scene.materials) radiosity_materials.emplace_back(m.kd, m.emission);
  const RadiositySettings& settings = scene.render.radiosity;
  if (!solved_ || solved_settings_.tolerance != settings.tolerance ||
      solved_settings_.max_iterations != settings.max_iterations || solved_materials_ != radiosity_materials) {
    solve_brightness(scene, geometry, progress);
    solved_materials_ = std::move(radiosity_materials);
  }
  stats_.memory_bytes = mesh_->stats.memory_bytes + (irradiance_.capacity() + brightness_.capacity()) * sizeof(Rgb) +
                        vertex_brightness_.memory_bytes() + (indirect_valid_ ? indirect_.memory_bytes() : 0) +
                        gather_.memory_bytes();
}

void RadiosityRenderer::build_mesh(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
  ProgressStages stages(progress);
  const auto t0 = std::chrono::steady_clock::now();
  mesh_.reset();
  lit_ = solved_ = vertex_layout_ = indirect_valid_ = gather_valid_ = false;
  gather_ = FinalGather();
  brightness_.clear();
  stages.enter(0.0, 0.07);
  if (!rays_) rays_ = shared_ray_scene(geometry, &progress);
  stages.enter(0.07, 1.0);
  mesh_ = std::make_unique<RadiosityMesh>(build_radiosity_mesh(scene, geometry, *rays_, progress));
  mesh_key_ = mesh_key(scene.render.radiosity);
  ++mesh_generation_;
  object_first_vertex_ = geometry.object_first_vertex;
  triangle_object_ = geometry.triangle_object;
  triangle_source_ = geometry.triangle_source;
  object_triangles_.clear();
  for (const Object& o : scene.objects) object_triangles_.push_back(o.mesh.triangles.size());
  stats_.mesh = mesh_->stats;
  stats_.mesh_seconds = seconds_since(t0);
  stats_.remeshed = true;
}

// Shadow feelers from each leaf's four sample points to every lamp and to
// every emitter gathered as an area light.
void RadiosityRenderer::light_leaves(const Scene& scene, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = mesh_->hierarchy.element_count();
  check_memory(n, 2 * sizeof(Rgb), "radiosity", "the lamp irradiance");
  irradiance_.assign(n, Rgb(0.0f));
  emitters_ = EmitterLight(mesh_->patches, scene.materials, kEmitterFeelers);
  emitter_irradiance_.assign(emitters_.empty() ? 0 : n, Rgb(0.0f));
  const Illumination illumination(scene);
  const std::size_t leaves = mesh_->leaves.size();
  const std::size_t chunk = 256;
  std::vector<std::uint64_t> rays((leaves + chunk - 1) / chunk, 0);
  if (!illumination.lights().empty() || !emitters_.empty()) {
    parallel_for(rays.size(), scene.render.threads, progress, [&](std::size_t c) {
      light_chunk(illumination, c * chunk, std::min(leaves, (c + 1) * chunk), rays[c]);
    });
  }
  stats_.lamp_rays = 0;
  for (std::uint64_t r : rays) stats_.lamp_rays += r;
  lit_ = true;
  lit_camera_ = scene.camera.world_from_camera;
  lit_emission_ = material_emissions(scene);
  // The final gather's ray counts follow the direct light (indirect_brightness).
  solved_ = indirect_valid_ = gather_valid_ = false;
  stats_.lamp_seconds = seconds_since(t0);
  stats_.relit = true;
}

// Leaves [begin, end): the mean over each one's sample points of the lamps'
// irradiance, and the gathered emitters' mean irradiance over the leaf.
void RadiosityRenderer::light_chunk(const Illumination& illumination, std::size_t begin, std::size_t end,
                                    std::uint64_t& rays) {
  std::vector<glm::dvec3> points;
  std::array<glm::dvec3, 4> polygon;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t e = mesh_->leaves[i];
    const Cell& cell = mesh_->element_cell[e];
    const PatchRoot& root = mesh_->patches.roots[cell.root];
    points.clear();
    cell_sample_points(root, cell, 1, points);
    Rgb sum(0.0f);
    for (const glm::dvec3& p : points) sum += lamp_irradiance(illumination, *rays_, glm::vec3(p), root.normal, rays);
    irradiance_[e] = sum / static_cast<float>(points.size());
    if (emitters_.empty()) continue;
    const int sides = cell_polygon(root, cell, polygon);
    emitter_irradiance_[e] = emitters_.polygon_irradiance(*rays_, std::span(polygon.data(), sides), root.normal,
                                                          cell.root, points, rays);
  }
}

void RadiosityRenderer::solve_brightness(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const RadiosityHierarchy& h = mesh_->hierarchy;
  const std::size_t n = h.element_count();
  emission_.assign(n, Rgb(0.0f));
  rho_.assign(n, Rgb(0.0f));
  for (std::size_t e = 0; e < n; ++e) {
    if (h.is_cluster[e]) continue;
    const Material& m = scene.materials.at(mesh_->patches.roots[mesh_->element_cell[e].root].material);
    rho_[e] = m.kd;
    emission_[e] = m.emission;
  }
  SolverSettings s;
  s.tolerance = scene.render.radiosity.tolerance;
  s.max_iterations = scene.render.radiosity.max_iterations;
  s.threads = scene.render.threads;
  if (emitters_.empty()) {
    stats_.solve = solve_radiosity(h, rho_, emission_, irradiance_, s, brightness_, progress);
  } else {
    // The gathered emitters' direct light is in the irradiance, so the links
    // carry only what the emitters reflect.
    std::vector<Rgb> irradiance(n), unlinked(n, Rgb(0.0f));
    for (std::size_t e = 0; e < n; ++e) irradiance[e] = irradiance_[e] + emitter_irradiance_[e];
    for (std::uint32_t e : mesh_->leaves)
      if (emitters_.gathers(mesh_->element_cell[e].root)) unlinked[e] = emission_[e];
    stats_.solve = solve_radiosity(h, rho_, emission_, irradiance, s, brightness_, progress, unlinked);
  }
  solved_settings_ = scene.render.radiosity;
  if (!vertex_layout_) {
    vertex_brightness_ = VertexBrightness(*mesh_, geometry.positions.size(), progress);
    vertex_layout_ = true;
  }
  vertex_brightness_.update(*mesh_, brightness_);
  indirect_valid_ = false;
  solved_ = true;
  stats_.solve_seconds = seconds_since(t0);
  stats_.resolved = true;
}

// The final gather's rays, once per mesh and lighting (final_gather.h). The
// importance that sets each node's ray count is the leaves' direct
// irradiance (lamps and gathered emitters; the emission when the emitters
// are left to the solution), which holds the sharp shadows a gather ray may
// cross and does not depend on kd: a kd edit re-weights the same rays, as a
// fresh render would trace them.
void RadiosityRenderer::trace_gather(const Scene& scene, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<float> importance(brightness_.size(), 0.0f);
  for (std::uint32_t e : mesh_->leaves) {
    const Rgb h = irradiance_[e] + (emitters_.empty() ? emission_[e] : emitter_irradiance_[e]);
    importance[e] = h.r + h.g + h.b;
  }
  FinalGather::Settings settings;
  settings.threads = scene.render.threads;
  gather_ = FinalGather(*mesh_, vertex_brightness_, *rays_, importance, settings, progress);
  gather_valid_ = true;
  stats_.gather_rays = gather_.rays();
  stats_.gather_bytes = gather_.memory_bytes();
  stats_.gather_seconds = seconds_since(t0);
  stats_.regathered = true;
}

// The two-pass display's second pass: the solution gathered at the nodes,
// then gathered again kFinalGatherBounces times from what the display shows
// (each a sparse sum over the kept rays, no ray cast).
const VertexBrightness& RadiosityRenderer::indirect_brightness(const Scene& scene, Progress& progress) {
  if (indirect_valid_) return indirect_;
  stats_.gather_seconds = 0.0;
  if (!gather_valid_) trace_gather(scene, progress);
  const auto t0 = std::chrono::steady_clock::now();
  // What a gather ray carries from the leaf it lands on: its brightness,
  // less the emission the display adds per pixel when the emitters are
  // gathered as area lights (the lamps' and emitters' light the leaf
  // reflects is interreflected light for the node, so it stays).
  const bool gathered = !emitters_.empty();
  std::vector<Rgb> seen(brightness_.size(), Rgb(0.0f));
  for (std::uint32_t e : mesh_->leaves) seen[e] = brightness_[e] - (gathered ? emission_[e] : Rgb(0.0f));
  // Per root, as solved for: rho, and the emission the display does not add.
  const std::size_t roots = mesh_->patches.roots.size();
  std::vector<Rgb> root_rho(roots), root_own(roots);
  for (std::size_t r = 0; r < roots; ++r) {
    const std::pair<Rgb, Rgb>& m = solved_materials_.at(mesh_->patches.roots[r].material);
    root_rho[r] = m.first;
    root_own[r] = gathered ? Rgb(0.0f) : m.second;
  }
  indirect_ = vertex_brightness_;  // the same layout
  // The nodes of small leaves (an eighth of a patch's side or less: where the
  // refinement followed a shadow or a corner) take only a few rays each, and
  // a line of them along an edge showed their noise as a dotted line a pixel
  // wide; one pass of smoothing over their neighbouring leaves (an eighth of
  // a patch) removes it. Nodes of larger leaves, whose smoothing would blur
  // over a patch, are left as gathered (smoothing them all measured 2.63 %
  // on the Cornell box, against 2.26 % unsmoothed, at that time's rays).
  const std::vector<float> areas = indirect_.node_leaf_areas(*mesh_);
  const double small_side = mesh_->patches.max_patch_size / 8.0;
  std::vector<std::uint8_t> small(areas.size());
  for (std::size_t n = 0; n < areas.size(); ++n) small[n] = areas[n] <= 1.01 * small_side * small_side;
  // A smooth mesh's triangles are roots of their own, each with its own
  // nodes at a shared vertex (and few rays each, their leaves being small):
  // the nodes at one input vertex pool their values where the roots' normals
  // are within 30 degrees (kGatherPoolCos), which took the grain off the
  // blob's shaded side (radiosity_cycles_test's blob box: the same 1.96 %).
  auto show = [&](const std::vector<Rgb>& nodes) {
    const std::vector<Rgb> pooled = indirect_.pool_shared_vertices(*mesh_, nodes, kGatherPoolCos);
    indirect_.set_nodes(indirect_.smooth_nodes(*mesh_, pooled, small));
  };
  show(gather_.node_values(seen, root_rho, root_own));
  // Further bounces: a leaf then carries its direct light (rho H, as the
  // display's first pass shows it) plus the mean of the gathered
  // interpolant over it, so the solution's own errors are seen one more
  // bounce away (each bounce divides them by rho). Against the Cycles
  // references (radiosity_cycles_test.cpp, at an earlier set of ray counts,
  // before the smoothing): 0, 1 and 2 further bounces measured 1.88 %,
  // 1.68 % and 1.70 % on the Cornell box, 2.88 %, 2.02 % and 1.89 % on the
  // blob box, whose underside and contact shadow are lit only indirectly. A
  // uniform solution in a closed scene stays exact.
  for (int k = 0; k < kFinalGatherBounces; ++k) {
    const std::vector<Rgb> shown = indirect_.leaf_means(*mesh_);
    for (std::uint32_t e : mesh_->leaves)
      seen[e] = shown[e] + rho_[e] * (irradiance_[e] + (gathered ? emitter_irradiance_[e] : Rgb(0.0f)));
    show(gather_.node_values(seen, root_rho, root_own));
  }
  stats_.gather_sum_seconds = seconds_since(t0);
  indirect_valid_ = true;
  return indirect_;
}

namespace {

constexpr std::size_t kSampleBytes = RadiosityRenderer::KeptSamples::kSampleBytes;
constexpr int kTileSize = 32;

}  // namespace

RadiosityRenderer::KeptSamples::View* RadiosityRenderer::view_for(const Scene& scene, const SceneGeometry& geometry,
                                                                  const std::vector<Tile>& tiles, int samples) {
  KeptSamples::View* v = views_.find_or_add({scene.camera, samples, kTileSize, geometry.generation}, tiles);
  if (v && v->stamp != mesh_generation_) {
    for (std::uint8_t& state : v->tile_state) state &= static_cast<std::uint8_t>(~kLocated);
    v->stamp = mesh_generation_;
  }
  return v;
}

// What the tiles of one render share.
struct RadiosityRenderer::Frame {
  const SceneGeometry& geometry;
  std::span<const Material> materials;
  const CameraModel camera;
  const SampleGrid grid;
  const std::vector<Tile> tiles;
  KeptSamples::View* kept;
  const glm::vec4 background;
  const VertexBrightness& shown;     // B (gouraud) or B - rho H (two-pass)
  const LampDisplay* lamps;          // the two-pass display's first pass; null for gouraud or no lamps
  const EmitterLight* emitters;      // the same for emitting patches; null for gouraud or none gathered
  Progress& progress;
  std::vector<std::uint64_t> rays, located;  // per tile
  std::vector<RayCounts> feelers;            // per tile
  PassBuffers* passes = nullptr;             // the passes asked for, if any
};

Image RadiosityRenderer::render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                                       PassBuffers& passes, Progress& progress) {
  check_method_passes(request.passes, Method::radiosity, "passes");
  if (!request.passes.empty() && scene.render.radiosity.display != RadiosityDisplay::two_pass)
    throw Error(Status::invalid_argument, "render.radiosity.display",
                "the radiosity passes need the two_pass display (gouraud interpolates direct and indirect light "
                "together)");
  ProgressStages stages(progress);
  stages.enter(0.0, 0.9);
  solve(scene, geometry, progress);
  const bool two_pass = scene.render.radiosity.display == RadiosityDisplay::two_pass &&
                        (!scene.lights.empty() || !emitters_.empty());
  // The final gather (traced once per mesh and lighting) in a stage of its
  // own, so that progress stays in order.
  stages.enter(0.9, 0.95);
  const VertexBrightness& shown = two_pass ? indirect_brightness(scene, progress) : vertex_brightness_;
  const auto t0 = std::chrono::steady_clock::now();
  stages.enter(0.95, 1.0);
  const int width = scene.camera.width, height = scene.camera.height;
  Image image(width, height, Image::Uninitialized{});  // the tiles cover every pixel
  std::unique_ptr<LampDisplay> lamps =
      two_pass && !scene.lights.empty() ? std::make_unique<LampDisplay>(scene, geometry, *rays_) : nullptr;
  const EmitterLight* emitters = two_pass && !emitters_.empty() ? &emitters_ : nullptr;
  const SampleGrid grid(std::max(1, scene.render.samples));
  std::vector<Tile> tiles = make_tiles(width, height, kTileSize);
  // A one-shot render (ViewKeeping::discard, the CLI) traces and locates
  // into per-tile buffers instead of filling a kept view nothing reads again.
  KeptSamples::View* kept =
      request.views == ViewKeeping::keep ? view_for(scene, geometry, tiles, grid.count()) : nullptr;
  Frame frame{geometry, scene.materials, CameraModel(scene.camera, width, height), grid, std::move(tiles), kept,
              glm::vec4(scene.background, 0.0f), shown, lamps.get(), emitters, progress, {}, {}, {}};
  frame.rays.assign(frame.tiles.size(), 0);
  frame.located.assign(frame.tiles.size(), 0);
  frame.feelers.assign(frame.tiles.size(), RayCounts{});
  if (!request.passes.empty()) {
    passes = PassBuffers(request.passes, width, height);
    frame.passes = &passes;
  }
  // Per worker: a tile's primary rays, and its hits and locations when they
  // are not kept.
  check_memory(static_cast<std::uint64_t>(kTileSize) * kTileSize * static_cast<std::uint64_t>(grid.count()) *
                   static_cast<std::uint64_t>(resolve_thread_count(scene.render.threads)),
               sizeof(Ray) + (kept ? 0 : kSampleBytes) + (two_pass ? sizeof(Rgb) : 0), "render.samples",
               "the radiosity image's per-tile buffers");
  const std::vector<std::size_t> needed = tiles_to_render(frame.tiles, scene);  // the render region's
  render_tiles(frame.tiles, needed, grid.count(), scene.render.threads, progress, image,
               [&](std::size_t index, const Tile&, std::span<glm::vec4> values) {
                 return render_tile(frame, index, values);
               });
  record_render_stats(frame);
  stats_.render_seconds = seconds_since(t0);
  return image;
}

// Step 4 for one tile: the first surface along each sample's primary ray,
// where it lies in the mesh (both kept with the view: they do not depend on
// the solution), then the brightness interpolated there, plus, for the
// two-pass display, the lamps' direct light.
bool RadiosityRenderer::render_tile(Frame& frame, std::size_t ti, std::span<glm::vec4> values) const {
  const Tile& t = frame.tiles[ti];
  const std::size_t count = values.size();
  std::vector<RayScene::Hit> own_hits;
  std::vector<VertexBrightness::Location> own_locations;
  std::span<RayScene::Hit> hits;
  std::span<VertexBrightness::Location> where;
  KeptSamples::View* kept = frame.kept;
  const std::uint8_t state = kept ? kept->tile_state[ti] : 0;
  if (kept) {
    hits = kept->tile<0>(ti);
    where = kept->tile<1>(ti);
  } else {
    own_hits.resize(count);
    own_locations.resize(count);
    hits = own_hits;
    where = own_locations;
  }
  std::vector<Ray> primary;
  if (!(state & kTraced) || frame.lamps || frame.emitters) primary = tile_primary_rays(frame.camera, t, frame.grid);
  if (!(state & kTraced)) {
    // The tile's primary rays as one coherent stream.
    rays_->intersect(primary, hits, 0.0f, std::numeric_limits<float>::infinity(), true);
    frame.rays[ti] = count;
  }
  if (!(state & kLocated)) {
    locate_samples(frame.geometry, hits, where);
    frame.located[ti] = count;
  }
  if (kept) kept->tile_state[ti] = kTraced | kLocated;
  std::vector<Rgb> direct, emission;
  if (frame.lamps || frame.emitters) direct.assign(count, Rgb(0.0f));
  if (frame.lamps) {
    frame.lamps->shade(primary, hits, direct, frame.feelers[ti], frame.progress);
    if (frame.progress.should_stop()) return false;  // parallel_for throws Status::cancelled
  }
  if (frame.emitters) {
    emission.assign(count, Rgb(0.0f));
    add_emitter_light(frame, ti, primary, hits, direct, emission);
  }
  shade_samples(frame, where, direct, emission, values);
  if (frame.passes) record_passes(frame, ti, where, direct, emission);
  return true;
}

// The passes of one tile: the first pass's lamps and emitters (direct), the
// emitters' own E (emission), the interpolated solution (indirect) and the
// background; per sample they sum to its unclamped value.
void RadiosityRenderer::record_passes(const Frame& frame, std::size_t ti,
                                      std::span<const VertexBrightness::Location> where, std::span<const Rgb> direct,
                                      std::span<const Rgb> emission) const {
  PassSamples samples(where.size());
  for (std::size_t k = 0; k < where.size(); ++k) {
    if (where[k].corners == VertexBrightness::Location::kNone) {
      samples.term(k, Pass::background) = Rgb(frame.background);
      continue;
    }
    if (!direct.empty()) samples.term(k, Pass::direct) = direct[k];
    if (!emission.empty()) samples.term(k, Pass::emission) = emission[k];
    samples.term(k, Pass::indirect) = frame.shown.at(where[k]);
  }
  filter_pass_tile(frame.tiles[ti], frame.grid.count(), samples, *frame.passes);
}

void RadiosityRenderer::locate_samples(const SceneGeometry& geometry, std::span<const RayScene::Hit> hits,
                                       std::span<VertexBrightness::Location> where) const {
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const RayScene::Hit& hit = hits[k];
    if (!hit.hit()) {
      where[k] = VertexBrightness::Location();
      continue;
    }
    const glm::uvec3& tri = geometry.triangles[hit.triangle];
    const glm::vec3 p = (1.0f - hit.u - hit.v) * geometry.positions[tri.x] + hit.u * geometry.positions[tri.y] +
                        hit.v * geometry.positions[tri.z];
    where[k] = vertex_brightness_.locate(*mesh_, mesh_->patches.triangle_root[hit.triangle], p);
  }
}

// The emitting patches' part of the two-pass display's first pass: each
// sample's emission plus rho times the light the emitters send it directly.
void RadiosityRenderer::add_emitter_light(Frame& frame, std::size_t tile, std::span<const Ray> primary,
                                          std::span<const RayScene::Hit> hits, std::span<Rgb> direct,
                                          std::span<Rgb> emission) const {
  std::vector<EmitterLight::Receiver> receivers(hits.size());
  for (std::size_t k = 0; k < hits.size(); ++k) {
    if (!hits[k].hit()) continue;
    const std::uint32_t root = mesh_->patches.triangle_root[hits[k].triangle];
    receivers[k] = {primary[k].origin + hits[k].t * primary[k].direction, mesh_->patches.roots[root].normal, root};
  }
  std::vector<Rgb> light(hits.size());
  emitters_.irradiance(*rays_, receivers, light, frame.feelers[tile].shadow);
  for (std::size_t k = 0; k < hits.size(); ++k) {
    if (receivers[k].root == kNoIndex) continue;
    const Material& m = frame.materials[mesh_->patches.roots[receivers[k].root].material];
    direct[k] += m.kd * light[k];
    emission[k] = m.emission;
  }
}

// Each sample's brightness (plus, for the two-pass display, the lamps' and
// emitters' direct light and the gathered emitters' own E), or the
// background where it saw no surface; alpha 1 on a surface.
void RadiosityRenderer::shade_samples(const Frame& frame, std::span<const VertexBrightness::Location> where,
                                      std::span<const Rgb> direct, std::span<const Rgb> emission,
                                      std::span<glm::vec4> values) const {
  for (std::size_t k = 0; k < values.size(); ++k) {
    const VertexBrightness::Location& l = where[k];
    if (l.corners == VertexBrightness::Location::kNone) {
      values[k] = frame.background;
      continue;
    }
    Rgb v = frame.shown.at(l);
    if (!direct.empty()) v += direct[k];
    if (!emission.empty()) v += emission[k];
    values[k] = glm::vec4(v, 1.0f);
  }
}

void RadiosityRenderer::record_render_stats(const Frame& frame) {
  stats_.render_rays = stats_.render_located = stats_.render_feelers = 0;
  for (std::uint64_t r : frame.rays) stats_.render_rays += r;
  for (std::uint64_t l : frame.located) stats_.render_located += l;
  for (const RayCounts& c : frame.feelers) stats_.render_feelers += c.shadow;
  stats_.view_bytes = views_.bytes();
}

std::string RadiosityRenderer::warning() const {
  const SolveReport& r = stats_.solve;
  if (!solved_ || r.converged) return {};
  char text[320];
  if (std::isfinite(r.error_bound))
    std::snprintf(text, sizeof text,
                  "radiosity: the solve stopped after %d sweeps (render.radiosity.max_iterations) before its "
                  "tolerance %g: the error bound reached is %g (brightness units)",
                  r.iterations, static_cast<double>(solved_settings_.tolerance), r.error_bound);
  else
    std::snprintf(text, sizeof text,
                  "radiosity: the solve stopped after %d sweeps (render.radiosity.max_iterations) before its "
                  "tolerance %g: the residual reached is %g (brightness units; no error bound: some row sums "
                  "exceed 1/rho, ||M|| = %g)",
                  r.iterations, static_cast<double>(solved_settings_.tolerance), r.residual, r.m_norm);
  return text;
}

namespace {

void check_solution(bool solved, std::size_t object_index, std::size_t object_count) {
  if (!solved)
    throw Error(Status::invalid_argument, "radiosity", "there is no radiosity solution yet: render or solve first");
  if (object_index >= object_count)
    throw Error(Status::invalid_argument, "objects[" + std::to_string(object_index) + "]",
                "is out of range (the solution has " + std::to_string(object_count) + " objects)");
}

}  // namespace

std::vector<Rgb> RadiosityRenderer::triangle_radiosity(std::size_t object_index) const {
  check_solution(solved_ && mesh_, object_index, object_triangles_.size());
  const PatchMesh& pm = mesh_->patches;
  const RadiosityHierarchy& h = mesh_->hierarchy;
  // A root's mean over its base patches (each an area-weighted mean of its leaves).
  std::vector<glm::dvec3> sum(pm.roots.size(), glm::dvec3(0.0));
  std::vector<double> area(pm.roots.size(), 0.0);
  for (std::size_t i = 0; i < pm.base_patches.size(); ++i) {
    const std::uint32_t e = h.receivers[i];
    const std::uint32_t r = pm.base_patches[i].root;
    sum[r] += static_cast<double>(h.area[e]) * glm::dvec3(brightness_[e]);
    area[r] += h.area[e];
  }
  std::vector<Rgb> out(object_triangles_[object_index], Rgb(0.0f));
  for (std::size_t t = 0; t < triangle_object_.size(); ++t) {
    if (triangle_object_[t] != object_index) continue;
    const std::uint32_t r = pm.triangle_root[t];
    if (area[r] > 0.0) out[triangle_source_[t]] = Rgb(sum[r] / area[r]);
  }
  return out;
}

std::vector<Rgb> RadiosityRenderer::vertex_radiosity(std::size_t object_index) const {
  check_solution(solved_ && mesh_, object_index, object_triangles_.size());
  const std::vector<Rgb>& v = vertex_brightness_.input_vertices();
  return std::vector<Rgb>(v.begin() + object_first_vertex_[object_index],
                          v.begin() + object_first_vertex_[object_index + 1]);
}

}  // namespace illum
