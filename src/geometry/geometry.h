// geometry/geometry.h: ray queries against the scene (the only code that
// knows Embree). One Embree scene; each glTF mesh used by several nodes is
// built once and instanced by every node that uses it; a mesh used by exactly
// one node is flattened (its vertices transformed once into world space and
// put directly into the top-level scene, which saves the instance level)
// when that transform maps its vertices to floats exactly (identity,
// representable translations...), so flattening changes no result.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "odraz/math.h"
#include "scene/scene.h"

namespace odraz::geometry {

using scene::Vec4;

struct Ray {
  Vec3 origin{0.0f};
  Vec3 direction{0.0f, 0.0f, 1.0f};  // need not be unit length; t is in its units
  float tmin = 0.0f;
  float tmax = std::numeric_limits<float>::infinity();
};

// What a closest-hit query returns: enough to build the shading point.
struct Hit {
  float t = 0.0f;
  int instance = -1;   // index into Scene::instances
  int primitive = -1;  // index into the mesh's primitives
  uint32_t triangle = 0;
  Vec2 barycentric{0.0f};  // (b1, b2) of vertices 1 and 2; b0 = 1 - b1 - b2
};

// The shading point reconstructed from a hit (world space).
struct SurfacePoint {
  // From the barycentrics and the instance-transformed vertices (not
  // origin + t dir); kept at least `error` inside the triangle's edges
  // (except in slivers thinner than that), so that spawned rays cannot slip
  // out through a neighbouring face.
  Vec3 position{0.0f};
  Vec3 geometric_normal{0.0f, 0.0f, 1.0f};  // unit, from the triangle's winding (front face = CCW)
  Vec3 shading_normal{0.0f, 0.0f, 1.0f};    // unit, interpolated vertex normal (or geometric)
  // xyz unit (world), w = handedness +-1 (negated by a mirroring instance so
  // that cross(shading_normal, xyz) * w stays the transformed bitangent);
  // w == 0: none available.
  Vec4 tangent{0.0f};
  Vec2 uv[2]{};
  // Texture-space derivatives for filtered lookups: grad_uv[k][0] and
  // grad_uv[k][1] are the world-space gradients of u and v of TEXCOORD_k
  // along the triangle's plane (du = dot(grad_uv[k][0], dp) for dp in the
  // plane); zero without that set or on a triangle degenerate in uv or space.
  Vec3 grad_uv[2][2]{};
  // World-space width of the ray cone at this point, stretched by the
  // incidence (render::trace_path sets it; 0: lookups read level 0).
  float footprint = 0.0f;
  Vec4 color{1.0f};                         // COLOR_0 interpolated (RGBA, linear); 1 without it
  float area = 0.0f;                        // triangle area in world units
  int material = -1;
  bool front_face = true;                   // ray arrived on the side the geometric normal faces
  // Conservative absolute bound, per coordinate, on how far the position may
  // be off the surface as Embree sees it (derivation in geometry.cpp).
  float error = 0.0f;
};

enum class BuildQuality { Low, Medium, High };

// A record of the rays a Geometry is asked to trace (bench_render uses it to
// re-trace one render's rays alone and time Embree). Appends are serialised
// by the mutex, so any thread count works, but the order of a multi-threaded
// render's rays is then interleaved; record single-threaded renders.
struct RayLog {
  std::mutex mutex;
  std::vector<Ray> closest;  // intersect() calls (valid rays only)
  std::vector<Ray> shadow;   // occluded() calls (valid rays only)
};

// The Geometry keeps references to `scene` (index buffers are shared with
// Embree, positions too when possible): the scene must outlive it and stay
// unchanged. Queries are const and thread-safe (any number of TBB threads).
class Geometry {
 public:
  // flatten = false instances every mesh, even one used once (tests of the
  // instanced path; the results are the same up to float rounding).
  Geometry(const scene::Scene& scene, BuildQuality quality = BuildQuality::Medium, bool flatten = true);
  ~Geometry();
  Geometry(const Geometry&) = delete;
  Geometry& operator=(const Geometry&) = delete;

  bool intersect(const Ray& ray, Hit* hit) const;
  bool occluded(const Ray& ray) const;
  // `tangent` false: the vertex tangents are not interpolated (tangent.w
  // stays 0), for scenes where no material reads the tangent frame.
  // `uv_gradients` false: grad_uv stays zero, for kernels that do no
  // filtered texture lookup.
  SurfacePoint surface_point(const Ray& ray, const Hit& hit, bool tangent = true, bool uv_gradients = true) const;

  // Origin for a ray leaving `p` in direction w: pushed off the surface along
  // the geometric normal (flipped to w's side) by an amount derived from the
  // floating-point error bound sp.error, then nudged one float further away
  // (pbrt-v4's OffsetRayOrigin idea), so it does not re-hit its own triangle
  // at any scale or distance from the origin. The offset is a few 1e-6 of the
  // coordinates' magnitude (1e-6 of the object's size near the origin), so
  // only geometry thinner than that can be tunnelled. Spawned rays use
  // tmin = 0.
  static Vec3 offset_origin(const SurfacePoint& sp, Vec3 w);

  scene::Bounds bounds() const;
  size_t triangle_count() const;  // counted per instance
  double build_seconds() const;

  // What was built, for tests and the CLI's statistics.
  struct Stats {
    size_t meshes_built = 0;            // Embree scenes, one per instanced scene::Mesh
    size_t instances = 0;               // valid scene::Instances (Embree instances + flattened ones)
    size_t flattened_instances = 0;     // of which flattened into the top-level scene
    size_t flattened_vertex_bytes = 0;  // world-space positions of the flattened meshes
    size_t skipped_instances = 0;       // mesh out of range / empty, singular or non-finite matrix
    size_t shared_vertex_buffers = 0;   // instanced positions used in place (vector had slack for SSE)
    size_t copied_vertex_buffers = 0;   // instanced positions copied once into a padded Embree buffer
    size_t copied_vertex_bytes = 0;
  };
  Stats stats() const;

  // Starts (log != nullptr) or stops recording the rays traced into `log`,
  // which must outlive the recording. Not for concurrent use with queries.
  // Without a log, a query pays one well-predicted branch for this.
  void set_ray_log(RayLog* log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace odraz::geometry
