// tests/cli/test_merge_cli.cpp: `odraz render --sample-offset` and `odraz
// merge` end to end (the binary as a child process, cli_runner.h), on a
// tiny scene (a floor, a sphere, a point light; 24 x 16 pixels, a few spp).
//
// The property: renders of disjoint sample ranges, merged, are the render of
// all their samples. The merge rebuilds each pixel's double sums from float
// channels (render/merge.h): the mean to ~2^-48 relative (R + meanLo), the
// batch difference and s^2/n to float precision (6e-8 relative of
// themselves), so the merged R, G, B and AOVs, rounded to float, differ from
// the whole render's by an ulp or two (tolerance 1e-6 relative), and the
// quantities built from the spread (variance AOV, error estimate) by a few
// float roundings of the spread (tolerance 1e-5 relative); whatever the
// sample count, the tolerances do not depend on it (no Monte Carlo noise
// enters: the same samples are summed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "common/error.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "render/exchange.h"
#include "render/gltf_test_util.h"
#include "render/merge.h"
#include "render/sphere_floor_scene.h"

namespace {

namespace fs = std::filesystem;
using cli_test::RunResult;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace img = odraz::image;

using gltf_test::sphere_on_floor_json;

class Merge : public ::testing::Test {
 protected:
  TempDir dir;
  std::string scene;
  void SetUp() override {
    ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
    scene = dir.file("scene.gltf");
    gltf_test::write_file(scene, sphere_on_floor_json());
  }
  RunResult run(const std::vector<std::string>& args) {
    cli_test::RunOptions o;
    o.cwd = dir.path.string();
    return cli_test::run_odraz(args, o);
  }
  // A small render of `spp` samples from `offset` (+ extra options); asserts success.
  std::string render(const std::string& name, int spp, int offset, std::vector<std::string> extra = {}) {
    const std::string out = dir.file(name);
    std::vector<std::string> a = {"render", scene, "-o", out, "-q", "--width", "24", "--height", "16",
                                  "--spp", std::to_string(spp), "--sample-offset", std::to_string(offset),
                                  "--aov", "albedo,depth,variance", "--threads", "1"};
    bool seeded = false;
    for (const std::string& e : extra) seeded |= e == "--seed";
    if (!seeded) a.insert(a.end(), {"--seed", "7"});
    a.insert(a.end(), extra.begin(), extra.end());
    const RunResult r = run(a);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    return out;
  }
};

template <class T>
T attr(const img::Attributes& a, const std::string& k) {
  const auto it = a.find(k);
  if (it == a.end() || !std::get_if<T>(&it->second)) {
    ADD_FAILURE() << "no attribute " << k;
    return T{};
  }
  return std::get<T>(it->second);
}

// Every channel of `got` against `want`: relative 1e-6 for the estimate and
// the AOVs, 1e-5 for what is built from the spread (file comment); an
// absolute floor of 1e-6 x the channel's largest value for values near 0.
void expect_same_image(const img::FloatImage& want, const img::FloatImage& got) {
  ASSERT_EQ(want.width, got.width);
  ASSERT_EQ(want.height, got.height);
  ASSERT_EQ(want.channels(), got.channels());
  for (int c = 0; c < want.channels(); ++c) {
    const std::string& name = want.channel_names[size_t(c)];
    const auto it = std::find(got.channel_names.begin(), got.channel_names.end(), name);
    ASSERT_NE(it, got.channel_names.end()) << name;
    const int g = int(it - got.channel_names.begin());
    const bool spread = name.rfind("variance", 0) == 0 || name.rfind("odraz.", 0) == 0;
    const double rel = spread ? 1e-5 : 1e-6;
    double top = 0.0;
    for (size_t i = 0; i < size_t(want.width * want.height); ++i)
      top = std::max(top, std::fabs(double(want.pixels[i * size_t(want.channels()) + size_t(c)])));
    if (name.rfind("odraz.meanLo", 0) == 0) continue;  // below float resolution of R, G, B by design
    int bad = 0;
    for (size_t i = 0; i < size_t(want.width * want.height); ++i) {
      const double a = want.pixels[i * size_t(want.channels()) + size_t(c)];
      const double b = got.pixels[i * size_t(got.channels()) + size_t(g)];
      if (std::fabs(a - b) > rel * std::max(std::fabs(a), 1e-6 * top) && bad++ < 3)
        ADD_FAILURE() << name << " pixel " << i << ": whole " << a << ", merged " << b;
    }
  }
}

// The whole render of 7 spp against: its two halves (samples 0-3 and 4-6,
// the odd tail last) merged; the first half made of two quarters merged
// first (a merge of a merge); and, as a check of seeds, the first half
// merged with the same samples of another seed.
TEST_F(Merge, HalvesMergedEqualTheWholeRender) {
  const std::string whole = render("whole.exr", 7, 0);
  const std::string a = render("a.exr", 4, 0), b = render("b.exr", 3, 4);
  const std::string out = dir.file("merged.exr");
  const RunResult r = run({"merge", out, b, a});  // any order
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  img::Attributes wa, ma, ba;
  const img::FloatImage w = img::read_image(whole, &wa), m = img::read_image(out, &ma);
  img::read_image(b, &ba);
  expect_same_image(w, m);
  EXPECT_EQ(attr<int>(ma, "odraz:spp"), 7);
  EXPECT_EQ(attr<std::string>(ma, "odraz:sampleRanges"), "7:0-6");
  EXPECT_EQ(attr<std::string>(wa, "odraz:sampleRanges"), "7:0-6");
  EXPECT_EQ(attr<std::string>(ba, "odraz:sampleRanges"), "7:4-6");
  EXPECT_EQ(attr<int>(ba, "odraz:sampleOffset"), 4);
  EXPECT_EQ(attr<int>(ma, "odraz:sampleOffset"), 0);
  EXPECT_EQ(attr<int>(ma, "odraz:seed"), 7);
  for (const char* k : {"odraz:relativeRmseEstimate", "odraz:relativeRmseUpper"})
    EXPECT_NEAR(attr<float>(ma, k), attr<float>(wa, k), 1e-5 * attr<float>(wa, k)) << k;
  // Every attribute of the whole render is in the merge, equal but the time.
  for (const auto& [k, v] : wa) {
    if (k.rfind("odraz:", 0) != 0 || k == "odraz:renderTimeSeconds" || k.rfind("odraz:relativeRmse", 0) == 0) continue;
    const auto it = ma.find(k);
    ASSERT_NE(it, ma.end()) << k;
    EXPECT_TRUE(it->second == v) << k;
  }

  // Quarters, merged, then merged with the second half.
  const std::string q1 = render("q1.exr", 2, 0), q2 = render("q2.exr", 2, 2);
  const std::string q = dir.file("q.exr"), qb = dir.file("qb.exr");
  ASSERT_EQ(run({"merge", q, q1, q2}).exit_code, 0);
  ASSERT_EQ(run({"merge", qb, q, b}).exit_code, 0);
  img::Attributes qa;
  expect_same_image(w, img::read_image(qb, &qa));
  EXPECT_EQ(attr<std::string>(qa, "odraz:sampleRanges"), "7:0-6");

  // Another seed: its samples are others, so they merge with the same indices.
  const std::string c = render("c.exr", 4, 0, {"--seed", "8"}), ac = dir.file("ac.exr");
  ASSERT_EQ(run({"merge", ac, a, c}).exit_code, 0);
  img::Attributes sa, aa;
  img::read_image(ac, &sa);
  img::read_image(a, &aa);
  EXPECT_EQ(attr<int>(sa, "odraz:seed"), -1);
  EXPECT_EQ(attr<std::string>(sa, "odraz:sampleRanges"), "7:0-3,8:0-3");
  EXPECT_EQ(attr<int>(sa, "odraz:spp"), 8);
  // Twice the samples: a smaller estimated error (about 1/sqrt(2); the
  // estimate's own spread over 384 pixels is ~10 %, far below the 30 % gap).
  EXPECT_LT(attr<float>(sa, "odraz:relativeRmseEstimate"), attr<float>(aa, "odraz:relativeRmseEstimate"));
}

// Refusals through the command: exit 2, one message naming the file and the
// attribute or channel, and no output file.
TEST_F(Merge, RefusesOverlapsOtherScenesAndHalfFiles) {
  const std::string a = render("a.exr", 4, 0);
  gltf_test::write_file(dir.file("other.gltf"), sphere_on_floor_json(20000.0f));
  const std::string overlap = render("overlap.exr", 4, 2), half = render("half.exr", 4, 4, {"--half"});
  const std::string other = dir.file("other.exr");
  const RunResult rr = run({"render", dir.file("other.gltf"), "-o", other, "-q", "--width", "24", "--height", "16",
                            "--spp", "4", "--sample-offset", "4", "--aov", "albedo,depth,variance", "--seed", "7"});
  ASSERT_EQ(rr.exit_code, 0) << rr.describe();
  const std::pair<std::string, std::string> cases[] = {
      {overlap, "overlap.exr: odraz:sampleRanges 7:2-5 overlaps " + a + "'s 7:0-3"},
      {other, "other.exr: odraz:settingsKey differs from " + a + "'s: scene="},
      {half, "half.exr: no channel odraz."},
  };
  for (const auto& [b, must_say] : cases) {
    const std::string out = dir.file("out.exr");
    const RunResult r = run({"merge", out, a, b});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.err.find(must_say), std::string::npos) << "wants '" << must_say << "'\n" << r.describe();
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.describe();
    EXPECT_FALSE(fs::exists(out));
  }
  // Usage: one input; an odd offset.
  EXPECT_EQ(run({"merge", dir.file("m.exr"), a}).exit_code, 2);
  const RunResult odd = run({"render", scene, "-o", dir.file("o.exr"), "--sample-offset", "3"});
  EXPECT_EQ(odd.exit_code, 2) << odd.describe();
  EXPECT_NE(odd.err.find("--sample-offset must be even"), std::string::npos) << odd.describe();
  EXPECT_FALSE(fs::exists(dir.file("o.exr")));
}

// The other refusals of merge_renders, on one real file changed in memory
// (a render of each case would cost a process start each).
TEST_F(Merge, RefusesOtherSizesSettingsAndCounts) {
  using odraz::render::MergeInput;
  MergeInput a;
  a.path = render("a.exr", 4, 0);
  a.image = img::read_image(a.path, &a.attrs);
  auto changed = [&](const std::string& path, auto&& edit) {
    MergeInput b = a;
    b.path = path;
    b.attrs["odraz:sampleRanges"] = std::string("7:4-7");
    edit(b);
    return b;
  };
  auto refuses = [&](const MergeInput& b, const std::string& must_say) {
    try {
      odraz::render::merge_renders({a, b});
      ADD_FAILURE() << "merged " << b.path;
    } catch (const odraz::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(must_say), std::string::npos) << "wants '" << must_say << "': " << e.what();
    }
  };
  // The edit itself merges (a control: only the edits below make it fail).
  EXPECT_NO_THROW(odraz::render::merge_renders({a, changed("b.exr", [](MergeInput&) {})}));
  refuses(changed("depth.exr", [](MergeInput& b) {
            std::string k = std::get<std::string>(b.attrs["odraz:settingsKey"]);
            k.replace(k.find("max_depth="), std::string("max_depth=64").size(), "max_depth=3");
            b.attrs["odraz:settingsKey"] = k;
          }),
          "depth.exr: odraz:settingsKey differs from " + a.path + "'s: max_depth=3, there max_depth=64");
  refuses(changed("size.exr", [](MergeInput& b) { b.image.height = 8, b.image.pixels.resize(b.image.pixels.size() / 2); }),
          "size.exr: the image is 24x8, " + a.path + " is 24x16");
  refuses(changed("ver.exr", [](MergeInput& b) { b.attrs["odraz:version"] = std::string("0.0.1"); }),
          "ver.exr: attribute odraz:version is '0.0.1'");
  refuses(changed("adaptive.exr", [](MergeInput& b) { b.attrs["odraz:adaptive"] = 1; }), "adaptive.exr: odraz:adaptive is 1");
  refuses(changed("count.exr", [](MergeInput& b) { b.attrs.erase("odraz:settingsKey"); }),
          "count.exr: no attribute odraz:settingsKey");
  refuses(changed("ranges.exr", [](MergeInput& b) { b.attrs["odraz:sampleRanges"] = std::string("7:9-2"); }),
          "ranges.exr: odraz:sampleRanges is malformed");
  // Two odd counts: the batch pairs would not line up.
  MergeInput odd_a = a;
  odd_a.attrs["odraz:spp"] = 3;
  odd_a.attrs["odraz:sampleRanges"] = std::string("7:0-2");
  MergeInput odd_b = changed("odd.exr", [](MergeInput& b) { b.attrs["odraz:spp"] = 3; });
  try {
    odraz::render::merge_renders({odd_a, odd_b});
    ADD_FAILURE() << "merged two odd counts";
  } catch (const odraz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd.exr: odraz:spp 3 is odd, as is"), std::string::npos) << e.what();
  }
}

// The checkpoint key holds the sample offset: a checkpoint of one range does
// not resume another.
TEST(SampleOffset, CheckpointKeyNamesTheOffset) {
  TempDir dir;
  odraz::render::RenderSettings s;
  const std::string k0 = odraz::render::checkpoint_key(s, "fp");
  s.sample_offset = 16;
  const std::string k16 = odraz::render::checkpoint_key(s, "fp");
  const std::string path = dir.file("c.ckp");
  odraz::render::write_checkpoint(path, k0, odraz::render::Film(2, 2, false), 2);
  try {
    odraz::render::read_checkpoint(path, k16);
    FAIL() << "resumed another sample range";
  } catch (const odraz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sample_offset=0, now sample_offset=16"), std::string::npos) << e.what();
  }
}

// The shares of a distributed pass (render/exchange.h): contiguous, even
// starts, proportional to the rates.
TEST(SplitSamples, SharesFollowTheRates) {
  using odraz::render::split_samples;
  EXPECT_EQ(split_samples(8, 24, {1.0, 1.0}), (std::vector<uint32_t>{8, 16, 24}));
  EXPECT_EQ(split_samples(0, 40, {3.0, 1.0}), (std::vector<uint32_t>{0, 30, 40}));
  EXPECT_EQ(split_samples(0, 7, {1.0, 1.0}), (std::vector<uint32_t>{0, 4, 7}));  // the odd tail last
  EXPECT_EQ(split_samples(4, 6, {1.0, 1.0, 1.0}), (std::vector<uint32_t>{4, 4, 6, 6}));
  EXPECT_EQ(split_samples(0, 20, {0.0, 1.0}), (std::vector<uint32_t>{0, 10, 20}));  // unknown: the mean
  for (uint32_t b : split_samples(2, 1000, {0.3, 1.7, 2.2, 0.9})) EXPECT_EQ(b % 2, 0u) << b;
}

}  // namespace
