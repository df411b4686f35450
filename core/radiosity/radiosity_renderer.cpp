#include "core/radiosity/radiosity_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <limits>
#include <span>
#include <string>
#include <utility>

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
    vertex_layout_ = false;
    return;
  }
  // A material edit re-solves only when a reflectance or an emission changed
  // (solve compares them): the solution depends on nothing else of a
  // material, so a ks or n slider leaves it, and the image, as they are.
}

void RadiosityRenderer::solve(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
  ProgressStages stages(progress);
  stats_.remeshed = stats_.relit = stats_.resolved = false;
  const RadiositySettings& settings = scene.render.radiosity;
  if (!(settings.tolerance > 0.0f))
    throw Error(Status::invalid_argument, "render.radiosity.tolerance", "must be > 0");
  if (settings.max_iterations < 1)
    throw Error(Status::invalid_argument, "render.radiosity.max_iterations", "must be >= 1");
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    if (glm::any(glm::greaterThan(scene.materials[m].kd, Rgb(1.0f))) ||
        glm::any(glm::lessThan(scene.materials[m].kd, Rgb(0.0f))))
      throw Error(Status::invalid_argument, "materials[" + std::to_string(m) + "].kd",
                  "must be in [0, 1] for radiosity (it is the reflectance rho)");

  // Steps 1 and 2: geometry only.
  if (!mesh_ || mesh_patch_size_ != settings.max_patch_size) {
    const auto t0 = std::chrono::steady_clock::now();
    mesh_.reset();
    lit_ = solved_ = vertex_layout_ = false;
    brightness_.clear();
    stages.enter(0.0, 0.05);
    if (!rays_) rays_ = shared_ray_scene(geometry, &progress);
    stages.enter(0.05, 0.7);
    mesh_ = std::make_unique<RadiosityMesh>(build_radiosity_mesh(scene, geometry, *rays_, options_, progress));
    mesh_patch_size_ = settings.max_patch_size;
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
  const RadiosityHierarchy& h = mesh_->hierarchy;
  const std::size_t n = h.element_count();

  // Lamps: shadow feelers from the leaves' sample points.
  if (!lit_ || (has_eye_space_lights(scene) && lit_camera_ != scene.camera.world_from_camera)) {
    const auto t0 = std::chrono::steady_clock::now();
    stages.enter(0.7, 0.85);
    check_memory(n, sizeof(Rgb), "radiosity", "the lamp irradiance");
    irradiance_.assign(n, Rgb(0.0f));
    const Illumination illumination(scene);
    const std::size_t leaves = mesh_->leaves.size();
    const std::size_t chunk = 256;
    std::vector<std::uint64_t> rays((leaves + chunk - 1) / chunk, 0);
    if (!illumination.lights().empty()) {
      parallel_for(rays.size(), scene.render.threads, progress, [&](std::size_t c) {
        std::vector<glm::dvec3> points;
        for (std::size_t i = c * chunk; i < std::min(leaves, (c + 1) * chunk); ++i) {
          const std::uint32_t e = mesh_->leaves[i];
          const Cell& cell = mesh_->element_cell[e];
          const PatchRoot& root = mesh_->patches.roots[cell.root];
          points.clear();
          cell_sample_points(root, cell, 1, points);
          Rgb sum(0.0f);
          for (const glm::dvec3& p : points) sum += lamp_irradiance(illumination, *rays_, glm::vec3(p), root.normal, rays[c]);
          irradiance_[e] = sum / static_cast<float>(points.size());
        }
      });
    }
    stats_.lamp_rays = 0;
    for (std::uint64_t r : rays) stats_.lamp_rays += r;
    lit_ = true;
    lit_camera_ = scene.camera.world_from_camera;
    solved_ = false;
    stats_.lamp_seconds = seconds_since(t0);
    stats_.relit = true;
  }

  // Step 3.
  std::vector<std::pair<Rgb, Rgb>> radiosity_materials;  // (rho, E) per material
  radiosity_materials.reserve(scene.materials.size());
  for (const Material& m : scene.materials) radiosity_materials.emplace_back(m.kd, m.emission);
  if (!solved_ || solved_settings_.tolerance != settings.tolerance ||
      solved_settings_.max_iterations != settings.max_iterations || solved_materials_ != radiosity_materials) {
    const auto t0 = std::chrono::steady_clock::now();
    stages.enter(0.85, 1.0);
    std::vector<Rgb> rho(n, Rgb(0.0f)), emission(n, Rgb(0.0f));
    for (std::size_t e = 0; e < n; ++e) {
      if (h.is_cluster[e]) continue;
      const Material& m = scene.materials.at(mesh_->patches.roots[mesh_->element_cell[e].root].material);
      rho[e] = m.kd;
      emission[e] = m.emission;
    }
    SolverSettings s;
    s.tolerance = settings.tolerance;
    s.max_iterations = settings.max_iterations;
    s.threads = scene.render.threads;
    stats_.solve = solve_radiosity(h, rho, emission, irradiance_, s, brightness_, progress);
    solved_settings_ = settings;
    solved_materials_ = std::move(radiosity_materials);
    if (!vertex_layout_) {
      vertex_brightness_ = VertexBrightness(*mesh_, geometry.positions.size(), progress);
      vertex_layout_ = true;
    }
    vertex_brightness_.update(*mesh_, brightness_);
    solved_ = true;
    stats_.solve_seconds = seconds_since(t0);
    stats_.resolved = true;
  }
  stats_.memory_bytes = mesh_->stats.memory_bytes + (irradiance_.capacity() + brightness_.capacity()) * sizeof(Rgb) +
                        vertex_brightness_.memory_bytes();
}

namespace {

// Everything of a camera that CameraModel::primary_ray depends on (near and
// far clip only the rasterizer).
bool same_view(const Camera& a, const Camera& b) {
  return a.projection == b.projection && a.world_from_camera == b.world_from_camera && a.fov_y == b.fov_y &&
         a.ortho_height == b.ortho_height && a.width == b.width && a.height == b.height;
}

constexpr std::size_t kSampleBytes = sizeof(RayScene::Hit) + sizeof(VertexBrightness::Location);
constexpr int kTileSize = 32;

}  // namespace

RadiosityRenderer::View* RadiosityRenderer::view_for(const Scene& scene, const SceneGeometry& geometry,
                                                     const std::vector<Tile>& tiles, int samples) {
  // Keyed on the whole view, not only on the invalidations: Session applies
  // per-render overrides (a quick low-resolution image) without telling the
  // renderer, so a changed camera or sample count must miss by itself.
  for (std::size_t i = 0; i < views_.size(); ++i) {
    View& v = views_[i];
    if (!same_view(v.camera, scene.camera) || v.samples != samples || v.geometry != &geometry ||
        v.triangles != geometry.triangles.size())
      continue;
    std::rotate(views_.begin(), views_.begin() + static_cast<std::ptrdiff_t>(i),
                views_.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    View& front = views_.front();
    if (front.mesh != mesh_generation_) {
      std::fill(front.located.begin(), front.located.end(), std::uint8_t{0});
      front.mesh = mesh_generation_;
    }
    return &front;
  }
  const std::uint64_t count = static_cast<std::uint64_t>(scene.camera.width) *
                              static_cast<std::uint64_t>(scene.camera.height) * static_cast<std::uint64_t>(samples);
  if (count * kSampleBytes > memory_limit_bytes() / 8) return nullptr;
  if (views_.size() >= kKeptViews) views_.pop_back();
  View v;
  v.camera = scene.camera;
  v.samples = samples;
  v.geometry = &geometry;
  v.triangles = geometry.triangles.size();
  v.mesh = mesh_generation_;
  v.tile_offset.resize(tiles.size() + 1, 0);
  for (std::size_t t = 0; t < tiles.size(); ++t)
    v.tile_offset[t + 1] = v.tile_offset[t] + static_cast<std::size_t>(tiles[t].x1 - tiles[t].x0) *
                                                  static_cast<std::size_t>(tiles[t].y1 - tiles[t].y0) *
                                                  static_cast<std::size_t>(samples);
  check_memory(v.tile_offset.back(), kSampleBytes, "radiosity", "the image's kept primary hits");
  v.hits.resize(v.tile_offset.back());
  v.locations.resize(v.tile_offset.back());
  v.traced.assign(tiles.size(), 0);
  v.located.assign(tiles.size(), 0);
  views_.insert(views_.begin(), std::move(v));
  return &views_.front();
}

Image RadiosityRenderer::render(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
  ProgressStages stages(progress);
  stages.enter(0.0, 0.95);
  solve(scene, geometry, progress);
  const auto t0 = std::chrono::steady_clock::now();
  stages.enter(0.95, 1.0);
  const int width = scene.camera.width, height = scene.camera.height;
  Image image(width, height, Image::Uninitialized{});  // the tiles cover every pixel
  const CameraModel camera(scene.camera, width, height);
  const SampleGrid grid(std::max(1, scene.render.samples));
  const int samples = grid.count();
  const std::vector<Tile> tiles = make_tiles(width, height, kTileSize);
  const glm::vec4 background(scene.background, 0.0f);
  View* kept = view_for(scene, geometry, tiles, samples);
  // Per worker: a tile's primary rays, and its hits and locations when they
  // are not kept.
  check_memory(static_cast<std::uint64_t>(kTileSize) * kTileSize * static_cast<std::uint64_t>(samples) *
                   static_cast<std::uint64_t>(resolve_thread_count(scene.render.threads)),
               sizeof(Ray) + (kept ? 0 : kSampleBytes), "render.samples", "the radiosity image's per-tile buffers");
  std::vector<std::uint64_t> rays(tiles.size(), 0), located(tiles.size(), 0);
  // Step 4 for the view: the first surface along each sample's primary ray,
  // where it lies in the mesh, and the vertex brightness interpolated there.
  // The first two are kept with the view; only the last depends on the
  // solution.
  const std::vector<std::size_t> needed = tiles_to_render(tiles, scene);  // the render region's
  parallel_for(needed.size(), scene.render.threads, progress, [&](std::size_t n) {
    const std::size_t ti = needed[n];
    const Tile& t = tiles[ti];
    const std::size_t count = static_cast<std::size_t>(t.x1 - t.x0) * static_cast<std::size_t>(t.y1 - t.y0) *
                              static_cast<std::size_t>(samples);
    std::vector<RayScene::Hit> own_hits;
    std::vector<VertexBrightness::Location> own_locations;
    std::span<RayScene::Hit> hits;
    std::span<VertexBrightness::Location> where;
    if (kept) {
      hits = std::span<RayScene::Hit>(kept->hits).subspan(kept->tile_offset[ti], count);
      where = std::span<VertexBrightness::Location>(kept->locations).subspan(kept->tile_offset[ti], count);
    } else {
      own_hits.resize(count);
      own_locations.resize(count);
      hits = own_hits;
      where = own_locations;
    }
    if (!kept || !kept->traced[ti]) {
      // The tile's primary rays as one coherent stream.
      const std::vector<Ray> primary = tile_primary_rays(camera, t, grid);
      rays_->intersect(primary, hits, 0.0f, std::numeric_limits<float>::infinity(), true);
      rays[ti] = count;
    }
    if (!kept || !kept->located[ti]) {
      for (std::size_t k = 0; k < count; ++k) {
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
      located[ti] = count;
    }
    if (kept) kept->traced[ti] = kept->located[ti] = 1;
    std::size_t k = 0;
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        glm::vec4 sum(0.0f);
        for (int s = 0; s < samples; ++s, ++k) {
          const VertexBrightness::Location& l = where[k];
          if (l.corners == VertexBrightness::Location::kNone) {
            sum += background;
            continue;
          }
          sum += glm::vec4(glm::clamp(vertex_brightness_.at(l), Rgb(0.0f), Rgb(1.0f)), 1.0f);
        }
        image.at(x, y) = glm::clamp(sum / static_cast<float>(samples), glm::vec4(0.0f), glm::vec4(1.0f));
      }
  });
  stats_.render_rays = stats_.render_located = 0;
  for (std::uint64_t r : rays) stats_.render_rays += r;
  for (std::uint64_t l : located) stats_.render_located += l;
  stats_.view_bytes = 0;
  for (const View& v : views_) stats_.view_bytes += v.hits.capacity() * sizeof(RayScene::Hit) +
                                                    v.locations.capacity() * sizeof(VertexBrightness::Location);
  stats_.render_seconds = seconds_since(t0);
  return image;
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
