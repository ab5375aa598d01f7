// render/lights.h: every light of a scene, and how the integrator samples
// them (next-event estimation) and weighs BSDF samples that hit them (MIS).
//
// Kinds (one light index space, in this order):
//   area         every triangle of every instanced primitive whose material
//                emits (emissive x strength x texture); from the front face
//                only unless the material is doubleSided. Sampled uniformly
//                by area, pdf converted to solid angle: p = r^2 / (|cos| A).
//   punctual     KHR_lights_punctual: point and spot (color x intensity as
//                radiant intensity in W/sr per channel, falling off as 1/r^2;
//                spot cones as the KHR spec recommends: t = clamp((cos -
//                cos_outer) / (cos_inner - cos_outer), 0, 1), attenuation
//                t^2), directional (color x intensity as irradiance in W/m^2
//                on a surface facing the light). `range` is ignored (glTF
//                allows it: the 1/r^2 law holds everywhere). Delta lights.
//   environment  uniform radiance (sampled uniformly over the sphere, no
//                table) or an equirectangular map (below), x scale.
// The default light (RenderSettings::default_light): a scene with no light
// of any kind (no emissive primitive, no punctual light, no environment;
// counted as present even at zero power) gets default_environment(), a
// uniform white sky of radiance 1, as its environment, so that it does not
// render silently black; default_light_used() says so.
// Selection: one discrete distribution over all lights, proportional to
// their power (area: pi A L (x2 two-sided); point: 4 pi I; spot: 2 pi
// (1 - cos of the mean cone angle) I; directional: pi R^2 E; environment:
// 4 pi^2 R^2 L_avg, R = the scene's bounding radius), by luminance.
//
// Equirectangular maps (OpenEXR's latitude-longitude convention, +y up):
//   for a direction d in the map's frame, theta = acos(d.y) from +y and
//   phi = atan2(d.x, d.z);  u = 0.5 - phi / (2 pi),  v = theta / pi,
// u, v in [0, 1) from the left and the top of the image: the centre of the
// image looks along +z, u = 0.25 along +x, u = 0.75 along -x, the left/right
// edge along -z, the top row is +y. rotation_deg turns the map about +y:
// d_world = R_y(rotation) d_map (positive angles turn +z towards +x).
// Radiance is bilinear between texel centres (u wraps, v clamps). The
// importance sampling density is a 2D piecewise-constant distribution over
// the texels of the integral of that bilinear luminance over each texel
// times sin(theta) (lights.cpp), positive wherever the radiance is:
//   p(d) = p(u, v) / (2 pi^2 sin theta).
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/geometry.h"
#include "odraz/math.h"
#include "odraz/sampling.h"
#include "odraz/spectrum.h"
#include "render/distribution.h"
#include "render/material.h"
#include "scene/scene.h"

namespace odraz::render {

struct LightSample {
  Spectrum radiance{0.0f};  // arriving at the reference point along -wi (intensity / r^2 for point lights)
  Vec3 wi{0.0f};            // unit direction from the reference point to the light
  float distance = 0.0f;    // to the sampled point; +inf for directional and environment
  float pdf = 0.0f;         // solid-angle density x selection probability; for delta lights the selection probability
  bool delta = false;       // point, spot, directional
  int light = -1;
  bool valid() const { return pdf > 0.0f; }
};

class EnvironmentMap {
 public:
  EnvironmentMap() = default;
  // RGB texels, row-major, top row first.
  EnvironmentMap(int width, int height, std::vector<Spectrum> texels, float scale, float rotation_deg);

  int width() const { return width_; }
  int height() const { return height_; }
  Spectrum radiance(Vec3 world_dir) const;  // scale included
  // Samples a world direction; returns its solid-angle pdf (0: no sample).
  Vec3 sample(Vec2 u, float* pdf) const;
  float pdf(Vec3 world_dir) const;
  Spectrum average() const { return average_; }  // mean radiance over the sphere
  // Direction <-> (u, v) in the map's own frame (no rotation).
  static Vec2 direction_to_uv(Vec3 d);
  static Vec3 uv_to_direction(Vec2 uv);

 private:
  Vec3 to_map(Vec3 w) const { return {cos_r_ * w.x - sin_r_ * w.z, w.y, sin_r_ * w.x + cos_r_ * w.z}; }
  Vec3 to_world(Vec3 d) const { return {cos_r_ * d.x + sin_r_ * d.z, d.y, -sin_r_ * d.x + cos_r_ * d.z}; }

  int width_ = 0, height_ = 0;
  std::vector<Spectrum> texels_;
  float scale_ = 1.0f;
  float cos_r_ = 1.0f, sin_r_ = 0.0f;
  Distribution2D distribution_;
  Spectrum average_{0.0f};
};

// The default light: a uniform sky of radiance 1 (W/(m^2 sr), white).
scene::Environment default_environment();

class Lights {
 public:
  // Reads the environment map through image::read_image (InputError when
  // missing or corrupt). Keeps references to scene and materials.
  // default_light: use default_environment() when the scene has no light.
  Lights(const scene::Scene& scene, const Materials& materials, const scene::Bounds& bounds,
         bool default_light = false);

  enum class Kind : uint8_t { Area, Point, Spot, Directional, Environment };

  size_t count() const { return kinds_.size(); }
  bool empty() const { return selection_.empty(); }
  Kind kind(int light) const { return kinds_[size_t(light)]; }
  float selection_pmf(int light) const { return selection_.pmf(size_t(light)); }

  bool has_environment() const { return env_index_ >= 0; }
  // The environment is default_environment(), the scene having no light.
  bool default_light_used() const { return default_light_used_; }
  bool has_environment_map() const { return env_map_.width() > 0; }
  bool has_area_lights() const { return !area_.empty(); }
  bool has_punctual() const { return !point_.empty(); }
  int environment_index() const { return env_index_; }

  // Next-event estimation at reference point p: a light chosen with u_select,
  // a point/direction on it with u. Occlusion is not tested here.
  LightSample sample(Vec3 p, float u_select, Vec2 u) const;
  // The same, compiled for the light kinds a kernel covers (render/
  // integrator.h; the kernel runs only on scenes without the other kinds:
  // covers()): with Env = false an area light is sampled inline and anything
  // else is punctual (with Punctual = false nothing else exists); with
  // Textured = false no area light has a texture. Same values as sample().
  template <bool Punctual, bool Env, bool Textured>
  LightSample sample_kinds(Vec3 p, float u_select, Vec2 u) const {
    if constexpr (Env) {
      return sample(p, u_select, u);
    } else {
      float sel = 0.0f;
      const size_t i = selection_.sample_discrete(u_select, &sel);
      if (!(sel > 0.0f)) return {};
      LightSample ls;
      if (!Punctual || kinds_[i] == Kind::Area) ls = sample_area_impl<Textured>(int(i), p, u);
      else ls = sample_punctual(int(i), p);
      if (!ls.valid()) return {};
      ls.pdf *= sel;
      return ls;
    }
  }

  // Environment radiance (scale included) in world direction w; 0 without one.
  Spectrum environment_radiance(Vec3 w) const;
  // Density (solid angle, x selection probability) with which sample()
  // produces direction w on the environment.
  float environment_pdf(Vec3 w) const;

  // The area light of a hit triangle (-1: not an emitter).
  int area_light(const geometry::Hit& hit) const;
  // Density (solid angle, x selection probability) with which sample() at
  // p_ref produces the point sp on area light `light` (no side test: callers
  // only ask for emitting sides).
  float area_pdf(int light, Vec3 p_ref, const geometry::SurfacePoint& sp) const;

  // Solid-angle pdf of one area light on its own (no selection), for tests.
  float area_pdf_unselected(int light, Vec3 p_ref, Vec3 p_light, Vec3 n_light) const;

  const EnvironmentMap& environment_map() const { return env_map_; }

 private:
  struct AreaLight {
    Vec3 p0, e1, e2;    // world vertex 0 and edges to vertices 1 and 2
    Vec3 n;             // unit geometric normal (front face)
    float area = 0.0f;
    int material = -1;
    bool two_sided = false;
    bool textured = false;        // the material has a texture (the emission may vary: uv needed)
    bool coated = false;          // under a clear coat (MaterialInfo::coated_emission)
    Spectrum radiance{0.0f};      // the emission when not textured (constant over the triangle)
    Vec2 uv0[2], uv1[2], uv2[2];  // texture coordinates of the vertices, both sets
  };
  struct PunctualLight {
    Vec3 position{0.0f};
    Vec3 direction{0.0f, 0.0f, -1.0f};  // spot axis / direction the light travels (unit)
    Spectrum intensity{0.0f};           // W/sr (point, spot) or W/m^2 (directional)
    float cos_outer = 0.0f, inv_cone = 1.0f;  // spot: 1 / (cos_inner - cos_outer)
  };

  // A point on area light `light`, uniform by area (pdf converted to solid
  // angle: r^2 / (|cos_l| A)); Textured = false: the light's texture is not
  // looked up (only for scenes without textures).
  // (Kept out of line: inlined into the path kernels it measured slower.)
  template <bool Textured>
  [[gnu::noinline]] LightSample sample_area_impl(int light, Vec3 p, Vec2 u) const {
    LightSample ls;
    const AreaLight& a = area_[size_t(payload_[size_t(light)])];
    if (!(a.area > 0.0f)) return ls;
    const Vec2 b = sample_uniform_triangle(u);
    const float b0 = b.x, b1 = b.y, b2 = std::max(0.0f, 1.0f - b.x - b.y);
    const Vec3 x = a.p0 + b1 * a.e1 + b2 * a.e2;
    const Vec3 d = x - p;
    const float r2 = glm::dot(d, d);
    if (!(r2 > 0.0f) || !std::isfinite(r2)) return ls;  // Guard: the reference point is on the light
    const float r = std::sqrt(r2);
    const Vec3 wi = d * (1.0f / r);
    const float cos_l = -glm::dot(a.n, wi);  // > 0: the front face looks at p
    if (!a.two_sided && !(cos_l > 0.0f)) return ls;
    const float c = std::abs(cos_l);
    if (!(c > 0.0f)) return ls;
    // Texture coordinates and a lookup only for a textured emission (a
    // constant one was stored with the light).
    Vec2 uv[2] = {Vec2(0.0f), Vec2(0.0f)};
    if (Textured && a.textured) {
      for (int s = 0; s < 2; ++s) uv[s] = b0 * a.uv0[s] + b1 * a.uv1[s] + b2 * a.uv2[s];
      ls.radiance = materials_.emission(a.material, uv);
    } else {
      ls.radiance = a.radiance;
    }
    // A clear coat dims the emission below it, by the emitted direction's
    // cosine (Materials::coat_emission_factor; a coat texture makes the light
    // textured, so uv is set whenever the factor reads it).
    if (a.coated) ls.radiance *= materials_.coat_emission_factor(a.material, uv, c);
    ls.wi = wi;
    ls.distance = r;
    ls.pdf = r2 / (c * a.area);
    if (!std::isfinite(ls.pdf)) ls.pdf = 0.0f;
    ls.light = light;
    return ls;
  }
  LightSample sample_punctual(int light, Vec3 p) const;

  const Materials& materials_;
  std::vector<Kind> kinds_;
  std::vector<int> payload_;  // index into area_ / point_ by light index
  std::vector<AreaLight> area_;
  std::vector<PunctualLight> point_;
  // Per instance, per primitive: light index of triangle 0 (-1: not emissive).
  std::vector<std::vector<int32_t>> area_base_;
  Spectrum env_uniform_{0.0f};
  EnvironmentMap env_map_;
  int env_index_ = -1;
  bool default_light_used_ = false;
  Distribution1D selection_;
};

}  // namespace odraz::render
