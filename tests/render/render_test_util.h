// tests/render/render_test_util.h: rendering a scene in a test and reading
// the result: settings with the variance AOV, and a Rendered image whose
// channels are R, G, B, ..., then the variance of the mean (the last three
// channels, Aov::Variance requested last).
#pragma once

#include <cmath>
#include <cstdint>

#include "geometry/geometry.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace render_test {

// A surface point of `material` at the origin facing +z (uv 0.25), for
// building a material's BSDF in a test.
inline odraz::geometry::SurfacePoint point(int material) {
  odraz::geometry::SurfacePoint sp;
  sp.position = odraz::Vec3(0.0f);
  sp.geometric_normal = sp.shading_normal = odraz::Vec3(0, 0, 1);
  sp.uv[0] = sp.uv[1] = odraz::Vec2(0.25f, 0.25f);
  sp.area = 1.0f;
  sp.material = material;
  return sp;
}

// The unit direction at polar angle deg (degrees) and azimuth phi (radians).
inline odraz::Vec3 dir_theta(float deg, float phi = 0.3f) {
  const float t = deg * odraz::kPi / 180.0f;
  return {std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)};
}

struct Rendered {
  odraz::render::RenderResult r;
  int nc = 0;
  int w() const { return r.image.width; }
  int h() const { return r.image.height; }
  float value(int x, int y, int c) const {
    return r.image.pixels[(size_t(y) * size_t(r.image.width) + size_t(x)) * size_t(nc) + size_t(c)];
  }
  float variance(int x, int y, int c) const { return value(x, y, nc - 3 + c); }
  float sigma(int x, int y, int c) const { return std::sqrt(variance(x, y, c)); }
  // The mean of R, G, B and its variance (the channels taken as independent).
  float lum(int x, int y) const { return (value(x, y, 0) + value(x, y, 1) + value(x, y, 2)) / 3.0f; }
  float lum_var(int x, int y) const { return (variance(x, y, 0) + variance(x, y, 1) + variance(x, y, 2)) / 9.0f; }
};

// w x h at spp samples per pixel, 2 threads, the variance AOV.
inline odraz::render::RenderSettings settings_with_variance(int w, int h, int spp, uint64_t seed) {
  odraz::render::RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.seed = seed;
  s.threads = 2;
  s.aovs = {odraz::render::Aov::Variance};
  return s;
}

inline Rendered render_scene(const odraz::scene::Scene& sc, const odraz::render::RenderSettings& s) {
  const odraz::geometry::Geometry geo(sc);
  Rendered out;
  out.r = odraz::render::render(sc, geo, s);
  out.nc = out.r.image.channels();
  return out;
}

}  // namespace render_test
