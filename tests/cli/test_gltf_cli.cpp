// tests/cli/test_gltf_cli.cpp: the command line of issue 18's glTF features:
// `odraz info --extensions` (the list the required-extension refusal points
// to), `odraz info` listing KHR_materials_variants, `odraz render --variant`
// (an unknown name: exit 2 naming it, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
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

// Refusals whose words come from tinygltf: plain words naming the element,
// one line, no sentence twice, from `odraz info` and `odraz render` alike
// (exit 2, nothing written).
TEST(GltfCli, TinygltfRefusalsNameTheElementOnce) {
  TempDir dir;
  const std::string a = R"("asset":{"version":"2.0"})";
  const struct {
    const char* name;
    std::string json;
    const char* want;
  } cases[] = {
      {"view.gltf", "{" + a + R"(,"images":[{"bufferView":3},{"bufferView":4}]})", "image 0: buffer view 3 does not exist"},
      {"both.gltf", "{" + a + R"(,"images":[{"uri":"x.png","bufferView":0}]})",
       "image 0: it has both a \"uri\" and a \"bufferView\" (glTF allows one of them)"},
      {"indices.gltf",
       "{" + a + R"(,"accessors":[{"componentType":5123,"count":3,"type":"SCALAR"}],)"
                 R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":0},{"attributes":{"POSITION":0},"indices":0}]}]})",
       "accessor 0 (the indices of a primitive): it has no buffer view, or one that does not exist"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    gltf_test::write_file(dir.path / c.name, c.json);
    const std::string f = dir.file(c.name);
    for (const char* cmd : {"info", "render"}) {
      const RunResult r = std::string(cmd) == "info"
                              ? run_odraz({"info", f})
                              : run_odraz({"render", f, "-o", dir.file("o.exr"), "--spp", "1", "--width", "4", "--height", "4"});
      EXPECT_EQ(r.exit_code, 2) << r.describe();
      EXPECT_NE(r.err.find(f + ": not a valid glTF file: " + c.want), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
      for (const char* terse : {"not found in the scene", "invalid bufferView", "should be defined", "image["})
        EXPECT_EQ(r.err.find(terse), std::string::npos) << r.err;
      // No sentence twice: the expected one once, and each "; "-separated
      // clause of the cause (after the file's name) once.
      const size_t at = r.err.find(c.want);
      EXPECT_EQ(r.err.find(c.want, at + 1), std::string::npos) << "twice: " << r.err;
      const std::string head = f + ": not a valid glTF file: ";
      const size_t h = r.err.find(head);
      const std::string m = h == std::string::npos ? r.err : r.err.substr(h + head.size(), r.err.size() - h - head.size() - 1);
      std::set<std::string> seen;
      size_t start = 0;
      for (size_t i = 0; i <= m.size(); ++i)
        if (i == m.size() || m.compare(i, 2, "; ") == 0) {
          EXPECT_TRUE(seen.insert(m.substr(start, i - start)).second) << "repeated: " << m;
          start = i + 2;
        }
      EXPECT_FALSE(fs::exists(dir.file("o.exr")));
    }
  }
}
