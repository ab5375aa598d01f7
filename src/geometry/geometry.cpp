// geometry/geometry.cpp: the Embree BVH of a scene::Scene and the reconstruction
// of surface points from hits.
//
// Structure: one RTCDevice, one top-level RTCScene. A scene::Mesh used by
// SEVERAL valid instances is built ONCE as its own RTCScene with one triangle
// geometry per primitive (geomID == primitive index), and the top-level scene
// holds one RTC_GEOMETRY_TYPE_INSTANCE per such scene::Instance (geomID ==
// instance index, so Embree's instID[0] is the index into Scene::instances):
// all the instances of a mesh point at that one scene, so no vertex is copied
// per instance. A mesh used by exactly ONE valid instance whose transform is
// exact in float (exact_in_float) is flattened: its positions are transformed
// once into a world-space buffer and its primitives are triangle geometries directly in
// the top-level scene (geomID == number of instances + index into
// flat_prims), so a ray skips the instance level (no second BVH, no per-ray
// transform). Flattened triangles also keep precomputed per-triangle data for
// surface_point (normal, area, error-bound magnitude, edge factors).
//
// Buffers: the index buffer of every primitive is shared with Embree in place
// (rtcSetSharedGeometryBuffer on Primitive::indices: 3 x uint32, stride 12;
// index buffers need no padding). Vertex buffers must be readable with a
// 16-byte SSE load at their last element, i.e. 4 bytes of slack after the last
// Vec3: when the positions vector's capacity exceeds its size (slack of at
// least one Vec3 inside the allocation) it is shared in place too; otherwise it
// is copied once per primitive into an Embree-owned buffer, which Embree pads
// itself (rtcSetNewGeometryBuffer). Stats tells which happened.
//
// Every scene is built with RTC_SCENE_FLAG_ROBUST (Embree's watertight
// triangle test, no accuracy-reducing shortcuts): it costs a little speed and
// is what lets the closed-box "no leak" test pass.

#include "geometry/geometry.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <utility>
#include <string>
#include <vector>

#include <glm/gtc/matrix_inverse.hpp>

#include "common/error.h"

namespace odraz::geometry {
namespace {

constexpr double kUnitRoundoff = 0x1p-24;  // u for float (round to nearest)

// gamma_n = n u / (1 - n u), Higham's bound on the relative error of n
// successive float operations (pbrt uses the same notation).
constexpr double gamma(int n) { return n * kUnitRoundoff / (1.0 - n * kUnitRoundoff); }

const char* embree_error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unknown error";
}

bool finite_matrix(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// Infinity norm (max row sum of |a_ij|) of a 3x3 matrix.
double norm_inf(const glm::dmat3& m) {
  double best = 0.0;
  for (int r = 0; r < 3; ++r)
    best = std::max(best, std::abs(m[0][r]) + std::abs(m[1][r]) + std::abs(m[2][r]));
  return best;
}

double max_abs(const glm::dvec3& v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

}  // namespace

struct Geometry::Impl {
  const scene::Scene& scene;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> mesh_scenes;  // per scene::Mesh; nullptr when not built

  // Per scene::Instance, what surface_point needs (precomputed once).
  struct Inst {
    bool valid = false;
    int mesh = -1;
    glm::dmat3 linear{1.0};       // upper 3x3 of object_to_world
    glm::dvec3 translation{0.0};
    glm::dmat3 normal_matrix{1.0};  // inverse-transpose of `linear`
    double det_sign = 1.0;         // sign of det(linear): < 0 mirrors (glTF: front faces reverse)
    double condition = 1.0;        // max(1, |linear|_inf |linear^-1|_inf)
    int flat = -1;                 // flattened: index in flat_prims of the mesh's primitive 0; -1: instanced
  };
  std::vector<Inst> instances;

  // One flattened triangle's precomputed shading data (world space).
  struct FlatTri {
    Vec3 ng{0.0f};      // unit geometric normal of the front face; 0: degenerate (surface_point falls back)
    float area = 0.0f;  // world area
    double A = 0.0;     // max over vertices and coordinates of |w_i|: the error bound's magnitude term
    double k[3] = {-1.0, -1.0, -1.0};  // 0.25 |edge_i| / |cross|, so that lo_i = err k_i; < 0: lo_i = 1
    // Flat shading: the three vertex normals are the same vector, so the
    // interpolated shading normal is that vector, normalised (ns); the
    // interpolation is skipped. ns = 0: interpolate.
    Vec3 ns{0.0f};
  };
  // One primitive of a flattened mesh.
  struct FlatPrim {
    int instance = -1, primitive = -1;
    std::vector<Vec3> world;          // world positions (+ 1 element of slack for Embree's SSE loads)
    std::vector<Vec3> world_normals;  // unit vertex normals mapped by the normal matrix (not renormalised);
                                      // empty: no normals, or some invalid (then the general path runs)
    std::vector<FlatTri> tris;
  };
  std::vector<FlatPrim> flat_prims;
  unsigned flat_base = 0;  // geomID of flat_prims[0] in the top-level scene

  std::vector<scene::Bounds> mesh_bounds;  // object space, per mesh (built ones)
  scene::Bounds world_bounds;
  size_t triangles = 0;
  double build_seconds = 0.0;
  Stats stats;

  std::mutex error_mutex;
  std::string last_error;

  RayLog* ray_log = nullptr;  // set_ray_log(); nullptr: not recording

  explicit Impl(const scene::Scene& s) : scene(s) {}

  ~Impl() {
    if (top) rtcReleaseScene(top);
    for (RTCScene s : mesh_scenes)
      if (s) rtcReleaseScene(s);
    if (device) rtcReleaseDevice(device);
  }

  static void on_error(void* user, RTCError code, const char* str) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    self->last_error = std::string(embree_error_name(code)) + (str ? std::string(": ") + str : "");
  }

  // Throws RuntimeError when Embree reported an error since the last check.
  void check(const std::string& what) {
    const RTCError e = rtcGetDeviceError(device);
    if (e == RTC_ERROR_NONE) return;
    std::string msg;
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      msg = last_error.empty() ? embree_error_name(e) : last_error;
    }
    throw RuntimeError(scene.source_path + ": Embree failed while " + what + ": " + msg);
  }

  RTCBuildQuality quality_of(BuildQuality q) const {
    switch (q) {
      case BuildQuality::Low: return RTC_BUILD_QUALITY_LOW;
      case BuildQuality::Medium: return RTC_BUILD_QUALITY_MEDIUM;
      case BuildQuality::High: return RTC_BUILD_QUALITY_HIGH;
    }
    return RTC_BUILD_QUALITY_MEDIUM;
  }

  std::string mesh_label(int m) const {
    const std::string& name = scene.meshes[size_t(m)].name;
    return "mesh " + std::to_string(m) + (name.empty() ? "" : " '" + name + "'");
  }

  // Builds the Embree scene of mesh m (once). Returns nullptr when the mesh
  // has no triangle at all.
  // Releases an Embree handle on every exit path, so an error thrown half-way
  // through a build (a bad index, an Embree failure) leaks nothing.
  template <class H, void (*Release)(H)>
  struct Handle {
    H h = nullptr;
    explicit Handle(H x) : h(x) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() {
      if (h) Release(h);
    }
    H release() { return std::exchange(h, nullptr); }
  };
  using SceneHandle = Handle<RTCScene, rtcReleaseScene>;
  using GeometryHandle = Handle<RTCGeometry, rtcReleaseGeometry>;

  RTCScene build_mesh(int m, RTCBuildQuality quality) {
    const scene::Mesh& mesh = scene.meshes[size_t(m)];
    SceneHandle scene_handle(rtcNewScene(device));
    const RTCScene rs = scene_handle.h;
    check("creating the scene of " + mesh_label(m));
    rtcSetSceneFlags(rs, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(rs, quality);
    scene::Bounds& ob = mesh_bounds[size_t(m)];
    size_t attached = 0;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const scene::Primitive& prim = mesh.primitives[p];
      const size_t nt = prim.triangle_count();
      const size_t nv = prim.positions.size();
      if (nt == 0 || nv == 0) continue;  // nothing to intersect (geomID p stays unused)
      validate_indices(m, p);
      for (const Vec3& v : prim.positions)
        if (is_finite(v)) ob.extend(v);

      GeometryHandle geometry_handle(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
      const RTCGeometry g = geometry_handle.h;
      check("creating a triangle geometry for " + mesh_label(m));
      rtcSetGeometryBuildQuality(g, quality);
      if (prim.positions.capacity() > nv) {
        // The allocation extends at least one Vec3 (12 bytes) past the last
        // vertex, which covers the 4 bytes of SSE over-read Embree needs.
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   prim.positions.data(), 0, sizeof(Vec3), nv);
        ++stats.shared_vertex_buffers;
      } else {
        void* dst = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                            sizeof(Vec3), nv);
        if (!dst) check("allocating the vertex buffer of " + mesh_label(m));
        std::copy(prim.positions.begin(), prim.positions.end(), static_cast<Vec3*>(dst));
        ++stats.copied_vertex_buffers;
        stats.copied_vertex_bytes += nv * sizeof(Vec3);
      }
      // Only whole triangles are passed (a trailing partial triangle is ignored).
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                 prim.indices.data(), 0, 3 * sizeof(uint32_t), nt);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(rs, g, unsigned(p));
      // geometry_handle releases our reference; the scene holds its own.
      check("setting up " + mesh_label(m) + " primitive " + std::to_string(p));
      ++attached;
    }
    if (attached == 0) return nullptr;  // scene_handle releases the empty scene
    rtcCommitScene(rs);
    check("building the BVH of " + mesh_label(m));
    ++stats.meshes_built;
    return scene_handle.release();
  }

  // Puts the primitives of instance i (the only user of its mesh) into the
  // top-level scene in world space, with their per-triangle data.
  void flatten_instance(int i, RTCBuildQuality quality) {
    Inst& inst = instances[size_t(i)];
    const scene::Mesh& mesh = scene.meshes[size_t(inst.mesh)];
    inst.flat = int(flat_prims.size());
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      flat_prims.emplace_back();
      FlatPrim& fp = flat_prims.back();
      fp.instance = i;
      fp.primitive = int(p);
      const scene::Primitive& prim = mesh.primitives[p];
      const size_t nt = prim.triangle_count();
      const size_t nv = prim.positions.size();
      if (nt == 0 || nv == 0) continue;  // nothing to intersect (its geomID stays unused)
      validate_indices(inst.mesh, p);
      scene::Bounds& ob = mesh_bounds[size_t(inst.mesh)];
      // World positions in double, rounded once: these floats ARE the surface
      // Embree intersects, and surface_point interpolates the same ones.
      fp.world.reserve(nv + 1);
      for (const Vec3& v : prim.positions) {
        if (is_finite(v)) ob.extend(v);
        fp.world.push_back(Vec3(inst.linear * glm::dvec3(v) + inst.translation));
      }
      fp.world.push_back(Vec3(0.0f));  // slack for the 16-byte load of the last vertex (not indexed)
      stats.flattened_vertex_bytes += fp.world.size() * sizeof(Vec3);
      if (prim.normals.size() == nv) {
        fp.world_normals.reserve(nv);
        for (const Vec3& n : prim.normals) {
          const glm::dvec3 nd(n);
          const double l = glm::length(nd);
          // Guard: an invalid vertex normal needs its triangle's normal in its
          // place (general path in surface_point): no table for this primitive.
          if (!(l > 0.0 && std::isfinite(l))) {
            fp.world_normals.clear();
            break;
          }
          fp.world_normals.push_back(Vec3(inst.normal_matrix * (nd / l)));
        }
      }
      fp.tris.resize(nt);
      for (size_t t = 0; t < nt; ++t) {
        const glm::dvec3 w0(fp.world[prim.indices[3 * t]]), w1(fp.world[prim.indices[3 * t + 1]]),
            w2(fp.world[prim.indices[3 * t + 2]]);
        FlatTri& ft = fp.tris[t];
        ft.A = std::max({max_abs(w0), max_abs(w1), max_abs(w2)});
        const glm::dvec3 c = glm::cross(w1 - w0, w2 - w0);
        const double cross_len = glm::length(c);
        const double edge[3] = {glm::length(w2 - w1), glm::length(w0 - w2), glm::length(w1 - w0)};
        for (int k = 0; k < 3; ++k) {
          const double f = cross_len > 0.0 ? 0.25 * edge[k] / cross_len : -1.0;
          ft.k[k] = std::isfinite(f) ? f : -1.0;
        }
        // Front face: see surface_point (det_sign undoes a mirror's reversal).
        const glm::dvec3 ng = c * inst.det_sign;
        ft.area = float(0.5 * cross_len);
        if (cross_len > 0.0 && std::isfinite(cross_len)) ft.ng = safe_normalize(Vec3(ng / cross_len), Vec3(0.0f));
        if (!fp.world_normals.empty()) {
          const Vec3& n0 = fp.world_normals[prim.indices[3 * t]];
          if (n0 == fp.world_normals[prim.indices[3 * t + 1]] && n0 == fp.world_normals[prim.indices[3 * t + 2]]) {
            const float l = glm::length(n0);
            if (l > 0.0f && std::isfinite(l)) ft.ns = n0 / l;
          }
        }
      }

      GeometryHandle geometry_handle(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
      const RTCGeometry g = geometry_handle.h;
      check("creating a triangle geometry for " + mesh_label(inst.mesh));
      rtcSetGeometryBuildQuality(g, quality);
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, fp.world.data(), 0, sizeof(Vec3),
                                 nv);
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, prim.indices.data(), 0,
                                 3 * sizeof(uint32_t), nt);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(top, g, flat_base + unsigned(flat_prims.size() - 1));
      check("setting up flattened " + mesh_label(inst.mesh) + " primitive " + std::to_string(p));
    }
    ++stats.flattened_instances;
  }

  // Whether every vertex of the instance's mesh maps to world coordinates
  // that are floats exactly (identity, translations and scales that keep the
  // values representable, axis permutations...). Only then is a mesh
  // flattened: the world-space floats Embree intersects are then exactly the
  // instanced surface, so flattening changes no hit, normal or error bound.
  // A general transform (a rotation, say) would round every vertex to the
  // world's float grid, which moves a small mesh far from the origin by a
  // noticeable fraction of its size; such meshes stay instanced.
  bool exact_in_float(const Inst& inst) const {
    for (const scene::Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) {
      if (p.triangle_count() == 0) continue;
      for (const Vec3& v : p.positions) {
        const glm::dvec3 w = inst.linear * glm::dvec3(v) + inst.translation;
        if (glm::dvec3(Vec3(w)) != w) return false;  // also false for NaN
      }
    }
    return true;
  }

  // Guard: an index past the vertex array would make Embree read outside
  // the buffer; the loader validates this, we check again rather than crash.
  void validate_indices(int m, size_t p) const {
    const scene::Primitive& prim = scene.meshes[size_t(m)].primitives[p];
    const size_t nt = prim.triangle_count(), nv = prim.positions.size();
    for (size_t i = 0; i < nt * 3; ++i) {
      if (prim.indices[i] >= nv)
        throw InputError(scene.source_path + ": " + mesh_label(m) + " primitive " + std::to_string(p) + ": index " +
                         std::to_string(prim.indices[i]) + " at position " + std::to_string(i) +
                         " is out of range (" + std::to_string(nv) + " vertices)");
    }
  }

  void build(BuildQuality q, bool flatten) {
    const auto start = std::chrono::steady_clock::now();
    device = rtcNewDevice(nullptr);
    if (!device)
      throw RuntimeError(scene.source_path + ": cannot create the Embree device: " +
                         embree_error_name(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(device, &Impl::on_error, this);
    const RTCBuildQuality quality = quality_of(q);

    mesh_scenes.assign(scene.meshes.size(), nullptr);
    mesh_bounds.assign(scene.meshes.size(), scene::Bounds{});
    std::vector<char> tried(scene.meshes.size(), 0);

    top = rtcNewScene(device);
    check("creating the top-level scene");
    rtcSetSceneFlags(top, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(top, quality);

    instances.assign(scene.instances.size(), Inst{});
    // Pass 1: validate the instances and count the valid users of each mesh.
    std::vector<int> users(scene.meshes.size(), 0);
    for (size_t i = 0; i < scene.instances.size(); ++i) {
      const scene::Instance& si = scene.instances[i];
      Inst& inst = instances[i];
      // Guard: an instance of no mesh, of a mesh index out of range, or with a
      // matrix that is non-finite or singular (zero scale: invisible; Embree
      // would need its inverse) is left out of the BVH and counted as skipped.
      if (si.mesh < 0 || size_t(si.mesh) >= scene.meshes.size() || !finite_matrix(si.object_to_world)) {
        ++stats.skipped_instances;
        continue;
      }
      const glm::dmat4 m(si.object_to_world);
      const glm::dmat3 lin(m);
      const double det = glm::determinant(lin);
      if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
        ++stats.skipped_instances;
        continue;
      }
      const glm::dmat3 inv = glm::inverse(lin);
      const double cond = norm_inf(lin) * norm_inf(inv);
      if (!std::isfinite(cond)) {
        ++stats.skipped_instances;
        continue;
      }
      bool has_triangles = false;
      for (const scene::Primitive& p : scene.meshes[size_t(si.mesh)].primitives)
        has_triangles = has_triangles || (p.triangle_count() > 0 && !p.positions.empty());
      if (!has_triangles) {
        ++stats.skipped_instances;
        continue;
      }
      inst.valid = true;
      inst.mesh = si.mesh;
      inst.linear = lin;
      inst.translation = glm::dvec3(m[3]);
      inst.normal_matrix = glm::transpose(inv);
      inst.det_sign = det < 0.0 ? -1.0 : 1.0;
      inst.condition = std::max(1.0, cond);
      ++users[size_t(si.mesh)];
    }
    flat_base = unsigned(scene.instances.size());
    // Pass 2: flatten or instance.
    for (size_t i = 0; i < scene.instances.size(); ++i) {
      Inst& inst = instances[i];
      if (!inst.valid) continue;
      const scene::Instance& si = scene.instances[i];
      if (flatten && users[size_t(si.mesh)] == 1 && exact_in_float(inst)) {
        flatten_instance(int(i), quality);
      } else {
        if (!tried[size_t(si.mesh)]) {
          tried[size_t(si.mesh)] = 1;
          mesh_scenes[size_t(si.mesh)] = build_mesh(si.mesh, quality);
        }
        RTCScene ms = mesh_scenes[size_t(si.mesh)];
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, ms);
        // glm stores matrices column-major, Embree reads the 3x4 affine part.
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &si.object_to_world[0][0]);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(top, g, unsigned(i));
        rtcReleaseGeometry(g);
        check("instancing " + mesh_label(si.mesh) + " for instance " + std::to_string(i));
      }
      ++stats.instances;
      for (const scene::Primitive& p : scene.meshes[size_t(si.mesh)].primitives)
        triangles += p.positions.empty() ? 0 : p.triangle_count();
    }
    rtcCommitScene(top);
    check("building the top-level BVH");
    compute_bounds();
    build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // World bounds of all instanced triangles. Exact (every vertex of every
  // instance transformed) up to 2e7 vertex transforms; beyond that, the eight
  // transformed corners of each mesh's object box (conservative, looser).
  void compute_bounds() {
    size_t work = 0;
    for (const Inst& inst : instances)
      if (inst.valid)
        for (const scene::Primitive& p : scene.meshes[size_t(inst.mesh)].primitives)
          work += p.positions.size();
    const bool exact = work <= size_t(20'000'000);
    for (const Inst& inst : instances) {
      if (!inst.valid) continue;
      auto xf = [&](Vec3 p) { return Vec3(inst.linear * glm::dvec3(p) + inst.translation); };
      if (exact) {
        for (const scene::Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) {
          if (p.triangle_count() == 0) continue;
          for (const Vec3& v : p.positions)
            if (is_finite(v)) world_bounds.extend(xf(v));
        }
      } else {
        const scene::Bounds& b = mesh_bounds[size_t(inst.mesh)];
        if (b.empty()) continue;
        for (int c = 0; c < 8; ++c)
          world_bounds.extend(xf(Vec3(c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y,
                                      c & 4 ? b.hi.z : b.lo.z)));
      }
    }
  }
};

Geometry::Geometry(const scene::Scene& scene, BuildQuality quality, bool flatten)
    : impl_(std::make_unique<Impl>(scene)) {
  impl_->build(quality, flatten);
}

Geometry::~Geometry() = default;

namespace {

// Guard: Embree needs finite origins, a finite non-zero direction and
// 0 <= tmin <= tmax; any other ray hits nothing.
bool valid_ray(const Ray& r) {
  return is_finite(r.origin) && is_finite(r.direction) && glm::dot(r.direction, r.direction) > 0.0f &&
         std::isfinite(r.tmin) && r.tmin >= 0.0f && !(r.tmax < r.tmin);  // tmax may be +inf
}

void fill_ray(const Ray& r, RTCRay* out) {
  out->org_x = r.origin.x;
  out->org_y = r.origin.y;
  out->org_z = r.origin.z;
  out->tnear = r.tmin;
  out->dir_x = r.direction.x;
  out->dir_y = r.direction.y;
  out->dir_z = r.direction.z;
  out->time = 0.0f;
  out->tfar = r.tmax;
  out->mask = 0xffffffffu;
  out->id = 0;
  out->flags = 0;
}

}  // namespace

bool Geometry::intersect(const Ray& ray, Hit* hit) const {
  if (!valid_ray(ray)) return false;
  if (impl_->ray_log) [[unlikely]] {
    std::lock_guard<std::mutex> lock(impl_->ray_log->mutex);
    impl_->ray_log->closest.push_back(ray);
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  fill_ray(ray, &rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  if (!std::isfinite(rh.ray.tfar)) return false;  // Guard: never report a non-finite hit
  if (hit) {
    hit->t = rh.ray.tfar;
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {  // an instanced mesh
      hit->instance = int(rh.hit.instID[0]);
      hit->primitive = int(rh.hit.geomID);
    } else {  // a flattened one
      const Impl::FlatPrim& fp = impl_->flat_prims[rh.hit.geomID - impl_->flat_base];
      hit->instance = fp.instance;
      hit->primitive = fp.primitive;
    }
    hit->triangle = rh.hit.primID;
    hit->barycentric = Vec2(rh.hit.u, rh.hit.v);
  }
  return true;
}

bool Geometry::occluded(const Ray& ray) const {
  if (!valid_ray(ray)) return false;
  if (impl_->ray_log) [[unlikely]] {
    std::lock_guard<std::mutex> lock(impl_->ray_log->mutex);
    impl_->ray_log->shadow.push_back(ray);
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  fill_ray(ray, &r);
  rtcOccluded1(impl_->top, &ctx, &r);
  // Embree sets tfar to -inf when something was found.
  return r.tfar == -std::numeric_limits<float>::infinity();
}

namespace {

// The position P = b0 w0 + b1 w1 + b2 w2, kept a margin inside the triangle's
// edges (see surface_point): lo[i] is the smallest admissible b_i.
glm::dvec3 position_inside(const double b_in[3], const glm::dvec3& w0, const glm::dvec3& w1, const glm::dvec3& w2,
                           const glm::dvec3& P, const double lo[3]) {
  double b[3] = {b_in[0], b_in[1], b_in[2]}, lo_sum = 0.0, slack = 0.0;
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    inside = inside && b[i] >= lo[i];
    lo_sum += lo[i];
    slack += std::max(b[i], lo[i]) - lo[i];
  }
  if (inside || !(lo_sum <= 0.5) || !(slack > 0.0)) return P;
  // b_i' = lo_i + k (max(b_i, lo_i) - lo_i), k so that the b' sum to 1.
  const double k = (1.0 - lo_sum) / slack;
  for (int i = 0; i < 3; ++i) b[i] = lo[i] + k * (std::max(b[i], lo[i]) - lo[i]);
  return b[0] * w0 + b[1] * w1 + b[2] * w2;
}

}  // namespace

// Reconstruction of the shading point (in double, rounded once at the end).
//
// Position: P = b0 W0 + b1 W1 + b2 W2 with W_i the world vertices, NOT
// origin + t_hit * dir, whose error grows with the ray length. For an
// instanced mesh W_i = L p_i + t (L the instance's linear part, t its
// translation); for a flattened mesh W_i are the float world positions
// Embree itself intersects. Errors in the barycentrics move P within the
// triangle's plane, which does not matter for re-intersection; what matters
// is the distance from the plane Embree will see. Error bound `error` (per
// coordinate, absolute), the sum of:
//  (1) rounding our double result to float: <= u |P|  (u = 2^-24);
//  (2) Embree's own work when the spawned ray is traced: for an instance it
//      maps the origin to object space with its float inverse transform (error
//      <= gamma_3 times the magnitudes |L^-1||o| + |L^-1 t|, amplified by the
//      conditioning of L when mapped back: kappa = |L|_inf |L^-1|_inf; a
//      flattened mesh has no such step: kappa = 1) and then evaluates the
//      watertight triangle test in float on differences v_i - o, whose rounding
//      is relative to max(|v_i|, |o|) (the vertex magnitudes, so a long
//      triangle far from the origin needs a larger offset, roughly gamma_5 of
//      the magnitudes);
// The magnitudes are bounded by A = max_c max_i (|L| |p_i| + |t|)_c (computed
// with absolute values, so it also covers cancellation between L p_i and t;
// for a flattened mesh simply max |W_i|_c) and by |P|. Adding the terms and
// rounding up generously:
//      error = gamma_16 * kappa * (A + |P|_inf)
// (16 float operations of slack instead of the ~8 counted above). For a point
// at distance 1e5 from the origin this is 16 * 6e-8 * 2e5 = 0.19 units, i.e.
// 2e-6 relative: small next to any feature a float scene can resolve there.
// The self-intersection and leak tests check that this bound suffices at
// scales 1e-4 to 1e4 and at 1e5 from the origin, flattened and instanced;
// with gamma_3 instead of gamma_16 they fail at 1e5, and without the vertex
// term A they fail near the origin (a big triangle through the origin, where
// |P| is ~0).
//
// Inside margin: the offset along the normal protects against the triangle
// itself; near an edge where two faces meet at an angle (a box's corner),
// rounding the point and its offset to floats may still carry it across the
// OTHER face's plane, and the spawned ray then leaks out. What can carry it
// across: rounding P (1/2 ulp), rounding P + offset and the one-float nudge
// (3/2 ulp), i.e. 2 ulp <= 4 u |P|, plus Embree's error on the origin when it
// tests the neighbour (gamma_3 kappa (A + |P|), see above). m = err / 4 =
// gamma_4 kappa (A + |P|) covers both. Moving the point within the plane by
// about m (less than the position's uncertainty) keeps it on the inner side
// of the neighbours. The distance to the edge opposite vertex i is b_i h_i,
// with h_i = |cross| / |edge_i|, so b_i must be at least
// lo_i = m |edge_i| / |cross|. Guard: a triangle too thin to hold such a
// point (sum of lo_i > 1/2: a sliver, or degenerate) keeps P as is, rather
// than moving it far along the sliver. The shading attributes use the
// unmodified barycentrics.
SurfacePoint Geometry::surface_point(const Ray& ray, const Hit& hit, bool tangent, bool uv_gradients) const {
  SurfacePoint sp;
  const Impl& im = *impl_;
  // Guard: a hit that does not come from this Geometry gives the default point.
  if (hit.instance < 0 || size_t(hit.instance) >= im.instances.size()) return sp;
  const Impl::Inst& inst = im.instances[size_t(hit.instance)];
  if (!inst.valid) return sp;
  const scene::Mesh& mesh = im.scene.meshes[size_t(inst.mesh)];
  if (hit.primitive < 0 || size_t(hit.primitive) >= mesh.primitives.size()) return sp;
  const scene::Primitive& prim = mesh.primitives[size_t(hit.primitive)];
  if (size_t(hit.triangle) >= prim.triangle_count()) return sp;

  const uint32_t i0 = prim.indices[3 * size_t(hit.triangle) + 0];
  const uint32_t i1 = prim.indices[3 * size_t(hit.triangle) + 1];
  const uint32_t i2 = prim.indices[3 * size_t(hit.triangle) + 2];

  // Barycentrics; Guard: clamped into the triangle (Embree's u, v may stray by
  // an ulp outside [0, 1] on edges).
  double b1 = std::clamp(double(hit.barycentric.x), 0.0, 1.0);
  double b2 = std::clamp(double(hit.barycentric.y), 0.0, 1.0);
  if (b1 + b2 > 1.0) {
    const double s = b1 + b2;
    b1 /= s;
    b2 /= s;
  }
  const double b0 = 1.0 - b1 - b2;
  const double b[3] = {b0, b1, b2};
  // Guard: a degenerate triangle faces the ray (computed only when needed).
  auto fallback = [&ray] { return -safe_normalize(ray.direction); };
  const size_t nv = prim.positions.size();
  bool shading_done = false;

  if (inst.flat >= 0) {
    // Flattened mesh: world vertices and per-triangle data were precomputed.
    const Impl::FlatPrim& fp = im.flat_prims[size_t(inst.flat + hit.primitive)];
    const Impl::FlatTri& ft = fp.tris[hit.triangle];
    const glm::dvec3 w0(fp.world[i0]), w1(fp.world[i1]), w2(fp.world[i2]);
    const glm::dvec3 P = b0 * w0 + b1 * w1 + b2 * w2;
    const double err = gamma(16) * (ft.A + max_abs(P));  // kappa = 1
    sp.error = float(err);
    // (k_i is finite or -1, so lo_i is finite whenever err is.)
    const bool err_finite = std::isfinite(err);
    double lo[3];
    for (int i = 0; i < 3; ++i) lo[i] = ft.k[i] >= 0.0 && err_finite ? err * ft.k[i] : 1.0;
    sp.position = Vec3(position_inside(b, w0, w1, w2, P, lo));
    sp.area = ft.area;
    sp.geometric_normal = ft.ng != Vec3(0.0f) ? ft.ng : fallback();
    sp.shading_normal = sp.geometric_normal;
    if (ft.ns != Vec3(0.0f)) {
      sp.shading_normal = ft.ns;  // flat shading (FlatTri::ns)
      shading_done = true;
    } else if (!fp.world_normals.empty()) {
      // Vertex normals already mapped by the inverse-transpose (linear, so
      // interpolating after mapping is the same as before).
      const Vec3 n = float(b0) * fp.world_normals[i0] + float(b1) * fp.world_normals[i1] +
                     float(b2) * fp.world_normals[i2];
      const float l = glm::length(n);
      if (l > 0.0f && std::isfinite(l)) sp.shading_normal = n / l;
      shading_done = true;
    } else {
      shading_done = prim.normals.size() != nv;  // no normals at all: the geometric one
    }
  }

  const glm::dvec3 p0(prim.positions[i0]), p1(prim.positions[i1]), p2(prim.positions[i2]);
  if (inst.flat < 0) {
    const glm::dvec3 w0 = inst.linear * p0 + inst.translation;
    const glm::dvec3 w1 = inst.linear * p1 + inst.translation;
    const glm::dvec3 w2 = inst.linear * p2 + inst.translation;
    const glm::dvec3 P = b0 * w0 + b1 * w1 + b2 * w2;

    // Error bound (see above).
    const glm::dmat3 abs_lin(glm::abs(inst.linear[0]), glm::abs(inst.linear[1]), glm::abs(inst.linear[2]));
    const glm::dvec3 abs_t = glm::abs(inst.translation);
    const double A = std::max({max_abs(abs_lin * glm::abs(p0) + abs_t), max_abs(abs_lin * glm::abs(p1) + abs_t),
                               max_abs(abs_lin * glm::abs(p2) + abs_t)});
    const double err = gamma(16) * inst.condition * (A + max_abs(P));
    sp.error = float(err);

    // Position, kept a margin m = err / 4 inside every edge (see above).
    const double cross_len = glm::length(glm::cross(w1 - w0, w2 - w0));
    const double edge[3] = {glm::length(w2 - w1), glm::length(w0 - w2), glm::length(w1 - w0)};
    double lo[3];
    for (int i = 0; i < 3; ++i) {
      lo[i] = cross_len > 0.0 ? 0.25 * err * edge[i] / cross_len : 1.0;
      if (!std::isfinite(lo[i])) lo[i] = 1.0;
    }
    sp.position = Vec3(position_inside(b, w0, w1, w2, P, lo));

    // Geometric normal from the world-space edges: counter-clockwise front
    // faces (glTF); a mirroring transform (det < 0) reverses the winding in
    // world space, and glTF says the front face reverses with it, so the world
    // cross product is flipped back.
    glm::dvec3 ng = glm::cross(w1 - w0, w2 - w0) * inst.det_sign;
    const double len = glm::length(ng);
    sp.area = float(0.5 * len);
    const Vec3 fb = fallback();
    sp.geometric_normal = (len > 0.0 && std::isfinite(len)) ? Vec3(ng / len) : fb;
    sp.geometric_normal = safe_normalize(sp.geometric_normal, fb);
    sp.shading_normal = sp.geometric_normal;
  }

  // Shading normal: vertex normals interpolated in object space and mapped by
  // the inverse-transpose. Guard: a zero-length or non-finite vertex normal is
  // replaced by the triangle's object-space geometric normal before
  // interpolating, and a zero-length result falls back to the geometric one.
  if (!shading_done && prim.normals.size() == nv) {
    const glm::dvec3 obj_ng = glm::cross(p1 - p0, p2 - p0);
    auto vn = [&](uint32_t i) {
      const glm::dvec3 n(prim.normals[i]);
      const double l = glm::length(n);
      return (l > 0.0 && std::isfinite(l)) ? n / l : obj_ng;
    };
    const glm::dvec3 n = inst.normal_matrix * (b0 * vn(i0) + b1 * vn(i1) + b2 * vn(i2));
    const double l = glm::length(n);
    if (l > 0.0 && std::isfinite(l)) sp.shading_normal = Vec3(n / l);
  }

  // Tangent: xyz interpolated and mapped by the linear part (tangents are
  // surface directions, not normals). w: glTF's handedness (+-1), with
  // bitangent = cross(normal, tangent.xyz) * w. A mirroring instance negates
  // cross(L^-T n, L t) relative to L (n x t), so w is multiplied by sign(det)
  // to keep the bitangent equal to the transformed one. Guard: w = 0 (none)
  // when the primitive has no tangents or the result has zero length.
  if (tangent && prim.tangents.size() == nv) {
    const auto& t0 = prim.tangents[i0];
    const auto& t1 = prim.tangents[i1];
    const auto& t2 = prim.tangents[i2];
    const glm::dvec3 t = inst.linear * (b0 * glm::dvec3(t0) + b1 * glm::dvec3(t1) + b2 * glm::dvec3(t2));
    const double l = glm::length(t);
    if (l > 0.0 && std::isfinite(l)) {
      const float w = (t0.w < 0.0f ? -1.0f : 1.0f) * float(inst.det_sign);
      sp.tangent = Vec4(Vec3(t / l), w);
    }
  }

  // uv and its gradients. With world edges e1 = w1 - w0, e2 = w2 - w0 and uv
  // differences d1, d2, the gradient g of u lies in span(e1, e2) with
  // dot(g, e1) = d1.u and dot(g, e2) = d2.u: g = a e1 + b e2 where
  // [e1.e1 e1.e2; e1.e2 e2.e2] (a, b) = (d1.u, d2.u) (the same for v).
  // Guard: a Gram determinant below 1e-12 of its scale (a sliver) or a
  // non-finite result leaves the gradients zero.
  glm::dvec3 e1(0.0), e2(0.0);
  double gram_det = 0.0, g11 = 0.0, g12 = 0.0, g22 = 0.0;
  bool edges = false;
  for (int k = 0; k < 2; ++k) {
    const auto& tc = prim.texcoords[k];
    if (tc.size() == nv) {
      const glm::dvec2 uv = b0 * glm::dvec2(tc[i0]) + b1 * glm::dvec2(tc[i1]) + b2 * glm::dvec2(tc[i2]);
      sp.uv[k] = Vec2(uv);
      if (!uv_gradients) continue;
      if (!edges) {
        e1 = inst.linear * (p1 - p0);
        e2 = inst.linear * (p2 - p0);
        g11 = glm::dot(e1, e1), g12 = glm::dot(e1, e2), g22 = glm::dot(e2, e2);
        gram_det = g11 * g22 - g12 * g12;
        edges = true;
      }
      if (!(gram_det > 1e-12 * g11 * g22) || !std::isfinite(gram_det)) continue;
      const glm::dvec2 d1 = glm::dvec2(tc[i1]) - glm::dvec2(tc[i0]);
      const glm::dvec2 d2 = glm::dvec2(tc[i2]) - glm::dvec2(tc[i0]);
      for (int c = 0; c < 2; ++c) {
        const double a = (g22 * d1[c] - g12 * d2[c]) / gram_det;
        const double b = (g11 * d2[c] - g12 * d1[c]) / gram_det;
        const Vec3 g(a * e1 + b * e2);
        if (std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.z)) sp.grad_uv[k][c] = g;
      }
    }
  }
  if (prim.colors.size() == nv)
    sp.color = Vec4(b0 * glm::dvec4(prim.colors[i0]) + b1 * glm::dvec4(prim.colors[i1]) +
                    b2 * glm::dvec4(prim.colors[i2]));
  sp.material = prim.material;
  sp.front_face = glm::dot(ray.direction, sp.geometric_normal) < 0.0f;
  return sp;
}

namespace {

// std::nextafter(v, +-inf) by bit arithmetic, inlined (the libm call showed
// in profiles). Same result for every float: -0 steps like +0 (to the
// smallest denormal of the step's sign), +-inf stays or steps to +-max, NaN
// stays NaN (its bits move within the NaN range).
inline float next_float_up(float v) {
  if (std::isinf(v) && v > 0.0f) return v;
  if (v == 0.0f) v = 0.0f;  // -0 -> +0
  uint32_t bits = std::bit_cast<uint32_t>(v);
  bits = v >= 0.0f ? bits + 1 : bits - 1;
  return std::bit_cast<float>(bits);
}
inline float next_float_down(float v) {
  if (std::isinf(v) && v < 0.0f) return v;
  if (v == 0.0f) v = -0.0f;  // +0 -> -0
  uint32_t bits = std::bit_cast<uint32_t>(v);
  bits = v > 0.0f ? bits - 1 : bits + 1;
  return std::bit_cast<float>(bits);
}

}  // namespace

Vec3 Geometry::offset_origin(const SurfacePoint& sp, Vec3 w) {
  const Vec3 n = sp.geometric_normal;
  // Guard: a non-finite point or normal cannot be offset meaningfully.
  if (!is_finite(sp.position) || !is_finite(n)) return sp.position;
  // Distance along n that covers an error of `error` in each coordinate:
  // the projection of the error box onto n, d = error (|nx| + |ny| + |nz|).
  const float err = std::isfinite(sp.error) ? std::max(sp.error, 0.0f) : 0.0f;
  const float d = err * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
  Vec3 offset = d * n;
  if (glm::dot(w, n) < 0.0f) offset = -offset;  // to the side w leaves on
  Vec3 po = sp.position + offset;
  // Rounding p + offset may land back towards the surface: move each
  // coordinate one more float away in the offset's direction.
  for (int c = 0; c < 3; ++c) {
    if (offset[c] > 0.0f)
      po[c] = next_float_up(po[c]);
    else if (offset[c] < 0.0f)
      po[c] = next_float_down(po[c]);
  }
  return po;
}

scene::Bounds Geometry::bounds() const { return impl_->world_bounds; }
size_t Geometry::triangle_count() const { return impl_->triangles; }
double Geometry::build_seconds() const { return impl_->build_seconds; }
Geometry::Stats Geometry::stats() const { return impl_->stats; }
void Geometry::set_ray_log(RayLog* log) { impl_->ray_log = log; }

}  // namespace odraz::geometry
