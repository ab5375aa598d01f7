// tests/render/test_robustness_loader.cpp: the loader's limits (checked
// before allocation) and the error paths tests/render/test_gltf_loader.cpp
// does not already cover (docs/robustness.md). Small files written by the
// test; deterministic, no tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "render/gltf_test_util.h"
#include "render/material.h"
#include "render/texture.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using namespace odraz::scene;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace fs = std::filesystem;

const std::vector<float> kTri = {0, 0, 0, 1, 0, 0, 0, 1, 0};

struct Robust : ::testing::Test {
  TempDir dir;
  std::string error_of_text(const std::string& text, const LoadOptions& opt = {}, const std::string& name = "bad.gltf") {
    gltf_test::write_file(dir.path / name, text);
    try {
      load_gltf(dir.file(name), opt);
    } catch (const InputError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected InputError, got: " << e.what();
      return {};
    }
    ADD_FAILURE() << "expected InputError, but the file loaded";
    return {};
  }
  std::string error_of(const Doc& d, const LoadOptions& opt = {}) { return error_of_text(d.json(), opt); }
};

#define EXPECT_HAS(msg, part) EXPECT_NE(std::string(msg).find(part), std::string::npos) << "message: " << (msg)

// ---- limits --------------------------------------------------------------------

TEST_F(Robust, AccessorWithoutBufferViewIsChargedBeforeAllocation) {
  // 2^28 - 1 VEC4 floats of zeros (4 GiB) from a file of a few hundred bytes:
  // refused by the default 2 GiB budget before a byte is allocated.
  Doc d;
  const int pos = d.accessor(-1, gltf_test::kFloat, (size_t(1) << 28) - 1, "VEC3");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const std::string m = error_of(d);
  EXPECT_HAS(m, "bad.gltf");
  EXPECT_HAS(m, "accessor 0");
  EXPECT_HAS(m, "past the limit of 2147483648 bytes");
}

TEST_F(Robust, OneAccessorUsedByManyPrimitivesExhaustsTheBudget) {
  // 300 vertices (3.6 KB decoded) used by 64 primitives: 230 KB decoded
  // from a 4 KB buffer. A 100 KB budget refuses it, naming the primitive's accessor.
  Doc d;
  std::vector<float> p(900, 0.0f);
  for (size_t i = 0; i < p.size(); ++i) p[i] = float(i % 7);
  const int pos = d.floats(p, "VEC3");
  std::string prims;
  for (int k = 0; k < 64; ++k) prims += std::string(k ? "," : "") + "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}";
  d.add(d.meshes, "{\"primitives\":[" + prims + "]}");
  d.add(d.nodes, "{\"mesh\":0}");
  LoadOptions opt;
  opt.limits.decoded_bytes = 100000;
  EXPECT_HAS(error_of(d, opt), "past the limit of 100000 bytes");
  opt.limits.decoded_bytes = 1000000;  // and within a larger one it loads
  gltf_test::write_file(dir.path / "ok.gltf", d.json());
  EXPECT_EQ(load_gltf(dir.file("ok.gltf"), opt).meshes.at(0).primitives.size(), 64u);
}

TEST_F(Robust, FileSizesAreCheckedBeforeReading) {
  Doc d;
  d.triangle_mesh(kTri);
  d.add(d.nodes, "{\"mesh\":0}");
  gltf_test::write_file(dir.path / "t.bin", d.bin);
  gltf_test::write_file(dir.path / "t.gltf", d.json("t.bin"));
  LoadOptions opt;
  opt.limits.resource_bytes = 4096;  // the .gltf fits, its 48-byte .bin too
  EXPECT_NO_THROW(load_gltf(dir.file("t.gltf"), opt));
  opt.limits.resource_bytes = 40;  // the .gltf itself is larger
  try {
    load_gltf(dir.file("t.gltf"), opt);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "t.gltf: the file holds");
  }
  // The buffer over the limit and the .gltf under it.
  const size_t main_size = fs::file_size(dir.path / "t.gltf");
  // Make the .bin larger than the .gltf.
  gltf_test::write_file(dir.path / "t.bin", d.bin + std::string(main_size + 100, '\0'));
  Doc d2 = d;
  d2.declared_byte_length = long(d.bin.size() + main_size + 100);
  gltf_test::write_file(dir.path / "t3.gltf", d2.json("t.bin"));
  opt.limits.resource_bytes = fs::file_size(dir.path / "t3.gltf") + 10;
  try {
    load_gltf(dir.file("t3.gltf"), opt);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "t3.gltf");
    EXPECT_HAS(e.what(), "URI \"t.bin\": the file holds");
    EXPECT_HAS(e.what(), "more than the limit of");
  }
}

// An image header that declares `w` x `h` (nothing behind it to decode).
std::string fake_png(uint32_t w, uint32_t h) {
  std::string s = gltf_test::png(1, 1, 3, {1, 2, 3});
  for (int k = 0; k < 4; ++k) {
    s[size_t(16 + k)] = char((w >> (24 - 8 * k)) & 0xFF);
    s[size_t(20 + k)] = char((h >> (24 - 8 * k)) & 0xFF);
  }
  return s;
}
std::string fake_jpeg(uint16_t w, uint16_t h) {
  std::string s = "\xFF\xD8\xFF\xE0";
  s += std::string("\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00", 16);
  s += std::string("\xFF\xC0\x00\x11\x08", 5);
  s += char(h >> 8), s += char(h & 0xFF), s += char(w >> 8), s += char(w & 0xFF);
  s += std::string("\x03\x01\x22\x00\x02\x11\x01\x03\x11\x01", 10);
  return s;
}
std::string fake_gif(uint16_t w, uint16_t h) {
  std::string s = "GIF89a";
  s += char(w & 0xFF), s += char(w >> 8), s += char(h & 0xFF), s += char(h >> 8);
  return s + std::string("\x00\x00\x00", 3);
}

TEST_F(Robust, ImageDimensionsAreCheckedFromTheHeaderBeforeDecoding) {
  struct Case {
    const char* what;
    std::string bytes;
    const char* mime;
    const char* expect;
  };
  const Case cases[] = {
      {"PNG 60000 x 60000", fake_png(60000, 60000), "image/png", "declares 60000 x 60000 texels"},
      {"PNG 9000 x 1", fake_png(9000, 1), "image/png", "declares 9000 x 1 texels"},
      {"JPEG 10000 x 10000", fake_jpeg(10000, 10000), "image/jpeg", "declares 10000 x 10000 texels"},
      {"GIF 65535 x 2", fake_gif(65535, 2), "image/gif", "declares 65535 x 2 texels"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Doc d;
    const int img_view = d.view(c.bytes);
    d.add(d.images, "{\"bufferView\":" + std::to_string(img_view) + ",\"mimeType\":\"" + c.mime + "\"}");
    d.add(d.textures, "{\"source\":0}");
    d.add(d.materials, "{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}");
    d.triangle_mesh(kTri, {}, 0);
    d.add(d.nodes, "{\"mesh\":0}");
    const std::string m = error_of(d);
    EXPECT_HAS(m, "image 0");
    EXPECT_HAS(m, c.expect);
  }
}

TEST_F(Robust, PrimitiveAndInstanceCountsAreLimited) {
  Doc d;
  d.triangle_mesh(kTri);
  const std::string p = "{\"attributes\":{\"POSITION\":0}}";
  d.meshes[0] = "{\"primitives\":[" + p + "," + p + "," + p + "]}";
  for (int i = 0; i < 5; ++i) d.add(d.nodes, "{\"mesh\":0}");
  d.scenes.push_back("{\"nodes\":[0,1,2,3,4]}");
  LoadOptions opt;
  opt.limits.primitives = 2;
  EXPECT_HAS(error_of(d, opt), "meshes: 3 primitives exceed the limit of 2");
  opt.limits.primitives = 3;
  opt.limits.instances = 4;
  const std::string m = error_of(d, opt);
  EXPECT_HAS(m, "node 4");
  EXPECT_HAS(m, "exceeds the limit of 4 instances");
  // EXT_mesh_gpu_instancing counts each instance.
  Doc g;
  g.triangle_mesh(kTri);
  const int t = g.floats({0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 4, 0, 0}, "VEC3");
  g.extensions_used = {"EXT_mesh_gpu_instancing"};
  g.add(g.nodes, "{\"mesh\":0,\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":" +
                     std::to_string(t) + "}}}}");
  EXPECT_HAS(error_of(g, opt), "placing 5 more instances exceeds the limit of 4");
}

TEST_F(Robust, UnreachableNodeChainsAndCyclesAreRefusedToo) {
  // A chain of 300 nodes no scene lists: deeper than the 256-level limit.
  std::string nodes;
  for (int i = 0; i < 300; ++i) nodes += std::string(i ? "," : "") + "{\"children\":[" + std::to_string(i + 1) + "]}";
  nodes += ",{}";
  const std::string head = "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[]}],\"nodes\":[";
  EXPECT_HAS(error_of_text(head + nodes + "]}"), "deeper than 256 levels");
  // A cycle no scene reaches.
  EXPECT_HAS(error_of_text(head + "{\"children\":[1]},{\"children\":[0]}]}"), "has a cycle");
  // A mesh no node uses, naming an accessor that does not exist.
  EXPECT_HAS(error_of_text("{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":[{\"attributes\":"
                           "{\"POSITION\":3}}]}]}"),
             "mesh 0 primitive 0: accessor (POSITION) 3 does not exist");
}

// ---- error paths not covered elsewhere ---------------------------------------------

TEST_F(Robust, DataUriBufferOfTheWrongSize) {
  Doc d;
  d.triangle_mesh(kTri);
  d.add(d.nodes, "{\"mesh\":0}");
  d.declared_byte_length = long(d.bin.size() + 12);  // the data: URI holds 12 bytes fewer
  const std::string m = error_of(d);
  EXPECT_HAS(m, "bad.gltf");
  EXPECT_HAS(m, "byteLength");
}

TEST_F(Robust, HugeUrisGiveAShortMessageAndNoStackOverflow) {
  // A 4 MB base64 data: URI whose size differs from byteLength, and a 4 MB
  // file name: tinygltf's message quotes them. The message was once tidied
  // with std::regex, whose recursion overflowed the stack on them (SIGSEGV).
  const std::string head = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":7,\"uri\":\"";
  std::string m = error_of_text(head + "data:application/octet-stream;base64," + std::string(4000000, 'A') + "\"}]}");
  EXPECT_HAS(m, "base64,...");
  EXPECT_LT(m.size(), 1000u);
  m = error_of_text(head + std::string(4000000, 'b') + ".bin\"}]}");
  EXPECT_HAS(m, "not found");
  EXPECT_LT(m.size(), 1000u);
}

TEST_F(Robust, UnknownSchemesAndEncodedDotDotAreRefused) {
  for (const std::string uri : {"file:///etc/passwd", "http://example.com/x.bin", "%2e%2e/x.bin", "sub/%2E%2E/../x.bin",
                                "C:/x.bin", "\\\\server\\share\\x.bin"}) {
    SCOPED_TRACE(uri);
    Doc d;
    d.triangle_mesh(kTri);
    d.add(d.nodes, "{\"mesh\":0}");
    std::string j = d.json("PLACEHOLDER");
    j.replace(j.find("PLACEHOLDER"), 11, uri == "\\\\server\\share\\x.bin" ? "\\\\\\\\server\\\\share\\\\x.bin" : uri);
    const std::string m = error_of_text(j);
    EXPECT_HAS(m, "bad.gltf");
    EXPECT_HAS(m, "URI");
  }
}

TEST_F(Robust, EmptySceneLoadsWithNothingToDraw) {
  const Scene s = [&] {
    gltf_test::write_file(dir.path / "empty.gltf", "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[]}]}");
    return load_gltf(dir.file("empty.gltf"));
  }();
  EXPECT_TRUE(s.instances.empty());
  EXPECT_TRUE(s.world_bounds().empty());
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_HAS(s.warnings[0], "places no meshes");
}

TEST_F(Robust, NegativeOrNonFiniteLobeParametersAreRefusedWhenTheMaterialIsBuilt) {
  // The loader keeps the numbers (finite floats); the lobe's own parameter
  // rules refuse negative albedos when the render builds the material.
  // NaN cannot be written in JSON; 1e400 is refused by the JSON parser.
  struct Case {
    std::string ext;
    const char* expect;
    bool at_load;
  };
  const Case cases[] = {
      {"{\"lobe\":\"lambert\",\"rho\":[-0.5,0.5,0.5]}", "rho", false},
      {"{\"lobe\":\"ward\",\"alpha_x\":-0.1,\"alpha_y\":0.2}", "alpha_x", false},
      {"{\"lobe\":\"lambert\",\"rho\":1e400}", "the JSON number 1e400 at line 1, column", true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.ext);
    Doc d;
    d.extensions_used = {"ODRAZ_materials_bsdf"};
    d.add(d.materials, "{\"name\":\"m\",\"extensions\":{\"ODRAZ_materials_bsdf\":" + c.ext + "}}");
    d.triangle_mesh(kTri, {}, 0);
    d.add(d.nodes, "{\"mesh\":0}");
    if (c.at_load) {
      EXPECT_HAS(error_of(d), c.expect);
      continue;
    }
    gltf_test::write_file(dir.path / "m.gltf", d.json());
    const Scene s = load_gltf(dir.file("m.gltf"));
    const render::Textures tex(s);
    try {
      const render::Materials mats(s, tex);
      ADD_FAILURE() << "the material was built";
    } catch (const InputError& e) {
      EXPECT_HAS(e.what(), "m.gltf");
      EXPECT_HAS(e.what(), c.expect);
    }
  }
}

}  // namespace
