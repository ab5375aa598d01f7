// scene/scene.cpp: bounds, triangle counts and the default camera.
#include <algorithm>
#include <cmath>

#include "scene/scene.h"

#include "common/hash.h"

namespace odraz::scene {

namespace {
template <class T>
uint64_t hash_vector(const std::vector<T>& v, uint64_t h) {
  const uint64_t n = v.size();
  h = fnv1a(&n, sizeof n, h);  // the length too: [a][bc] and [ab][c] differ
  return v.empty() ? h : fnv1a(v.data(), v.size() * sizeof(T), h);
}
}  // namespace

uint64_t Scene::content_hash() const {
  uint64_t h = kFnvOffset;
  for (const Mesh& m : meshes) {
    for (const Primitive& p : m.primitives) {
      h = hash_vector(p.positions, h);
      h = hash_vector(p.normals, h);
      h = hash_vector(p.tangents, h);
      h = hash_vector(p.texcoords[0], h);
      h = hash_vector(p.texcoords[1], h);
      // (Only when present, so scenes without COLOR_0 keep their hashes.)
      if (!p.colors.empty()) h = hash_vector(p.colors, h);
      h = hash_vector(p.indices, h);
      h = fnv1a(&p.material, sizeof p.material, h);
    }
  }
  for (const Instance& i : instances) {
    h = fnv1a(&i.mesh, sizeof i.mesh, h);
    h = fnv1a(&i.object_to_world, sizeof i.object_to_world, h);
  }
  for (const Image& im : images) {
    const int dims[3] = {im.width, im.height, im.channels};
    h = fnv1a(dims, sizeof dims, h);
    h = hash_vector(im.texels, h);
  }
  return h;
}

Bounds Scene::world_bounds() const {
  // Per mesh, the vertices its triangles use (unreferenced vertices of a
  // shared vertex buffer must not inflate the bounds); then each instance
  // transforms those.
  std::vector<std::vector<Vec3>> used(meshes.size());
  std::vector<char> done(meshes.size(), 0);
  Bounds b;
  for (const Instance& inst : instances) {
    if (inst.mesh < 0 || size_t(inst.mesh) >= meshes.size()) continue;
    auto& pts = used[size_t(inst.mesh)];
    if (!done[size_t(inst.mesh)]) {
      for (const Primitive& p : meshes[size_t(inst.mesh)].primitives) {
        std::vector<char> seen(p.positions.size(), 0);
        for (uint32_t i : p.indices)
          if (i < p.positions.size() && !seen[i]) {
            seen[i] = 1;
            pts.push_back(p.positions[i]);
          }
      }
      done[size_t(inst.mesh)] = 1;
    }
    for (const Vec3& p : pts) b.extend(Vec3(inst.object_to_world * Vec4(p, 1.0f)));
  }
  return b;
}

size_t Scene::unique_triangle_count() const {
  size_t n = 0;
  for (const Mesh& m : meshes)
    for (const Primitive& p : m.primitives) n += p.triangle_count();
  return n;
}

size_t Scene::instanced_triangle_count() const {
  std::vector<size_t> per_mesh(meshes.size(), 0);
  for (size_t i = 0; i < meshes.size(); ++i)
    for (const Primitive& p : meshes[i].primitives) per_mesh[i] += p.triangle_count();
  size_t n = 0;
  for (const Instance& inst : instances)
    if (inst.mesh >= 0 && size_t(inst.mesh) < meshes.size()) n += per_mesh[size_t(inst.mesh)];
  return n;
}

Camera default_camera(const Bounds& bounds, float aspect) {
  Camera cam;
  cam.name = "default";
  cam.type = Camera::Type::Perspective;
  cam.yfov = 0.8f;
  // Guard: a non-positive or non-finite aspect falls back to square.
  if (!(aspect > 0.0f) || !std::isfinite(aspect)) aspect = 1.0f;
  cam.aspect = aspect;
  if (bounds.empty()) {
    cam.camera_to_world = Mat4(1.0f);
    cam.camera_to_world[3] = Vec4(0.0f, 0.0f, 1.0f, 1.0f);
    return cam;
  }
  const Vec3 c = bounds.center();
  // The bounding sphere (radius r) fits the narrower field of view:
  // horizontal fov = 2 atan(aspect tan(yfov / 2)); distance d = r / sin(fov/2).
  const float half_y = 0.5f * cam.yfov;
  const float half_x = std::atan(aspect * std::tan(half_y));
  const float half = std::min(half_x, half_y);
  float r = 0.5f * glm::length(bounds.extent());
  // Guard: a point-like scene still gets a finite, non-zero distance.
  const float scale = std::max({1.0f, std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  r = std::max(r, 1e-4f * scale);
  const float d = r / std::sin(half);
  cam.camera_to_world = Mat4(1.0f);  // looks down -z: from +z towards the centre
  cam.camera_to_world[3] = Vec4(c + Vec3(0.0f, 0.0f, d), 1.0f);
  cam.znear = std::max(1e-4f * d, 0.5f * (d - r));
  return cam;
}

}  // namespace odraz::scene
