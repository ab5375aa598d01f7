// tests/render/test_shared_assets.cpp: the real files of ../shared/assets
// (README there), rendered, not only loaded: every Khronos sample model
// (one variant each) renders at 8 x 8 pixels and 2 samples without error or a
// non-finite or negative value, and every glTF validator test file either
// renders or is refused with an InputError (the CLI's exit code 2) naming
// the file; none crashes or hangs (the sanitizer build runs this too). Files
// whose validator test names a data-unusable error are refused (see
// must_refuse). Skips, saying so, when the folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <regex>

#include "geometry/geometry.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
namespace fs = std::filesystem;

const fs::path kAssets = fs::path(ODRAZ_SOURCE_DIR) / ".." / "shared" / "assets";

enum class Outcome { Rendered, Refused };

// Loads and renders `path` (8 x 8, 2 spp, depth 3). Refusals come back as
// the InputError's message in *why; any other exception propagates.
Outcome load_and_render(const fs::path& path, std::string* why) {
  try {
    const scene::Scene s = scene::load_gltf(path.string());
    const geometry::Geometry geo(s);
    render::RenderSettings st;
    st.width = st.height = 8;
    st.spp = 2;
    st.max_depth = 3;
    st.threads = 2;
    st.aovs = {render::Aov::Albedo, render::Aov::Normal, render::Aov::Depth, render::Aov::Variance};
    const render::RenderResult r = render::render(s, geo, st);
    for (float v : r.image.pixels)
      if (!std::isfinite(v)) {
        ADD_FAILURE() << path << ": a non-finite pixel value";
        break;
      }
    for (size_t i = 0; i < r.image.pixels.size(); i += size_t(r.image.channels()))
      if (r.image.pixels[i] < 0.0f || r.image.pixels[i + 1] < 0.0f || r.image.pixels[i + 2] < 0.0f) {
        ADD_FAILURE() << path << ": a negative pixel value";
        break;
      }
    return Outcome::Rendered;
  } catch (const InputError& e) {
    *why = e.what();
    return Outcome::Refused;
  }
}

TEST(SharedAssets, EverySampleModelRenders) {
  const fs::path root = kAssets / "gltf";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no sample models at " << root << " (shared assets absent)";
  int rendered = 0;
  std::vector<std::string> refused;
  // One variant per model (glTF/, else the first glTF-*): the variants hold
  // the same scene, and test_gltf_loader loads all of them; decoding the
  // textures dominates the time.
  for (const auto& model : fs::directory_iterator(root)) {
    if (!model.is_directory()) continue;
    std::vector<fs::path> variants;
    for (const auto& variant : fs::directory_iterator(model.path()))
      if (variant.is_directory() && variant.path().filename().string().rfind("glTF", 0) == 0)
        variants.push_back(variant.path());
    std::sort(variants.begin(), variants.end());
    if (variants.size() > 1) variants.resize(1);  // "glTF" sorts before "glTF-Binary", ...
    for (const fs::path& variant : variants) {
      for (const auto& f : fs::directory_iterator(variant)) {
        const std::string ext = f.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        const std::string rel = fs::relative(f.path(), root).string();
        std::string why;
        try {
          if (load_and_render(f.path(), &why) == Outcome::Rendered) {
            ++rendered;
          } else {
            // The refusals test_gltf_loader accepts: an unsupported
            // required extension, point/line primitives.
            const bool ok = why.find("extensionsRequired") != std::string::npos ||
                            why.find("odraz renders surfaces") != std::string::npos;
            EXPECT_TRUE(ok) << rel << ": " << why;
            refused.push_back(rel + ": " + why);
          }
        } catch (const std::exception& e) {
          ADD_FAILURE() << rel << ": neither rendered nor an InputError: " << e.what();
        }
      }
    }
  }
  std::cout << "[ sample models ] " << rendered << " rendered, " << refused.size() << " refused\n";
  for (const auto& r : refused) std::cout << "  " << r << "\n";
  EXPECT_GE(rendered, 25);
}

// The validator's report files are not in shared/assets (README promises
// them; they are absent), so which files hold data-unusable errors is taken
// from the test's own name, which names the error: bad JSON, a broken GLB
// container, a buffer shorter than declared, an index that resolves to
// nothing the render uses, an accessor or buffer view out of range.
bool must_refuse(const std::string& rel) {
  static const std::regex unusable(
      R"(^base/data/(json/(empty_file|invalid_object))"
      R"(|glb/(chunk_too_big|empty_json_chunk|invalid_magic|truncated_chunk_data|zero_length|only_bin_chunk|two_empty_json_chunks))"
      R"(|buffer/(invalid_uri_data|invalid_uri_data_bytelength))"
      R"(|buffer_view/(invalid_length|invalid_stride_too_big))"
      R"(|node/(node_loop|node_parent_override))"
      R"(|[a-z_]+/unresolved_[a-z_]+))"  // an index that names nothing, in a core object
      R"(\.gl(tf|b)$)");
  return std::regex_search(rel, unusable);
}

TEST(SharedAssets, EveryValidatorFileRendersOrIsRefused) {
  const fs::path root = kAssets / "gltf-invalid" / "test";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no validator files at " << root << " (shared assets absent)";
  int rendered = 0, refused = 0, expected_refusals = 0;
  std::vector<fs::path> files;
  for (const auto& f : fs::recursive_directory_iterator(root)) {
    const std::string ext = f.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") files.push_back(f.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const std::string rel = fs::relative(f, root).string();
    std::string why;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const Outcome o = load_and_render(f, &why);
      if (o == Outcome::Rendered) {
        ++rendered;
        EXPECT_FALSE(must_refuse(rel)) << rel << ": its data is unusable, but it rendered";
      } else {
        ++refused;
        EXPECT_NE(why.find(f.string()), std::string::npos) << rel << ": the message does not name the file: " << why;
        EXPECT_EQ(why.find('\n'), std::string::npos) << rel << ": more than one line: " << why;
      }
      expected_refusals += must_refuse(rel) ? 1 : 0;
    } catch (const std::exception& e) {
      ADD_FAILURE() << rel << ": neither rendered nor an InputError: " << e.what();
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(dt, 30.0) << rel << " took " << dt << " s";
    if (std::getenv("ODRAZ_VERBOSE_ASSETS"))
      std::cout << (why.empty() ? "rendered " : "refused  ") << rel << (why.empty() ? "" : ": ") << why << "\n";
  }
  std::cout << "[ validator files ] " << files.size() << " files: " << rendered << " rendered, " << refused
            << " refused (" << expected_refusals << " of them required to be)\n";
  EXPECT_GT(files.size(), 100u);
  EXPECT_GE(expected_refusals, 20);
}

// The refusals issue 18 named, in plain words (tinygltf said "Invalid glTF
// binary.", "JSON string too short.", "unknown error", or listed every
// supported extension): each names the element and the cause.
TEST(SharedAssets, ValidatorRefusalsSayWhatIsWrong) {
  const fs::path root = kAssets / "gltf-invalid" / "test";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no validator files at " << root << " (shared assets absent)";
  const std::vector<std::pair<std::string, std::string>> expect = {
      {"base/data/glb/chunk_too_big.glb", "declares a total length of 13 bytes, too small"},
      {"base/data/glb/empty_json_chunk.glb", "the JSON chunk is empty"},
      {"base/data/glb/invalid_magic.glb", "does not start with the .glb magic \"glTF\""},
      {"base/data/glb/only_bin_chunk.glb", "the first chunk is BIN, not JSON"},
      {"base/data/glb/truncated_chunk_data.glb", "declares 48 bytes but the file holds only 47 (truncated)"},
      {"base/data/glb/two_empty_json_chunks.glb", "the JSON chunk is empty"},
      {"base/data/glb/two_valid_json_chunks.glb", "chunk 1 (at byte 48) is a second JSON chunk"},
      {"base/data/glb/misplaced_bin_chunk.glb", "chunk 2 (at byte 88) is a BIN chunk out of place"},
      {"base/data/glb/unknown_chunk.glb", "the first chunk is of unknown type 0x4E4B4E55, not JSON"},
      {"base/data/glb/zero_length.glb", "declares a total length of 0 bytes"},
      {"base/data/json/invalid_object.gltf", "the JSON document is an array, not an object"},
      {"base/data/root/empty_object.gltf", "the required object \"asset\""},
      {"base/data/root/invalid_array_elements.gltf", "materials[0] is not a JSON object"},
      {"base/data/accessor/empty_object.gltf", "accessor 0: the required property \"componentType\" is missing"},
      {"base/data/buffer/zero_bytelength.gltf", "buffer 0: it has no \"uri\""},
      {"base/data/buffer/valid_placeholder.glb", "buffer 1: it has no \"uri\""},
      {"base/data/root/undefined_used_extensions.gltf",
       "extension \"KHR_extension\" is required by the file, but odraz does not support it (`odraz info --extensions`"},
      {"ext/KHR_lights_punctual/data/light/empty_light_object.gltf",
       "KHR_lights_punctual light 0: the required property \"type\" is missing"},
      {"ext/KHR_lights_punctual/data/light/spot_light_without_spot_object.gltf", "a spot light needs its \"spot\""},
  };
  for (const auto& [rel, part] : expect) {
    const fs::path f = root / rel;
    std::string why;
    try {
      scene::load_gltf(f.string());
      ADD_FAILURE() << rel << " loaded";
    } catch (const InputError& e) {
      why = e.what();
    }
    EXPECT_NE(why.find(f.string() + ": "), std::string::npos) << why;
    EXPECT_NE(why.find(part), std::string::npos) << rel << ": " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

}  // namespace
