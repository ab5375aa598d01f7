// `odraz render --kernel` and `odraz info`'s effects report, run as a child
// process on the repository's Cornell box.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/cli_runner.h"
#include "image/image_io.h"
#include "render/gltf_test_util.h"

namespace fs = std::filesystem;
using cli_test::run_odraz;
using cli_test::RunResult;

namespace {

const std::string kScene = std::string(ODRAZ_SOURCE_DIR) + "/scenes/cornell-box.gltf";

std::string kernel_attr(const std::string& exr) {
  odraz::image::Attributes a;
  (void)odraz::image::read_image(exr, &a);
  const auto it = a.find("odraz:kernel");
  if (it == a.end()) return "<missing>";
  const std::string* s = std::get_if<std::string>(&it->second);
  return s ? *s : "<not a string>";
}

}  // namespace

TEST(KernelCli, RenderNamesTheKernelInSummaryAndExr) {
  ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
  gltf_test::TempDir dir;
  for (const std::string mode : {"auto", "general"}) {
    SCOPED_TRACE(mode);
    const std::string out = dir.file(mode + ".exr");
    const RunResult r = run_odraz({"render", kScene, "-o", out, "--width", "16", "--height", "16", "--spp", "2",
                                   "--kernel", mode, "--verbose"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const std::string kernel = mode == "auto" ? "lambert-lights" : "general";
    EXPECT_EQ(kernel_attr(out), kernel);
    EXPECT_NE(r.err.find("kernel " + kernel + " (--kernel " + mode + ")"), std::string::npos) << r.describe();
    EXPECT_NE(r.err.find("no transmissive material: refraction skipped"), std::string::npos) << r.describe();
    EXPECT_NE(r.err.find("no dispersion: RGB transport"), std::string::npos) << r.describe();
  }
  const RunResult bad = run_odraz({"render", kScene, "-o", dir.file("x.exr"), "--kernel", "fast"});
  EXPECT_EQ(bad.exit_code, 2) << bad.describe();
  EXPECT_NE(bad.err.find("--kernel must be auto or general"), std::string::npos) << bad.describe();
  EXPECT_FALSE(fs::exists(dir.file("x.exr")));
}

TEST(KernelCli, InfoListsSimulatedAndSkippedEffects) {
  ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
  const RunResult r = run_odraz({"info", kScene});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(r.out.find("kernel (path integrator, --kernel auto): lambert-lights"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("simulated: surface emission"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped:   refraction and total internal reflection -- no transmissive material: "
                       "refraction skipped"),
            std::string::npos)
      << r.out;
}
