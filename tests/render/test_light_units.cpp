// tests/render/test_light_units.cpp: KHR_lights_punctual intensities in the
// spec's photometric units, converted as Blender's glTF importer does
// (docs/scene-format.md, "Light units"), and LightUnits::Raw.
//
// The files are written here as Blender's exporter writes them in its
// default ("Standard") lighting mode (io_scene_gltf2/blender/exp/lights.py):
// a point or spot light of P watts as P / (4 pi) x 683 cd, a sun of S W/m^2
// as S x 683 lux. The loaded radiometric intensity must then be P / (4 pi)
// W/sr (irradiance P / (4 pi r^2) at distance r) and S W/m^2: checked to a
// few float ulps (EXPECT_FLOAT_EQ), since the conversion is one division.
// The render checks use the direct-lighting integrator on a Lambert plane
// of albedo 1 seen from above through a tiny orthographic footprint:
// radiance at the foot point = E / pi. A point light is a delta light, so
// the estimate has no sampling noise at a fixed shading point; the only
// spread is the footprint (half-width 0.005 at r = 2: the cos/r^2 factor
// varies by < 1e-5 relative), and the tolerance is 5 sigma of the reported
// per-pixel error plus 1e-4 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "geometry/geometry.h"
#include "odraz/math.h"
#include "render/gltf_test_util.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using gltf_test::Doc;
using gltf_test::TempDir;

constexpr double kP = 1000.0;  // Blender point/spot power, W
constexpr double kS = 3.0;     // Blender sun strength, W/m^2
constexpr double kR = 2.0;     // light height above the plane

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Blender's exporter, Standard mode (PBR_WATTS_TO_LUMENS = 683).
double blender_point_candela(double watts) { return watts / (4.0 * double(kPi)) * 683.0; }
double blender_sun_lux(double w_per_m2) { return w_per_m2 * 683.0; }

// Rotation of -90 degrees about x: the node's -z looks down (world -y).
const std::string kLookDown = R"("rotation":[-0.70710678118654757,0,0,0.70710678118654757])";

// A white Lambert plane (y = 0, 20 x 20), an orthographic camera above the
// origin looking down with a 0.01 x 0.01 footprint, and `light_json` placed
// at (0, kR, 0) pointing down.
Doc plane_under(const std::string& light_json) {
  Doc d;
  d.add(d.materials, R"({"name":"white","extensions":{"ODRAZ_materials_bsdf":{"lobe":"lambert","rho":[1,1,1]}}})");
  d.triangle_mesh({-10, 0, 10, 10, 0, 10, 10, 0, -10, -10, 0, -10}, {0, 1, 2, 0, 2, 3}, 0, "plane");
  d.add(d.lights, light_json);
  d.add(d.cameras, R"({"name":"top","type":"orthographic","orthographic":{"xmag":0.005,"ymag":0.005,)"
                   R"("znear":0.0,"zfar":10}})");
  d.add(d.nodes, R"({"name":"plane","mesh":0})");
  d.add(d.nodes, R"({"name":"lamp","translation":[0,)" + num(kR) + "," + "0]," + kLookDown +
                     R"(,"extensions":{"KHR_lights_punctual":{"light":0}}})");
  d.add(d.nodes, R"({"name":"top","translation":[0,3,0],)" + kLookDown + R"(,"camera":0})");
  d.scenes = {R"({"nodes":[0,1,2]})"};
  d.extensions_used = {"KHR_lights_punctual", "ODRAZ_materials_bsdf"};
  return d;
}

const std::string kBlenderPoint =
    R"({"name":"Point","type":"point","color":[1,1,1],"intensity":)" + num(blender_point_candela(kP)) + "}";
const std::string kBlenderSpot = R"({"name":"Spot","type":"spot","color":[1,1,1],"intensity":)" +
                                 num(blender_point_candela(kP)) +
                                 R"(,"spot":{"innerConeAngle":0.3,"outerConeAngle":0.6}})";
const std::string kBlenderSun =
    R"({"name":"Sun","type":"directional","color":[1,1,1],"intensity":)" + num(blender_sun_lux(kS)) + "}";

struct LightUnitsTest : ::testing::Test {
  TempDir dir;
  scene::Scene load(const Doc& d, scene::LightUnits units = scene::LightUnits::Photometric) {
    gltf_test::write_file(dir.path / "t.gltf", d.json());
    scene::LoadOptions opt;
    opt.light_units = units;
    return scene::load_gltf(dir.file("t.gltf"), opt);
  }
  // Radiance R at the centre of the 1x1 image (direct lighting), and its
  // estimated standard error.
  static std::pair<float, float> foot_radiance(const scene::Scene& sc) {
    const geometry::Geometry geo(sc);
    render::RenderSettings s;
    s.width = s.height = 1;
    s.spp = 64;
    s.seed = 5;
    s.threads = 2;
    s.integrator = render::IntegratorKind::Direct;
    s.aovs = {render::Aov::Variance};
    const render::RenderResult r = render::render(sc, geo, s);
    EXPECT_FALSE(r.default_light_used);
    return {r.image.pixels[0], std::sqrt(r.image.pixels[size_t(r.image.channels()) - 3])};
  }
};

// The point light: Blender's P watts come back as P / (4 pi) W/sr, so the
// irradiance at r = 2 is P / (4 pi r^2); the render's radiance is E / pi.
TEST_F(LightUnitsTest, BlenderPointLightGivesPOver4PiR2) {
  const scene::Scene sc = load(plane_under(kBlenderPoint));
  ASSERT_EQ(sc.lights.size(), 1u);
  const double I = kP / (4.0 * double(kPi));
  EXPECT_FLOAT_EQ(sc.lights[0].intensity, float(I));
  const double E = sc.lights[0].intensity / (kR * kR);
  EXPECT_NEAR(E, kP / (4.0 * double(kPi) * kR * kR), 1e-6 * E);
  const auto [L, sigma] = foot_radiance(sc);
  const double expect = kP / (4.0 * double(kPi) * kR * kR) / double(kPi);  // 6.3326 for P = 1000 W
  std::printf("[ light units ] point %g W at r %g: I %.6f W/sr, E %.6f W/m^2, foot radiance %.6f (expected %.6f, "
              "sigma %.2g)\n", kP, kR, double(sc.lights[0].intensity), E, double(L), expect, double(sigma));
  EXPECT_NEAR(L, expect, 5.0 * sigma + 1e-4 * expect) << "foot-point radiance of a white Lambert plane";
}

// Spots follow Blender's point convention: P / (4 pi) W/sr on the axis,
// not normalised by the cone.
TEST_F(LightUnitsTest, BlenderSpotIsNotNormalisedByItsCone) {
  const scene::Scene sc = load(plane_under(kBlenderSpot));
  ASSERT_EQ(sc.lights.size(), 1u);
  EXPECT_EQ(sc.lights[0].type, scene::PunctualLight::Type::Spot);
  EXPECT_FLOAT_EQ(sc.lights[0].intensity, float(kP / (4.0 * double(kPi))));
  const auto [L, sigma] = foot_radiance(sc);  // on the axis: inside the inner cone
  const double expect = kP / (4.0 * double(kPi) * kR * kR) / double(kPi);
  EXPECT_NEAR(L, expect, 5.0 * sigma + 1e-4 * expect);
}

// The sun: S W/m^2 comes back as irradiance S; radiance S / pi.
TEST_F(LightUnitsTest, BlenderSunGivesItsStrengthAsIrradiance) {
  const scene::Scene sc = load(plane_under(kBlenderSun));
  ASSERT_EQ(sc.lights.size(), 1u);
  EXPECT_FLOAT_EQ(sc.lights[0].intensity, float(kS));
  const auto [L, sigma] = foot_radiance(sc);
  const double expect = kS / double(kPi);
  std::printf("[ light units ] sun %g W/m^2: E %.6f W/m^2, radiance %.6f (expected %.6f, sigma %.2g)\n", kS,
              double(sc.lights[0].intensity), double(L), expect, double(sigma));
  EXPECT_NEAR(L, expect, 5.0 * sigma + 1e-4 * expect);
}

// The colour multiplies (the loader keeps it beside the intensity; the
// render's red channel is colour.r x E / pi).
TEST_F(LightUnitsTest, ColourMultiplies) {
  const std::string coloured =
      R"({"type":"directional","color":[0.5,0.25,1],"intensity":)" + num(blender_sun_lux(kS)) + "}";
  const scene::Scene sc = load(plane_under(coloured));
  EXPECT_FLOAT_EQ(sc.lights[0].intensity, float(kS));
  EXPECT_FLOAT_EQ(sc.lights[0].color.r, 0.5f);
  const auto [L, sigma] = foot_radiance(sc);
  EXPECT_NEAR(L, 0.5 * kS / double(kPi), 5.0 * sigma + 1e-4 * kS);
}

// Raw keeps the file's number as W/sr and W/m^2 (odraz before the option).
TEST_F(LightUnitsTest, RawKeepsTheNumber) {
  for (const std::string& light : {kBlenderPoint, kBlenderSpot, kBlenderSun}) {
    const scene::Scene raw = load(plane_under(light), scene::LightUnits::Raw);
    const scene::Scene photometric = load(plane_under(light));
    const double file = light == kBlenderSun ? blender_sun_lux(kS) : blender_point_candela(kP);
    EXPECT_FLOAT_EQ(raw.lights[0].intensity, float(file)) << light;
    EXPECT_FLOAT_EQ(photometric.lights[0].intensity, float(file / 683.0)) << light;
  }
  const scene::Scene raw = load(plane_under(kBlenderSun), scene::LightUnits::Raw);
  const auto [L, sigma] = foot_radiance(raw);
  const double expect = blender_sun_lux(kS) / double(kPi);
  EXPECT_NEAR(L, expect, 5.0 * sigma + 1e-4 * expect);
}

// The glTF default intensity (1 cd, 1 lux) is 1/683 W/sr or W/m^2.
TEST_F(LightUnitsTest, DefaultIntensityIsOneCandela) {
  const scene::Scene sc = load(plane_under(R"({"type":"point"})"));
  EXPECT_FLOAT_EQ(sc.lights[0].intensity, float(1.0 / 683.0));
}

// Guard: an intensity that float cannot hold is refused, naming the light
// (Raw); the photometric division brings the same number into range.
TEST_F(LightUnitsTest, IntensityBeyondFloatIsRefusedInRaw) {
  const Doc d = plane_under(R"({"name":"huge","type":"point","intensity":1e39})");
  const scene::Scene ok = load(d);
  EXPECT_FLOAT_EQ(ok.lights[0].intensity, float(1e39 / 683.0));
  try {
    load(d, scene::LightUnits::Raw);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t.gltf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\"huge\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("intensity 1e+39 is beyond the float range (raw units)"), std::string::npos) << msg;
  }
}

// The names the command line will use round-trip; anything else is refused.
TEST(LightUnitsNames, ParseAndPrint) {
  for (scene::LightUnits u : {scene::LightUnits::Photometric, scene::LightUnits::Raw})
    EXPECT_EQ(scene::parse_light_units(scene::to_string(u)), u);
  EXPECT_STREQ(scene::to_string(scene::LightUnits::Photometric), "photometric");
  EXPECT_STREQ(scene::to_string(scene::LightUnits::Raw), "raw");
  EXPECT_FALSE(scene::parse_light_units("candela").has_value());
  EXPECT_FALSE(scene::parse_light_units("").has_value());
  EXPECT_FALSE(scene::parse_light_units("Raw").has_value());
}

}  // namespace
