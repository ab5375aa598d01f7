// render/exr_attributes.cpp: the odraz:* EXR metadata (renderer.h exr_attributes).
#include "render/renderer.h"

#include <algorithm>
#include <limits>

#include "render/merge.h"

namespace odraz::render {

const char* version() { return ODRAZ_VERSION; }

image::Attributes exr_attributes(const std::string& scene_path, const RenderSettings& rs, const RenderResult& result,
                                 const std::string& settings_key) {
  image::Attributes attrs;
  attrs["odraz:version"] = std::string(ODRAZ_VERSION);
  attrs["odraz:scene"] = scene_path;
  attrs["odraz:camera"] = result.camera_name;
  attrs["odraz:spp"] = result.samples;
  attrs["odraz:sppRequested"] = rs.spp;
  attrs["odraz:partial"] = result.partial ? 1 : 0;
  attrs["odraz:renderTimeSeconds"] = float(result.render_seconds);
  attrs["odraz:integrator"] = std::string(to_string(rs.integrator));
  attrs["odraz:sampler"] = std::string(to_string(rs.sampler));
  attrs["odraz:filter"] = std::string(to_string(rs.filter));
  attrs["odraz:kernel"] = std::string(to_string(result.kernel));
  attrs["odraz:maxDepth"] = rs.max_depth;
  attrs["odraz:maxDepthUsed"] = result.max_depth;
  attrs["odraz:rrDepth"] = rs.rr_depth;
  attrs["odraz:seed"] = int(rs.seed);  // kSeedLimit: 0..2^31-1, an EXR int (validated before rendering)
  attrs["odraz:relativeRmseEstimate"] = float(result.relative_rmse);
  attrs["odraz:transport"] = std::string(rs.spectral || result.features.dispersion ? "spectral" : "rgb");
  attrs["odraz:relativeRmseUpper"] = float(result.upper_relative_rmse);
  attrs["odraz:stoppedBy"] = std::string(to_string(result.stopped));
  attrs["odraz:adaptive"] = rs.adaptive ? 1 : 0;
  // 1: the scene had no light of any kind and was lit by the default white sky (renderer.h default_light).
  attrs["odraz:defaultLight"] = result.default_light_used ? 1 : 0;
  // 1: textures read over the pixel cone's footprint on mip pyramids; 0: level 0 only (renderer.h texture_filtering).
  attrs["odraz:textureFiltering"] = rs.texture_filtering ? 1 : 0;
  // The samples taken, for odraz merge (merge.h): indices K..K+spp-1 of the seed's sequence.
  attrs["odraz:sampleOffset"] = rs.sample_offset;
  attrs["odraz:sampleRanges"] = format_ranges(
      {SampleRange{int64_t(rs.seed), rs.sample_offset, int64_t(rs.sample_offset) + std::max(result.samples, 1) - 1}});
  if (!settings_key.empty()) attrs["odraz:settingsKey"] = settings_key;
  if (rs.time_budget > 0.0) attrs["odraz:timeBudgetSeconds"] = float(rs.time_budget);
  if (rs.target_error > 0.0) attrs["odraz:targetError"] = float(rs.target_error);
  // OpenEXR's standard attributes (docs/output.md): the RGB space, and the
  // camera (glm's column-major storage of a column-vector matrix M is, float
  // for float, Imath's row-major storage of M^T, the row-vector form EXR keeps).
  attrs["chromaticities"] = image::kRec709;
  auto m44 = [](const glm::mat4& m) {
    image::Matrix44 out;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) out.m[size_t(4 * c + r)] = m[c][r];
    return out;
  };
  attrs["worldToCamera"] = m44(result.world_to_camera);
  attrs["worldToNDC"] = m44(result.world_to_ndc);
  return attrs;
}

}  // namespace odraz::render
