// render/procedural.h: scenes built in code (tests, benchmarks, analytic
// checks): spheres, quads, boxes, materials and cameras added to a
// scene::Scene. Triangles are wound counter-clockwise seen from the outside
// (glTF front faces); no vertex normals unless asked (flat shading), so a
// sphere is an exactly convex polyhedron.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "odraz/math.h"
#include "scene/scene.h"

namespace odraz::render::procedural {

inline int add_material(scene::Scene& s, const scene::Material& m) {
  s.materials.push_back(m);
  return int(s.materials.size()) - 1;
}

// A glTF core dielectric with no specular layer: exactly Lambert(rho).
inline scene::Material lambert_material(Spectrum rho) {
  scene::Material m;
  m.base_color = rho;
  m.metallic = 0.0f;
  m.roughness = 1.0f;
  m.specular = 0.0f;
  return m;
}

// ODRAZ_materials_bsdf with a named lobe and numeric parameters.
inline scene::Material lobe_material(const std::string& lobe,
                                     const std::vector<std::pair<std::string, std::vector<float>>>& params) {
  scene::Material m;
  m.lobe = lobe;
  for (const auto& [k, v] : params) m.lobe_params[k].numbers = v;
  return m;
}

// Adds a mesh with one primitive and one instance of it; returns the instance index.
inline int add_mesh(scene::Scene& s, scene::Primitive prim, const glm::mat4& xf = glm::mat4(1.0f),
                    const std::string& name = "") {
  scene::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(std::move(prim));
  s.meshes.push_back(std::move(mesh));
  scene::Instance inst;
  inst.mesh = int(s.meshes.size()) - 1;
  inst.object_to_world = xf;
  inst.node_name = name;
  s.instances.push_back(inst);
  return int(s.instances.size()) - 1;
}

// Latitude-longitude sphere (slices around y, stacks from +y to -y), outward
// faces; flat unless smooth_normals.
inline scene::Primitive sphere(Vec3 center, float radius, int material, int slices = 48, int stacks = 24,
                               bool smooth_normals = false) {
  scene::Primitive p;
  p.material = material;
  p.positions.push_back(center + Vec3(0.0f, radius, 0.0f));  // north pole
  for (int i = 1; i < stacks; ++i) {
    const float th = kPi * float(i) / float(stacks);
    for (int j = 0; j < slices; ++j) {
      const float ph = 2.0f * kPi * float(j) / float(slices);
      p.positions.push_back(center + radius * Vec3(std::sin(th) * std::sin(ph), std::cos(th), std::sin(th) * std::cos(ph)));
    }
  }
  p.positions.push_back(center - Vec3(0.0f, radius, 0.0f));  // south pole
  const uint32_t south = uint32_t(p.positions.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + ((j % slices) + slices) % slices); };
  for (int j = 0; j < slices; ++j) {  // fan at the north pole
    p.indices.insert(p.indices.end(), {0u, ring(1, j), ring(1, j + 1)});
  }
  for (int i = 1; i + 1 < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const uint32_t a = ring(i, j), b = ring(i, j + 1), c = ring(i + 1, j), d = ring(i + 1, j + 1);
      p.indices.insert(p.indices.end(), {a, c, d, a, d, b});
    }
  }
  for (int j = 0; j < slices; ++j) {  // fan at the south pole
    p.indices.insert(p.indices.end(), {south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
  }
  if (smooth_normals)
    for (const Vec3& q : p.positions) p.normals.push_back(glm::normalize(q - center));
  return p;
}

// Quad with corners o, o + a, o + a + b, o + b; front face towards a x b.
// uv: (0,0) at o, u along a, v along b.
inline scene::Primitive quad(Vec3 o, Vec3 a, Vec3 b, int material) {
  scene::Primitive p;
  p.material = material;
  p.positions = {o, o + a, o + a + b, o + b};
  p.texcoords[0] = {Vec2(0.0f, 0.0f), Vec2(1.0f, 0.0f), Vec2(1.0f, 1.0f), Vec2(0.0f, 1.0f)};
  p.indices = {0, 1, 2, 0, 2, 3};
  return p;
}

// Axis-aligned box [lo, hi]; faces point outwards, or inwards when `inward`.
inline scene::Primitive box(Vec3 lo, Vec3 hi, int material, bool inward = false) {
  scene::Primitive p;
  p.material = material;
  for (int k = 0; k < 8; ++k) p.positions.push_back({(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z});
  // Each face as a quad (a, b, c, d) counter-clockwise seen from outside.
  const uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    if (!inward) p.indices.insert(p.indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
    else p.indices.insert(p.indices.end(), {f[0], f[2], f[1], f[0], f[3], f[2]});
  }
  return p;
}

// A perspective camera at `eye` looking at `target` (+y up).
inline scene::Camera look_at(Vec3 eye, Vec3 target, float yfov = 0.8f, Vec3 up = Vec3(0.0f, 1.0f, 0.0f)) {
  scene::Camera c;
  c.type = scene::Camera::Type::Perspective;
  c.yfov = yfov;
  c.znear = 1e-3f;
  // glm::lookAt gives world -> camera (camera looking down -z, +y up).
  c.camera_to_world = glm::inverse(glm::lookAt(eye, target, up));
  return c;
}

inline void uniform_sky(scene::Scene& s, Spectrum radiance) {
  s.environment.type = scene::Environment::Type::Uniform;
  s.environment.radiance = radiance;
  s.environment.scale = 1.0f;
}

// The Cornell box (the classic 5.5 m room scaled to 1 unit, light in the
// ceiling), core Lambert materials, camera in front of the open side.
inline scene::Scene cornell_box() {
  scene::Scene s;
  s.source_path = "<procedural cornell box>";
  const int white = add_material(s, lambert_material(Spectrum(0.73f, 0.73f, 0.73f)));
  const int red = add_material(s, lambert_material(Spectrum(0.65f, 0.05f, 0.05f)));
  const int green = add_material(s, lambert_material(Spectrum(0.12f, 0.45f, 0.15f)));
  scene::Material light = lambert_material(Spectrum(0.78f));
  light.emissive = Spectrum(17.0f, 12.0f, 4.0f);
  const int lamp = add_material(s, light);
  const float L = 1.0f;
  // quad(o, a, b) faces a x b: every wall faces into the room.
  add_mesh(s, quad({0, 0, 0}, {L, 0, 0}, {0, 0, -L}, white), glm::mat4(1.0f), "floor");
  add_mesh(s, quad({0, L, 0}, {0, 0, -L}, {L, 0, 0}, white), glm::mat4(1.0f), "ceiling");
  add_mesh(s, quad({0, 0, -L}, {L, 0, 0}, {0, L, 0}, white), glm::mat4(1.0f), "back");
  add_mesh(s, quad({0, 0, 0}, {0, 0, -L}, {0, L, 0}, red), glm::mat4(1.0f), "left");
  add_mesh(s, quad({L, 0, 0}, {0, L, 0}, {0, 0, -L}, green), glm::mat4(1.0f), "right");
  const float a = 0.38f, b = 0.62f, y = L - 1e-3f;
  add_mesh(s, quad({a, y, -a}, {0, 0, -(b - a)}, {b - a, 0, 0}, lamp), glm::mat4(1.0f), "light");
  // Two boxes.
  glm::mat4 tall = glm::translate(glm::mat4(1.0f), Vec3(0.33f, 0.0f, -0.62f));
  tall = glm::rotate(tall, 0.29f, Vec3(0, 1, 0));
  add_mesh(s, box({-0.15f, 0.0f, -0.15f}, {0.15f, 0.6f, 0.15f}, white), tall, "tall block");
  glm::mat4 shortb = glm::translate(glm::mat4(1.0f), Vec3(0.67f, 0.0f, -0.32f));
  shortb = glm::rotate(shortb, -0.31f, Vec3(0, 1, 0));
  add_mesh(s, box({-0.15f, 0.0f, -0.15f}, {0.15f, 0.3f, 0.15f}, white), shortb, "short block");
  s.cameras.push_back(look_at({0.5f, 0.5f, 1.4f}, {0.5f, 0.5f, 0.0f}, 0.69f));
  s.cameras.back().name = "front";
  return s;
}

// A height field y = h(x, z) over [-half, half]^2, n x n cells, faces up
// (+y: counter-clockwise seen from above).
template <class H>
scene::Primitive heightfield(float half, int n, int material, H&& h) {
  scene::Primitive p;
  p.material = material;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = -half + 2.0f * half * float(i) / float(n), z = -half + 2.0f * half * float(j) / float(n);
      p.positions.push_back({x, h(x, z), z});
    }
  auto at = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      p.indices.insert(p.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i + 1, j)});
  return p;
}

// Stand-in for scenes/whiteout.gltf: rolling all-Lambert snow (rho 0.9,
// valleys that bounce light many times) and two snow boulders under a
// uniform white sky: the all-Lambert, uniform-sky case.
inline scene::Scene whiteout_standin() {
  scene::Scene s;
  s.source_path = "<procedural whiteout>";
  const int snow = add_material(s, lambert_material(Spectrum(0.9f, 0.9f, 0.92f)));
  add_mesh(s, heightfield(8.0f, 48, snow, [](float x, float z) {
             return 0.9f * std::sin(0.9f * x) * std::cos(0.7f * z) + 0.5f * std::sin(1.7f * z + 0.4f * x);
           }), glm::mat4(1.0f), "snow");
  add_mesh(s, sphere({0.8f, 0.6f, 1.5f}, 0.55f, snow, 24, 12), glm::mat4(1.0f), "boulder 1");
  add_mesh(s, sphere({-1.2f, 0.9f, -0.5f}, 0.7f, snow, 24, 12), glm::mat4(1.0f), "boulder 2");
  uniform_sky(s, Spectrum(1.0f));
  s.cameras.push_back(look_at({0.0f, 2.6f, 6.5f}, {0.0f, 0.0f, 0.0f}, 0.9f));
  s.cameras.back().name = "view";
  return s;
}

// ---- scenes for the kernel tests and benchmark (one or more per
// specialised kernel, render/integrator.h) ----

// One smooth Lambert ball under a sky: a closed convex body (max useful depth 1).
inline scene::Scene convex_sphere_under_sky() {
  scene::Scene s;
  s.source_path = "<procedural convex sphere>";
  const int m = add_material(s, lambert_material(Spectrum(0.8f, 0.6f, 0.3f)));
  add_mesh(s, sphere({0.0f, 0.0f, 0.0f}, 1.0f, m, 32, 16, true), glm::mat4(1.0f), "ball");
  uniform_sky(s, Spectrum(1.0f, 0.9f, 0.8f));
  s.cameras.push_back(look_at({0.0f, 0.5f, 3.2f}, {0.0f, 0.0f, 0.0f}, 0.8f));
  return s;
}

inline scene::Scene unlit_box() {
  scene::Scene s = cornell_box();
  s.materials[3].emissive = Spectrum(0.0f);  // the lamp is off: nothing emits
  return s;
}

inline scene::Scene cornell_point_light() {
  scene::Scene s = cornell_box();
  s.materials[3].emissive = Spectrum(0.0f);
  scene::PunctualLight l;
  l.type = scene::PunctualLight::Type::Point;
  l.position = {0.5f, 0.9f, -0.5f};
  l.color = Spectrum(1.0f, 0.9f, 0.7f);
  l.intensity = 2.0f;
  s.lights.push_back(l);
  return s;
}

inline scene::Material metal(Spectrum base, float roughness) {
  scene::Material m;
  m.base_color = base;
  m.metallic = 1.0f;
  m.roughness = roughness;
  return m;
}

// Rough metal and a glTF core dielectric (GGX + Lambert) on a Lambert floor
// under a sky: opaque, no delta, environment only.
inline scene::Scene glossy_under_sky() {
  scene::Scene s;
  s.source_path = "<procedural glossy under sky>";
  const int floor = add_material(s, lambert_material(Spectrum(0.5f)));
  const int gold = add_material(s, metal(Spectrum(1.0f, 0.78f, 0.34f), 0.35f));
  scene::Material plastic;
  plastic.base_color = Spectrum(0.2f, 0.3f, 0.8f);
  plastic.metallic = 0.0f;
  plastic.roughness = 0.3f;
  const int blue = add_material(s, plastic);
  add_mesh(s, quad({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}, floor), glm::mat4(1.0f), "floor");
  add_mesh(s, sphere({-0.6f, 0.5f, 0.0f}, 0.5f, gold, 32, 16, true), glm::mat4(1.0f), "gold");
  add_mesh(s, sphere({0.6f, 0.5f, 0.0f}, 0.5f, blue, 32, 16, true), glm::mat4(1.0f), "plastic");
  uniform_sky(s, Spectrum(0.9f, 0.95f, 1.0f));
  s.cameras.push_back(look_at({0.0f, 1.2f, 3.0f}, {0.0f, 0.4f, 0.0f}, 0.8f));
  return s;
}

// The Cornell box with a mirror and a glossy ball and a point light:
// opaque, delta reflection, area and punctual lights.
inline scene::Scene cornell_mirror_glossy() {
  scene::Scene s = cornell_box();
  const int mirror = add_material(s, metal(Spectrum(0.95f), 0.0f));
  const int glossy = add_material(s, metal(Spectrum(0.9f, 0.6f, 0.5f), 0.3f));
  add_mesh(s, sphere({0.3f, 0.78f, -0.6f}, 0.15f, mirror, 24, 12, true), glm::mat4(1.0f), "mirror");
  add_mesh(s, sphere({0.7f, 0.45f, -0.35f}, 0.13f, glossy, 24, 12, true), glm::mat4(1.0f), "glossy");
  scene::PunctualLight l;
  l.position = {0.2f, 0.5f, -0.2f};
  l.intensity = 0.3f;
  s.lights.push_back(l);
  return s;
}

// A glass ball with absorption in the Cornell box: the general kernel.
inline scene::Scene cornell_glass() {
  scene::Scene s = cornell_box();
  scene::Material glass;
  glass.base_color = Spectrum(1.0f);
  glass.metallic = 0.0f;
  glass.roughness = 0.0f;
  glass.transmission = 1.0f;
  glass.has_volume = true;
  glass.attenuation_color = Spectrum(0.6f, 0.9f, 0.7f);
  glass.attenuation_distance = 0.3f;
  const int g = add_material(s, glass);
  add_mesh(s, sphere({0.45f, 0.75f, -0.45f}, 0.15f, g, 24, 12, true), glm::mat4(1.0f), "glass");
  return s;
}

// The convex ball under the sky plus a point light above it (a sky and a
// sun): all-Lambert under an environment and a punctual light.
inline scene::Scene convex_sphere_sky_and_bulb() {
  scene::Scene s = convex_sphere_under_sky();
  scene::PunctualLight bulb;
  bulb.type = scene::PunctualLight::Type::Point;
  bulb.name = "bulb";
  bulb.color = Spectrum(1.0f, 0.95f, 0.85f);
  bulb.intensity = 4.0f;
  bulb.position = Vec3(1.5f, 3.0f, 2.0f);
  s.lights.push_back(bulb);
  return s;
}

// The same glass ball without absorption (KHR_materials_volume with an
// infinite attenuation distance): refraction and total internal reflection,
// no Beer-Lambert (the `transmission` kernel).
inline scene::Scene cornell_clear_glass() {
  scene::Scene s = cornell_glass();
  s.materials.back().attenuation_distance = 0.0f;
  s.materials.back().attenuation_color = Spectrum(1.0f);
  return s;
}

// The Cornell box with a half-transparent short block: alphaMode BLEND,
// alpha 0.5 on a copy of the white material (see-through surfaces, which only
// the general kernel handles).
inline scene::Scene cornell_alpha() {
  scene::Scene s = cornell_box();
  scene::Material m = s.materials.at(0);
  m.alpha = 0.5f;
  m.alpha_mode = scene::AlphaMode::Blend;
  const int a = add_material(s, m);
  // The short block is the last mesh cornell_box() adds.
  for (scene::Primitive& p : s.meshes.back().primitives) p.material = a;
  return s;
}

// ---- study stand-ins (odraz study builtin:NAME) ---------------------------
// Small scenes for the accuracy-versus-time study, one per kind of light
// transport, lit by an area light (plus a dim sky) so every strategy can
// find the light.

// A glTF core dielectric/metal (pbrMetallicRoughness).
inline scene::Material core_material(Spectrum base, float metallic, float roughness) {
  scene::Material m;
  m.base_color = base;
  m.metallic = metallic;
  m.roughness = roughness;
  return m;
}

// A glTF solid glass (transmission 1, KHR_materials_volume, ior 1.5).
inline scene::Material glass_material(float roughness) {
  scene::Material m = core_material(Spectrum(1.0f), 0.0f, roughness);
  m.transmission = 1.0f;
  m.has_volume = true;
  m.thickness = 1.0f;
  return m;
}

// A white floor, a square area light above, a dim uniform sky and a camera.
inline void studio(scene::Scene& s, float light_half, Spectrum light_radiance, Spectrum sky) {
  const int floor = add_material(s, lambert_material(Spectrum(0.6f)));
  add_mesh(s, quad({-3.0f, 0.0f, 3.0f}, {6.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -6.0f}, floor), glm::mat4(1.0f), "floor");
  scene::Material lamp = lambert_material(Spectrum(0.0f));
  lamp.emissive = light_radiance;
  const int l = add_material(s, lamp);
  // Facing down: a x b = (+x) x (+z) = -y.
  add_mesh(s, quad({-light_half, 2.0f, -light_half}, {2.0f * light_half, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f * light_half}, l),
           glm::mat4(1.0f), "light");
  uniform_sky(s, sky);
}

// Material gallery: four spheres on the floor, left to right rough gold
// (metal, roughness 0.3), glossy red plastic (dielectric, roughness 0.2),
// rough glass (roughness 0.3) and white Lambert.
inline scene::Scene gallery() {
  scene::Scene s;
  s.source_path = "<procedural material gallery>";
  studio(s, 0.5f, Spectrum(12.0f), Spectrum(0.2f));
  const scene::Material mats[4] = {core_material(Spectrum(1.0f, 0.78f, 0.34f), 1.0f, 0.3f),
                                   core_material(Spectrum(0.7f, 0.05f, 0.05f), 0.0f, 0.2f), glass_material(0.3f),
                                   lambert_material(Spectrum(0.8f))};
  for (int i = 0; i < 4; ++i)
    add_mesh(s, sphere(Vec3(-1.2f + 0.8f * float(i), 0.35f, 0.0f), 0.35f, add_material(s, mats[i]), 48, 24, true),
             glm::mat4(1.0f), "sphere " + std::to_string(i));
  s.cameras.push_back(look_at({0.0f, 1.3f, 4.2f}, {0.0f, 0.3f, 0.0f}, 0.8f));
  s.cameras.back().name = "front";
  return s;
}

// Glass: a smooth glass sphere on the floor under a small bright light (a
// caustic on the floor, found only by paths through the glass).
inline scene::Scene glass() {
  scene::Scene s;
  s.source_path = "<procedural glass>";
  studio(s, 0.15f, Spectrum(150.0f), Spectrum(0.1f));
  add_mesh(s, sphere(Vec3(0.0f, 0.5f, 0.0f), 0.5f, add_material(s, glass_material(0.0f)), 64, 32, true),
           glm::mat4(1.0f), "glass sphere");
  s.cameras.push_back(look_at({0.0f, 1.4f, 2.6f}, {0.0f, 0.35f, 0.0f}, 0.7f));
  s.cameras.back().name = "front";
  return s;
}

// Whiteout: near-white (0.9) Lambert blocks in a near-white open box under
// a uniform white sky: many bounces carry the light, so truncating paths
// (max depth) shows its bias clearly.
inline scene::Scene whiteout() {
  scene::Scene s;
  s.source_path = "<procedural whiteout>";
  const int white = add_material(s, lambert_material(Spectrum(0.9f)));
  add_mesh(s, box({-1.5f, 0.0f, -1.5f}, {1.5f, 1.5f, 1.5f}, white, true), glm::mat4(1.0f), "room");
  // The camera sits inside the closed room, near its front wall.
  glm::mat4 a = glm::rotate(glm::translate(glm::mat4(1.0f), Vec3(-0.4f, 0.0f, -0.3f)), 0.4f, Vec3(0, 1, 0));
  add_mesh(s, box({-0.3f, 0.0f, -0.3f}, {0.3f, 0.9f, 0.3f}, white), a, "tall block");
  glm::mat4 b = glm::rotate(glm::translate(glm::mat4(1.0f), Vec3(0.5f, 0.0f, 0.2f)), -0.3f, Vec3(0, 1, 0));
  add_mesh(s, box({-0.25f, 0.0f, -0.25f}, {0.25f, 0.5f, 0.25f}, white), b, "short block");
  scene::Material lamp = lambert_material(Spectrum(0.0f));
  lamp.emissive = Spectrum(6.0f);
  // Facing down into the room: a x b = (+x) x (+z) = -y.
  add_mesh(s, quad({-0.4f, 1.499f, -0.4f}, {0.8f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.8f}, add_material(s, lamp)),
           glm::mat4(1.0f), "light");
  s.cameras.push_back(look_at({0.0f, 0.8f, 1.45f}, {0.0f, 0.4f, 0.0f}, 0.9f));
  s.cameras.back().name = "front";
  return s;
}

}  // namespace odraz::render::procedural
