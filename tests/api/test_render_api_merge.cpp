// tests/api/test_render_api_merge.cpp: EXRs written by the library
// (odraz/render.h, Settings::merge_channels) are merged by `odraz merge`
// (the binary as a child process, cli/cli_runner.h) into the render of all
// their samples, and combine with the CLI's own renders of the same scene
// file and settings: both write the same odraz:settingsKey
// (render::scene_fingerprint).
//
// Tolerances as tests/cli/test_merge_cli.cpp: the same samples are summed, so
// no Monte Carlo noise enters; the merge rebuilds the double sums from float
// channels, so R, G, B differ from the whole render's by an ulp or two
// (relative 1e-6, whatever the sample count), the error estimate built from
// the spread by a few float roundings of it (relative 1e-5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "image/image_io.h"
#include "odraz/render.h"
#include "render/gltf_test_util.h"

namespace {

namespace rd = odraz::renderer;
namespace img = odraz::image;
using cli_test::RunResult;
using gltf_test::Doc;
using gltf_test::TempDir;

// A rough orange quad (2 triangles) under a uniform sky of radiance `sky`,
// seen at an angle.
std::string quad_json(const char* sky = "[1,0.9,0.8]") {
  Doc d;
  const int mat = d.add(d.materials, R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.5,0.3,1],"metallicFactor":0,)"
                                     R"("roughnessFactor":0.5}})");
  const int mesh = d.triangle_mesh({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, {0, 1, 2, 0, 2, 3}, mat, "quad");
  d.add(d.cameras, R"({"name":"front","type":"perspective","perspective":{"yfov":0.9,"znear":0.01,"aspectRatio":1.5}})");
  d.add(d.nodes, "{\"mesh\":" + std::to_string(mesh) + "}");
  d.add(d.nodes, R"({"camera":0,"translation":[0.6,0.3,2.5]})");
  d.scenes.push_back(R"({"nodes":[0,1]})");
  d.extensions_used.push_back("ODRAZ_environment");
  d.root_extensions = std::string(R"("ODRAZ_environment":{"radiance":)") + sky + "}";
  return d.json();
}

rd::Settings settings(int spp, int offset) {
  rd::Settings s;
  s.width = 24;
  s.height = 16;
  s.spp = spp;
  s.sample_offset = offset;
  s.seed = 5;
  s.threads = 1;
  s.merge_channels = true;
  return s;
}

std::string text_attr(const img::Attributes& a, const std::string& k) {
  const auto it = a.find(k);
  if (it == a.end() || !std::get_if<std::string>(&it->second)) {
    ADD_FAILURE() << "no attribute " << k;
    return {};
  }
  return std::get<std::string>(it->second);
}

// R, G, B of `got` against `want` (file comment: relative 1e-6, an absolute
// floor of 1e-6 x the largest value for values near 0).
void expect_same_rgb(const img::FloatImage& want, const img::FloatImage& got) {
  ASSERT_EQ(want.width, got.width);
  ASSERT_EQ(want.height, got.height);
  for (const char* name : {"R", "G", "B"}) {
    const auto cw = std::find(want.channel_names.begin(), want.channel_names.end(), name);
    const auto cg = std::find(got.channel_names.begin(), got.channel_names.end(), name);
    ASSERT_NE(cw, want.channel_names.end());
    ASSERT_NE(cg, got.channel_names.end());
    const size_t a = size_t(cw - want.channel_names.begin()), b = size_t(cg - got.channel_names.begin());
    const size_t na = size_t(want.channels()), nb = size_t(got.channels()), px = size_t(want.width * want.height);
    double top = 0.0;
    for (size_t i = 0; i < px; ++i) top = std::max(top, std::fabs(double(want.pixels[i * na + a])));
    ASSERT_GT(top, 0.05) << "a black image: the comparison would mean nothing";
    int bad = 0;
    for (size_t i = 0; i < px; ++i) {
      const double x = want.pixels[i * na + a], y = got.pixels[i * nb + b];
      if (std::fabs(x - y) > 1e-6 * std::max(std::fabs(x), 1e-6 * top) && bad++ < 3)
        ADD_FAILURE() << name << " pixel " << i << ": whole " << x << ", merged " << y;
    }
  }
}

class ApiMerge : public ::testing::Test {
 protected:
  TempDir dir;
  std::string scene_path;
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
    scene_path = dir.file("quad.gltf");
    gltf_test::write_file(scene_path, quad_json());
  }
  std::string write(const rd::Scene& scene, const rd::Settings& s, const std::string& name) {
    const std::string path = dir.file(name);
    rd::write_exr(path, rd::render(scene, s));
    return path;
  }
  RunResult run(const std::vector<std::string>& args) {
    cli_test::RunOptions o;
    o.cwd = dir.path.string();
    return cli_test::run_odraz(args, o);
  }
};

// Samples 0-7 and 8-15 of the library, merged by `odraz merge`, are the
// library's render of samples 0-15; so are the library's 0-7 merged with
// the CLI's 8-15 (`odraz render --sample-offset 8`).
TEST_F(ApiMerge, LibraryHalvesMergeIntoTheWholeRender) {
  const rd::Scene scene = rd::Scene::from_file(scene_path);
  const std::string whole = write(scene, settings(16, 0), "whole.exr");
  const std::string a = write(scene, settings(8, 0), "a.exr"), b = write(scene, settings(8, 8), "b.exr");
  img::Attributes aa, ba;
  const img::FloatImage ai = img::read_image(a, &aa);
  img::read_image(b, &ba);
  EXPECT_EQ(ai.channels(), 13);  // R, G, B and the 10 merge channels (render/merge.h)
  EXPECT_EQ(text_attr(aa, "odraz:sampleRanges"), "5:0-7");
  EXPECT_EQ(text_attr(ba, "odraz:sampleRanges"), "5:8-15");
  EXPECT_FALSE(text_attr(aa, "odraz:settingsKey").empty());

  const std::string merged = dir.file("merged.exr");
  const RunResult r = run({"merge", merged, a, b});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  img::Attributes wa, ma;
  const img::FloatImage w = img::read_image(whole, &wa), m = img::read_image(merged, &ma);
  expect_same_rgb(w, m);
  EXPECT_EQ(text_attr(ma, "odraz:sampleRanges"), "5:0-15");
  EXPECT_NEAR(std::get<float>(ma.at("odraz:relativeRmseEstimate")), std::get<float>(wa.at("odraz:relativeRmseEstimate")),
              1e-5 * std::get<float>(wa.at("odraz:relativeRmseEstimate")));

  // The CLI's second half instead of the library's: the same settings key.
  const std::string cli = dir.file("cli.exr");
  const RunResult c = run({"render", scene_path, "-o", cli, "-q", "--width", "24", "--height", "16", "--spp", "8",
                           "--sample-offset", "8", "--seed", "5", "--threads", "1"});
  ASSERT_EQ(c.exit_code, 0) << c.describe();
  img::Attributes ca;
  img::read_image(cli, &ca);
  EXPECT_EQ(text_attr(ca, "odraz:settingsKey"), text_attr(ba, "odraz:settingsKey"));
  const std::string mixed = dir.file("mixed.exr");
  const RunResult mr = run({"merge", mixed, a, cli});
  ASSERT_EQ(mr.exit_code, 0) << mr.describe();
  expect_same_rgb(w, img::read_image(mixed));
}

// Another seed: other samples of the same indices, which merge too; another
// scene is refused naming the settings key's line, and a file
// without the merge channels (merge_channels off, or half) naming the channel.
TEST_F(ApiMerge, SeedsMergeOtherSettingsAndMissingChannelsAreRefused) {
  const rd::Scene scene = rd::Scene::from_file(scene_path);
  const std::string a = write(scene, settings(8, 0), "a.exr");
  rd::Settings other_seed = settings(8, 0);
  other_seed.seed = 6;
  const std::string b = write(scene, other_seed, "b.exr"), ab = dir.file("ab.exr");
  const RunResult r = run({"merge", ab, a, b});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  img::Attributes abs;
  img::read_image(ab, &abs);
  EXPECT_EQ(text_attr(abs, "odraz:sampleRanges"), "5:0-7,6:0-7");

  // Another scene (its sky): the fingerprint in the settings key differs.
  gltf_test::write_file(dir.file("bluer.gltf"), quad_json("[0.8,0.9,1]"));
  const std::string d = write(rd::Scene::from_file(dir.file("bluer.gltf")), settings(8, 8), "d.exr");
  const std::string ad = dir.file("ad.exr");
  const RunResult rd_ = run({"merge", ad, a, d});
  EXPECT_EQ(rd_.exit_code, 2) << rd_.describe();
  EXPECT_NE(rd_.err.find("d.exr: odraz:settingsKey differs"), std::string::npos) << rd_.describe();
  EXPECT_NE(rd_.err.find("another scene"), std::string::npos) << rd_.describe();
  EXPECT_FALSE(std::filesystem::exists(ad));

  rd::Settings plain = settings(8, 8);
  plain.merge_channels = false;
  const rd::Image pi = rd::render(scene, plain);
  EXPECT_TRUE(pi.merge_channels.empty());
  const std::string p = dir.file("p.exr"), ap = dir.file("ap.exr");
  rd::write_exr(p, pi);
  const RunResult rp = run({"merge", ap, a, p});
  EXPECT_EQ(rp.exit_code, 2) << rp.describe();
  EXPECT_NE(rp.err.find("p.exr: no channel odraz."), std::string::npos) << rp.describe();
}

}  // namespace
