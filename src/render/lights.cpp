// render/lights.cpp: see lights.h.
#include "render/lights.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "image/image_io.h"
#include "odraz/sampling.h"

namespace odraz::render {

// ---------------------------------------------------------------------------
// EnvironmentMap

EnvironmentMap::EnvironmentMap(int width, int height, std::vector<Spectrum> texels, float scale, float rotation_deg)
    : width_(width), height_(height), texels_(std::move(texels)), scale_(scale) {
  const float r = rotation_deg * kPi / 180.0f;
  cos_r_ = std::cos(r);
  sin_r_ = std::sin(r);
  // Guard: a map with no texels (or a size mismatch) is black.
  if (width_ <= 0 || height_ <= 0 || texels_.size() != size_t(width_) * size_t(height_)) {
    width_ = height_ = 0;
    texels_.clear();
    return;
  }
  // Importance: the integral over each texel of the bilinear luminance that
  // radiance() returns, times sin(theta) at the row centre (the solid angle
  // of a texel is proportional to sin theta). Over texel i's extent the
  // linear interpolation between centres integrates to (g[i-1] + 6 g[i] +
  // g[i+1]) / 8 in each axis (u wraps, v clamps at the poles), so the weight
  // of a texel is the 3 x 3 tensor (1, 6, 1) x (1, 6, 1) / 64 of its
  // neighbours: positive wherever radiance() can be, as sampling requires.
  std::vector<double> lum(texels_.size());
  for (size_t i = 0; i < texels_.size(); ++i) lum[i] = std::max(0.0, double(luminance(texels_[i])));
  std::vector<double> f(texels_.size());
  DVec3 sum(0.0);
  double wsum = 0.0;
  constexpr double kTap[3] = {1.0 / 8.0, 6.0 / 8.0, 1.0 / 8.0};
  for (int y = 0; y < height_; ++y) {
    const double sin_t = std::sin(kPi * (double(y) + 0.5) / double(height_));
    for (int x = 0; x < width_; ++x) {
      double g = 0.0;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = std::clamp(y + dy, 0, height_ - 1);
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = (x + dx + width_) % width_;
          g += kTap[dy + 1] * kTap[dx + 1] * lum[size_t(yy) * size_t(width_) + size_t(xx)];
        }
      }
      f[size_t(y) * size_t(width_) + size_t(x)] = g * sin_t;
      const Spectrum& t = texels_[size_t(y) * size_t(width_) + size_t(x)];
      sum += DVec3(t) * sin_t;
      wsum += sin_t;
    }
  }
  distribution_.build(f, width_, height_);
  average_ = wsum > 0.0 ? Spectrum(sum / wsum) * scale_ : Spectrum(0.0f);
}

Vec2 EnvironmentMap::direction_to_uv(Vec3 d) {
  const float theta = safe_acos(d.y);
  const float phi = (d.x == 0.0f && d.z == 0.0f) ? 0.0f : std::atan2(d.x, d.z);
  float u = 0.5f - phi * kInv2Pi;
  // Guard: u = 1 exactly (phi = -pi after rounding) wraps to 0.
  if (!(u < 1.0f)) u = 0.0f;
  if (!(u >= 0.0f)) u = 0.0f;
  return {u, std::clamp(theta * kInvPi, 0.0f, kOneMinusEpsilon)};
}

Vec3 EnvironmentMap::uv_to_direction(Vec2 uv) {
  const float theta = uv.y * kPi, phi = 2.0f * kPi * (0.5f - uv.x);
  const float st = std::sin(theta);
  return {st * std::sin(phi), std::cos(theta), st * std::cos(phi)};
}

Spectrum EnvironmentMap::radiance(Vec3 world_dir) const {
  if (width_ == 0) return Spectrum(0.0f);
  // Bilinear between the four nearest texel centres ((i + 0.5) / W, (j +
  // 0.5) / H): u wraps around, v clamps at the poles' rows.
  const Vec2 uv = direction_to_uv(to_map(world_dir));
  const float fx = uv.x * float(width_) - 0.5f, fy = uv.y * float(height_) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float tx = fx - x0f, ty = fy - y0f;
  const int x0 = ((int(x0f) % width_) + width_) % width_, x1 = (x0 + 1) % width_;
  const int y0 = std::clamp(int(y0f), 0, height_ - 1), y1 = std::clamp(int(y0f) + 1, 0, height_ - 1);
  auto t = [&](int x, int y) { return texels_[size_t(y) * size_t(width_) + size_t(x)]; };
  const Spectrum L = (1.0f - ty) * ((1.0f - tx) * t(x0, y0) + tx * t(x1, y0)) + ty * ((1.0f - tx) * t(x0, y1) + tx * t(x1, y1));
  return L * scale_;
}

Vec3 EnvironmentMap::sample(Vec2 u, float* pdf_out) const {
  *pdf_out = 0.0f;
  if (width_ == 0 || distribution_.empty()) return Vec3(0.0f, 1.0f, 0.0f);
  float p_uv = 0.0f;
  const Vec2 uv = distribution_.sample(u, &p_uv);
  const float sin_t = std::sin(uv.y * kPi);
  // Guard: the poles (sin theta = 0) have no density per solid angle.
  if (!(sin_t > 0.0f) || !(p_uv > 0.0f)) return Vec3(0.0f, 1.0f, 0.0f);
  const Vec3 w = to_world(uv_to_direction(uv));
  // The density of the texel the direction falls in (as pdf() and
  // radiance() see it): float rounding can put a sample on the far side of
  // a texel edge, where the density differs.
  *pdf_out = pdf(w);
  (void)p_uv;
  return w;
}

float EnvironmentMap::pdf(Vec3 world_dir) const {
  if (width_ == 0 || distribution_.empty()) return 0.0f;
  const Vec2 uv = direction_to_uv(to_map(world_dir));
  const float sin_t = std::sin(uv.y * kPi);
  if (!(sin_t > 0.0f)) return 0.0f;  // Guard: poles
  return distribution_.pdf(uv) / (2.0f * kPi * kPi * sin_t);
}

// ---------------------------------------------------------------------------
// Lights

namespace {

EnvironmentMap load_environment(const scene::Environment& env, const std::string& scene_path) {
  image::FloatImage img = image::read_image(env.map_path);
  const int w = img.width, h = img.height, nc = img.channels();
  if (w <= 0 || h <= 0 || nc <= 0)
    throw InputError(env.map_path + ": environment map (for " + scene_path + ") has no pixels");
  auto find = [&](const char* name) {
    for (int c = 0; c < nc; ++c)
      if (img.channel_names[size_t(c)] == name) return c;
    return -1;
  };
  int cr = find("R"), cg = find("G"), cb = find("B");
  if (cr < 0 || cg < 0 || cb < 0) {
    if (nc >= 3) {
      cr = 0, cg = 1, cb = 2;
    } else {
      cr = cg = cb = 0;  // grey
    }
  }
  std::vector<Spectrum> texels(size_t(w) * size_t(h));
  for (size_t i = 0; i < texels.size(); ++i) {
    const float* p = img.pixels.data() + i * size_t(nc);
    Spectrum s(p[cr], p[cg], p[cb]);
    // Guard: negative texels (possible in EXR) are clamped to 0.
    s = glm::max(s, Spectrum(0.0f));
    texels[i] = s;
  }
  return EnvironmentMap(w, h, std::move(texels), env.scale, env.rotation_deg);
}

}  // namespace

scene::Environment default_environment() {
  scene::Environment e;
  e.type = scene::Environment::Type::Uniform;
  e.radiance = Spectrum(1.0f);
  return e;
}

Lights::Lights(const scene::Scene& scene, const Materials& materials, const scene::Bounds& bounds,
               bool default_light)
    : materials_(materials) {
  std::vector<double> power;
  const float radius = bounds.empty() ? 1.0f : std::max(0.5f * glm::length(bounds.extent()), 1e-6f);

  // Area lights.
  area_base_.resize(scene.instances.size());
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const scene::Instance& inst = scene.instances[i];
    if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size()) continue;
    const scene::Mesh& mesh = scene.meshes[size_t(inst.mesh)];
    area_base_[i].assign(mesh.primitives.size(), -1);
    const glm::mat4& M = inst.object_to_world;
    const bool mirrored = glm::determinant(glm::mat3(M)) < 0.0f;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const scene::Primitive& prim = mesh.primitives[p];
      const MaterialInfo& info = materials.info(prim.material);
      if (!info.emissive || info.unlit) continue;  // unlit surfaces show a colour, they are no lamps
      const Spectrum mean_le = materials.mean_emission(prim.material);
      area_base_[i][p] = int32_t(kinds_.size());
      for (size_t t = 0; t < prim.triangle_count(); ++t) {
        AreaLight a{};
        uint32_t idx[3];
        bool ok = true;
        for (int k = 0; k < 3; ++k) {
          idx[k] = prim.indices[3 * t + size_t(k)];
          ok = ok && idx[k] < prim.positions.size();
        }
        if (ok) {
          const Vec3 w0 = Vec3(M * glm::vec4(prim.positions[idx[0]], 1.0f));
          const Vec3 w1 = Vec3(M * glm::vec4(prim.positions[idx[1]], 1.0f));
          const Vec3 w2 = Vec3(M * glm::vec4(prim.positions[idx[2]], 1.0f));
          a.p0 = w0;
          a.e1 = w1 - w0;
          a.e2 = w2 - w0;
          // Front face = counter-clockwise in the object; a mirroring
          // transform reverses the winding, and glTF flips the front face with it.
          const Vec3 c = glm::cross(a.e1, a.e2) * (mirrored ? -1.0f : 1.0f);
          const float len = glm::length(c);
          a.area = std::isfinite(len) ? 0.5f * len : 0.0f;
          a.n = a.area > 0.0f ? c / len : Vec3(0.0f, 0.0f, 1.0f);
          for (int s = 0; s < 2; ++s) {
            const auto& uv = prim.texcoords[s];
            const bool has_uv = idx[0] < uv.size() && idx[1] < uv.size() && idx[2] < uv.size();
            a.uv0[s] = has_uv ? uv[idx[0]] : Vec2(0.0f);
            a.uv1[s] = has_uv ? uv[idx[1]] : Vec2(0.0f);
            a.uv2[s] = has_uv ? uv[idx[2]] : Vec2(0.0f);
          }
        }
        a.material = prim.material;
        a.two_sided = info.double_sided;
        a.textured = info.textured;
        a.coated = info.coated_emission;
        if (!a.textured) a.radiance = materials.emission(prim.material, a.uv0);
        // Power = pi A L (per emitting side); zero-area triangles keep their
        // index (the map from hits stays contiguous) with zero power.
        const double pw = double(kPi) * double(a.area) * std::max(0.0f, luminance(mean_le)) * (a.two_sided ? 2.0 : 1.0);
        kinds_.push_back(Kind::Area);
        payload_.push_back(int(area_.size()));
        area_.push_back(a);
        power.push_back(pw);
      }
    }
  }

  // Punctual lights.
  for (const scene::PunctualLight& l : scene.lights) {
    PunctualLight pl;
    pl.position = l.position;
    pl.direction = safe_normalize(l.direction, Vec3(0.0f, 0.0f, -1.0f));
    pl.intensity = glm::max(l.color * l.intensity, Spectrum(0.0f));
    if (!is_valid_radiance(pl.intensity)) pl.intensity = Spectrum(0.0f);  // Guard
    double pw = 0.0;
    const double lum = luminance(pl.intensity);
    Kind kind = Kind::Point;
    switch (l.type) {
      case scene::PunctualLight::Type::Point:
        kind = Kind::Point;
        pw = 4.0 * kPi * lum;
        break;
      case scene::PunctualLight::Type::Spot: {
        kind = Kind::Spot;
        const float outer = std::clamp(l.outer_cone, 0.0f, kPiOver2);
        const float inner = std::clamp(l.inner_cone, 0.0f, outer);
        pl.cos_outer = std::cos(outer);
        // Guard: inner == outer would divide by zero (a hard-edged cone).
        pl.inv_cone = 1.0f / std::max(std::cos(inner) - pl.cos_outer, 1e-4f);
        pw = 2.0 * kPi * (1.0 - std::cos(0.5 * (inner + outer))) * lum;
        break;
      }
      case scene::PunctualLight::Type::Directional:
        kind = Kind::Directional;
        pw = kPi * double(radius) * double(radius) * lum;
        break;
    }
    kinds_.push_back(kind);
    payload_.push_back(int(point_.size()));
    point_.push_back(pl);
    power.push_back(pw);
  }

  // Environment; the default one when nothing above was found and the scene
  // has none (lights.h).
  default_light_used_ = default_light && kinds_.empty() && scene.environment.type == scene::Environment::Type::None;
  const scene::Environment env = default_light_used_ ? default_environment() : scene.environment;
  if (env.type != scene::Environment::Type::None) {
    // Guard: a negative or non-finite scale counts as 0.
    const float scale = env.scale >= 0.0f && std::isfinite(env.scale) ? env.scale : 0.0f;
    Spectrum avg(0.0f);
    if (env.type == scene::Environment::Type::Uniform) {
      env_uniform_ = glm::max(env.radiance * scale, Spectrum(0.0f));
      if (!is_valid_radiance(env_uniform_)) env_uniform_ = Spectrum(0.0f);
      avg = env_uniform_;
    } else {
      scene::Environment e2 = env;
      e2.scale = scale;
      env_map_ = load_environment(e2, scene.source_path);
      avg = env_map_.average();
    }
    env_index_ = int(kinds_.size());
    kinds_.push_back(Kind::Environment);
    payload_.push_back(0);
    power.push_back(4.0 * kPi * kPi * double(radius) * double(radius) * std::max(0.0f, luminance(avg)));
  }
  selection_.build(power);
}

int Lights::area_light(const geometry::Hit& hit) const {
  if (hit.instance < 0 || size_t(hit.instance) >= area_base_.size()) return -1;
  const auto& prims = area_base_[size_t(hit.instance)];
  if (hit.primitive < 0 || size_t(hit.primitive) >= prims.size()) return -1;
  const int base = prims[size_t(hit.primitive)];
  return base < 0 ? -1 : base + int(hit.triangle);
}

float Lights::area_pdf_unselected(int light, Vec3 p_ref, Vec3 p_light, Vec3) const {
  const AreaLight& a = area_[size_t(payload_[size_t(light)])];
  const Vec3 d = p_light - p_ref;
  const float r2 = glm::dot(d, d);
  if (!(r2 > 0.0f) || !(a.area > 0.0f)) return 0.0f;  // Guard: coincident points, degenerate triangle
  const float c = std::abs(glm::dot(a.n, d)) / std::sqrt(r2);
  const float p = r2 / (c * a.area);
  return std::isfinite(p) ? p : 0.0f;  // Guard: grazing (cos = 0)
}

float Lights::area_pdf(int light, Vec3 p_ref, const geometry::SurfacePoint& sp) const {
  if (light < 0 || size_t(light) >= kinds_.size()) return 0.0f;
  const float sel = selection_.pmf(size_t(light));
  if (!(sel > 0.0f)) return 0.0f;
  return sel * area_pdf_unselected(light, p_ref, sp.position, sp.geometric_normal);
}

Spectrum Lights::environment_radiance(Vec3 w) const {
  if (env_index_ < 0) return Spectrum(0.0f);
  if (env_map_.width() > 0) return env_map_.radiance(w);
  return env_uniform_;
}

float Lights::environment_pdf(Vec3 w) const {
  if (env_index_ < 0) return 0.0f;
  const float sel = selection_.pmf(size_t(env_index_));
  if (!(sel > 0.0f)) return 0.0f;
  return sel * (env_map_.width() > 0 ? env_map_.pdf(w) : kInv4Pi);
}

LightSample Lights::sample_punctual(int light, Vec3 p) const {
  LightSample ls;
  const PunctualLight& l = point_[size_t(payload_[size_t(light)])];
  ls.delta = true;
  ls.light = light;
  ls.pdf = 1.0f;
  if (kinds_[size_t(light)] == Kind::Directional) {
    ls.wi = -l.direction;
    ls.distance = std::numeric_limits<float>::infinity();
    ls.radiance = l.intensity;  // irradiance on a surface facing the light
    return ls;
  }
  const Vec3 d = l.position - p;
  const float r2 = glm::dot(d, d);
  if (!(r2 > 0.0f) || !std::isfinite(r2)) return {};  // Guard: the reference point is at the light
  const float r = std::sqrt(r2);
  ls.wi = d / r;
  ls.distance = r;
  Spectrum I = l.intensity;
  if (kinds_[size_t(light)] == Kind::Spot) {
    // KHR_lights_punctual: t = saturate((cos - cos_outer) / (cos_inner - cos_outer)), falloff t^2.
    const float cd = glm::dot(l.direction, -ls.wi);
    const float t = std::clamp((cd - l.cos_outer) * l.inv_cone, 0.0f, 1.0f);
    I *= t * t;
  }
  ls.radiance = I / r2;
  return ls;
}

LightSample Lights::sample(Vec3 p, float u_select, Vec2 u) const {
  float sel = 0.0f;
  const size_t i = selection_.sample_discrete(u_select, &sel);
  if (!(sel > 0.0f)) return {};
  LightSample ls;
  switch (kinds_[i]) {
    case Kind::Area: ls = sample_area_impl<true>(int(i), p, u); break;
    case Kind::Point:
    case Kind::Spot:
    case Kind::Directional: ls = sample_punctual(int(i), p); break;
    case Kind::Environment: {
      ls.light = int(i);
      ls.distance = std::numeric_limits<float>::infinity();
      if (env_map_.width() > 0) {
        ls.wi = env_map_.sample(u, &ls.pdf);
        if (ls.pdf > 0.0f) ls.radiance = env_map_.radiance(ls.wi);
      } else {
        ls.wi = sample_uniform_sphere(u);
        ls.pdf = kInv4Pi;
        ls.radiance = env_uniform_;
      }
      break;
    }
  }
  if (!ls.valid()) return {};
  ls.pdf *= sel;
  return ls;
}

}  // namespace odraz::render
