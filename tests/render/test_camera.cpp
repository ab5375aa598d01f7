// The camera's OpenEXR matrices (worldToCamera, worldToNDC): a world point on
// the ray through film position (x, y) projects to NDC (x / W, y / H), and
// camera space is left-handed with +z along the view axis. Exact up to float
// rounding (tolerance 1e-4 in NDC, i.e. well under a pixel of a 512-wide image).
#include <gtest/gtest.h>

#include "render/camera.h"
#include "render/procedural.h"

namespace odraz::render {
namespace {

Vec3 transform_point(const glm::mat4& m, Vec3 p) {
  const glm::vec4 h = m * glm::vec4(p, 1.0f);
  return Vec3(h) / h.w;
}

void expect_projects_to_film(const scene::Camera& c, int w, int h) {
  const CameraModel cam(c, w, h);
  const glm::mat4 ndc = cam.world_to_ndc_exr();
  const glm::mat4 to_cam = cam.world_to_camera_exr();
  for (Vec2 film : {Vec2(0.0f, 0.0f), Vec2(float(w), float(h)), Vec2(0.25f * float(w), 0.8f * float(h)),
                    Vec2(0.5f * float(w), 0.5f * float(h))}) {
    const geometry::Ray ray = cam.generate(film);
    for (float t : {0.5f, 3.0f, 40.0f}) {
      const Vec3 p = ray.origin + t * ray.direction;
      const Vec3 q = transform_point(ndc, p);
      EXPECT_NEAR(q.x, film.x / float(w), 1e-4f) << "t " << t;
      EXPECT_NEAR(q.y, film.y / float(h), 1e-4f) << "t " << t;
      // In front of the camera: +z in EXR camera space.
      EXPECT_GT(transform_point(to_cam, p).z, 0.0f);
    }
  }
  // The view axis is camera +z; the camera sits at the origin.
  const Vec3 eye = Vec3(glm::inverse(to_cam) * glm::vec4(0, 0, 0, 1));
  const Vec3 ahead = transform_point(to_cam, eye + 2.0f * cam.forward());
  EXPECT_NEAR(ahead.x, 0.0f, 1e-4f);
  EXPECT_NEAR(ahead.y, 0.0f, 1e-4f);
  EXPECT_NEAR(ahead.z, 2.0f, 1e-4f);
  EXPECT_NE(glm::determinant(ndc), 0.0f);
}

TEST(CameraMatrices, PerspectiveProjectsRaysToTheirFilmPosition) {
  expect_projects_to_film(procedural::look_at({0.3f, 1.2f, 4.0f}, {0.0f, 0.5f, 0.0f}, 0.7f), 320, 200);
}

TEST(CameraMatrices, OrthographicProjectsRaysToTheirFilmPosition) {
  scene::Camera c = procedural::look_at({1.0f, 2.0f, 3.0f}, {0.0f, 0.0f, 0.0f});
  c.type = scene::Camera::Type::Orthographic;
  c.ymag = 1.5f;
  c.xmag = 1.5f;
  expect_projects_to_film(c, 256, 128);
}

TEST(CameraMatrices, UpIsUpAndRightIsRight) {
  // Camera at +z looking at the origin, +y up: world +x is camera +x, world +y camera +y.
  const CameraModel cam(procedural::look_at({0.0f, 0.0f, 5.0f}, {0.0f, 0.0f, 0.0f}), 64, 64);
  const Vec3 r = transform_point(cam.world_to_camera_exr(), {1.0f, 2.0f, 0.0f});
  EXPECT_NEAR(r.x, 1.0f, 1e-5f);
  EXPECT_NEAR(r.y, 2.0f, 1e-5f);
  EXPECT_NEAR(r.z, 5.0f, 1e-5f);
  // Up in the world is up in the image: smaller NDC y.
  const Vec3 top = transform_point(cam.world_to_ndc_exr(), {0.0f, 1.0f, 0.0f});
  EXPECT_LT(top.y, 0.5f);
}

}  // namespace
}  // namespace odraz::render
