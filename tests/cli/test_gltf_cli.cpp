// tests/cli/test_gltf_cli.cpp: the command line of issue 18's glTF features:
// `odraz info --extensions` (the list the required-extension refusal points
// to), `odraz info` listing KHR_materials_variants, `odraz render --variant`
// (an unknown name: exit 2 naming it, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/cli_runner.h"
#include "render/gltf_test_util.h"
#include "scene/gltf_loader.h"

namespace {

using cli_test::RunResult;
using cli_test::run_odraz;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace fs = std::filesystem;

std::string variants_scene(const TempDir& dir) {
  Doc d;
  const int pos = d.floats({-1, -1, 0, 1, -1, 0, -1, 1, 0}, "VEC3");
  d.add(d.materials, R"({"pbrMetallicRoughness":{"metallicFactor":0}})");
  d.add(d.materials, R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1],"metallicFactor":0}})");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                      R"(},"material":0,"extensions":{"KHR_materials_variants":{"mappings":[{"material":1,"variants":[0]}]}}}]})");
  d.add(d.nodes, "{\"mesh\":0}");
  d.extensions_used = {"KHR_materials_variants"};
  d.root_extensions = R"("KHR_materials_variants":{"variants":[{"name":"Red Shoe"}]})";
  gltf_test::write_file(dir.path / "v.gltf", d.json());
  return dir.file("v.gltf");
}

TEST(GltfCli, InfoListsTheSupportedExtensions) {
  const RunResult r = run_odraz({"info", "--extensions"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  std::string want;
  for (const std::string& e : odraz::scene::supported_required_extensions()) want += e + "\n";
  EXPECT_EQ(r.out, want);
  EXPECT_EQ(run_odraz({"info", "--extensions", "x.gltf"}).exit_code, 2);
}

TEST(GltfCli, VariantsAreListedAndChosen) {
  TempDir dir;
  const std::string f = variants_scene(dir);
  const RunResult info = run_odraz({"info", f});
  ASSERT_EQ(info.exit_code, 0) << info.describe();
  EXPECT_NE(info.out.find("variants (KHR_materials_variants, --variant NAME): 1\n  \"Red Shoe\"\n"), std::string::npos)
      << info.out;
  const RunResult ok = run_odraz({"render", f, "--variant", "Red Shoe", "-o", dir.file("ok.exr"), "--spp", "1",
                                  "--width", "4", "--height", "4", "-q"});
  EXPECT_EQ(ok.exit_code, 0) << ok.describe();
  const RunResult bad = run_odraz({"render", f, "--variant", "Blue Shoe", "-o", dir.file("bad.exr"), "--spp", "1",
                                   "--width", "4", "--height", "4"});
  EXPECT_EQ(bad.exit_code, 2) << bad.describe();
  EXPECT_NE(bad.err.find("--variant \"Blue Shoe\": no such variant (the file has \"Red Shoe\")"), std::string::npos)
      << bad.err;
  EXPECT_EQ(bad.err.find('\n'), bad.err.size() - 1) << "one line: " << bad.err;
  EXPECT_FALSE(fs::exists(dir.file("bad.exr")));
}

}  // namespace
