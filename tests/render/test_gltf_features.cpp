// tests/render/test_gltf_features.cpp: core glTF and KHR features that real
// files use, each loaded from a small glTF written by the test and rendered
// with an analytic expectation:
//   COLOR_0 vertex colours (every component type; base colour and alpha),
// Scenes: a 2 x 2 quad in z = 0 facing +z, seen by an orthographic camera
// that it fills, under the default white sky of radiance 1 (no light in the
// file). A Lambert surface of albedo rho then renders exactly rho: cosine
// sampling gives every path the weight rho, and every bounced ray escapes to
// the sky (the quad is flat), so the pixel values carry no noise; tolerances
// are float rounding (1e-5) unless a test says otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "render/gltf_test_util.h"
#include "render/render_test_util.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using scene::Vec4;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace fs = std::filesystem;

std::string error_of(const std::string& path) {
  try {
    scene::load_gltf(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded, but should have been refused";
  return {};
}

// The quad (vertices (-1,-1), (1,-1), (-1,1), (1,1)), its `attributes` JSON
// after POSITION (e.g. ",\"COLOR_0\":3"), material 0 given by `material`, and
// an orthographic camera 2 m in front filling the image with the quad's
// middle (xmag = ymag = 0.9).
struct QuadDoc {
  Doc d;
  int pos = -1;
  explicit QuadDoc(const std::string& material) {
    pos = d.floats({-1, -1, 0, 1, -1, 0, -1, 1, 0, 1, 1, 0}, "VEC3");
    if (!material.empty()) d.add(d.materials, material);
    d.add(d.cameras, R"({"type":"orthographic","orthographic":{"xmag":0.9,"ymag":0.9,"znear":0.01,"zfar":10}})");
  }
  // Finishes the document: the mesh with `extra_attributes`, two nodes.
  std::string write(TempDir& dir, const std::string& extra_attributes, const std::string& name = "q.gltf",
                    const std::string& primitive_extra = "") {
    const int idx = d.indices_u32({0, 1, 2, 2, 1, 3});
    d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + extra_attributes +
                        "},\"indices\":" + std::to_string(idx) + (d.materials.empty() ? "" : ",\"material\":0") +
                        primitive_extra + "}]}");
    d.add(d.nodes, "{\"mesh\":0}");
    d.add(d.nodes, "{\"camera\":0,\"translation\":[0,0,2]}");
    d.scenes = {"{\"nodes\":[0,1]}"};
    gltf_test::write_file(dir.path / name, d.json());
    return dir.file(name);
  }
};

const char* kWhiteLambert = R"({"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0},
    "extensions":{"KHR_materials_specular":{"specularFactor":0}}})";

render_test::Rendered render_file(const std::string& path, int spp = 4, uint64_t seed = 7) {
  const scene::Scene sc = scene::load_gltf(path);
  return render_test::render_scene(sc, render_test::settings_with_variance(8, 8, spp, seed));
}

// Every pixel's channel c within tol(x, y, c) of expect(x, y, c).
template <class Expect, class Tol>
int count_off(const render_test::Rendered& r, Expect expect, Tol tol) {
  int bad = 0;
  for (int y = 0; y < r.h(); ++y)
    for (int x = 0; x < r.w(); ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = r.value(x, y, c), e = expect(x, y, c), t = tol(x, y, c);
        if (!(std::abs(v - e) <= t) && bad++ < 6)
          ADD_FAILURE() << "pixel (" << x << ", " << y << ") channel " << c << " = " << v << ", expected " << e
                        << " +- " << t;
      }
  return bad;
}

int count_off_const(const render_test::Rendered& r, Spectrum expect, float tol = 1e-5f) {
  return count_off(r, [&](int, int, int c) { return expect[c]; }, [&](int, int, int) { return tol; });
}

// =============================================================================
// COLOR_0
// =============================================================================
TEST(VertexColors, EveryComponentTypeLoads) {
  TempDir dir;
  struct Case {
    const char* what;
    int type;
    const char* vec;
    bool normalized;
    std::string bytes;
    Vec4 v1;  // the expected second vertex
  };
  const std::vector<Case> cases = {
      {"float VEC3", gltf_test::kFloat, "VEC3", false,
       gltf_test::bytes_of(std::vector<float>{1, 0, 0, 0.25f, 0.5f, 0.75f, 0, 0, 1, 1, 1, 1}), {0.25f, 0.5f, 0.75f, 1}},
      {"float VEC4", gltf_test::kFloat, "VEC4", false,
       gltf_test::bytes_of(std::vector<float>{1, 0, 0, 1, 0.25f, 0.5f, 0.75f, 0.5f, 0, 0, 1, 1, 1, 1, 1, 1}),
       {0.25f, 0.5f, 0.75f, 0.5f}},
      {"unsigned byte VEC4", gltf_test::kUByte, "VEC4", true,
       gltf_test::bytes_of(std::vector<uint8_t>{255, 0, 0, 255, 51, 102, 153, 204, 0, 0, 255, 255, 255, 255, 255, 255}),
       {0.2f, 0.4f, 0.6f, 0.8f}},
      {"unsigned byte VEC3", gltf_test::kUByte, "VEC3", true,
       gltf_test::bytes_of(std::vector<uint8_t>{255, 0, 0, 51, 102, 153, 0, 0, 255, 255, 255, 255}),
       {0.2f, 0.4f, 0.6f, 1.0f}},
      {"unsigned short VEC3", gltf_test::kUShort, "VEC3", true,
       gltf_test::bytes_of(std::vector<uint16_t>{65535, 0, 0, 13107, 26214, 39321, 0, 0, 65535, 65535, 65535, 65535}),
       {0.2f, 0.4f, 0.6f, 1.0f}},
      {"unsigned short VEC4", gltf_test::kUShort, "VEC4", true,
       gltf_test::bytes_of(std::vector<uint16_t>{65535, 0, 0, 65535, 13107, 26214, 39321, 52428, 0, 0, 65535, 65535,
                                                 65535, 65535, 65535, 65535}),
       {0.2f, 0.4f, 0.6f, 0.8f}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    QuadDoc q(kWhiteLambert);
    const int col = q.d.accessor(q.d.view(c.bytes), c.type, 4, c.vec, 0, c.normalized);
    const scene::Scene sc = scene::load_gltf(q.write(dir, ",\"COLOR_0\":" + std::to_string(col)));
    const auto& colors = sc.meshes.at(0).primitives.at(0).colors;
    ASSERT_EQ(colors.size(), 4u);
    EXPECT_EQ(colors[0], Vec4(1, 0, 0, 1));
    // Normalised integers: c / 255 or c / 65535 exactly as float division.
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(colors[1][k], c.v1[k], 1e-6f) << "component " << k;
    EXPECT_EQ(colors[3], Vec4(1.0f));
  }
  // Without COLOR_0: no colours (which means white).
  QuadDoc q(kWhiteLambert);
  EXPECT_TRUE(scene::load_gltf(q.write(dir, "")).meshes[0].primitives[0].colors.empty());
}

TEST(VertexColors, WrongTypesAreRefusedNamingTheAccessor) {
  TempDir dir;
  {  // integers must be normalized
    QuadDoc q(kWhiteLambert);
    const int col = q.d.accessor(q.d.view(std::string(16, '\1')), gltf_test::kUByte, 4, "VEC4");
    const std::string m = error_of(q.write(dir, ",\"COLOR_0\":" + std::to_string(col), "a.gltf"));
    EXPECT_NE(m.find("a.gltf: accessor 1 (COLOR_0 of mesh 0 primitive 0): must be FLOAT, or UNSIGNED_BYTE"),
              std::string::npos) << m;
  }
  {  // VEC2 is no colour
    QuadDoc q(kWhiteLambert);
    const int col = q.d.floats({1, 0, 1, 0, 1, 0, 1, 0}, "VEC2");
    const std::string m = error_of(q.write(dir, ",\"COLOR_0\":" + std::to_string(col), "b.gltf"));
    EXPECT_NE(m.find("(COLOR_0 of mesh 0 primitive 0): must be VEC3 or VEC4 (got VEC2)"), std::string::npos) << m;
  }
  {  // signed bytes are not a colour type
    QuadDoc q(kWhiteLambert);
    const int col = q.d.accessor(q.d.view(std::string(12, '\1')), gltf_test::kByte, 4, "VEC3", 0, true);
    const std::string m = error_of(q.write(dir, ",\"COLOR_0\":" + std::to_string(col), "c.gltf"));
    EXPECT_NE(m.find("(got BYTE, normalized)"), std::string::npos) << m;
  }
  {  // one colour per vertex
    QuadDoc q(kWhiteLambert);
    const int col = q.d.floats({1, 0, 0, 1, 0, 0, 1, 0, 0}, "VEC3");
    const std::string m = error_of(q.write(dir, ",\"COLOR_0\":" + std::to_string(col), "d.gltf"));
    EXPECT_NE(m.find("COLOR_0 has 3 elements but POSITION has 4"), std::string::npos) << m;
  }
}

// A white Lambert quad with red vertices renders red, exactly: rho = white
// x COLOR_0 = (1, 0, 0), through the uniform-sky Lambert kernel (which reads
// the vertex colour in LambertBsdf).
TEST(VertexColors, RedVerticesOnAWhiteMaterialRenderRed) {
  TempDir dir;
  QuadDoc q(kWhiteLambert);
  // All four vertices (255, 0, 0, 255), normalised unsigned bytes.
  std::vector<uint8_t> red;
  for (int k = 0; k < 4; ++k) red.insert(red.end(), {255, 0, 0, 255});
  const int col = q.d.accessor(q.d.view(gltf_test::bytes_of(red)), gltf_test::kUByte, 4, "VEC4", 0, true);
  const render_test::Rendered r = render_file(q.write(dir, ",\"COLOR_0\":" + std::to_string(col)));
  EXPECT_TRUE(r.r.default_light_used);
  EXPECT_EQ(r.r.kernel, render::KernelId::LambertSky);
  EXPECT_EQ(count_off_const(r, Spectrum(1, 0, 0)), 0);
}

// Interpolated at the hit: red on the left edge, blue on the right, so
// rho(x) = (1 - u, 0, u) with u = (x + 1) / 2 the quad's horizontal
// coordinate. The pixel filter averages that linear function over a
// symmetric footprint, whose mean is the value at the pixel centre; the
// sample positions are random, so the tolerance is 5 sigma of the pixel's
// reported standard error (64 samples) plus 1e-5.
TEST(VertexColors, AreInterpolatedAcrossTheTriangle) {
  TempDir dir;
  QuadDoc q(kWhiteLambert);
  const int col = q.d.floats({1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1}, "VEC3");
  const render_test::Rendered r = render_file(q.write(dir, ",\"COLOR_0\":" + std::to_string(col)), 64);
  auto u = [&](int x) { return ((2.0f * (float(x) + 0.5f) / float(r.w()) - 1.0f) * 0.9f + 1.0f) / 2.0f; };
  EXPECT_EQ(count_off(
                r, [&](int x, int, int c) { return c == 0 ? 1.0f - u(x) : c == 2 ? u(x) : 0.0f; },
                [&](int x, int y, int c) { return 5.0f * r.sigma(x, y, c) + 1e-5f; }),
            0);
  // The gradient is really there (not a flat average).
  EXPECT_GT(r.value(0, 4, 0), r.value(7, 4, 0) + 0.5f);
}

// The general path (a glossy dielectric, textured or not, so not the
// Lambert kernels): white x red vertices renders as the red material without
// vertex colours, sample for sample (same seed, same paths: base colours
// equal bit for bit).
TEST(VertexColors, MultiplyTheBaseColourOfAnyCoreMaterial) {
  TempDir dir;
  const std::string white = R"({"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0,
      "roughnessFactor":0.4}})";
  const std::string red = R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1],"metallicFactor":0,
      "roughnessFactor":0.4}})";
  QuadDoc a(white);
  const int col = a.d.floats({1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0}, "VEC3");
  const render_test::Rendered ra = render_file(a.write(dir, ",\"COLOR_0\":" + std::to_string(col), "a.gltf"), 16);
  QuadDoc b(red);
  const render_test::Rendered rb = render_file(b.write(dir, "", "b.gltf"), 16);
  EXPECT_NE(ra.r.kernel, render::KernelId::LambertSky);
  EXPECT_EQ(count_off(
                ra, [&](int x, int y, int c) { return rb.value(x, y, c); }, [](int, int, int) { return 1e-6f; }),
            0);
  // And it is red: R near 1 (the white furnace of the red channel), G and B
  // only the dielectric's specular reflection (E_spec < 0.15).
  EXPECT_NEAR(ra.value(4, 4, 0), 1.0f, 0.05f);
  EXPECT_LT(ra.value(4, 4, 1), 0.15f);
}

// Alpha: COLOR_0's alpha multiplies baseColorFactor.a. MASK with cutoff 0.5:
// vertex alpha 0.25 hides the quad (the sky, 1, shows), 0.75 keeps it. An
// alpha-tested scene runs the general kernel, whose light sampling (MIS)
// is noisy: 5 sigma of each pixel's standard error (64 samples) + 1e-5.
TEST(VertexColors, AlphaMultipliesTheMaterialAlpha) {
  TempDir dir;
  const std::string mask = R"({"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0},
      "alphaMode":"MASK","alphaCutoff":0.5,"extensions":{"KHR_materials_specular":{"specularFactor":0}}})";
  for (float alpha : {0.25f, 0.75f}) {
    SCOPED_TRACE(alpha);
    QuadDoc q(mask);
    std::vector<float> c;
    for (int k = 0; k < 4; ++k) c.insert(c.end(), {1, 0, 0, alpha});
    const int col = q.d.floats(c, "VEC4");
    const render_test::Rendered r = render_file(
        q.write(dir, ",\"COLOR_0\":" + std::to_string(col), "m" + std::to_string(int(alpha * 100)) + ".gltf"), 64);
    const Spectrum expect = alpha < 0.5f ? Spectrum(1.0f) : Spectrum(1, 0, 0);
    EXPECT_EQ(count_off(
                  r, [&](int, int, int c) { return expect[c]; },
                  [&](int x, int y, int c) { return 5.0f * r.sigma(x, y, c) + 1e-5f; }),
              0);
  }
}

}  // namespace

namespace {

const fs::path kSamples = fs::path(ODRAZ_SOURCE_DIR) / ".." / "shared" / "assets" / "gltf";

// The Khronos VertexColorTest: its test row's COLOR_0 (float VEC4, 48
// vertices) reaches the primitive: four vertices each of pure red, green and
// blue (the quads behind the three test checkmarks), all opaque.
TEST(VertexColors, KhronosVertexColorTestCarriesItsColours) {
  const fs::path f = kSamples / "VertexColorTest" / "glTF" / "VertexColorTest.gltf";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f << " (shared assets absent)";
  const scene::Scene sc = scene::load_gltf(f.string());
  size_t colored = 0, red = 0, green = 0, blue = 0;
  for (const scene::Mesh& m : sc.meshes)
    for (const scene::Primitive& p : m.primitives)
      for (const Vec4& c : p.colors) {
        ++colored;
        EXPECT_EQ(c.a, 1.0f);
        red += c == Vec4(1, 0, 0, 1);
        green += c == Vec4(0, 1, 0, 1);
        blue += c == Vec4(0, 0, 1, 1);
      }
  EXPECT_EQ(colored, 48u);
  EXPECT_EQ(red, 4u);
  EXPECT_EQ(green, 4u);
  EXPECT_EQ(blue, 4u);
}

}  // namespace

// =============================================================================
// KHR_materials_unlit
// =============================================================================
namespace {

const char* kUnlit = R"({"pbrMetallicRoughness":{"baseColorFactor":[0.2,0.5,0.8,1]},
    "extensions":{"KHR_materials_unlit":{}}})";

TEST(Unlit, LoadsAsUnlitAndMayBeRequired) {
  TempDir dir;
  QuadDoc q(kUnlit);
  q.d.extensions_used = {"KHR_materials_unlit"};
  q.d.extensions_required = {"KHR_materials_unlit"};
  const scene::Scene sc = scene::load_gltf(q.write(dir, ""));
  ASSERT_EQ(sc.materials.size(), 1u);
  EXPECT_TRUE(sc.materials[0].unlit);
  EXPECT_EQ(sc.materials[0].extensions, std::vector<std::string>{"KHR_materials_unlit"});
}

// The camera sees exactly the base colour: no scattering (the white default
// sky of radiance 1 would make a Lambert surface brighter), whatever the
// kernel; with the default light off as well. Exact up to float rounding.
TEST(Unlit, TheCameraSeesExactlyTheBaseColour) {
  TempDir dir;
  for (bool sky : {true, false}) {
    SCOPED_TRACE(sky);
    QuadDoc q(kUnlit);
    const scene::Scene sc = scene::load_gltf(q.write(dir, "", sky ? "a.gltf" : "b.gltf"));
    render::RenderSettings st = render_test::settings_with_variance(8, 8, 4, 3);
    st.default_light = sky;
    const render_test::Rendered r = render_test::render_scene(sc, st);
    EXPECT_TRUE(r.r.features.unlit);
    EXPECT_EQ(count_off_const(r, Spectrum(0.2f, 0.5f, 0.8f), 1e-6f), 0);
  }
}

// Times COLOR_0: a white unlit quad with red vertices shows (1, 0, 0).
TEST(Unlit, ShowsTheVertexColour) {
  TempDir dir;
  QuadDoc q(R"({"extensions":{"KHR_materials_unlit":{}}})");
  const int col = q.d.floats({1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0}, "VEC3");
  const render_test::Rendered r = render_file(q.write(dir, ",\"COLOR_0\":" + std::to_string(col)));
  EXPECT_EQ(count_off_const(r, Spectrum(1, 0, 0), 1e-6f), 0);
}

// An unlit surface is not a lamp: a scene whose only "emitter" is unlit
// has no light of its own, so the default sky comes on.
TEST(Unlit, IsNotCountedAsALight) {
  TempDir dir;
  QuadDoc q(kUnlit);
  const render_test::Rendered r = render_file(q.write(dir, ""));
  EXPECT_TRUE(r.r.default_light_used);
}

TEST(Unlit, KhronosUnlitTestLoadsUnlit) {
  const fs::path f = kSamples / "UnlitTest" / "glTF" / "UnlitTest.gltf";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f << " (shared assets absent)";
  const scene::Scene sc = scene::load_gltf(f.string());
  ASSERT_FALSE(sc.materials.empty());
  for (const scene::Material& m : sc.materials) EXPECT_TRUE(m.unlit) << m.name;
}

}  // namespace

// =============================================================================
// doubleSided (docs/scene-format.md, "One-sided and double-sided surfaces")
// =============================================================================
namespace {

// The quad seen from behind: camera at z = -2 looking towards +z.
std::string from_behind(QuadDoc& q, TempDir& dir, const std::string& name, const std::string& node_extra = "") {
  const int idx = q.d.indices_u32({0, 1, 2, 2, 1, 3});
  q.d.add(q.d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(q.pos) +
                          "},\"indices\":" + std::to_string(idx) + ",\"material\":0}]}");
  q.d.add(q.d.nodes, "{\"mesh\":0" + node_extra + "}");
  q.d.add(q.d.nodes, R"({"camera":0,"translation":[0,0,-2],"rotation":[0,1,0,0]})");
  q.d.scenes = {"{\"nodes\":[0,1]}"};
  gltf_test::write_file(dir.path / name, q.d.json());
  return dir.file(name);
}

// A one-sided (doubleSided false) Lambert quad still scatters from its back,
// as in Cycles: under the white sky it renders its albedo, 0.5, exactly.
TEST(DoubleSided, OneSidedSurfacesScatterFromBothSides) {
  TempDir dir;
  QuadDoc q(R"({"pbrMetallicRoughness":{"baseColorFactor":[0.5,0.5,0.5,1],"metallicFactor":0},
      "extensions":{"KHR_materials_specular":{"specularFactor":0}}})");
  const render_test::Rendered r = render_file(from_behind(q, dir, "back.gltf"));
  EXPECT_EQ(count_off_const(r, Spectrum(0.5f)), 0);
}

// Emission is one-sided unless doubleSided: an emissive
// quad (radiance 2, black base colour so nothing else shows) seen from
// behind is black one-sided, 2 double-sided; a mirrored node (scale -1 in
// x) flips the winding and glTF flips the front face with it, so the same
// holds. No light but the quad and no default sky: the values are exact.
TEST(DoubleSided, EmissionIsOneSidedUnlessDoubleSidedAlsoUnderAMirror) {
  TempDir dir;
  for (bool two : {false, true})
    for (bool mirror : {false, true}) {
      SCOPED_TRACE(std::to_string(two) + std::to_string(mirror));
      QuadDoc q(std::string(R"({"pbrMetallicRoughness":{"baseColorFactor":[0,0,0,1],"metallicFactor":0},
          "emissiveFactor":[1,1,1],"extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":2}},)") +
                "\"doubleSided\":" + (two ? "true" : "false") + "}");
      const std::string f = from_behind(q, dir, "e" + std::to_string(two) + std::to_string(mirror) + ".gltf",
                                        mirror ? ",\"scale\":[-1,1,1]" : "");
      const scene::Scene sc = scene::load_gltf(f);
      render::RenderSettings st = render_test::settings_with_variance(8, 8, 4, 5);
      st.default_light = false;
      const render_test::Rendered r = render_test::render_scene(sc, st);
      // The black base colour still has a specular layer; nothing lights it but itself.
      EXPECT_EQ(count_off_const(r, Spectrum(two ? 2.0f : 0.0f), 1e-5f), 0);
    }
}

TEST(DoubleSided, KhronosNegativeScaleAndTextureSettingsTestsRender) {
  for (const char* name : {"NegativeScaleTest", "TextureSettingsTest"}) {
    const fs::path f = kSamples / name / "glTF" / (std::string(name) + ".gltf");
    if (!fs::exists(f)) GTEST_SKIP() << "no " << f << " (not among the shared assets)";
    const scene::Scene sc = scene::load_gltf(f.string());
    bool mirrored = false, one_sided = false, two_sided = false;
    for (const scene::Instance& i : sc.instances) mirrored |= glm::determinant(glm::mat3(i.object_to_world)) < 0.0f;
    for (const scene::Material& m : sc.materials) (m.double_sided ? two_sided : one_sided) = true;
    if (std::string(name) == "NegativeScaleTest") EXPECT_TRUE(mirrored);
    else EXPECT_TRUE(one_sided && two_sided);
    const render_test::Rendered r = render_test::render_scene(sc, render_test::settings_with_variance(16, 16, 2, 1));
    for (float v : r.r.image.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
  }
}

}  // namespace

// =============================================================================
// KHR_materials_pbrSpecularGlossiness
// =============================================================================
namespace {

std::string spec_gloss(const std::string& diffuse, const std::string& specular, float gloss,
                       const std::string& more = "") {
  return R"({"extensions":{"KHR_materials_pbrSpecularGlossiness":{"diffuseFactor":)" + diffuse +
         R"(,"specularFactor":)" + specular + ",\"glossinessFactor\":" + std::to_string(gloss) + more + "}}}";
}

// Khronos' conversion (convert-between-workflows): a dielectric's F0 of 0.04
// gives metallic 0 and base = diffuse; a black diffuse with a bright
// specular gives metallic 1 and base = specular. Tolerance: float rounding
// of the quadratic's root (1e-5).
TEST(SpecularGlossiness, ConvertsAsKhronosDoes) {
  TempDir dir;
  {
    QuadDoc q(spec_gloss("[0.5,0.3,0.2,0.75]", "[0.04,0.04,0.04]", 0.6f));
    const scene::Material m = scene::load_gltf(q.write(dir, "", "d.gltf")).materials.at(0);
    EXPECT_EQ(m.metallic, 0.0f);
    EXPECT_NEAR(m.base_color.r, 0.5f, 1e-6f);
    EXPECT_NEAR(m.base_color.g, 0.3f, 1e-6f);
    EXPECT_NEAR(m.base_color.b, 0.2f, 1e-6f);
    EXPECT_NEAR(m.roughness, 0.4f, 1e-6f);
    EXPECT_EQ(m.alpha, 0.75f);
  }
  {
    QuadDoc q(spec_gloss("[0,0,0,1]", "[0.9,0.6,0.3]", 0.8f));
    const scene::Material m = scene::load_gltf(q.write(dir, "", "m.gltf")).materials.at(0);
    EXPECT_NEAR(m.metallic, 1.0f, 1e-5f);
    EXPECT_NEAR(m.base_color.r, 0.9f, 1e-5f);
    EXPECT_NEAR(m.base_color.g, 0.6f, 1e-5f);
    EXPECT_NEAR(m.base_color.b, 0.3f, 1e-5f);
    EXPECT_NEAR(m.roughness, 0.2f, 1e-6f);
  }
  {  // In between: the quadratic's root. diffuse 0.5 grey, specular 0.3 grey:
     // P(d) = 0.5, P(s) = 0.3, b = 0.5 x 0.7 / 0.96 + 0.3 - 0.08, c = -0.26.
    QuadDoc q(spec_gloss("[0.5,0.5,0.5,1]", "[0.3,0.3,0.3]", 1.0f));
    const scene::Material m = scene::load_gltf(q.write(dir, "", "x.gltf")).materials.at(0);
    const double b = 0.5 * 0.7 / 0.96 + 0.3 - 0.08, c = 0.04 - 0.3;
    const double metal = (-b + std::sqrt(b * b - 4 * 0.04 * c)) / (2 * 0.04);
    EXPECT_NEAR(m.metallic, metal, 1e-5);
    const double base = (0.5 * 0.7 / 0.96 / (1 - metal)) * (1 - metal * metal) + (0.3 - 0.04 * (1 - metal)) / metal * metal * metal;
    EXPECT_NEAR(m.base_color.r, base, 1e-5);
  }
}

// A spec-gloss material equal to a known metal/rough one renders the same,
// sample for sample (same seed; the converted parameters are equal to 1e-6,
// so the images agree to 1e-4 of their values).
TEST(SpecularGlossiness, RendersAsTheEquivalentMetalRoughMaterial) {
  TempDir dir;
  struct Pair {
    std::string sg, mr;
  };
  const std::vector<Pair> pairs = {
      {spec_gloss("[0.5,0.3,0.2,1]", "[0.04,0.04,0.04]", 0.6f),
       R"({"pbrMetallicRoughness":{"baseColorFactor":[0.5,0.3,0.2,1],"metallicFactor":0,"roughnessFactor":0.4}})"},
      {spec_gloss("[0,0,0,1]", "[0.9,0.6,0.3]", 0.7f),
       R"({"pbrMetallicRoughness":{"baseColorFactor":[0.9,0.6,0.3,1],"metallicFactor":1,"roughnessFactor":0.3}})"},
  };
  int k = 0;
  for (const Pair& p : pairs) {
    SCOPED_TRACE(k);
    QuadDoc a(p.sg), b(p.mr);
    const render_test::Rendered ra = render_file(a.write(dir, "", "sg" + std::to_string(k) + ".gltf"), 16);
    const render_test::Rendered rb = render_file(b.write(dir, "", "mr" + std::to_string(k) + ".gltf"), 16);
    EXPECT_EQ(count_off(
                  ra, [&](int x, int y, int c) { return rb.value(x, y, c); },
                  [&](int x, int y, int c) { return 1e-4f * rb.value(x, y, c) + 1e-6f; }),
              0);
    ++k;
  }
}

// specularGlossinessTexture: its alpha is the glossiness, baked into a
// metallic-roughness image with G = 1 - glossinessFactor x A (exact; the
// 8-bit A is 128 / 255).
TEST(SpecularGlossiness, GlossinessTextureBecomesRoughness) {
  TempDir dir;
  gltf_test::write_file(dir.path / "sg.png", gltf_test::png(1, 1, 4, {10, 10, 10, 128}));
  QuadDoc q(spec_gloss("[0.5,0.5,0.5,1]", "[0.04,0.04,0.04]", 0.5f, R"(,"specularGlossinessTexture":{"index":0})"));
  q.d.add(q.d.images, "{\"uri\":\"sg.png\"}");
  q.d.add(q.d.textures, "{\"source\":0}");
  const scene::Scene sc = scene::load_gltf(q.write(dir, ""));
  const scene::Material& m = sc.materials.at(0);
  ASSERT_TRUE(m.metallic_roughness_texture.valid());
  const scene::Image& img = sc.images.at(size_t(m.metallic_roughness_texture.image));
  EXPECT_NEAR(img.texels[1], 1.0f - 0.5f * 128.0f / 255.0f, 1e-6f);
  EXPECT_EQ(img.texels[2], 1.0f);
  EXPECT_EQ(m.roughness, 1.0f);
  EXPECT_EQ(sc.warnings.size(), 1u);
}

}  // namespace

// =============================================================================
// KHR_materials_variants
// =============================================================================
namespace {

// The quad with material 0 (white Lambert) and, in variant "red", material 1
// (red Lambert); variant "blue" maps material 2.
std::string variants_file(TempDir& dir) {
  QuadDoc q(kWhiteLambert);
  q.d.add(q.d.materials, R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1],"metallicFactor":0},
      "extensions":{"KHR_materials_specular":{"specularFactor":0}}})");
  q.d.add(q.d.materials, R"({"pbrMetallicRoughness":{"baseColorFactor":[0,0,1,1],"metallicFactor":0},
      "extensions":{"KHR_materials_specular":{"specularFactor":0}}})");
  q.d.root_extensions = R"("KHR_materials_variants":{"variants":[{"name":"red"},{"name":"blue"}]})";
  q.d.extensions_used = {"KHR_materials_variants"};
  return q.write(dir, "", "v.gltf",
                 R"(,"extensions":{"KHR_materials_variants":{"mappings":[{"material":1,"variants":[0]},)"
                 R"({"material":2,"variants":[1]}]}})");
}

TEST(Variants, NamesAreListedAndAVariantSwapsTheMaterials) {
  TempDir dir;
  const std::string f = variants_file(dir);
  const scene::Scene plain = scene::load_gltf(f);
  EXPECT_EQ(plain.variants, (std::vector<std::string>{"red", "blue"}));
  EXPECT_EQ(plain.variant, -1);
  EXPECT_EQ(plain.materials.at(size_t(plain.meshes[0].primitives[0].material)).base_color, Spectrum(1.0f));
  for (const auto& [name, colour] : std::vector<std::pair<std::string, Spectrum>>{{"red", {1, 0, 0}}, {"blue", {0, 0, 1}}}) {
    SCOPED_TRACE(name);
    scene::LoadOptions opt;
    opt.variant = name;
    const scene::Scene sc = scene::load_gltf(f, opt);
    EXPECT_EQ(sc.variants[size_t(sc.variant)], name);
    // Rendered under the default sky: exactly the variant's albedo.
    const render_test::Rendered r = render_test::render_scene(sc, render_test::settings_with_variance(8, 8, 4, 2));
    EXPECT_EQ(count_off_const(r, colour), 0);
  }
}

TEST(Variants, AnUnknownNameIsRefusedNamingIt) {
  TempDir dir;
  scene::LoadOptions opt;
  opt.variant = "green";
  std::string m;
  try {
    scene::load_gltf(variants_file(dir), opt);
  } catch (const InputError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("v.gltf: --variant \"green\": no such variant (the file has \"red\", \"blue\")"), std::string::npos)
      << m;
  QuadDoc q(kWhiteLambert);
  try {
    m.clear();
    scene::load_gltf(q.write(dir, "", "none.gltf"), opt);
  } catch (const InputError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("--variant \"green\": the file defines no KHR_materials_variants"), std::string::npos) << m;
}

TEST(Variants, KhronosMaterialsVariantsShoe) {
  const fs::path f = kSamples / "MaterialsVariantsShoe" / "glTF" / "MaterialsVariantsShoe.gltf";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f << " (shared assets absent)";
  const scene::Scene plain = scene::load_gltf(f.string());
  ASSERT_EQ(plain.variants.size(), 3u);
  // Its three materials share a name and differ in their textures: each
  // variant loads other images (Scene::content_hash covers the texels).
  std::set<uint64_t> hashes;
  for (const std::string& v : plain.variants) {
    scene::LoadOptions opt;
    opt.variant = v;
    hashes.insert(scene::load_gltf(f.string(), opt).content_hash());
  }
  EXPECT_EQ(hashes.size(), 3u);
}

}  // namespace
