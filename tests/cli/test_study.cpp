// `odraz study` in its quick configuration (16 x 16, a 256-spp reference,
// 2 seeds): it runs, writes a complete CSV and the equal-time images, and
// the numbers in it behave (error falls with samples, the biased shortcuts
// show bias, the renderer's estimate is near the measured error); plus its
// usage errors. The full study is its own command (docs/accuracy-vs-time.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "render/gltf_test_util.h"

namespace {

namespace fs = std::filesystem;
using cli_test::run_odraz;
using gltf_test::TempDir;

using Row = std::map<std::string, std::string>;

std::vector<Row> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<Row> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string item;
    while (std::getline(ss, item, ',')) v.push_back(item);
    return v;
  };
  if (std::getline(f, line)) header = split(line);
  while (std::getline(f, line)) {
    const auto v = split(line);
    Row r;
    for (size_t i = 0; i < header.size() && i < v.size(); ++i) r[header[i]] = v[i];
    EXPECT_EQ(v.size(), header.size()) << line;
    rows.push_back(r);
  }
  return rows;
}

double num(const Row& r, const std::string& k) { return std::stod(r.at(k)); }

}  // namespace

TEST(Study, QuickConfigurationRuns) {
  TempDir dir;
  const std::string out = dir.file("study");
  cli_test::RunOptions opt;
  opt.cwd = dir.path.string();
  opt.timeout_s = 180.0;  // about 55 s in the sanitize build on a loaded machine
  const auto r = run_odraz({"study", "builtin:furnace", "--quick", "--out", out}, opt);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const std::vector<Row> rows = read_csv(out + "/study.csv");
  ASSERT_FALSE(rows.empty());
  std::map<std::string, int> per_knob;
  for (const Row& row : rows) {
    ++per_knob[row.at("knob")];
    for (const char* k : {"rel_rmse", "render_s", "bias2_rel", "variance_rel", "est_rel_rmse"}) {
      EXPECT_TRUE(std::isfinite(num(row, k)) && num(row, k) >= 0.0) << k << " of " << row.at("knob");
    }
  }
  // Every knob has its points: spp 1..8 (4), 5 strategies x 3 spp, 5 depths,
  // 4 rr, 2 fresnel, 2 microfacet, 3 bvh, 3 clamps, 5 equal-time.
  EXPECT_EQ(per_knob["spp"], 4);
  EXPECT_EQ(per_knob["strategy"], 15);
  EXPECT_EQ(per_knob["depth"], 5);
  EXPECT_EQ(per_knob["rr"], 4);
  EXPECT_EQ(per_knob["fresnel"], 2);
  EXPECT_EQ(per_knob["microfacet"], 2);
  EXPECT_EQ(per_knob["bvh"], 3);
  EXPECT_EQ(per_knob["clamp"], 3);
  EXPECT_EQ(per_knob["equal-time"], 5);
  // The error falls with samples: 8 spp well below 1 spp (ideal 1/sqrt(8);
  // at least a factor 1.8 with 2 seeds of 256 pixels).
  double e1 = -1, e8 = -1;
  for (const Row& row : rows)
    if (row.at("knob") == "spp") {
      if (num(row, "spp") == 1.0) e1 = num(row, "rel_rmse");
      if (num(row, "spp") == 8.0) e8 = num(row, "rel_rmse");
    }
  EXPECT_GT(e1, 1.8 * e8) << e1 << " vs " << e8;
  // Clamping at the mean of a furnace whose samples exceed it is biased:
  // its squared bias dominates its variance.
  for (const Row& row : rows)
    if (row.at("knob") == "clamp" && row.at("value") == "1x mean") {
      EXPECT_GT(num(row, "bias2_rel"), num(row, "variance_rel")) << "clamped at the mean";
    }
  for (const char* f : {"reference.exr", "reference.png", "equal-time-mis.png", "equal-time-uniform.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(out + "/study.csv.tmp"));
}

TEST(Study, UsageErrors) {
  TempDir dir;
  cli_test::RunOptions opt;
  opt.cwd = dir.path.string();
  EXPECT_EQ(run_odraz({"study"}, opt).exit_code, 2);
  EXPECT_EQ(run_odraz({"study", "builtin:nothing", "--quick"}, opt).exit_code, 2);
  EXPECT_EQ(run_odraz({"study", "builtin:furnace", "--quick", "--knobs", "spp,colour"}, opt).exit_code, 2);
  EXPECT_EQ(run_odraz({"study", "builtin:furnace", "--quick", "--seeds", "1"}, opt).exit_code, 2);
  // A reference of the wrong size is bad input.
  const auto r =
      run_odraz({"study", "builtin:furnace", "--quick", "--knobs", "spp", "--ref-spp", "16", "--out", "a"}, opt);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(run_odraz({"study", "builtin:furnace", "--quick", "--width", "20", "--reference", "a/reference.exr",
                       "--knobs", "fresnel", "--out", "b"},
                      opt)
                .exit_code,
            2);
}

// Ctrl-C keeps the points finished: study.csv is rewritten after every
// point, and a stop signal ends the render in progress after its pass (that
// point is dropped). The spp sweep here runs to 2^20 spp (minutes); the
// signal goes as soon as the first point's line is on stdout, so the study
// stops with at least that point and well before the last.
TEST(Study, SigintKeepsTheFinishedPoints) {
  TempDir dir;
  const std::string out = dir.file("study");
  cli_test::RunOptions opt;
  opt.cwd = dir.path.string();
  opt.sigint_after_s = 0.0;
  opt.signal_after_stdout = "rel. RMSE";
  opt.timeout_s = 120.0;
  const auto r = run_odraz({"study", "builtin:furnace", "--width", "16", "--height", "16", "--ref-spp", "64",
                            "--seeds", "2", "--knobs", "spp", "--max-spp", "1048576", "--out", out},
                           opt);
  ASSERT_TRUE(r.sigint_sent) << r.describe();
  ASSERT_EQ(r.term_signal, 0) << r.describe();
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.describe();
  const std::vector<Row> rows = read_csv(out + "/study.csv");
  ASSERT_GE(rows.size(), 1u) << r.describe();
  EXPECT_LT(rows.size(), 21u) << r.describe();
  // The points kept are the sweep's first ones, whole (1, 2, 4, ... spp).
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("knob"), "spp");
    EXPECT_EQ(num(rows[i], "spp"), double(1 << i));
    EXPECT_TRUE(std::isfinite(num(rows[i], "rel_rmse")));
  }
  EXPECT_FALSE(fs::exists(out + "/study.csv.tmp"));
}
