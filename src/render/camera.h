// render/camera.h: camera rays from a scene::Camera, and pixel filters.
//
// Film coordinates: (x, y) in pixels, x to the right, y down, (0, 0) the
// top-left corner of the image; pixel (i, j) covers [i, i+1) x [j, j+1).
// Perspective: vertical field of view yfov, aspect = width / height of the
// image (the file's aspectRatio is not used: the image size decides), rays
// from the camera position through the image plane, starting at the near
// plane znear (measured along the view axis).
// Orthographic: parallel rays along the view axis from a window of half
// height ymag and half width ymag x aspect (xmag is not used, for the same
// reason), starting at znear.
// The camera looks down its local -z with +y up (glTF); camera_to_world may
// scale: directions are normalised after the transform.
//
// Filters (filter importance sampling, every sample has weight 1):
//   box       uniform over the pixel (the default);
//   gaussian  sigma = 0.5 px truncated at radius 1.5 px, sampled per axis by
//             the inverse CDF of the truncated normal.
#pragma once

#include "odraz/enum_names.h"
#include "geometry/geometry.h"
#include "odraz/math.h"
#include "scene/scene.h"

namespace odraz::render {

enum class PixelFilter { Box, Gaussian };
inline constexpr EnumNames<PixelFilter, 2> kFilterNames{
    {{{PixelFilter::Box, "box"}, {PixelFilter::Gaussian, "gaussian"}}}};
inline const char* to_string(PixelFilter f) { return kFilterNames.name(f); }
inline std::optional<PixelFilter> parse_filter(std::string_view name) { return kFilterNames.parse(name); }

inline constexpr float kGaussianSigma = 0.5f;
inline constexpr float kGaussianRadius = 1.5f;

// Offset from the pixel's top-left corner for a uniform u in [0, 1)^2.
Vec2 filter_sample(PixelFilter filter, Vec2 u);

// Inverse error function (single precision, max error ~4e-7 on (-1, 1)).
float erf_inv(float x);

struct PixelCone {
  float width0 = 0.0f, spread = 0.0f;
};

class CameraModel {
 public:
  CameraModel(const scene::Camera& camera, int width, int height);
  // A ray through film position `film` (pixels); direction unit length.
  geometry::Ray generate(Vec2 film) const;
  // Unit view axis in world space (for z-depth = t * dot(dir, forward)).
  Vec3 forward() const { return forward_; }
  // The cone of one pixel's rays, for texture filtering: width0 + spread * t
  // across at distance t. Perspective: spread = 2 tan(yfov/2) / height (a
  // pixel's angle at the image centre), width0 = 0; orthographic: width0 =
  // 2 ymag / height, spread = 0. (A camera node's scale is ignored.)
  PixelCone pixel_cone() const;

  // OpenEXR's camera conventions, for its standard attributes (column-vector
  // matrices here; image::Matrix44 stores them in Imath's row-vector form):
  //   worldToCamera: world points to a left-handed camera space with the
  //     camera at the origin, +x right, +y up and +z along the view axis
  //     (glTF's camera space with z negated);
  //   worldToNDC: world points to the image plane, (0, 0) the top-left and
  //     (1, 1) the bottom-right corner of the image, after the homogeneous
  //     divide (perspective: x = 0.5 + 0.5 x_c / (z_c tan(fov/2) aspect),
  //     y = 0.5 - 0.5 y_c / (z_c tan(fov/2)), and z = 1 / z_c, which keeps
  //     the matrix invertible; orthographic: the same without the division
  //     by z_c, and z = z_c).
  glm::mat4 world_to_camera_exr() const;
  glm::mat4 world_to_ndc_exr() const;

 private:
  scene::Camera::Type type_;
  glm::mat4 to_world_;
  glm::mat3 linear_;
  Vec3 origin_, forward_;
  float width_, height_;
  float half_w_, half_h_;  // tan(fov/2) x aspect and tan(fov/2), or ortho half extents
  float znear_;
};

}  // namespace odraz::render
