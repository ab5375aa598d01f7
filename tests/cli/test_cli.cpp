// tests/cli/test_cli.cpp: end-to-end tests of the `odraz` binary: each test
// runs it as a child process (cli_runner.h: fork + execv, timeout, captured
// stdout/stderr and exit code) in a fresh temporary folder, on tiny glTF
// scenes written here (a floor plane, a sphere, a point light and a camera),
// and checks exit codes, messages, the files written and their contents.
// Renders are tiny (32 x 24 pixels, a few spp) so the whole binary runs in
// well under a minute.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "common/error.h"
#include "image/image_io.h"
#include "odraz/io/merl.h"
#include "render/gltf_test_util.h"
#include "render/merge.h"
#include "render/procedural.h"
#include "render/renderer.h"

namespace {

namespace fs = std::filesystem;
using cli_test::lines_of;
using cli_test::run_odraz;
using cli_test::RunOptions;
using cli_test::RunResult;
using gltf_test::Doc;
using gltf_test::TempDir;

// ---- the test scene -------------------------------------------------------------

struct SceneSpec {
  float aspect = 4.0f / 3.0f;       // the camera's aspectRatio (<= 0: none given)
  std::string camera_name = "main";
  std::string lobe = "ward";        // the sphere's ODRAZ_materials_bsdf lobe
  bool points = false;              // add a mesh with a POINTS primitive
  bool light = true;                // the point light (false: no light of any kind)
};

constexpr int kSphereSlices = 16, kSphereStacks = 8;
// 2 floor triangles + the sphere's: 2 polar fans + 2 per quad of the inner bands.
constexpr int kTriangles = 2 + 2 * kSphereSlices + 2 * kSphereSlices * (kSphereStacks - 2);

// An 8 x 8 floor (y = 0, facing up: the lower half of the frame), a unit sphere standing on it, a point
// light above and in front, and a perspective camera looking down -z at them.
std::string scene_json(const SceneSpec& spec = {}) {
  Doc d;
  d.add(d.materials,
        R"({"name":"floor","pbrMetallicRoughness":{"baseColorFactor":[0.6,0.6,0.6,1],"metallicFactor":0,)"
        R"("roughnessFactor":1}})");
  d.add(d.materials, R"({"name":"ball","pbrMetallicRoughness":{"baseColorFactor":[0.7,0.3,0.2,1]},)"
                     R"("extensions":{"ODRAZ_materials_bsdf":{"lobe":")" +
                         spec.lobe + R"(","alpha":0.2,"rho_d":[0.5,0.2,0.1],"rho_s":[0.3,0.3,0.3]}}})");
  d.triangle_mesh({-4, 0, 4, 4, 0, 4, 4, 0, -4, -4, 0, -4}, {0, 1, 2, 0, 2, 3}, 0, "floor");
  const odraz::scene::Primitive ball =
      odraz::render::procedural::sphere({0.0f, 1.0f, 0.0f}, 1.0f, 1, kSphereSlices, kSphereStacks);
  std::vector<float> pos;
  for (const auto& p : ball.positions) pos.insert(pos.end(), {p.x, p.y, p.z});
  d.triangle_mesh(pos, ball.indices, 1, "ball");
  d.add(d.lights, R"({"name":"bulb","type":"point","color":[1,0.9,0.8],"intensity":40980})");  // 60 W/sr x 683 lm/W
  std::string cam = R"({"name":")" + spec.camera_name + R"(","type":"perspective","perspective":{"yfov":0.7,)";
  if (spec.aspect > 0.0f) cam += "\"aspectRatio\":" + std::to_string(spec.aspect) + ",";
  cam += "\"znear\":0.01}}";
  d.add(d.cameras, cam);
  d.add(d.nodes, R"({"name":"floor","mesh":0})");
  d.add(d.nodes, R"({"name":"ball","mesh":1})");
  if (spec.light)
    d.add(d.nodes, R"({"name":"bulb","translation":[1.5,4,3],"extensions":{"KHR_lights_punctual":{"light":0}}})");
  else
    d.add(d.nodes, R"({"name":"no-bulb"})");
  d.add(d.nodes, R"({"name":"eye","translation":[0,1.2,5.5],"camera":0})");
  std::string nodes = "0,1,2,3";
  if (spec.points) {
    const int acc = d.floats({0, 0, 0, 1, 1, 1}, "VEC3");
    d.add(d.meshes, R"({"name":"dust","primitives":[{"attributes":{"POSITION":)" + std::to_string(acc) +
                        R"(},"mode":0}]})");
    d.add(d.nodes, R"({"name":"dust","mesh":2})");
    nodes += ",4";
  }
  d.scenes = {"{\"nodes\":[" + nodes + "]}"};
  d.extensions_used = {"KHR_lights_punctual", "ODRAZ_materials_bsdf"};
  return d.json();
}

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// The names of the entries of a folder.
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Fixture: a fresh temporary folder holding scene.gltf.
class Cli : public ::testing::Test {
 protected:
  TempDir dir;
  std::string scene;  // absolute path of scene.gltf
  void SetUp() override {
    ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
    scene = write_scene("scene.gltf");
  }
  std::string write_scene(const std::string& name, const SceneSpec& spec = {}) {
    const std::string p = dir.file(name);
    gltf_test::write_file(p, scene_json(spec));
    return p;
  }
  // `odraz` with the temporary folder as the working directory.
  RunResult run(const std::vector<std::string>& args, RunOptions opt = {}) {
    if (opt.cwd.empty()) opt.cwd = dir.path.string();
    return run_odraz(args, opt);
  }
};

// The small, fast render settings every render test starts from.
std::vector<std::string> small(std::vector<std::string> args) {
  for (const char* a : {"--width", "32", "--height", "24", "--spp", "4", "--seed", "7"}) args.push_back(a);
  return args;
}

template <class T>
const T* attr(const odraz::image::Attributes& a, const std::string& key) {
  const auto it = a.find(key);
  return it == a.end() ? nullptr : std::get_if<T>(&it->second);
}

int channel_index(const odraz::image::FloatImage& img, const std::string& name) {
  for (int c = 0; c < img.channels(); ++c)
    if (img.channel_names[size_t(c)] == name) return c;
  return -1;
}

// ---- a good render ----------------------------------------------------------------

TEST_F(Cli, RenderWritesExrWithAovsAttributesPreviewAndSummary) {
  const std::string out = dir.file("out.exr"), png = dir.file("out.png");
  const RunResult r = run(small({"render", scene, "-o", out, "--aov", "albedo,normal,depth,variance", "--preview", png}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(r.out.empty()) << r.describe();

  odraz::image::Attributes a;
  const odraz::image::FloatImage img = odraz::image::read_image(out, &a);
  EXPECT_EQ(img.width, 32);
  EXPECT_EQ(img.height, 24);
  std::vector<std::string> want = {"R",        "G",        "B",        "albedo.R",   "albedo.G",
                                   "albedo.B", "normal.X", "normal.Y", "normal.Z",   "depth.Z",
                                   "variance.R", "variance.G", "variance.B"};
  want.insert(want.end(), odraz::render::kMergeChannels.begin(), odraz::render::kMergeChannels.end());
  ASSERT_EQ(img.channels(), int(want.size()));
  std::vector<int> idx;
  for (const auto& name : want) {
    idx.push_back(channel_index(img, name));
    EXPECT_GE(idx.back(), 0) << "channel " << name << " missing";
  }
  if (::testing::Test::HasFailure()) return;

  // Every value finite; radiance, albedo, depth, variance >= 0; normals unit
  // length (or 0 where the ray escaped); albedo <= 1.
  double sum_rgb = 0.0;
  int hits = 0;
  const int nc = img.channels();
  for (int p = 0; p < img.width * img.height; ++p) {
    const float* px = &img.pixels[size_t(p) * size_t(nc)];
    auto v = [&](int k) { return px[idx[size_t(k)]]; };
    for (int k = 0; k < nc; ++k) ASSERT_TRUE(std::isfinite(px[k])) << "pixel " << p << " channel " << k;
    for (int k : {0, 1, 2, 3, 4, 5, 9, 10, 11, 12}) ASSERT_GE(v(k), 0.0f) << "pixel " << p << " " << want[size_t(k)];
    for (int k : {3, 4, 5}) EXPECT_LE(v(k), 1.0f + 1e-5f) << "pixel " << p << " " << want[size_t(k)];
    // The normal AOV is the mean over the pixel's samples (an escaped one
    // counts 0): length <= 1, and exactly 1 where all 4 samples hit one flat
    // face.
    const float n2 = v(6) * v(6) + v(7) * v(7) + v(8) * v(8);
    EXPECT_LE(n2, 1.0f + 1e-4f) << "pixel " << p;
    if (std::abs(n2 - 1.0f) < 1e-4f) ++hits;
    sum_rgb += v(0) + v(1) + v(2);
  }
  EXPECT_GT(sum_rgb, 0.0) << "the lit scene rendered black";
  // The floor fills the lower half of the frame (the camera looks at the
  // horizon), the faceted sphere a part of the upper half.
  EXPECT_GT(hits, img.width * img.height / 4) << "unit normals on the floor and the sphere's facets";

  // Attributes.
  ASSERT_NE(attr<int>(a, "odraz:spp"), nullptr);
  EXPECT_EQ(*attr<int>(a, "odraz:spp"), 4);
  ASSERT_NE(attr<int>(a, "odraz:partial"), nullptr);
  EXPECT_EQ(*attr<int>(a, "odraz:partial"), 0);
  ASSERT_NE(attr<float>(a, "odraz:renderTimeSeconds"), nullptr);
  const float t = *attr<float>(a, "odraz:renderTimeSeconds");
  EXPECT_TRUE(t >= 0.0f && t <= r.seconds) << t << " s of a run that took " << r.seconds << " s";
  ASSERT_NE(attr<std::string>(a, "odraz:version"), nullptr);
  const RunResult ver = run({"--version"});
  EXPECT_EQ(ver.exit_code, 0);
  EXPECT_EQ(ver.out, "odraz " + *attr<std::string>(a, "odraz:version") + "\n");
  ASSERT_NE(attr<std::string>(a, "odraz:scene"), nullptr);
  EXPECT_EQ(*attr<std::string>(a, "odraz:scene"), scene);
  ASSERT_NE(attr<std::string>(a, "odraz:integrator"), nullptr);
  EXPECT_EQ(*attr<std::string>(a, "odraz:integrator"), "path");
  ASSERT_NE(attr<std::string>(a, "odraz:camera"), nullptr);
  EXPECT_EQ(*attr<std::string>(a, "odraz:camera"), "main");
  ASSERT_NE(attr<float>(a, "odraz:relativeRmseEstimate"), nullptr);
  const float rmse4 = *attr<float>(a, "odraz:relativeRmseEstimate");
  // Plausible: a noisy 4 spp image has a clearly non-zero error, and far
  // less than 10x its mean.
  EXPECT_TRUE(rmse4 > 1e-3f && rmse4 < 10.0f) << rmse4;

  // The preview: an 8-bit RGB PNG of the same size.
  const odraz::image::FloatImage prev = odraz::image::read_image(png);
  EXPECT_EQ(prev.width, 32);
  EXPECT_EQ(prev.height, 24);
  EXPECT_GE(prev.channels(), 3);

  // Summary on stderr: the written files, size, spp, the time split and the ray rate.
  const std::regex summary(
      R"(odraz render: wrote .*out\.exr and .*out\.png: 32x24, 4 spp; load [0-9.]+s, BVH [0-9.]+s, )"
      R"(setup [0-9.]+s, render [0-9.]+s; [0-9.]+ Mrays/s; estimated relative RMSE [0-9.e+-]+)");
  bool found = false;
  for (const auto& line : lines_of(r.err)) found = found || std::regex_search(line, summary);
  EXPECT_TRUE(found) << r.describe();
  // No temporary files left behind.
  for (const auto& name : entries(dir.path)) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;

  // 16 spp: the estimated error falls as 1/sqrt(spp), i.e. by about 2 (the
  // per-pixel variance estimates of 768 pixels x 3 channels average out, so
  // the ratio is well within [1.4, 2.8]).
  const std::string out16 = dir.file("out16.exr");
  const RunResult r16 =
      run({"render", scene, "-o", out16, "--quiet", "--width", "32", "--height", "24", "--spp", "16", "--seed", "7"});
  ASSERT_EQ(r16.exit_code, 0) << r16.describe();
  odraz::image::Attributes a16;
  odraz::image::read_image(out16, &a16);
  ASSERT_NE(attr<float>(a16, "odraz:relativeRmseEstimate"), nullptr);
  const float rmse16 = *attr<float>(a16, "odraz:relativeRmseEstimate");
  EXPECT_EQ(*attr<int>(a16, "odraz:spp"), 16);
  EXPECT_GT(rmse4 / rmse16, 1.4f) << rmse4 << " vs " << rmse16;
  EXPECT_LT(rmse4 / rmse16, 2.8f) << rmse4 << " vs " << rmse16;
}

// R, G, B and the merge channels (render/merge.h), nothing else.
TEST_F(Cli, RenderWithoutAovsHasOnlyRgbAndTheMergeChannels) {
  const std::string out = dir.file("plain.exr");
  const RunResult r = run(small({"render", scene, "-o", out, "--quiet"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const odraz::image::FloatImage img = odraz::image::read_image(out);
  std::set<std::string> want = {"R", "G", "B"};
  want.insert(odraz::render::kMergeChannels.begin(), odraz::render::kMergeChannels.end());
  EXPECT_EQ(std::set<std::string>(img.channel_names.begin(), img.channel_names.end()), want);
}

// --spectral forces spectral transport (odraz:transport says which ran); the
// scene has no dispersive material, so without the flag it is RGB, and both
// images are finite and not black.
TEST_F(Cli, SpectralFlagSelectsTheTransport) {
  for (bool spectral : {false, true}) {
    const std::string out = dir.file(spectral ? "spectral.exr" : "rgb.exr");
    std::vector<std::string> args = small({"render", scene, "-o", out, "--quiet"});
    if (spectral) args.push_back("--spectral");
    const RunResult r = run(args);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    odraz::image::Attributes a;
    const odraz::image::FloatImage img = odraz::image::read_image(out, &a);
    ASSERT_NE(attr<std::string>(a, "odraz:transport"), nullptr);
    EXPECT_EQ(*attr<std::string>(a, "odraz:transport"), spectral ? "spectral" : "rgb");
    double sum = 0.0;
    for (float v : img.pixels) {
      ASSERT_TRUE(std::isfinite(v));
      sum += v;
    }
    EXPECT_GT(sum, 0.0);
  }
}

TEST_F(Cli, QuietPrintsNothing) {
  const RunResult r = run(small({"render", scene, "-o", dir.file("q.exr"), "--quiet"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(fs::exists(dir.file("q.exr")));
}

TEST_F(Cli, DefaultOutputIsSceneStemInCurrentFolder) {
  // The scene in a subfolder; the output lands in the working directory.
  fs::create_directories(dir.path / "scenes");
  const std::string sub = write_scene("scenes/tiny.gltf");
  const RunResult r = run(small({"render", sub, "--quiet"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(fs::exists(dir.path / "tiny.exr"));
  EXPECT_FALSE(fs::exists(dir.path / "scenes" / "tiny.exr"));
  // A relative scene path works the same way.
  const RunResult r2 = run(small({"render", "scenes/tiny.gltf", "--quiet", "--integrator", "albedo"}));
  ASSERT_EQ(r2.exit_code, 0) << r2.describe();
  odraz::image::Attributes a;
  odraz::image::read_image(dir.file("tiny.exr"), &a);
  EXPECT_EQ(*attr<std::string>(a, "odraz:integrator"), "albedo");
}

TEST_F(Cli, ImageSizeFollowsTheCameraAspect) {
  const std::string wide = write_scene("wide.gltf", {.aspect = 2.0f});
  auto size_of = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"render", wide, "-o", dir.file("wide.exr"), "--spp", "1", "--quiet",
                                     "--integrator", "albedo"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    const auto img = odraz::image::read_image(dir.file("wide.exr"));
    return std::pair(img.width, img.height);
  };
  EXPECT_EQ(size_of({}), std::pair(512, 256));
  EXPECT_EQ(size_of({"--height", "50"}), std::pair(100, 50));
  EXPECT_EQ(size_of({"--width", "64"}), std::pair(64, 32));
  EXPECT_EQ(size_of({"--width", "40", "--height", "10"}), std::pair(40, 10));
}

TEST_F(Cli, ThreadCountDoesNotChangeThePixels) {
  const RunResult r1 = run(small({"render", scene, "-o", dir.file("t1.exr"), "--threads", "1", "--quiet"}));
  const RunResult r2 = run(small({"render", scene, "-o", dir.file("t2.exr"), "--threads", "2", "--quiet"}));
  ASSERT_EQ(r1.exit_code, 0) << r1.describe();
  ASSERT_EQ(r2.exit_code, 0) << r2.describe();
  const auto a = odraz::image::read_image(dir.file("t1.exr"));
  const auto b = odraz::image::read_image(dir.file("t2.exr"));
  ASSERT_EQ(a.channel_names, b.channel_names);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0)
      << "--threads 1 and --threads 2 differ";
}

// ---- bad input: exit 2, one line naming the culprit, no file ------------------------

class CliBadInput : public Cli {
 protected:
  // Runs `odraz render args` and checks exit 2, empty stdout, exactly one
  // stderr line containing each of `names`, and that the folder holds only
  // `before` (nothing written, no temporary files).
  void expect_bad(const std::string& what, const std::vector<std::string>& args,
                  const std::vector<std::string>& names) {
    SCOPED_TRACE(what);
    const std::set<std::string> before = entries(dir.path);
    std::vector<std::string> full = {"render"};
    full.insert(full.end(), args.begin(), args.end());
    const RunResult r = run(full);
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_EQ(r.out, "") << r.describe();
    const auto lines = lines_of(r.err);
    EXPECT_EQ(lines.size(), 1u) << r.describe();
    for (const auto& n : names) EXPECT_NE(r.err.find(n), std::string::npos) << "should name '" << n << "'\n" << r.describe();
    EXPECT_EQ(entries(dir.path), before) << r.describe();
  }
};

TEST_F(CliBadInput, EachBadInputIsExit2WithOneLineAndNoOutput) {
  const std::string out = dir.file("out.exr");
  expect_bad("missing scene", small({dir.file("nope.gltf"), "-o", out}), {"nope.gltf", "no such file"});
  gltf_test::write_file(dir.file("broken.gltf"), "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":");
  expect_bad("malformed JSON", small({dir.file("broken.gltf"), "-o", out}), {"broken.gltf"});
  expect_bad("unknown option", small({scene, "-o", out, "--bogus", "1"}), {"--bogus"});
  expect_bad("unknown flag", small({scene, "-o", out, "--fast"}), {"--fast"});
  expect_bad("--spp not a number", {scene, "-o", out, "--spp", "many"}, {"--spp", "many"});
  expect_bad("--spp zero", {scene, "-o", out, "--spp", "0"}, {"--spp", "'0'"});
  expect_bad("--spp trailing junk", {scene, "-o", out, "--spp", "4x"}, {"--spp", "4x"});
  expect_bad("--spp without value", {scene, "-o", out, "--spp"}, {"--spp"});
  expect_bad("--width negative", {scene, "-o", out, "--width", "-5"}, {"--width", "-5"});
  expect_bad("unknown integrator", small({scene, "-o", out, "--integrator", "photon"}), {"--integrator", "photon"});
  expect_bad("unknown camera", small({scene, "-o", out, "--camera", "side"}), {"scene.gltf", "side"});
  expect_bad("camera index out of range", small({scene, "-o", out, "--camera", "3"}), {"scene.gltf", "'3'"});
  expect_bad("missing env map", small({scene, "-o", out, "--env", dir.file("sky.exr")}), {"sky.exr"});
  expect_bad("--env and --sky", small({scene, "-o", out, "--env", dir.file("sky.exr"), "--sky", "1,1,1"}),
             {"--env", "--sky"});
  expect_bad("bad --sky", small({scene, "-o", out, "--sky", "1,2"}), {"--sky"});
  expect_bad("output not .exr", small({scene, "-o", dir.file("out.png")}), {"out.png", ".exr"});
  expect_bad("output is the scene (-o scene.gltf)", small({scene, "-o", scene}), {"scene.gltf"});
  EXPECT_TRUE(read_bytes(scene) == scene_json()) << "the scene file was modified";
  expect_bad("preview not .png", small({scene, "-o", out, "--preview", dir.file("p.jpg")}), {"p.jpg", "--preview"});
  expect_bad("two scenes", small({scene, scene, "-o", out}), {"SCENE"});
  expect_bad("unknown AOV", small({scene, "-o", out, "--aov", "albedo,glow"}), {"--aov", "glow"});
  // A repeated AOV would make duplicate EXR channels (once refused only after the render, exit 1).
  expect_bad("repeated AOV", small({scene, "-o", out, "--aov", "depth,albedo,depth"}), {"--aov", "depth"});
}

TEST_F(CliBadInput, OutputPathEqualToSceneIsRefusedAndSceneKept) {
  // A glTF named .exr: -o pointing at it, and the default output (its stem +
  // .exr in the current folder) being the scene itself.
  const std::string odd = write_scene("odd.exr");
  expect_bad("-o the scene", small({odd, "-o", odd}), {"odd.exr", "overwrite the scene"});
  expect_bad("-o the scene via another spelling", small({odd, "-o", (dir.path / "." / "odd.exr").string()}),
             {"odd.exr", "overwrite the scene"});
  expect_bad("default output is the scene", small({"odd.exr"}), {"odd.exr", "overwrite the scene"});
  EXPECT_TRUE(read_bytes(odd) == scene_json()) << "the scene file was modified";
}

TEST_F(CliBadInput, UnknownLobeAndPointsPrimitive) {
  const std::string out = dir.file("out.exr");
  const std::string lobe = write_scene("lobe.gltf", {.lobe = "glitter"});
  expect_bad("unknown lobe", small({lobe, "-o", out}), {"lobe.gltf", "glitter", "ODRAZ_materials_bsdf"});
  const std::string pts = write_scene("points.gltf", {.points = true});
  expect_bad("points primitive", small({pts, "-o", out}), {"points.gltf", "POINTS"});
}

TEST_F(CliBadInput, ExistingGoodExrIsKeptWhenTheRenderFails) {
  const std::string out = dir.file("keep.exr");
  const RunResult good = run(small({"render", scene, "-o", out, "--quiet"}));
  ASSERT_EQ(good.exit_code, 0) << good.describe();
  const std::string bytes = read_bytes(out);
  ASSERT_FALSE(bytes.empty());
  const std::string lobe = write_scene("lobe.gltf", {.lobe = "glitter"});
  expect_bad("unknown lobe over a good EXR", small({lobe, "-o", out}), {"glitter"});
  expect_bad("bad camera over a good EXR", small({scene, "-o", out, "--camera", "nobody"}), {"nobody"});
  expect_bad("missing env over a good EXR", small({scene, "-o", out, "--env", dir.file("none.hdr")}), {"none.hdr"});
  expect_bad("bad option over a good EXR", {scene, "-o", out, "--spp", "-1"}, {"--spp"});
  EXPECT_TRUE(read_bytes(out) == bytes) << "the previous EXR was replaced";
}

// ---- runtime failures: exit 1 -----------------------------------------------------

TEST_F(Cli, FailingWriteIsExit1AndLeavesNoTemporaryFiles) {
  const std::set<std::string> before = entries(dir.path);
  const std::string out = dir.file("missing/sub/out.exr");
  const RunResult r = run(small({"render", scene, "-o", out}));
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_NE(r.err.find("missing/sub"), std::string::npos) << r.describe();
  // Found before rendering: one line, no progress.
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.describe();
  EXPECT_EQ(entries(dir.path), before) << r.describe();

  // The preview's folder is missing: no EXR written either (once the EXR
  // was written, then the run failed with exit 1).
  const RunResult rp = run(small({"render", scene, "-o", dir.file("p.exr"), "--preview", dir.file("nodir/p.png")}));
  EXPECT_EQ(rp.exit_code, 1) << rp.describe();
  EXPECT_NE(rp.err.find("nodir"), std::string::npos) << rp.describe();
  EXPECT_EQ(lines_of(rp.err).size(), 1u) << rp.describe();
  EXPECT_EQ(entries(dir.path), before) << rp.describe();

  // The output path is a folder: nothing written beside it either.
  fs::create_directories(dir.path / "taken.exr");
  const std::set<std::string> before2 = entries(dir.path);
  const RunResult r2 = run(small({"render", scene, "-o", dir.file("taken.exr"), "--quiet"}));
  EXPECT_EQ(r2.exit_code, 1) << r2.describe();
  EXPECT_NE(r2.err.find("taken.exr"), std::string::npos) << r2.describe();
  EXPECT_EQ(entries(dir.path), before2) << r2.describe();
  EXPECT_TRUE(fs::is_empty(dir.path / "taken.exr"));
}

// ---- Ctrl-C --------------------------------------------------------------------------

// SIGINT (Ctrl-C), SIGTERM and SIGHUP all stop the render the same way.
TEST_F(Cli, StopSignalsWriteAPartialExr) {
  // Far more samples than can finish: the render runs until interrupted. The
  // signal goes 0.7 s after the binary installs its handler for it (the
  // render loop is running then; non-tty progress lines only come every 5 s,
  // too late to wait for). The render stops at the end of the current pass
  // (passes are kept under about a second).
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(strsignal(sig));
    const std::string out = dir.file("partial-" + std::to_string(sig) + ".exr");
    RunOptions opt;
    opt.sigint_after_s = 0.7;
    opt.signal = sig;
    opt.timeout_s = 30.0;
    const RunResult r = run({"render", scene, "-o", out, "--width", "32", "--height", "24", "--spp", "16000000"}, opt);
    ASSERT_TRUE(r.sigint_sent) << r.describe();
    ASSERT_EQ(r.term_signal, 0) << "killed by the signal instead of stopping\n" << r.describe();
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_LT(r.seconds, 10.0) << r.describe();
    odraz::image::Attributes a;
    const auto img = odraz::image::read_image(out, &a);
    EXPECT_EQ(img.width, 32);
    ASSERT_NE(attr<int>(a, "odraz:partial"), nullptr);
    EXPECT_EQ(*attr<int>(a, "odraz:partial"), 1);
    ASSERT_NE(attr<int>(a, "odraz:spp"), nullptr);
    EXPECT_GT(*attr<int>(a, "odraz:spp"), 0);
    EXPECT_LT(*attr<int>(a, "odraz:spp"), 16000000);
    EXPECT_EQ(*attr<int>(a, "odraz:sppRequested"), 16000000);
    EXPECT_NE(r.err.find("partial"), std::string::npos) << r.describe();
    // Finite; >= 0 but in the merge channels (differences: render/merge.h).
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const float v = img.pixels[i];
      const bool signed_channel = img.channel_names[i % size_t(img.channels())].rfind("odraz.", 0) == 0;
      ASSERT_TRUE(std::isfinite(v) && (signed_channel || v >= 0.0f)) << img.channel_names[i % size_t(img.channels())];
    }
  }
}

// ---- odraz info ------------------------------------------------------------------------

TEST_F(Cli, InfoListsTheScene) {
  const RunResult r = run({"info", scene});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const std::string& o = r.out;
  EXPECT_NE(o.find("meshes: 2"), std::string::npos) << o;
  EXPECT_NE(o.find("triangles: " + std::to_string(kTriangles) + " unique, " + std::to_string(kTriangles) +
                   " instanced"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("materials: 2"), std::string::npos) << o;
  EXPECT_NE(o.find("\"floor\": core PBR"), std::string::npos) << o;
  EXPECT_NE(o.find("\"ball\": lobe ward (ODRAZ_materials_bsdf)"), std::string::npos) << o;
  EXPECT_NE(o.find("lights: 1"), std::string::npos) << o;
  EXPECT_NE(o.find("point \"bulb\""), std::string::npos) << o;
  EXPECT_NE(o.find("cameras: 1"), std::string::npos) << o;
  EXPECT_NE(o.find("\"main\": perspective"), std::string::npos) << o;
  EXPECT_EQ(r.err, "") << r.describe();
}

TEST_F(Cli, InfoOfAMissingFileIsExit2) {
  const RunResult r = run({"info", dir.file("absent.gltf")});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.describe();
  EXPECT_NE(r.err.find("absent.gltf"), std::string::npos) << r.describe();
  const RunResult none = run({"info"});
  EXPECT_EQ(none.exit_code, 2) << none.describe();
}

// ---- odraz bsdf ------------------------------------------------------------------------

TEST_F(Cli, BsdfWardCheckPasses) {
  const RunResult r = run({"bsdf", "ward", "--alpha-x", "0.1", "--alpha-y", "0.4", "--check"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  // The albedo table: a header and rows from 0 to 89.9 degrees.
  EXPECT_NE(r.out.find("directional albedo"), std::string::npos) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+0\.0\s+[0-9.]+\s+[0-9.]+\s+[0-9.]+)"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+89\.9\s+[0-9.]+\s+[0-9.]+\s+[0-9.]+)"))) << r.out;
  for (const char* check : {"reciprocity", "energy", "chi-square", "weights"})
    EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string(check) + R"(\s+PASS)"))) << check << "\n" << r.out;
  EXPECT_NE(r.out.find("result: PASS"), std::string::npos) << r.out;
}

TEST_F(Cli, BsdfPhongFailsReciprocity) {
  const RunResult r = run({"bsdf", "phong", "--check"});
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(reciprocity\s+FAIL)"))) << r.out;
  EXPECT_NE(r.out.find("result: FAIL"), std::string::npos) << r.out;
}

TEST_F(Cli, BsdfModifiedPhongOverUnitEnergyIsExit2) {
  const RunResult r = run({"bsdf", "modified-phong", "--rho-d", "0.8", "--rho-s", "0.5"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.describe();
  EXPECT_NE(r.err.find("rho_d + rho_s"), std::string::npos) << r.describe();
}

// The KHR layer lobes print the parameters they used and refuse bad ones.
TEST_F(Cli, BsdfLayerLobesPrintTheirParameters) {
  const RunResult c = run({"bsdf", "clearcoat", "--roughness", "0", "--rho", "1", "--samples", "4096"});
  EXPECT_EQ(c.exit_code, 0) << c.describe();
  EXPECT_NE(c.out.find("parameters: factor=1 roughness=0 eta=1.5 rho=1"), std::string::npos) << c.describe();
  const RunResult s = run({"bsdf", "sheen", "--color", "0.5", "--samples", "4096"});
  EXPECT_EQ(s.exit_code, 0) << s.describe();
  EXPECT_NE(s.out.find("parameters: color=0.5 roughness=0.5 rho=0.5"), std::string::npos) << s.describe();
  const RunResult d = run({"bsdf", "diffuse-transmission", "--transmission", "2"});
  EXPECT_EQ(d.exit_code, 2) << d.describe();
  EXPECT_NE(d.err.find("transmission"), std::string::npos) << d.describe();
}

TEST_F(Cli, BsdfUnknownLobeIsExit2) {
  const RunResult r = run({"bsdf", "glitter"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("glitter"), std::string::npos) << r.describe();
}

// `odraz bsdf measured`: a table read from a file. A constant table (a
// Lambert of rho (0.5, 0.4, 0.3), written as an odraz CSV on a 10 x 10 x 7
// grid) times --scale 0.5 has albedo 0.25 away from grazing; the estimate
// (2e4 samples, standard error about 1.5e-4) is asserted within 0.005. The
// checks pass; a missing file or no --file is exit 2 in one line.
TEST_F(Cli, BsdfMeasuredReadsATable) {
  const std::string csv = dir.file("lambert.csv");
  odraz::io::write_brdf_csv(
      csv, [](odraz::Vec3, odraz::Vec3) { return odraz::Spectrum(0.5f, 0.4f, 0.3f) * odraz::kInvPi; }, 10, 7);
  const RunResult r = run({"bsdf", "measured", "--file", csv, "--scale", "0.5", "--samples", "20000", "--check"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(\n\s+30\.0\s+([0-9.]+)\s+([0-9.]+)\s+([0-9.]+))"))) << r.out;
  EXPECT_NEAR(std::stod(m[1].str()), 0.25, 0.005) << r.out;
  EXPECT_NEAR(std::stod(m[3].str()), 0.15, 0.005) << r.out;
  EXPECT_NE(r.out.find("result: PASS"), std::string::npos) << r.out;
  const RunResult missing = run({"bsdf", "measured", "--file", dir.file("absent.binary")});
  EXPECT_EQ(missing.exit_code, 2) << missing.describe();
  EXPECT_EQ(lines_of(missing.err).size(), 1u) << missing.describe();
  EXPECT_NE(missing.err.find("absent.binary"), std::string::npos) << missing.describe();
  const RunResult none = run({"bsdf", "measured"});
  EXPECT_EQ(none.exit_code, 2) << none.describe();
  EXPECT_NE(none.err.find("file"), std::string::npos) << none.describe();
}

TEST_F(Cli, BsdfPlotSvg) {
  const std::string svg = dir.file("ward.svg");
  const RunResult r = run({"bsdf", "ward", "--alpha-x", "0.1", "--alpha-y", "0.4", "--samples", "4096", "--plot", svg});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const std::string s = read_bytes(svg);
  EXPECT_EQ(s.rfind("<svg", 0), 0u) << s.substr(0, 200);
  EXPECT_NE(s.find("<polyline"), std::string::npos);
  // Well-formed enough: one root element closed at the end, every polyline
  // self-closed, no NaN coordinates.
  EXPECT_TRUE(std::regex_search(s, std::regex(R"(</svg>\s*$)")));
  size_t opened = 0, closed = 0;
  for (size_t p = s.find("<polyline"); p != std::string::npos; p = s.find("<polyline", p + 1)) {
    ++opened;
    const size_t end = s.find('>', p);
    if (end != std::string::npos && s[end - 1] == '/') ++closed;
  }
  EXPECT_EQ(opened, 4u);  // one curve per incident angle
  EXPECT_EQ(closed, opened);
  EXPECT_EQ(s.find("nan"), std::string::npos);
  EXPECT_EQ(s.find("inf"), std::string::npos);
  for (const auto& name : entries(dir.path)) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
}

TEST_F(Cli, BsdfPlotPng) {
  const std::string png = dir.file("ward.png");
  const bool have_mpl = fs::exists("/usr/bin/python3") &&
                        std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
  const RunResult r = run({"bsdf", "ward", "--samples", "4096", "--plot", png});
  if (!have_mpl) {
    // Without matplotlib: a runtime failure saying what is missing, no PNG and no data file left.
    EXPECT_EQ(r.exit_code, 1) << r.describe();
    EXPECT_NE(r.err.find("matplotlib"), std::string::npos) << r.describe();
    EXPECT_FALSE(fs::exists(png));
    EXPECT_FALSE(fs::exists(png + ".data.csv"));
    GTEST_SKIP() << "/usr/bin/python3 with matplotlib is not available: the PNG plot cannot be drawn";
  }
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const odraz::image::FloatImage img = odraz::image::read_image(png);
  EXPECT_GT(img.width, 100);
  EXPECT_GT(img.height, 100);
  EXPECT_FALSE(fs::exists(png + ".data.csv"));

  // Any character in the file name reaches the plotting script as is (it
  // once went through a shell command line in single quotes).
  const std::string odd = dir.file("it's a \"plot\" $(x).png");
  const RunResult r2 = run({"bsdf", "lambert", "--samples", "4096", "--plot", odd});
  EXPECT_EQ(r2.exit_code, 0) << r2.describe();
  EXPECT_TRUE(fs::exists(odd)) << r2.describe();
  EXPECT_FALSE(fs::exists(odd + ".data.csv"));

  // A missing folder is a write failure saying so (it was reported as
  // matplotlib missing, after a Python traceback).
  const RunResult r3 = run({"bsdf", "lambert", "--samples", "4096", "--plot", dir.file("nodir/x.png")});
  EXPECT_EQ(r3.exit_code, 1) << r3.describe();
  EXPECT_NE(r3.err.find("nodir"), std::string::npos) << r3.describe();
  EXPECT_EQ(r3.err.find("matplotlib"), std::string::npos) << r3.describe();
  EXPECT_EQ(r3.err.find("Traceback"), std::string::npos) << r3.describe();
}

// ---- usage -------------------------------------------------------------------------------

TEST_F(Cli, HelpAndUsage) {
  const std::vector<std::vector<std::string>> helps = {{"--help"}, {"-h"}, {"help"}, {"render", "--help"},
                                                       {"render", "-h"}, {"info", "--help"}, {"bsdf", "--help"}};
  for (const auto& args : helps) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << args[0] << "\n" << r.describe();
    EXPECT_NE(r.out.find("usage: odraz"), std::string::npos) << r.describe();
  }
  const RunResult bare = run({});
  EXPECT_EQ(bare.exit_code, 2) << bare.describe();
  EXPECT_NE(bare.err.find("usage: odraz"), std::string::npos) << bare.describe();
  const RunResult unknown = run({"paint", "x"});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.describe();
  EXPECT_EQ(lines_of(unknown.err).size(), 1u) << unknown.describe();
  EXPECT_NE(unknown.err.find("paint"), std::string::npos) << unknown.describe();
}

// ---- the command line (CLI11, apps/odraz/cli.h) ------------------------------------------

// A usage error: exit 2, one line on stderr naming `names`, nothing on stdout.
void expect_usage_error(const RunResult& r, const std::vector<std::string>& names) {
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_EQ(r.out, "") << r.describe();
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.describe();
  for (const auto& n : names) EXPECT_NE(r.err.find(n), std::string::npos) << "should say '" << n << "'\n" << r.describe();
}

// An unknown option is called unknown (it was "option --bogus needs a
// value" when last), in every command.
TEST_F(Cli, UnknownOptionsAreNamedUnknown) {
  const std::string out = dir.file("u.exr");
  for (const auto& args : std::vector<std::vector<std::string>>{{"render", scene, "-o", out, "--bogus"},
                                                                {"render", scene, "--bogus", "1", "-o", out},
                                                                {"render", "--bogus=1", scene},
                                                                {"info", scene, "--bogus"},
                                                                {"fit", "x.binary", "--model", "ward", "--bogus"},
                                                                {"study", "builtin:furnace", "--bogus"}}) {
    const RunResult r = run(args);
    SCOPED_TRACE(args[0]);
    expect_usage_error(r, {"unknown option --bogus"});
    EXPECT_EQ(r.err.find("needs a value"), std::string::npos) << r.describe();
  }
  // An unknown short option is no scene file.
  expect_usage_error(run({"info", scene, "-z"}), {"unknown option -z"});
  EXPECT_FALSE(fs::exists(out));
}

// Short options: -o -q -t -s (render), and -v adds the effects list that a
// default run leaves out (one summary line).
TEST_F(Cli, ShortOptionsQuietAndVerbose) {
  const std::string out = dir.file("short.exr");
  const RunResult q = run({"render", scene, "-o", out, "-q", "-t", "2", "-s", "2", "--width", "8", "--height", "6"});
  ASSERT_EQ(q.exit_code, 0) << q.describe();
  EXPECT_EQ(q.out, "") << q.describe();
  EXPECT_EQ(q.err, "") << q.describe();
  odraz::image::Attributes a;
  odraz::image::read_image(out, &a);
  ASSERT_NE(attr<int>(a, "odraz:spp"), nullptr);
  EXPECT_EQ(*attr<int>(a, "odraz:spp"), 2);

  auto count = [](const std::vector<std::string>& lines, const std::string& text) {
    return std::count_if(lines.begin(), lines.end(),
                         [&](const std::string& l) { return l.find(text) != std::string::npos; });
  };
  const RunResult d = run({"render", scene, "-o", out, "-s", "2", "--width", "8", "--height", "6"});
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  const auto dl = lines_of(d.err);
  EXPECT_EQ(count(dl, "odraz render: wrote " + out), 1) << d.describe();
  EXPECT_EQ(count(dl, "effects"), 0) << d.describe();
  EXPECT_EQ(count(dl, "kernel"), 0) << d.describe();
  // Non-tty progress: the last pass's line, then the summary; nothing else.
  EXPECT_EQ(dl.size(), 2u) << d.describe();
  const RunResult v = run({"render", scene, "-o", out, "-v", "-s", "2", "--width", "8", "--height", "6"});
  ASSERT_EQ(v.exit_code, 0) << v.describe();
  const auto vl = lines_of(v.err);
  EXPECT_EQ(count(vl, "odraz render: wrote " + out), 1) << v.describe();
  EXPECT_EQ(count(vl, "odraz render: kernel "), 1) << v.describe();
  EXPECT_GT(count(vl, "simulated:"), 0) << v.describe();
  EXPECT_GT(vl.size(), dl.size() + 2) << v.describe();
  expect_usage_error(run({"render", scene, "-o", out, "-q", "-v"}), {"--quiet", "--verbose"});
}

// Every option is in --help, with its default and range where it has them,
// and every help states the exit codes; the ranges are the renderer's
// (render/renderer.h), which the options also enforce: the lowest value
// passes, one below is refused naming the option (exit 2), and the help
// says so.
TEST_F(Cli, HelpListsEveryOptionWithDefaultAndRange) {
  for (const char* cmd : {"render", "info", "bsdf", "fit", "study"}) {
    SCOPED_TRACE(cmd);
    const RunResult r = run({cmd, "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.out.find("usage: odraz " + std::string(cmd)), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Exit codes: 0 success, 1 runtime failure, 2 bad input or usage"), std::string::npos) << r.out;
    // Each option's entry: its line "  -x,--name KIND  text" and the indented
    // lines below it. A valued option (a KIND after the names) has a default.
    const auto lines = lines_of(r.out);
    int valued = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].rfind("  -", 0) != 0) continue;
      std::string entry = lines[i];
      for (size_t j = i + 1; j < lines.size() && lines[j].rfind("    ", 0) == 0; ++j) entry += " " + lines[j];
      std::istringstream words(lines[i]);
      std::string names, kind;
      words >> names >> kind;
      const bool has_kind =
          !kind.empty() && (std::isupper(static_cast<unsigned char>(kind[0])) || kind.find('|') != std::string::npos);
      if (names == "-h,--help" || !has_kind) continue;
      ++valued;
      EXPECT_NE(entry.find("default "), std::string::npos) << entry;
    }
    EXPECT_GT(valued, 0) << r.out;
  }
  const RunResult h = run({"render", "-h"});
  for (const char* opt : {"-o,--output", "-s,--spp", "-t,--threads", "-q,--quiet", "-v,--verbose", "--seed",
                          "--max-depth", "--rr-depth", "--width", "--height", "--checkpoint", "--resume"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
  namespace R = odraz::render;
  for (const R::SettingLimit& l : {R::kSppLimit, R::kWidthLimit, R::kHeightLimit, R::kMaxDepthLimit,
                                   R::kRrDepthLimit, R::kThreadsLimit, R::kSeedLimit}) {
    SCOPED_TRACE(l.name);
    const std::string range = std::to_string(l.min) + ".." + std::to_string(l.max);
    EXPECT_NE(h.out.find("--" + std::string(l.name)), std::string::npos) << h.out;
    EXPECT_NE(h.out.find("[" + range), std::string::npos) << h.out;
    const std::string out = dir.file(std::string(l.name) + ".exr");
    // A tiny render with the setting at v (and the other tiny settings).
    auto with = [&](int64_t v) {
      std::vector<std::string> a = {"render", scene, "-o", out, "-q", "--" + std::string(l.name), std::to_string(v)};
      for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
               {"width", "4"}, {"height", "4"}, {"spp", "1"}})
        if (name != l.name) a.insert(a.end(), {"--" + name, value});
      return run(a);
    };
    const RunResult lo = with(l.min);
    EXPECT_EQ(lo.exit_code, 0) << lo.describe();
    expect_usage_error(with(l.min - 1), {"--" + std::string(l.name), "'" + std::to_string(l.min - 1) + "'"});
    expect_usage_error(with(l.max + 1), {"--" + std::string(l.name), std::to_string(l.max)});
  }
}

// An option given twice is refused naming it (it silently took the last).
TEST_F(Cli, RepeatedOptionsAreRefused) {
  const std::string out = dir.file("rep.exr");
  expect_usage_error(run(small({"render", scene, "-o", out, "--spp", "2"})), {"--spp", "2 times"});
  expect_usage_error(run(small({"render", scene, "-o", out, "--output", out})), {"--output", "2 times"});
  expect_usage_error(run(small({"render", scene, "-o", out, "-q", "--quiet"})), {"--quiet", "2 times"});
  expect_usage_error(run({"bsdf", "ward", "--alpha-x", "0.1", "--alpha-x", "0.2"}), {"--alpha-x", "twice"});
  expect_usage_error(run({"study", "builtin:furnace", "--quick", "--seeds", "2", "--seeds", "3"}), {"--seeds"});
  EXPECT_FALSE(fs::exists(out));
}

// odraz bsdf prints the parameters it used, defaults included, before the
// albedo table; lobe parameters stay dynamic: one the lobe does not read is
// refused naming it, and one given without a value means "true" (the lobe
// then judges the text: ward's alpha_x is a number, so "true" is refused
// naming it, whether the end or another option follows).
TEST_F(Cli, BsdfPrintsItsParametersAndReadsValuelessOnesAsTrue) {
  const RunResult r = run({"bsdf", "ward", "--alpha-x", "0.1", "-n", "2000"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const size_t params = r.out.find("\nparameters: rho_d=0.5 rho_s=0.2 alpha_x=0.1 alpha_y=0.2 normalization=");
  ASSERT_NE(params, std::string::npos) << r.out;
  EXPECT_LT(params, r.out.find("directional albedo")) << r.out;
  const RunResult ts = run({"bsdf", "torrance-sparrow", "--samples", "2000"});
  ASSERT_EQ(ts.exit_code, 0) << ts.describe();
  EXPECT_NE(ts.out.find("parameters: distribution=ggx alpha_x=0.25 alpha_y=0.25 masking=smith-correlated "
                        "sampling=visible-normals"),
            std::string::npos)
      << ts.out;
  EXPECT_NE(ts.out.find("fresnel=dielectric eta=1.5"), std::string::npos) << ts.out;
  expect_usage_error(run({"bsdf", "ward", "--glitter", "1"}), {"unknown parameter 'glitter'"});
  expect_usage_error(run({"bsdf", "ward", "--alpha-x"}), {"alpha_x", "expects one number"});
  expect_usage_error(run({"bsdf", "ward", "--alpha-x", "--check"}), {"alpha_x", "expects one number"});
  expect_usage_error(run({"bsdf", "ward", "--normalization", "-c"}), {"normalization", "got 'true'"});
}

}  // namespace

// ---- lights: units and the default light --------------------------------------------

double mean_rgb(const odraz::image::FloatImage& img) {
  double sum = 0.0;
  const int nc = img.channels();
  for (size_t i = 0; i < img.pixels.size(); ++i)
    if (int(i % size_t(nc)) < 3) sum += img.pixels[i];
  return sum / (double(img.width) * img.height * 3.0);
}

TEST_F(Cli, LightUnitsRawReadsTheNumberAsWattsPerSteradian) {
  // The only emitter is the point light: the image is linear in its
  // intensity, and the same seed gives the same paths, so raw / photometric
  // = 683 up to float rounding (tolerance 1e-4 relative).
  const RunResult a = run(small({"render", scene, "-o", dir.file("photometric.exr"), "-q"}));
  const RunResult b = run(small({"render", scene, "-o", dir.file("raw.exr"), "-q", "--light-units", "raw"}));
  ASSERT_EQ(a.exit_code, 0) << a.describe();
  ASSERT_EQ(b.exit_code, 0) << b.describe();
  const double m_photometric = mean_rgb(odraz::image::read_image(dir.file("photometric.exr")));
  const double m_raw = mean_rgb(odraz::image::read_image(dir.file("raw.exr")));
  ASSERT_GT(m_photometric, 0.0);
  EXPECT_NEAR(m_raw / m_photometric, 683.0, 683.0 * 1e-4);
  const RunResult bad = run(small({"render", scene, "-o", dir.file("bad.exr"), "--light-units", "lux"}));
  EXPECT_EQ(bad.exit_code, 2) << bad.describe();
  EXPECT_NE(bad.err.find("--light-units"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir.file("bad.exr")));
}

TEST_F(Cli, ASceneWithNoLightIsLitByTheDefaultSkyAndSaysSo) {
  SceneSpec dark;
  dark.light = false;
  const std::string unlit = write_scene("unlit.gltf", dark);
  const RunResult r = run(small({"render", unlit, "-o", dir.file("lit.exr")}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(r.err.find("no light of any kind"), std::string::npos) << r.err;
  odraz::image::Attributes a;
  const auto lit = odraz::image::read_image(dir.file("lit.exr"), &a);
  ASSERT_NE(attr<int>(a, "odraz:defaultLight"), nullptr);
  EXPECT_EQ(*attr<int>(a, "odraz:defaultLight"), 1);
  EXPECT_GT(mean_rgb(lit), 0.05);

  // --no-default-light: black, and nothing said about a default light.
  const RunResult d = run(small({"render", unlit, "-o", dir.file("dark.exr"), "--no-default-light"}));
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  EXPECT_EQ(d.err.find("no light of any kind"), std::string::npos) << d.err;
  odraz::image::Attributes b;
  const auto dark_img = odraz::image::read_image(dir.file("dark.exr"), &b);
  EXPECT_EQ(*attr<int>(b, "odraz:defaultLight"), 0);
  EXPECT_EQ(mean_rgb(dark_img), 0.0);

  // A lit scene keeps its own light.
  const RunResult l = run(small({"render", scene, "-o", dir.file("own.exr")}));
  ASSERT_EQ(l.exit_code, 0) << l.describe();
  EXPECT_EQ(l.err.find("no light of any kind"), std::string::npos) << l.err;
  odraz::image::Attributes c;
  odraz::image::read_image(dir.file("own.exr"), &c);
  EXPECT_EQ(*attr<int>(c, "odraz:defaultLight"), 0);
}
