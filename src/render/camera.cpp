// render/camera.cpp: see camera.h.
#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace odraz::render {

float erf_inv(float x) {
  // Giles (2012), "Approximating the erfinv function": two polynomial
  // branches in w = -ln(1 - x^2).
  x = std::clamp(x, -kOneMinusEpsilon, kOneMinusEpsilon);
  float w = -std::log((1.0f - x) * (1.0f + x));
  float p;
  if (w < 5.0f) {
    w -= 2.5f;
    p = 2.81022636e-08f;
    p = 3.43273939e-07f + p * w;
    p = -3.5233877e-06f + p * w;
    p = -4.39150654e-06f + p * w;
    p = 0.00021858087f + p * w;
    p = -0.00125372503f + p * w;
    p = -0.00417768164f + p * w;
    p = 0.246640727f + p * w;
    p = 1.50140941f + p * w;
  } else {
    w = std::sqrt(w) - 3.0f;
    p = -0.000200214257f;
    p = 0.000100950558f + p * w;
    p = 0.00134934322f + p * w;
    p = -0.00367342844f + p * w;
    p = 0.00573950773f + p * w;
    p = -0.0076224613f + p * w;
    p = 0.00943887047f + p * w;
    p = 1.00167406f + p * w;
    p = 2.83297682f + p * w;
  }
  return p * x;
}

Vec2 filter_sample(PixelFilter filter, Vec2 u) {
  if (filter == PixelFilter::Box) return u;
  // Truncated normal per axis: x = sigma sqrt(2) erfinv(e), e uniform in
  // [-erf(r / (sigma sqrt 2)), +erf(r / (sigma sqrt 2))].
  const float s2 = kGaussianSigma * std::sqrt(2.0f);
  const float e = std::erf(kGaussianRadius / s2);
  auto axis = [&](float v) {
    const float x = s2 * erf_inv((2.0f * v - 1.0f) * e);
    return std::clamp(x, -kGaussianRadius, kGaussianRadius);
  };
  return {0.5f + axis(u.x), 0.5f + axis(u.y)};
}

CameraModel::CameraModel(const scene::Camera& camera, int width, int height)
    : type_(camera.type), to_world_(camera.camera_to_world) {
  linear_ = glm::mat3(to_world_);
  origin_ = Vec3(to_world_ * glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  forward_ = safe_normalize(linear_ * Vec3(0.0f, 0.0f, -1.0f), Vec3(0.0f, 0.0f, -1.0f));
  width_ = float(std::max(width, 1));
  height_ = float(std::max(height, 1));
  const float aspect = width_ / height_;
  if (type_ == scene::Camera::Type::Perspective) {
    // Guard: fov clamped to (0, pi) so tan stays finite and positive.
    const float fov = std::clamp(camera.yfov, 1e-4f, kPi - 1e-3f);
    half_h_ = std::tan(0.5f * fov);
  } else {
    half_h_ = camera.ymag > 0.0f && std::isfinite(camera.ymag) ? camera.ymag : 1.0f;
  }
  half_w_ = half_h_ * aspect;
  znear_ = camera.znear > 0.0f && std::isfinite(camera.znear) ? camera.znear : 0.0f;
}

glm::mat4 CameraModel::world_to_camera_exr() const {
  glm::mat4 flip_z(1.0f);
  flip_z[2][2] = -1.0f;
  return flip_z * glm::inverse(to_world_);
}

glm::mat4 CameraModel::world_to_ndc_exr() const {
  // glm is column-major: m[column][row].
  glm::mat4 p(0.0f);
  p[0][0] = 0.5f / half_w_;
  p[1][1] = -0.5f / half_h_;
  if (type_ == scene::Camera::Type::Perspective) {
    p[2][0] = 0.5f;  // x' = x / (2 half_w) + z / 2, w' = z
    p[2][1] = 0.5f;
    p[3][2] = 1.0f;  // z' = 1: z'/w' = 1 / z_c
    p[2][3] = 1.0f;
  } else {
    p[3][0] = 0.5f;
    p[3][1] = 0.5f;
    p[2][2] = 1.0f;
    p[3][3] = 1.0f;
  }
  return p * world_to_camera_exr();
}

geometry::Ray CameraModel::generate(Vec2 film) const {
  // Image plane coordinates in [-1, 1], +y up.
  const float sx = 2.0f * film.x / width_ - 1.0f;
  const float sy = 1.0f - 2.0f * film.y / height_;
  geometry::Ray ray;
  if (type_ == scene::Camera::Type::Perspective) {
    const Vec3 d_cam(sx * half_w_, sy * half_h_, -1.0f);
    ray.origin = origin_;
    ray.direction = safe_normalize(linear_ * d_cam, forward_);
    // Near plane at camera-space depth znear: t = znear |d_cam| along the
    // normalised direction (|d_cam| >= 1 so the plane, not a sphere).
    ray.tmin = znear_ * glm::length(d_cam);
  } else {
    const Vec3 o_cam(sx * half_w_, sy * half_h_, 0.0f);
    ray.origin = Vec3(to_world_ * glm::vec4(o_cam, 1.0f));
    ray.direction = forward_;
    ray.tmin = znear_;
  }
  ray.tmax = std::numeric_limits<float>::infinity();
  return ray;
}

PixelCone CameraModel::pixel_cone() const {
  const float per_pixel = 2.0f * half_h_ / std::max(height_, 1.0f);
  if (!std::isfinite(per_pixel) || !(per_pixel > 0.0f)) return {};  // Guard: a degenerate camera does not filter
  if (type_ == scene::Camera::Type::Perspective) return {0.0f, per_pixel};
  return {per_pixel, 0.0f};
}

}  // namespace odraz::render
