// tests/render/test_gltf_messages.cpp: refusals in plain words. Each file
// tinygltf refuses with a terse sentence ("unknown error", "Invalid glTF
// binary.", "JSON string too short.", nlohmann's exception codes) is refused
// with a message naming the file, the element and the cause, on one line,
// no sentence twice. Deterministic (no sampling).
#include <gtest/gtest.h>

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <set>
#include <string>

#include "render/gltf_test_util.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using gltf_test::Doc;
using gltf_test::TempDir;

struct Messages : ::testing::Test {
  TempDir dir;
  std::string refusal(const std::string& name, const std::string& bytes) {
    gltf_test::write_file(dir.path / name, bytes);
    try {
      scene::load_gltf(dir.file(name));
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(dir.file(name) + ": ", 0), 0u) << "does not start with the file: " << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << "more than one line: " << m;
      EXPECT_LT(m.size(), dir.file(name).size() + 240) << "too long: " << m;
      // No clause twice ("a: b; a: b"), compared after the file's name and
      // a "not a valid glTF ...: " lead (else the first clause, carrying
      // them, would never equal its repetition).
      std::string cause = m.substr(std::min(m.size(), dir.file(name).size() + 2));
      for (const char* lead : {"not a valid glTF file: ", "not a valid glTF binary (.glb): "})
        if (cause.rfind(lead, 0) == 0) cause = cause.substr(std::string(lead).size());
      std::set<std::string> seen;
      size_t start = 0;
      for (size_t i = 0; i <= cause.size(); ++i)
        if (i == cause.size() || cause.compare(i, 2, "; ") == 0) {
          EXPECT_TRUE(seen.insert(cause.substr(start, i - start)).second) << "repeated: " << m;
          start = i + 2;
        }
      for (const char* terse : {"unknown error", "Invalid glTF binary", "JSON string too short", "json.exception"})
        EXPECT_EQ(m.find(terse), std::string::npos) << m;
      return m.substr(dir.file(name).size() + 2);
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": not an InputError: " << e.what();
      return {};
    }
    ADD_FAILURE() << name << " loaded";
    return {};
  }
};

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

const std::string kAsset = R"("asset":{"version":"2.0"})";

TEST_F(Messages, JsonDocuments) {
  EXPECT_HAS(refusal("skin.gltf", "{" + kAsset + R"(,"skins":[{}]})"),
             "skin 0: the required property \"joints\" is missing");
  EXPECT_HAS(refusal("acc.gltf", "{" + kAsset + R"(,"accessors":[{"count":1,"type":"SCALAR","name":"a"}]})"),
             "accessor 0 \"a\": the required property \"componentType\" is missing");
  const std::string ovf = refusal("ovf.gltf", "{" + kAsset + ",\n\"nodes\":[{\"translation\":[1e309,0,0]}]}");
  EXPECT_HAS(ovf, "the JSON number 1e309 at line 2, column 26 is too large for a double");
  EXPECT_HAS(refusal("short.gltf", "{]"), "the JSON is malformed: expected a key at offset 1");
  EXPECT_HAS(refusal("empty.gltf", "{}"), "the required object \"asset\"");
  EXPECT_HAS(refusal("syntax.gltf", "{" + kAsset + ",\n \"nodes\": [}"), "the JSON is malformed: ");
  EXPECT_HAS(refusal("cam.gltf", "{" + kAsset + R"(,"cameras":[{"type":"perspective"}]})"),
             "camera 0: the required object \"perspective\" is missing");
  EXPECT_HAS(refusal("mat.gltf", "{" + kAsset + R"(,"materials":["red"]})"), "materials[0] is not a JSON object");
}

TEST_F(Messages, BufferWithoutUriIsNamed) {
  const std::string m = refusal(
      "uri.gltf", "{" + kAsset +
                      R"(,"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},)"
                      R"({"byteLength":4,"uri":""}]})");
  EXPECT_HAS(m, "buffer 1: it has an empty \"uri\"");
}

std::string u32(uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }

TEST_F(Messages, BrokenGlbContainers) {
  Doc d;
  d.triangle_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0});
  d.add(d.nodes, "{\"mesh\":0}");
  const std::string glb = d.glb();
  uint32_t json_len;
  std::memcpy(&json_len, glb.data() + 12, 4);
  EXPECT_HAS(refusal("cut.glb", glb.substr(0, glb.size() - 8)), "but the file holds only");
  EXPECT_HAS(refusal("tiny.glb", glb.substr(0, 8)), "the file holds 8 bytes, fewer than the 12 of a .glb header");
  EXPECT_HAS(refusal("magic.glb", "glTX" + glb.substr(4)), "does not start with the .glb magic");
  EXPECT_HAS(refusal("v1.glb", glb.substr(0, 4) + u32(1) + glb.substr(8)), "version 1");
  // The JSON chunk claims more than there is.
  std::string big = glb;
  const uint32_t more = json_len + 4096;
  std::memcpy(&big[12], &more, 4);
  EXPECT_HAS(refusal("big.glb", big), "chunk 0 (at byte 12), JSON: its " + std::to_string(more) + " bytes run past");
  // An empty JSON chunk; a BIN chunk first; two JSON chunks.
  EXPECT_HAS(refusal("nojson.glb", "glTF" + u32(2) + u32(20) + u32(0) + u32(0x4E4F534A)), "the JSON chunk is empty");
  EXPECT_HAS(refusal("bin.glb", "glTF" + u32(2) + u32(24) + u32(4) + u32(0x004E4942) + u32(0)),
             "the first chunk is BIN, not JSON");
  const std::string json_chunk = glb.substr(12, 8 + json_len);
  const std::string two = "glTF" + u32(2) + u32(uint32_t(12 + 2 * json_chunk.size())) + json_chunk + json_chunk;
  EXPECT_HAS(refusal("two.glb", two), "chunk 1 (at byte " + std::to_string(20 + json_len) + ") is a second JSON chunk");
}

// glTF 2.0: "client implementations must ignore chunks with unknown types";
// tinygltf 2.7 refused one right after the JSON chunk.
TEST_F(Messages, UnknownChunkAfterTheJsonIsIgnored) {
  Doc d;
  d.triangle_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0});
  d.add(d.nodes, "{\"mesh\":0}");
  // Embedded buffer: the .glb holds the JSON chunk only, then an unknown one.
  std::string js = d.json();
  while (js.size() % 4) js += ' ';
  const std::string glb = "glTF" + u32(2) + u32(uint32_t(12 + 8 + js.size() + 12)) + u32(uint32_t(js.size())) +
                          u32(0x4E4F534A) + js + u32(4) + u32(0x12345678) + u32(0);
  gltf_test::write_file(dir.path / "unknown.glb", glb);
  const scene::Scene sc = scene::load_gltf(dir.file("unknown.glb"));
  EXPECT_EQ(sc.meshes.size(), 1u);
}

TEST_F(Messages, RequiredExtensionsNameTheExtensionAndTheWayOut) {
  // Debian packages no Basis Universal transcoder: the refusal says what to
  // do, in one line.
  const std::string basisu = refusal(
      "d.gltf", "{" + kAsset + R"(,"extensionsUsed":["KHR_texture_basisu"],)"
                               R"("extensionsRequired":["KHR_texture_basisu"]})");
  EXPECT_HAS(basisu, "extensionsRequired: extension \"KHR_texture_basisu\" is required by the file, but odraz "
                     "cannot decode KTX2/Basis Universal textures");
  EXPECT_HAS(basisu, "`basisu -unpack FILE.ktx2`");
  EXPECT_EQ(basisu.find('\n'), std::string::npos) << basisu;
  const std::string other =
      refusal("o.gltf", "{" + kAsset + R"(,"extensionsUsed":["X_y"],"extensionsRequired":["X_y"]})");
  EXPECT_HAS(other, "odraz does not support it (`odraz info --extensions` lists those it does)");
  // The list is not in the message (it is `odraz info --extensions`).
  for (const std::string& e : scene::supported_required_extensions()) EXPECT_EQ(other.find(e), std::string::npos);
}

// docs/robustness.md: BUFFER_VIEW_INVALID_BYTE_STRIDE is refused: an index
// accessor's buffer view must not have a byteStride (glTF 2.0), used or not.
TEST_F(Messages, IndexBufferViewWithAByteStrideIsRefused) {
  for (bool used : {true, false}) {
    SCOPED_TRACE(used);
    Doc d;
    const int pos = d.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
    const int idx = d.accessor(d.view(gltf_test::bytes_of(std::vector<uint32_t>{0, 1, 2}), 4), gltf_test::kUInt, 3,
                               "SCALAR");
    d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                        "},\"indices\":" + std::to_string(idx) + "}]}");
    if (used) d.add(d.nodes, "{\"mesh\":0}");
    else d.add(d.nodes, "{\"name\":\"empty\"}");
    const std::string m = refusal(used ? "used.gltf" : "unused.gltf", d.json());
    EXPECT_HAS(m, "accessor 1 (indices of mesh 0 primitive 0): its buffer view 1 has byteStride 4");
    EXPECT_HAS(m, "BUFFER_VIEW_INVALID_BYTE_STRIDE");
  }
}

}  // namespace
