// tests/render/test_gltf_loader.cpp: glTF 2.0 into odraz::scene::Scene.
// Every small scene is written from the test into a temporary folder
// (gltf_test_util.h); the Khronos sample models and the validator's broken
// files are used from ../shared/assets when that folder exists. All checks
// are deterministic (no sampling): float tolerances are a few ulps of the
// values involved (1e-5 relative), or the 8/16-bit quantisation step for
// normalised integers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <unistd.h>

#include "render/gltf_test_util.h"
#include "scene/describe.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using namespace odraz::scene;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace fs = std::filesystem;

constexpr float kTol = 1e-5f;

// One triangle in the z = 0 plane.
const std::vector<float> kTri = {0, 0, 0, 1, 0, 0, 0, 1, 0};

struct LoaderTest : ::testing::Test {
  TempDir dir;

  Scene load(const Doc& d, const std::string& name = "t.gltf", const LoadOptions& opt = {}) {
    gltf_test::write_file(dir.path / name, d.json());
    return load_gltf(dir.file(name), opt);
  }
  // The InputError message of loading `text` as `name`; fails the test if
  // loading succeeds or throws anything else.
  std::string error_of_text(const std::string& text, const std::string& name = "bad.gltf",
                            const LoadOptions& opt = {}) {
    gltf_test::write_file(dir.path / name, text);
    return error_of_file(dir.file(name), opt);
  }
  std::string error_of(const Doc& d, const std::string& name = "bad.gltf", const LoadOptions& opt = {}) {
    return error_of_text(d.json(), name, opt);
  }
  static std::string error_of_file(const std::string& path, const LoadOptions& opt = {}) {
    try {
      load_gltf(path, opt);
    } catch (const InputError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
      return {};
    }
    ADD_FAILURE() << "expected InputError, but " << path << " loaded";
    return {};
  }
};

// Message checks: the file is named, and so is the element.
#define EXPECT_NAMES(msg, file, element)                                         \
  do {                                                                           \
    const std::string _m = (msg);                                                \
    EXPECT_NE(_m.find(file), std::string::npos) << "message: " << _m;           \
    EXPECT_NE(_m.find(element), std::string::npos) << "message: " << _m;        \
  } while (0)

void expect_mat_near(const Mat4& a, const Mat4& b, float tol = kTol) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], tol) << "column " << c << " row " << r;
}

void expect_vec_near(Vec3 a, Vec3 b, float tol = kTol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// =============================================================================
// Structure: transforms, hierarchy, instancing
// =============================================================================
TEST_F(LoaderTest, TrsAndMatrixGiveTheSameTransform) {
  Doc d;
  d.triangle_mesh(kTri);
  // TRS: translate (1, 2, 3), rotate 90 deg about z, scale 2. Quaternion for
  // 90 deg about z: (0, 0, sin 45, cos 45).
  const float s = std::sqrt(0.5f);
  d.add(d.nodes, "{\"mesh\":0,\"translation\":[1,2,3],\"rotation\":[0,0," + std::to_string(s) + "," +
                     std::to_string(s) + "],\"scale\":[2,2,2]}");
  // The same as a column-major matrix: columns R S = (0,2,0), (-2,0,0), (0,0,2).
  d.add(d.nodes, "{\"mesh\":0,\"matrix\":[0,2,0,0, -2,0,0,0, 0,0,2,0, 1,2,3,1]}");
  d.scenes = {"{\"nodes\":[0,1]}"};
  const Scene sc = load(d);
  ASSERT_EQ(sc.instances.size(), 2u);
  expect_mat_near(sc.instances[0].object_to_world, sc.instances[1].object_to_world);
  // Vertex (1, 0, 0) -> R S -> (0, 2, 0) -> + T = (1, 4, 3).
  const Vec3 p = Vec3(sc.instances[0].object_to_world * Vec4(1, 0, 0, 1));
  expect_vec_near(p, {1, 4, 3});
}

TEST_F(LoaderTest, HierarchyComposesParentTimesChild) {
  Doc d;
  d.triangle_mesh(kTri);
  d.add(d.nodes, "{\"name\":\"parent\",\"translation\":[10,0,0],\"scale\":[2,2,2],\"children\":[1]}");
  d.add(d.nodes, "{\"name\":\"child\",\"translation\":[0,1,0],\"children\":[2]}");
  d.add(d.nodes, "{\"name\":\"leaf\",\"mesh\":0,\"translation\":[0,0,1]}");
  const Scene sc = load(d);
  ASSERT_EQ(sc.instances.size(), 1u);
  EXPECT_EQ(sc.instances[0].node_name, "leaf");
  // world = T(10,0,0) S(2) T(0,1,0) T(0,0,1): origin -> (10, 2, 2).
  expect_vec_near(Vec3(sc.instances[0].object_to_world * Vec4(0, 0, 0, 1)), {10, 2, 2});
  const Bounds b = sc.world_bounds();
  expect_vec_near(b.lo, {10, 2, 2});
  expect_vec_near(b.hi, {12, 4, 2});
}

TEST_F(LoaderTest, MeshUsedByTwoNodesIsOneMeshTwoInstances) {
  Doc d;
  d.triangle_mesh(kTri, {}, -1, "shared");
  d.add(d.nodes, "{\"mesh\":0}");
  d.add(d.nodes, "{\"mesh\":0,\"translation\":[5,0,0]}");
  d.scenes = {"{\"nodes\":[0,1]}"};
  const Scene sc = load(d);
  ASSERT_EQ(sc.meshes.size(), 1u);
  EXPECT_EQ(sc.meshes[0].name, "shared");
  ASSERT_EQ(sc.instances.size(), 2u);
  EXPECT_EQ(sc.instances[0].mesh, 0);
  EXPECT_EQ(sc.instances[1].mesh, 0);
  EXPECT_EQ(sc.unique_triangle_count(), 1u);
  EXPECT_EQ(sc.instanced_triangle_count(), 2u);
}

TEST_F(LoaderTest, SceneSelection) {
  Doc d;
  d.triangle_mesh(kTri);
  d.add(d.nodes, "{\"mesh\":0}");
  d.add(d.nodes, "{\"mesh\":0}");
  d.add(d.nodes, "{\"mesh\":0}");
  d.scenes = {"{\"name\":\"one\",\"nodes\":[0]}", "{\"name\":\"two\",\"nodes\":[1,2]}"};
  d.extra_root = "\"scene\":1";
  EXPECT_EQ(load(d).instances.size(), 2u);  // the file's default scene
  LoadOptions opt;
  opt.scene_index = 0;
  const Scene s0 = load(d, "t.gltf", opt);
  EXPECT_EQ(s0.instances.size(), 1u);
  EXPECT_EQ(s0.name, "one");
  opt.scene_index = 2;
  EXPECT_NAMES(error_of(d, "bad.gltf", opt), "bad.gltf", "scene 2 does not exist");
}

// =============================================================================
// Primitives: modes, index types, non-indexed, sparse, stride, normalised
// =============================================================================
TEST_F(LoaderTest, StripsAndFansBecomeTriangleLists) {
  Doc d;
  std::vector<float> five;
  for (int i = 0; i < 5; ++i) five.insert(five.end(), {float(i), float(i % 2), 0.0f});
  const int pos = d.floats(five, "VEC3");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "},\"mode\":5}," +
                      "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "},\"mode\":6}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  ASSERT_EQ(sc.meshes[0].primitives.size(), 2u);
  // Strip: (0,1,2), (1,3,2), (2,3,4): the odd triangle is flipped to keep
  // the winding.
  EXPECT_EQ(sc.meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
  // Fan: (1,2,0), (2,3,0), (3,4,0).
  EXPECT_EQ(sc.meshes[0].primitives[1].indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0}));
}

class IndexTypeTest : public LoaderTest, public ::testing::WithParamInterface<int> {};

TEST_P(IndexTypeTest, AllIndexComponentTypes) {
  const int type = GetParam();
  Doc d;
  const int pos = d.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3");
  const std::vector<uint32_t> idx = {0, 1, 2, 2, 1, 3};
  std::string raw;
  for (uint32_t i : idx) {
    if (type == gltf_test::kUByte) raw += char(i);
    else if (type == gltf_test::kUShort) raw += gltf_test::bytes_of(std::vector<uint16_t>{uint16_t(i)});
    else raw += gltf_test::bytes_of(std::vector<uint32_t>{i});
  }
  const int acc = d.accessor(d.view(raw), type, idx.size(), "SCALAR");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                      "},\"indices\":" + std::to_string(acc) + "}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  EXPECT_EQ(sc.meshes[0].primitives[0].indices, idx);
}
INSTANTIATE_TEST_SUITE_P(Types, IndexTypeTest,
                         ::testing::Values(gltf_test::kUByte, gltf_test::kUShort, gltf_test::kUInt));

TEST_F(LoaderTest, NonIndexedPrimitive) {
  Doc d;
  d.triangle_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 1, 2, 0});
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  EXPECT_EQ(sc.meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_TRUE(sc.meshes[0].primitives[0].normals.empty());  // flat: no normals
  EXPECT_EQ(sc.meshes[0].primitives[0].material, -1);
}

TEST_F(LoaderTest, SparseAccessorsReplaceElements) {
  Doc d;
  // Base positions, with vertex 1 replaced by (5, 6, 7) through sparse.
  const int base = d.view(gltf_test::bytes_of(kTri));
  const int sidx = d.view(gltf_test::bytes_of(std::vector<uint16_t>{1, 0}));  // one u16 index (+ padding)
  const int sval = d.view(gltf_test::bytes_of(std::vector<float>{5, 6, 7}));
  const std::string sparse = ",\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":" + std::to_string(sidx) +
                             ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(sval) + "}}";
  const int pos = d.accessor(base, gltf_test::kFloat, 3, "VEC3", 0, false, sparse);
  // An accessor with no buffer view: zeros, then sparse values (TEXCOORD_0,
  // vertex 2 set to (0.25, 0.75)).
  const int sidx2 = d.view(gltf_test::bytes_of(std::vector<uint8_t>{2, 0, 0, 0}));
  const int sval2 = d.view(gltf_test::bytes_of(std::vector<float>{0.25f, 0.75f}));
  const int uv = d.accessor(-1, gltf_test::kFloat, 3, "VEC2", 0, false,
                            ",\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":" + std::to_string(sidx2) +
                                ",\"componentType\":5121},\"values\":{\"bufferView\":" + std::to_string(sval2) + "}}");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                      ",\"TEXCOORD_0\":" + std::to_string(uv) + "}}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  const Primitive& p = sc.meshes[0].primitives[0];
  expect_vec_near(p.positions[0], {0, 0, 0});
  expect_vec_near(p.positions[1], {5, 6, 7});
  expect_vec_near(p.positions[2], {0, 1, 0});
  ASSERT_EQ(p.texcoords[0].size(), 3u);
  EXPECT_EQ(p.texcoords[0][0], Vec2(0.0f));
  EXPECT_EQ(p.texcoords[0][2], Vec2(0.25f, 0.75f));
}

TEST_F(LoaderTest, InterleavedByteStride) {
  Doc d;
  // Per vertex: position (3 floats) + normal (3 floats) = stride 24.
  std::vector<float> inter;
  for (int i = 0; i < 3; ++i) {
    inter.insert(inter.end(), {kTri[size_t(3 * i)], kTri[size_t(3 * i + 1)], kTri[size_t(3 * i + 2)]});
    inter.insert(inter.end(), {0.0f, 0.0f, 1.0f});
  }
  const int v = d.view(gltf_test::bytes_of(inter), 24);
  const int pos = d.accessor(v, gltf_test::kFloat, 3, "VEC3", 0);
  const int nrm = d.accessor(v, gltf_test::kFloat, 3, "VEC3", 12);
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                      ",\"NORMAL\":" + std::to_string(nrm) + "}}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  const Primitive& p = sc.meshes[0].primitives[0];
  for (int i = 0; i < 3; ++i) {
    expect_vec_near(p.positions[size_t(i)], {kTri[size_t(3 * i)], kTri[size_t(3 * i + 1)], kTri[size_t(3 * i + 2)]});
    expect_vec_near(p.normals[size_t(i)], {0, 0, 1});
  }
}

TEST_F(LoaderTest, NormalizedIntegerTexcoords) {
  Doc d;
  const int pos = d.floats(kTri, "VEC3");
  // u8 normalised: c / 255; u16 normalised: c / 65535 (glTF's mapping).
  const int uv0 = d.accessor(d.view(gltf_test::bytes_of(std::vector<uint8_t>{0, 255, 128, 64, 255, 0})),
                             gltf_test::kUByte, 3, "VEC2", 0, true);
  const int uv1 = d.accessor(d.view(gltf_test::bytes_of(std::vector<uint16_t>{0, 65535, 32768, 16384, 65535, 0})),
                             gltf_test::kUShort, 3, "VEC2", 0, true);
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"TEXCOORD_0\":" +
                      std::to_string(uv0) + ",\"TEXCOORD_1\":" + std::to_string(uv1) + "}}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  const Scene sc = load(d);
  const Primitive& p = sc.meshes[0].primitives[0];
  EXPECT_EQ(p.texcoords[0][0], Vec2(0.0f, 1.0f));
  EXPECT_NEAR(p.texcoords[0][1].x, 128.0f / 255.0f, 1e-7f);
  EXPECT_NEAR(p.texcoords[0][1].y, 64.0f / 255.0f, 1e-7f);
  EXPECT_EQ(p.texcoords[1][0], Vec2(0.0f, 1.0f));
  EXPECT_NEAR(p.texcoords[1][1].x, 32768.0f / 65535.0f, 1e-7f);
  EXPECT_EQ(p.texcoords[1][2], Vec2(1.0f, 0.0f));
}

TEST_F(LoaderTest, GpuInstancingExtension) {
  Doc d;
  d.triangle_mesh(kTri);
  const int t = d.floats({0, 0, 0, 10, 0, 0, 0, 10, 0}, "VEC3");
  const int s = d.floats({1, 1, 1, 2, 2, 2, 1, 1, 1}, "VEC3");
  d.add(d.nodes, "{\"name\":\"crowd\",\"mesh\":0,\"translation\":[0,0,5],\"extensions\":{\"EXT_mesh_gpu_instancing\":"
                 "{\"attributes\":{\"TRANSLATION\":" + std::to_string(t) + ",\"SCALE\":" + std::to_string(s) + "}}}}");
  d.extensions_used = {"EXT_mesh_gpu_instancing"};
  d.extensions_required = {"EXT_mesh_gpu_instancing"};
  const Scene sc = load(d);
  ASSERT_EQ(sc.meshes.size(), 1u);
  ASSERT_EQ(sc.instances.size(), 3u);
  EXPECT_EQ(sc.instances[1].node_name, "crowd#1");
  // node * T * S: vertex (1, 0, 0) of instance 1 -> (2, 0, 0) + (10, 0, 0) + (0, 0, 5).
  expect_vec_near(Vec3(sc.instances[1].object_to_world * Vec4(1, 0, 0, 1)), {12, 0, 5});
  EXPECT_EQ(sc.instanced_triangle_count(), 3u);
}

// =============================================================================
// Containers: .glb, embedded data URI, external .bin
// =============================================================================
Doc quad_doc() {
  Doc d;
  d.triangle_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, {0, 1, 2, 2, 1, 3}, -1, "quad");
  d.add(d.nodes, "{\"mesh\":0,\"name\":\"q\"}");
  return d;
}

TEST_F(LoaderTest, GlbEmbeddedAndExternalBuffersAgree) {
  const Doc d = quad_doc();
  gltf_test::write_file(dir.path / "q.glb", d.glb());
  gltf_test::write_file(dir.path / "q-embedded.gltf", d.json());
  gltf_test::write_file(dir.path / "q.bin", d.bin);
  gltf_test::write_file(dir.path / "q-external.gltf", d.json("q.bin"));
  fs::create_directories(dir.path / "sub folder");
  gltf_test::write_file(dir.path / "sub folder" / "q 2.bin", d.bin);
  gltf_test::write_file(dir.path / "q-percent.gltf", d.json("sub%20folder/q%202.bin"));
  for (const char* name : {"q.glb", "q-embedded.gltf", "q-external.gltf", "q-percent.gltf"}) {
    SCOPED_TRACE(name);
    const Scene sc = load_gltf(dir.file(name));
    ASSERT_EQ(sc.meshes.size(), 1u);
    EXPECT_EQ(sc.meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3}));
    expect_vec_near(sc.meshes[0].primitives[0].positions[3], {1, 1, 0});
  }
}

TEST_F(LoaderTest, ResourcesAreNeverTakenFromTheWorkingDirectory) {
  // tinygltf falls back to "./<uri>" when a file is missing beside the glTF
  // file; our file callbacks refuse that.
  const Doc d = quad_doc();
  TempDir other;
  gltf_test::write_file(other.path / "only-here.bin", d.bin);
  gltf_test::write_file(dir.path / "q.gltf", d.json("only-here.bin"));
  const fs::path old = fs::current_path();
  fs::current_path(other.path);
  const std::string msg = error_of_file(dir.file("q.gltf"));
  fs::current_path(old);
  EXPECT_NAMES(msg, "q.gltf", "only-here.bin");
}

TEST_F(LoaderTest, AllowedDirsRefuseSymlinksLeadingOutside) {
  const Doc d = quad_doc();
  TempDir outside;
  gltf_test::write_file(outside.path / "q.bin", d.bin);
  fs::create_symlink(outside.path / "q.bin", dir.path / "link.bin");
  gltf_test::write_file(dir.path / "q.gltf", d.json("link.bin"));
  EXPECT_NO_THROW(load_gltf(dir.file("q.gltf")));  // no allowed_dirs: string rules only
  LoadOptions opt;
  opt.allowed_dirs = {dir.path.string()};
  EXPECT_NAMES(error_of_file(dir.file("q.gltf"), opt), "q.gltf", "outside the allowed folders");
  opt.allowed_dirs = {dir.path.string(), outside.path.string()};
  EXPECT_NO_THROW(load_gltf(dir.file("q.gltf"), opt));
}

// =============================================================================
// Cameras and lights
// =============================================================================
TEST_F(LoaderTest, PerspectiveAndOrthographicCameras) {
  Doc d;
  d.add(d.cameras, "{\"name\":\"persp\",\"type\":\"perspective\",\"perspective\":{\"yfov\":0.7,\"znear\":0.05,"
                   "\"aspectRatio\":1.5}}");
  d.add(d.cameras, "{\"type\":\"orthographic\",\"orthographic\":{\"xmag\":2,\"ymag\":1,\"znear\":0,\"zfar\":10}}");
  // Camera 0 at (0, 0, 5) rotated 90 deg about y (looks down world -x), with
  // a scale that must not leak into the camera frame.
  const float s = std::sqrt(0.5f);
  d.add(d.nodes, "{\"camera\":0,\"translation\":[0,0,5],\"rotation\":[0," + std::to_string(s) + ",0," +
                     std::to_string(s) + "],\"scale\":[3,3,3]}");
  d.add(d.nodes, "{\"name\":\"ortho-node\",\"camera\":1}");
  d.scenes = {"{\"nodes\":[0,1]}"};
  const Scene sc = load(d);
  ASSERT_EQ(sc.cameras.size(), 2u);
  const Camera& p = sc.cameras[0];
  EXPECT_EQ(p.name, "persp");
  EXPECT_EQ(p.type, Camera::Type::Perspective);
  EXPECT_FLOAT_EQ(p.yfov, 0.7f);
  EXPECT_FLOAT_EQ(p.znear, 0.05f);
  ASSERT_TRUE(p.aspect.has_value());
  EXPECT_FLOAT_EQ(*p.aspect, 1.5f);
  expect_vec_near(Vec3(p.camera_to_world[3]), {0, 0, 5});
  // The view direction -z of the camera, rotated 90 deg about +y, is -x.
  expect_vec_near(-Vec3(p.camera_to_world[2]), {-1, 0, 0});
  expect_vec_near(Vec3(p.camera_to_world[1]), {0, 1, 0});
  EXPECT_NEAR(glm::length(Vec3(p.camera_to_world[0])), 1.0f, kTol);  // scale removed
  const Camera& o = sc.cameras[1];
  EXPECT_EQ(o.name, "ortho-node");  // unnamed camera: the node's name
  EXPECT_EQ(o.type, Camera::Type::Orthographic);
  EXPECT_FLOAT_EQ(o.xmag, 2.0f);
  EXPECT_FLOAT_EQ(o.ymag, 1.0f);
}

TEST_F(LoaderTest, PunctualLights) {
  Doc d;
  d.add(d.lights, "{\"name\":\"bulb\",\"type\":\"point\",\"color\":[1,0.5,0.25],\"intensity\":20,\"range\":4}");
  d.add(d.lights, "{\"type\":\"spot\",\"intensity\":5,\"spot\":{\"innerConeAngle\":0.2,\"outerConeAngle\":0.5}}");
  d.add(d.lights, "{\"type\":\"directional\",\"intensity\":3}");
  d.extensions_used = {"KHR_lights_punctual"};
  const float s = std::sqrt(0.5f);
  d.add(d.nodes, "{\"translation\":[1,2,3],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}");
  // Rotated -90 deg about x: local -z points to world -y (down).
  d.add(d.nodes, "{\"translation\":[0,4,0],\"rotation\":[" + std::to_string(-s) + ",0,0," + std::to_string(s) +
                     "],\"extensions\":{\"KHR_lights_punctual\":{\"light\":1}}}");
  d.add(d.nodes, "{\"extensions\":{\"KHR_lights_punctual\":{\"light\":2}}}");
  d.scenes = {"{\"nodes\":[0,1,2]}"};
  // Raw: the intensities as W/sr and W/m^2 (the photometric default divides
  // them by 683: test_light_units.cpp).
  LoadOptions raw;
  raw.light_units = LightUnits::Raw;
  const Scene sc = load(d, "t.gltf", raw);
  ASSERT_EQ(sc.lights.size(), 3u);
  const PunctualLight& pt = sc.lights[0];
  EXPECT_EQ(pt.type, PunctualLight::Type::Point);
  EXPECT_EQ(pt.name, "bulb");
  expect_vec_near(pt.color, {1, 0.5f, 0.25f});
  EXPECT_FLOAT_EQ(pt.intensity, 20.0f);
  EXPECT_FLOAT_EQ(pt.range, 4.0f);
  expect_vec_near(pt.position, {1, 2, 3});
  const PunctualLight& sp = sc.lights[1];
  EXPECT_EQ(sp.type, PunctualLight::Type::Spot);
  EXPECT_FLOAT_EQ(sp.inner_cone, 0.2f);
  EXPECT_FLOAT_EQ(sp.outer_cone, 0.5f);
  expect_vec_near(sp.position, {0, 4, 0});
  expect_vec_near(sp.direction, {0, -1, 0});
  const PunctualLight& dl = sc.lights[2];
  EXPECT_EQ(dl.type, PunctualLight::Type::Directional);
  expect_vec_near(dl.direction, {0, 0, -1});
}

// =============================================================================
// Materials, textures, extensions
// =============================================================================
// A document with a triangle (with TEXCOORD_0) using material 0, and two
// PNG textures beside it: 0 = opaque RGB 2x2, 1 = RGBA 1x1 with alpha 128.
struct MaterialDoc {
  Doc d;
  explicit MaterialDoc(TempDir& dir, const std::string& material_json) {
    const int pos = d.floats(kTri, "VEC3");
    const int uv = d.floats({0, 0, 1, 0, 0, 1}, "VEC2");
    d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"TEXCOORD_0\":" +
                        std::to_string(uv) + "},\"material\":0}]}");
    d.add(d.nodes, "{\"mesh\":0}");
    d.add(d.materials, material_json);
    gltf_test::write_file(dir.path / "rgb.png", gltf_test::png(2, 2, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255}));
    gltf_test::write_file(dir.path / "rgba.png", gltf_test::png(1, 1, 4, {10, 20, 30, 128}));
    d.add(d.images, "{\"uri\":\"rgb.png\"}");
    d.add(d.images, "{\"uri\":\"rgba.png\"}");
    d.add(d.samplers, "{\"magFilter\":9728,\"wrapS\":33071,\"wrapT\":33648}");
    d.add(d.textures, "{\"source\":0,\"sampler\":0}");
    d.add(d.textures, "{\"source\":1}");
  }
};

TEST_F(LoaderTest, CoreMaterialAndTextures) {
  MaterialDoc m(dir, R"({"name":"core","pbrMetallicRoughness":{"baseColorFactor":[0.5,0.25,1,0.75],
      "baseColorTexture":{"index":0},"metallicFactor":0.3,"roughnessFactor":0.6,
      "metallicRoughnessTexture":{"index":1,"texCoord":1}},
      "normalTexture":{"index":0,"scale":0.5},"occlusionTexture":{"index":1,"strength":0.25},
      "emissiveFactor":[1,0.5,0],"emissiveTexture":{"index":1},
      "doubleSided":true,"alphaMode":"MASK","alphaCutoff":0.3})");
  const Scene sc = load(m.d);
  ASSERT_EQ(sc.materials.size(), 1u);
  const Material& mat = sc.materials[0];
  EXPECT_EQ(mat.name, "core");
  expect_vec_near(mat.base_color, {0.5f, 0.25f, 1.0f});
  EXPECT_FLOAT_EQ(mat.alpha, 0.75f);
  EXPECT_FLOAT_EQ(mat.metallic, 0.3f);
  EXPECT_FLOAT_EQ(mat.roughness, 0.6f);
  EXPECT_TRUE(mat.double_sided);
  EXPECT_EQ(mat.alpha_mode, AlphaMode::Mask);
  EXPECT_FLOAT_EQ(mat.alpha_cutoff, 0.3f);
  expect_vec_near(mat.emissive, {1, 0.5f, 0});
  EXPECT_FLOAT_EQ(mat.normal_texture.scale, 0.5f);
  EXPECT_FLOAT_EQ(mat.occlusion_texture.scale, 0.25f);
  EXPECT_EQ(mat.metallic_roughness_texture.texcoord, 1);
  EXPECT_TRUE(mat.lobe.empty());
  // Two distinct images, each decoded once although used several times.
  ASSERT_EQ(sc.images.size(), 2u);
  const Image& rgb = sc.images[size_t(mat.base_color_texture.image)];
  EXPECT_EQ(rgb.width, 2);
  EXPECT_EQ(rgb.height, 2);
  EXPECT_EQ(rgb.channels, 3);  // opaque: alpha dropped
  EXPECT_EQ(rgb.texels[0], 1.0f);  // top-left texel red
  EXPECT_EQ(rgb.texels[1], 0.0f);
  EXPECT_EQ(rgb.texels[4], 1.0f);  // texel (1, 0) green
  EXPECT_EQ(mat.base_color_texture.wrap_s, Wrap::ClampToEdge);
  EXPECT_EQ(mat.base_color_texture.wrap_t, Wrap::MirroredRepeat);
  EXPECT_EQ(mat.base_color_texture.filter, Filter::Nearest);
  const Image& rgba = sc.images[size_t(mat.emissive_texture.image)];
  EXPECT_EQ(rgba.channels, 4);
  EXPECT_NEAR(rgba.texels[3], 128.0f / 255.0f, 1e-7f);
  EXPECT_EQ(mat.emissive_texture.image, mat.metallic_roughness_texture.image);
}

TEST_F(LoaderTest, KhrMaterialExtensions) {
  MaterialDoc m(dir, R"({"name":"glass","emissiveFactor":[1,1,1],
      "pbrMetallicRoughness":{"baseColorTexture":{"index":0,"texCoord":0,
        "extensions":{"KHR_texture_transform":{"offset":[0.5,0.25],"rotation":0.5,"scale":[2,3],"texCoord":1}}}},
      "extensions":{
        "KHR_materials_emissive_strength":{"emissiveStrength":5},
        "KHR_materials_ior":{"ior":1.33},
        "KHR_materials_transmission":{"transmissionFactor":0.9,"transmissionTexture":{"index":1}},
        "KHR_materials_volume":{"thicknessFactor":0.2,"attenuationDistance":0.5,"attenuationColor":[0.9,0.8,0.7],
                                "thicknessTexture":{"index":1}},
        "KHR_materials_specular":{"specularFactor":0.7,"specularColorFactor":[1.2,1,0.8],
                                  "specularTexture":{"index":1},"specularColorTexture":{"index":0}},
        "KHR_materials_anisotropy":{"anisotropyStrength":0.6,"anisotropyRotation":1.2,"anisotropyTexture":{"index":0}},
        "KHR_materials_dispersion":{"dispersion":0.4}}})");
  m.d.extensions_used = {"KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_transmission",
                         "KHR_materials_volume", "KHR_materials_specular", "KHR_materials_anisotropy",
                         "KHR_materials_dispersion", "KHR_texture_transform"};
  m.d.extensions_required = {"KHR_texture_transform", "KHR_materials_volume"};  // both supported
  const Scene sc = load(m.d);
  const Material& mat = sc.materials[0];
  expect_vec_near(mat.emissive, {5, 5, 5});
  EXPECT_FLOAT_EQ(mat.ior, 1.33f);
  EXPECT_FLOAT_EQ(mat.transmission, 0.9f);
  EXPECT_TRUE(mat.transmission_texture.valid());
  EXPECT_TRUE(mat.has_volume);
  EXPECT_FLOAT_EQ(mat.thickness, 0.2f);
  EXPECT_TRUE(mat.thickness_texture.valid());
  EXPECT_FLOAT_EQ(mat.attenuation_distance, 0.5f);
  expect_vec_near(mat.attenuation_color, {0.9f, 0.8f, 0.7f});
  EXPECT_FLOAT_EQ(mat.specular, 0.7f);
  expect_vec_near(mat.specular_color, {1.2f, 1, 0.8f});
  EXPECT_TRUE(mat.specular_texture.valid());
  EXPECT_TRUE(mat.specular_color_texture.valid());
  EXPECT_FLOAT_EQ(mat.anisotropy_strength, 0.6f);
  EXPECT_FLOAT_EQ(mat.anisotropy_rotation, 1.2f);
  EXPECT_TRUE(mat.anisotropy_texture.valid());
  EXPECT_FLOAT_EQ(mat.dispersion, 0.4f);
  // KHR_texture_transform: texCoord override, and uv' = T R S uv.
  const TextureRef& t = mat.base_color_texture;
  EXPECT_EQ(t.texcoord, 1);
  const float c = std::cos(0.5f), s = std::sin(0.5f);
  const glm::vec3 uv = t.transform * glm::vec3(1.0f, 0.0f, 1.0f);  // (1, 0) -> S: (2, 0) -> R -> T
  EXPECT_NEAR(uv.x, 2 * c + 0.5f, kTol);
  EXPECT_NEAR(uv.y, -2 * s + 0.25f, kTol);
  const glm::vec3 uv2 = t.transform * glm::vec3(0.0f, 1.0f, 1.0f);  // (0, 1) -> (0, 3)
  EXPECT_NEAR(uv2.x, 3 * s + 0.5f, kTol);
  EXPECT_NEAR(uv2.y, 3 * c + 0.25f, kTol);
  EXPECT_NE(material_model(mat).find("transmission"), std::string::npos);
}

TEST_F(LoaderTest, VolumeWithZeroThicknessIsThinWalled) {
  MaterialDoc m(dir, R"({"extensions":{"KHR_materials_transmission":{"transmissionFactor":1},
                          "KHR_materials_volume":{"thicknessFactor":0}}})");
  const Scene sc = load(m.d);
  const Material& mat = sc.materials[0];
  EXPECT_FALSE(mat.has_volume);
  EXPECT_FLOAT_EQ(mat.attenuation_distance, 0.0f);  // absent: infinite
}

TEST_F(LoaderTest, ProjectBsdfExtension) {
  MaterialDoc m(dir, R"({"name":"brushed","pbrMetallicRoughness":{"metallicFactor":1,"roughnessFactor":0.3},
      "extensions":{"ODRAZ_materials_bsdf":{"lobe":"ward","alpha_x":0.1,"alpha_y":0.4,
        "rho_d":[0.1,0.1,0.1],"rho_s":[0.5,0.45,0.4],"preset":"steel"}}})");
  m.d.extensions_used = {"ODRAZ_materials_bsdf"};
  const Scene sc = load(m.d);
  const Material& mat = sc.materials[0];
  EXPECT_EQ(mat.lobe, "ward");
  ASSERT_EQ(mat.lobe_params.size(), 5u);
  EXPECT_EQ(mat.lobe_params.at("alpha_x").numbers, std::vector<float>{0.1f});
  EXPECT_EQ(mat.lobe_params.at("rho_s").numbers, (std::vector<float>{0.5f, 0.45f, 0.4f}));
  EXPECT_EQ(mat.lobe_params.at("preset").text, "steel");
  EXPECT_EQ(material_model(mat), "lobe ward (ODRAZ_materials_bsdf)");
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();  // our own extension raises no warning
}

TEST_F(LoaderTest, ProjectBsdfExtensionRejectsJunk) {
  const std::map<std::string, std::string> bad = {
      {R"({"alpha":0.1})", "needs \"lobe\""},
      {R"({"lobe":""})", "needs \"lobe\""},
      {R"({"lobe":3})", "needs \"lobe\""},
      {R"({"lobe":"phong","n":true})", "parameter \"n\""},
      {R"({"lobe":"phong","n":{"x":1}})", "parameter \"n\""},
      {R"({"lobe":"phong","n":[1,"a"]})", "parameter \"n\""},
      {R"({"lobe":"phong","n":[[1]]})", "parameter \"n\""},
      {R"({"lobe":"phong","n":[]})", "parameter \"n\""},
      {R"({"lobe":"phong","n":null})", "parameter \"n\""},
      {R"({"lobe":"phong","n":[1,null]})", "parameter \"n\""},
      {R"({"lobe":"phong","n":{}})", "parameter \"n\""},
  };
  for (const auto& [ext, want] : bad) {
    SCOPED_TRACE(ext);
    MaterialDoc m(dir, "{\"name\":\"m\",\"extensions\":{\"ODRAZ_materials_bsdf\":" + ext + "}}");
    const std::string msg = error_of(m.d);
    EXPECT_NAMES(msg, "bad.gltf", "material 0 \"m\" ODRAZ_materials_bsdf");
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  }
}

TEST_F(LoaderTest, MaterialsOutOfRangeAreRefused) {
  const std::map<std::string, std::string> bad = {
      {R"({"pbrMetallicRoughness":{"baseColorFactor":[2,0,0,1]}})", "baseColorFactor"},
      {R"({"pbrMetallicRoughness":{"roughnessFactor":-0.5}})", "roughnessFactor"},
      {R"({"extensions":{"KHR_materials_ior":{"ior":0.5}}})", "KHR_materials_ior.ior"},
      {R"({"extensions":{"KHR_materials_transmission":{"transmissionFactor":"x"}}})", "transmissionFactor"},
      {R"({"extensions":{"KHR_materials_volume":{"attenuationDistance":0}}})", "attenuationDistance"},
      {R"({"extensions":{"KHR_materials_specular":{"specularColorFactor":[1,1]}}})", "specularColorFactor"},
      {R"({"alphaMode":"CLEAR"})", "alphaMode"},
      {R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":7}}})", "texture 7 does not exist"},
  };
  for (const auto& [json, want] : bad) {
    SCOPED_TRACE(json);
    MaterialDoc m(dir, json);
    const std::string msg = error_of(m.d);
    EXPECT_NAMES(msg, "bad.gltf", "material 0");
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  }
}

TEST_F(LoaderTest, EmbeddedAndBufferViewImages) {
  // The same PNG as a data: URI and inside the binary buffer of a .glb.
  const std::string png = gltf_test::png(1, 1, 3, {0, 128, 255});
  for (int variant = 0; variant < 2; ++variant) {
    SCOPED_TRACE(variant);
    Doc d;
    d.triangle_mesh(kTri, {}, 0);
    d.add(d.nodes, "{\"mesh\":0}");
    d.add(d.materials, "{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}");
    d.add(d.textures, "{\"source\":0}");
    std::string name;
    if (variant == 0) {
      d.add(d.images, "{\"uri\":\"data:image/png;base64," + gltf_test::base64(png) + "\"}");
      name = "img.gltf";
      gltf_test::write_file(dir.path / name, d.json());
    } else {
      d.add(d.images, "{\"bufferView\":" + std::to_string(d.view(png)) + ",\"mimeType\":\"image/png\"}");
      name = "img.glb";
      gltf_test::write_file(dir.path / name, d.glb());
    }
    const Scene sc = load_gltf(dir.file(name));
    ASSERT_EQ(sc.images.size(), 1u);
    EXPECT_EQ(sc.images[0].channels, 3);
    EXPECT_NEAR(sc.images[0].texels[1], 128.0f / 255.0f, 1e-7f);
    EXPECT_EQ(sc.images[0].texels[2], 1.0f);
  }
}

TEST_F(LoaderTest, UnusedBrokenImagesDoNotMatter) {
  Doc d = quad_doc();
  d.add(d.images, "{\"uri\":\"missing.png\"}");
  d.add(d.textures, "{\"source\":0}");
  EXPECT_NO_THROW(load(d));
}

// =============================================================================
// ODRAZ_environment
// =============================================================================
TEST_F(LoaderTest, EnvironmentExtension) {
  {
    Doc d = quad_doc();
    d.scenes = {R"({"nodes":[0],"extensions":{"ODRAZ_environment":{"radiance":[0.5,0.6,0.7],"scale":2}}})"};
    d.extensions_used = {"ODRAZ_environment"};
    const Scene sc = load(d);
    EXPECT_EQ(sc.environment.type, Environment::Type::Uniform);
    expect_vec_near(sc.environment.radiance, {1.0f, 1.2f, 1.4f});
  }
  {
    fs::create_directories(dir.path / "env");
    gltf_test::write_file(dir.path / "env" / "sky.exr", "not really an EXR: only its existence is checked here");
    Doc d = quad_doc();
    d.root_extensions = R"("ODRAZ_environment":{"map":"env/sky.exr","scale":0.5,"rotation":90})";
    const Scene sc = load(d);
    EXPECT_EQ(sc.environment.type, Environment::Type::Map);
    EXPECT_EQ(fs::path(sc.environment.map_path), (dir.path / "env" / "sky.exr").lexically_normal());
    EXPECT_FLOAT_EQ(sc.environment.scale, 0.5f);
    EXPECT_FLOAT_EQ(sc.environment.rotation_deg, 90.0f);
  }
  const std::map<std::string, std::string> bad = {
      {R"({"map":"../sky.exr"})", "\"..\" segments"},
      {R"({"map":"/etc/sky.exr"})", "absolute"},
      {R"({"map":"nothere.exr"})", "no such file"},
      {R"({"radiance":[1,1,1],"map":"x.exr"})", "not both"},
      {R"({"radiance":[1,-1,1]})", "radiance[1]"},
      {R"({"radiance":[1,1]})", "radiance must be an array of 3"},
      {R"({"colour":[1,1,1]})", "unknown property"},
  };
  for (const auto& [ext, want] : bad) {
    SCOPED_TRACE(ext);
    Doc d = quad_doc();
    d.scenes = {"{\"nodes\":[0],\"extensions\":{\"ODRAZ_environment\":" + ext + "}}"};
    const std::string msg = error_of(d);
    EXPECT_NAMES(msg, "bad.gltf", "ODRAZ_environment");
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  }
}

// =============================================================================
// Bad input: each an InputError naming the file and the element
// =============================================================================
TEST_F(LoaderTest, MalformedJson) {
  EXPECT_NAMES(error_of_text("{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [ {"), "bad.gltf",
               "the JSON is malformed: parse error at line 1, column 43");
  EXPECT_NAMES(error_of_text("[1, 2, 3]"), "bad.gltf", "the JSON document is an array, not an object");
  EXPECT_NAMES(error_of_text(""), "bad.gltf", "empty");
  EXPECT_NAMES(error_of_text("{\"asset\":{\"version\":\"2.0\"},\"x\":1e400}"), "bad.gltf",
               "the JSON number 1e400 at line 1, column 32 is too large for a double");
  EXPECT_NAMES(error_of_file(dir.file("does-not-exist.gltf")), "does-not-exist.gltf", "no such file");
}

TEST_F(LoaderTest, DeeplyNestedJsonIsRefusedBeforeParsing) {
  // tinygltf converts JSON values recursively: 200000 levels would overflow
  // the stack.
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  EXPECT_NAMES(error_of_text("{\"asset\":{\"version\":\"2.0\"},\"extras\":" + deep + "}"), "bad.gltf",
               "nested deeper than");
  // Brackets inside strings do not count.
  Doc d = quad_doc();
  d.extra_root = "\"extras\":{\"note\":\"" + std::string(1000, '[') + "\"}";
  EXPECT_NO_THROW(load(d));
}

TEST_F(LoaderTest, TruncatedGlb) {
  const std::string glb = quad_doc().glb();
  for (size_t keep : {size_t(8), size_t(30), glb.size() - 8}) {
    SCOPED_TRACE(keep);
    EXPECT_NAMES(error_of_text(glb.substr(0, keep), "cut.glb"), "cut.glb", "not a valid glTF binary");
  }
}

TEST_F(LoaderTest, BufferShorterThanDeclared) {
  Doc d = quad_doc();
  d.declared_byte_length = long(d.bin.size()) + 16;
  EXPECT_NAMES(error_of(d), "bad.gltf", "byteLength");
  gltf_test::write_file(dir.path / "short.bin", d.bin);
  gltf_test::write_file(dir.path / "ext.gltf", d.json("short.bin"));
  EXPECT_NAMES(error_of_file(dir.file("ext.gltf")), "ext.gltf", "short.bin");
}

TEST_F(LoaderTest, BufferViewBeyondItsBuffer) {
  Doc d = quad_doc();
  d.buffer_views[0] = "{\"buffer\":0,\"byteOffset\":4,\"byteLength\":4096}";
  EXPECT_NAMES(error_of(d), "bad.gltf", "buffer view 0: byteOffset 4 + byteLength 4096 exceeds buffer 0");
}

TEST_F(LoaderTest, IndexOutOfRange) {
  Doc d;
  d.triangle_mesh(kTri, {0, 1, 3}, -1, "m");
  d.add(d.nodes, "{\"mesh\":0}");
  const std::string msg = error_of(d);
  EXPECT_NAMES(msg, "bad.gltf", "accessor 1 (indices of mesh 0 \"m\" primitive 0)");
  EXPECT_NE(msg.find("index 3"), std::string::npos) << msg;
}

TEST_F(LoaderTest, AccessorOverflowingItsBufferView) {
  Doc d = quad_doc();
  d.accessors[0] = "{\"bufferView\":0,\"componentType\":5126,\"count\":10,\"type\":\"VEC3\"}";
  const std::string msg = error_of(d);
  EXPECT_NAMES(msg, "bad.gltf", "accessor 0 (POSITION of mesh 0 \"quad\" primitive 0)");
  EXPECT_NE(msg.find("count 10 x stride 12"), std::string::npos) << msg;
  // A byteStride smaller than the element.
  Doc d2 = quad_doc();
  d2.buffer_views[0] = "{\"buffer\":0,\"byteLength\":48,\"byteStride\":8}";
  EXPECT_NAMES(error_of(d2), "bad.gltf", "smaller than the element size");
}

TEST_F(LoaderTest, NonFinitePosition) {
  Doc d;
  std::vector<float> p = kTri;
  p[4] = std::numeric_limits<float>::quiet_NaN();
  d.triangle_mesh(p);
  d.add(d.nodes, "{\"mesh\":0}");
  const std::string msg = error_of(d);
  EXPECT_NAMES(msg, "bad.gltf", "POSITION of mesh 0");
  EXPECT_NE(msg.find("element 1 is not finite"), std::string::npos) << msg;
  p[4] = std::numeric_limits<float>::infinity();
  Doc d2;
  d2.triangle_mesh(p);
  d2.add(d2.nodes, "{\"mesh\":0}");
  EXPECT_NAMES(error_of(d2), "bad.gltf", "not finite");
}

TEST_F(LoaderTest, MissingAndUndecodableTextures) {
  {
    MaterialDoc m(dir, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":2}}})");
    m.d.add(m.d.images, "{\"uri\":\"missing.png\"}");
    m.d.add(m.d.textures, "{\"source\":2}");
    EXPECT_NAMES(error_of(m.d), "bad.gltf", "image 2 (URI \"missing.png\")");
  }
  {
    gltf_test::write_file(dir.path / "junk.png", "this is not a PNG");
    MaterialDoc m(dir, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":2}}})");
    m.d.add(m.d.images, "{\"uri\":\"junk.png\"}");
    m.d.add(m.d.textures, "{\"source\":2}");
    const std::string msg = error_of(m.d);
    EXPECT_NAMES(msg, "bad.gltf", "image 2 (URI \"junk.png\")");
    EXPECT_NE(msg.find("cannot be decoded"), std::string::npos) << msg;
  }
}

TEST_F(LoaderTest, UnsupportedRequiredExtension) {
  Doc d = quad_doc();
  d.extensions_used = {"KHR_texture_basisu"};
  d.extensions_required = {"KHR_texture_basisu"};
  EXPECT_NAMES(error_of(d), "bad.gltf", "extension \"KHR_texture_basisu\" is required");
  // Not required: loads, with a warning.
  d.extensions_required.clear();
  const Scene sc = load(d);
  ASSERT_EQ(sc.warnings.size(), 1u);
  EXPECT_NE(sc.warnings[0].find("KHR_texture_basisu"), std::string::npos);
  // Our own extensions are optional by design.
  d.extensions_used = {"ODRAZ_materials_bsdf"};
  d.extensions_required = {"ODRAZ_materials_bsdf"};
  EXPECT_NAMES(error_of(d), "bad.gltf", "must not be required");
}

TEST_F(LoaderTest, PointAndLinePrimitivesAreRefused) {
  for (int mode : {0, 1, 2, 3}) {
    SCOPED_TRACE(mode);
    Doc d;
    const int pos = d.floats(kTri, "VEC3");
    d.add(d.meshes, "{\"name\":\"dots\",\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                        "},\"mode\":" + std::to_string(mode) + "}]}");
    d.add(d.nodes, "{\"mesh\":0}");
    const std::string msg = error_of(d);
    EXPECT_NAMES(msg, "bad.gltf", "mesh 0 \"dots\" primitive 0");
    EXPECT_NE(msg.find(mode == 0 ? "POINTS" : "LINE"), std::string::npos) << msg;
  }
}

TEST_F(LoaderTest, UnsafeUris) {
  TempDir outside;
  const Doc d = quad_doc();
  gltf_test::write_file(outside.path / "q.bin", d.bin);
  fs::create_directories(dir.path / "a");
  gltf_test::write_file(dir.path / "q.bin", d.bin);
  const std::map<std::string, std::string> bad = {
      {"../" + outside.path.filename().string() + "/q.bin", "\"..\" segments"},
      {"a/../q.bin", "\"..\" segments"},
      {"a/%2e%2e/q.bin", "\"..\" segments"},
      {(outside.path / "q.bin").string(), "absolute"},
      {"file:///etc/passwd", "scheme \"file:\""},
      {"http://example.com/q.bin", "scheme \"http:\""},
      {"data:text/html,hello", "data: URI"},
  };
  for (const auto& [uri, want] : bad) {
    SCOPED_TRACE(uri);
    const std::string msg = error_of_text(d.json(uri));
    EXPECT_NAMES(msg, "bad.gltf", want);
    EXPECT_NE(msg.find("URI"), std::string::npos) << msg;
  }
  // Images follow the same rules.
  MaterialDoc m(dir, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":2}}})");
  m.d.add(m.d.images, "{\"uri\":\"../x.png\"}");
  m.d.add(m.d.textures, "{\"source\":2}");
  EXPECT_NAMES(error_of(m.d), "bad.gltf", "image 2");
}

TEST_F(LoaderTest, NodeCyclesAndSharedNodes) {
  {
    Doc d;
    d.triangle_mesh(kTri);
    d.add(d.nodes, "{\"name\":\"a\",\"children\":[1]}");
    d.add(d.nodes, "{\"name\":\"b\",\"mesh\":0,\"children\":[0]}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "node 0 \"a\": is its own ancestor");
  }
  {
    Doc d;
    d.add(d.nodes, "{\"children\":[0]}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "node 0: is its own ancestor");
  }
  {
    // A diamond (two parents) would be instanced twice; listed twice, too.
    Doc d;
    d.triangle_mesh(kTri);
    d.add(d.nodes, "{\"children\":[1,2]}");
    d.add(d.nodes, "{\"children\":[3]}");
    d.add(d.nodes, "{\"children\":[3]}");
    d.add(d.nodes, "{\"mesh\":0}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "node 3: is reached twice");
  }
  {
    Doc d;
    d.add(d.nodes, "{\"children\":[5]}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "node index 5 does not exist");
  }
  {
    // A chain deeper than the limit (256).
    Doc d;
    for (int i = 0; i < 300; ++i) d.add(d.nodes, "{\"children\":[" + std::to_string(i + 1) + "]}");
    d.add(d.nodes, "{}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "deeper than 256");
  }
}

TEST_F(LoaderTest, DegenerateCameras) {
  const std::map<std::string, std::string> bad = {
      {R"({"type":"perspective","perspective":{"yfov":0,"znear":0.1}})", "perspective.yfov = 0"},
      {R"({"type":"perspective","perspective":{"yfov":3.5,"znear":0.1}})", "perspective.yfov"},
      {R"({"type":"perspective","perspective":{"yfov":0.5,"znear":0}})", "perspective.znear"},
      {R"({"type":"orthographic","orthographic":{"xmag":0,"ymag":1,"znear":0,"zfar":1}})", "orthographic.xmag = 0"},
      {R"({"type":"orthographic","orthographic":{"xmag":1,"ymag":0,"znear":0,"zfar":1}})", "orthographic.ymag = 0"},
  };
  for (const auto& [cam, want] : bad) {
    SCOPED_TRACE(cam);
    Doc d;
    d.add(d.cameras, cam);
    d.add(d.nodes, "{\"camera\":0}");
    EXPECT_NAMES(error_of(d), "bad.gltf", "camera 0: " + want);
  }
  Doc d;
  d.add(d.cameras, R"({"type":"perspective","perspective":{"yfov":0.5,"znear":0.1}})");
  d.add(d.nodes, "{\"camera\":0,\"scale\":[0,0,0]}");
  EXPECT_NAMES(error_of(d), "bad.gltf", "degenerate");
}

TEST_F(LoaderTest, BadAttributes) {
  Doc d;
  const int pos = d.floats(kTri, "VEC3");
  const int n2 = d.floats({0, 0, 1, 0, 0, 1}, "VEC3");  // 2 normals for 3 vertices
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                      ",\"NORMAL\":" + std::to_string(n2) + "}}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  EXPECT_NAMES(error_of(d), "bad.gltf", "NORMAL has 2 elements but POSITION has 3");
  Doc e;
  const int p2 = e.floats({0, 0, 1, 0, 0, 1}, "VEC2");
  e.add(e.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p2) + "}}]}");
  e.add(e.nodes, "{\"mesh\":0}");
  EXPECT_NAMES(error_of(e), "bad.gltf", "must be VEC3 (got VEC2)");
}

// =============================================================================
// default_camera, bounds, describe
// =============================================================================
TEST(DefaultCamera, FramesTheBoundingSphere) {
  Bounds b;
  b.extend(Vec3(-1, -2, -3));
  b.extend(Vec3(3, 2, 1));
  for (float aspect : {0.5f, 1.0f, 2.0f}) {
    SCOPED_TRACE(aspect);
    const Camera c = default_camera(b, aspect);
    EXPECT_EQ(c.type, Camera::Type::Perspective);
    EXPECT_FLOAT_EQ(c.yfov, 0.8f);
    ASSERT_TRUE(c.aspect.has_value());
    EXPECT_FLOAT_EQ(*c.aspect, aspect);
    const Vec3 pos = Vec3(c.camera_to_world[3]);
    // From +z towards the centre (1, 0, -1), looking down -z.
    EXPECT_NEAR(pos.x, 1.0f, kTol);
    EXPECT_NEAR(pos.y, 0.0f, kTol);
    expect_vec_near(-Vec3(c.camera_to_world[2]), {0, 0, -1});
    // The sphere of radius r = |extent| / 2 touches the narrower half-angle.
    const float r = 0.5f * glm::length(b.extent());
    const float half = std::min(0.4f, std::atan(aspect * std::tan(0.4f)));
    EXPECT_NEAR(pos.z - (-1.0f), r / std::sin(half), 1e-4f);
    EXPECT_GT(c.znear, 0.0f);
    EXPECT_LT(c.znear, pos.z - (-1.0f) - r);
  }
  const Camera e = default_camera(Bounds{}, 1.0f);  // empty bounds
  expect_vec_near(Vec3(e.camera_to_world[3]), {0, 0, 1});
  const Camera p = default_camera([] { Bounds x; x.extend(Vec3(2, 2, 2)); return x; }(), 1.0f);  // a point
  EXPECT_TRUE(std::isfinite(p.camera_to_world[3].z));
  EXPECT_GT(p.camera_to_world[3].z, 2.0f);
}

TEST_F(LoaderTest, BoundsIgnoreUnreferencedVertices) {
  Doc d;
  d.triangle_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0, 100, 100, 100}, {0, 1, 2});
  d.add(d.nodes, "{\"mesh\":0}");
  const Bounds b = load(d).world_bounds();
  expect_vec_near(b.hi, {1, 1, 0});
}

TEST_F(LoaderTest, DescribeSummarisesTheScene) {
  MaterialDoc m(dir, R"({"name":"lamp","emissiveFactor":[1,1,1],
      "extensions":{"ODRAZ_materials_bsdf":{"lobe":"lambert","rho":[0.5,0.5,0.5]}}})");
  m.d.add(m.d.nodes, "{\"mesh\":0,\"translation\":[2,0,0]}");
  m.d.add(m.d.lights, "{\"type\":\"point\",\"intensity\":4781}");  // 7 x 683 cd: 7 W/sr
  m.d.add(m.d.nodes, "{\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}");
  m.d.add(m.d.cameras, R"({"name":"cam","type":"perspective","perspective":{"yfov":0.5,"znear":0.1}})");
  m.d.add(m.d.nodes, "{\"camera\":0}");
  m.d.scenes = {"{\"nodes\":[0,1,2,3]}"};
  const std::string text = describe(load(m.d));
  for (const char* want : {"meshes: 1 (1 primitives)", "triangles: 1 unique, 2 instanced", "instances: 2",
                           "\"lamp\": lobe lambert", "emissive materials: 1 (\"lamp\")", "point", "intensity 7 W/sr",
                           "\"cam\": perspective, yfov 0.5", "bounds:"})
    EXPECT_NE(text.find(want), std::string::npos) << "missing \"" << want << "\" in:\n" << text;
}

// =============================================================================
// The default scene: scenes/cornell-box.gltf
// =============================================================================
TEST(CornellBox, LoadsAsTheClassicBox) {
  const std::string path = ODRAZ_SOURCE_DIR "/scenes/cornell-box.gltf";
  const Scene sc = load_gltf(path);
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
  ASSERT_EQ(sc.cameras.size(), 1u);
  const Camera& cam = sc.cameras[0];
  EXPECT_EQ(cam.name, "cornell-camera");
  EXPECT_NEAR(cam.yfov, 2.0f * std::atan(12.5f / 35.0f), 1e-5f);
  expect_vec_near(Vec3(cam.camera_to_world[3]), {0.278f, 0.273f, -0.8f});
  expect_vec_near(-Vec3(cam.camera_to_world[2]), {0, 0, 1});  // looks +z
  const Bounds b = sc.world_bounds();
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(b.extent()[i], 0.54f);
    EXPECT_LT(b.extent()[i], 0.57f);
  }
  int emissive = 0;
  for (const Material& m : sc.materials) {
    EXPECT_EQ(m.lobe, "lambert") << m.name;
    EXPECT_EQ(m.lobe_params.count("rho"), 1u) << m.name;
    EXPECT_EQ(m.metallic, 0.0f);
    EXPECT_EQ(m.roughness, 1.0f);
    if (!is_black(m.emissive)) {
      ++emissive;
      EXPECT_NEAR(m.emissive.r, 17.0f, 1e-3f);
      EXPECT_NEAR(m.emissive.g, 12.0f, 1e-3f);
      EXPECT_NEAR(m.emissive.b, 4.0f, 1e-3f);
    }
  }
  EXPECT_EQ(emissive, 1);
  // In camera space (x right, y up, looking down -z) the red wall is on the
  // left and the green one on the right, as in the photographs; every face
  // points into the box: towards the camera-visible side.
  const Mat4 world_to_cam = glm::inverse(cam.camera_to_world);
  bool saw_red = false, saw_green = false;
  const Vec3 centre = b.center();
  for (const Instance& inst : sc.instances) {
    const Mesh& mesh = sc.meshes[size_t(inst.mesh)];
    for (const Primitive& p : mesh.primitives) {
      const Material& m = sc.materials[size_t(p.material)];
      Vec3 c(0.0f);
      for (const Vec3& v : p.positions) c += Vec3(inst.object_to_world * Vec4(v, 1.0f));
      c /= float(p.positions.size());
      const Vec3 cc = Vec3(world_to_cam * Vec4(c, 1.0f));
      if (m.name.find("red") != std::string::npos) {
        saw_red = true;
        EXPECT_LT(cc.x, -0.2f);
      }
      if (m.name.find("green") != std::string::npos) {
        saw_green = true;
        EXPECT_GT(cc.x, 0.2f);
      }
      // Walls, floor, ceiling and light face the box's centre (the blocks
      // face outwards from their own centres: checked by the generator).
      if (mesh.name.find("block") == std::string::npos) {
        for (size_t t = 0; t < p.triangle_count(); ++t) {
          const Vec3 a = p.positions[p.indices[3 * t]], bb = p.positions[p.indices[3 * t + 1]],
                     cv = p.positions[p.indices[3 * t + 2]];
          const Vec3 n = glm::cross(bb - a, cv - a);  // front face: counter-clockwise
          EXPECT_GT(glm::dot(n, centre - a), 0.0f) << mesh.name << " triangle " << t;
        }
      }
    }
  }
  EXPECT_TRUE(saw_red);
  EXPECT_TRUE(saw_green);
}

// =============================================================================
// Real files: the Khronos sample models and the validator's broken files
// =============================================================================
const std::string kAssets = ODRAZ_SOURCE_DIR "/../shared/assets";

TEST(SampleModels, EveryVariantLoadsOrIsRefusedForAStatedReason) {
  const fs::path root = fs::path(kAssets) / "gltf";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no sample models at " << root << " (shared assets absent)";
  int loaded = 0;
  std::vector<std::string> refused;
  for (const auto& model : fs::directory_iterator(root)) {
    if (!model.is_directory()) continue;
    for (const auto& variant : fs::directory_iterator(model.path())) {
      if (!variant.is_directory()) continue;
      const std::string vname = variant.path().filename().string();
      if (vname.rfind("glTF", 0) != 0) continue;
      for (const auto& f : fs::directory_iterator(variant.path())) {
        const std::string ext = f.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        const std::string rel = model.path().filename().string() + "/" + vname + "/" + f.path().filename().string();
        try {
          const Scene sc = load_gltf(f.path().string());
          ++loaded;
          EXPECT_FALSE(sc.world_bounds().empty()) << rel;
        } catch (const InputError& e) {
          const std::string msg = e.what();
          // The acceptable refusals: a required extension we lack, and
          // point/line primitives (odraz renders surfaces only).
          const bool ok = msg.find("extensionsRequired") != std::string::npos ||
                          msg.find("odraz renders surfaces") != std::string::npos;
          EXPECT_TRUE(ok) << rel << ": " << msg;
          refused.push_back(rel + ": " + msg);
        } catch (const std::exception& e) {
          ADD_FAILURE() << rel << ": unexpected exception " << e.what();
        }
      }
    }
  }
  std::cout << "[ sample models ] " << loaded << " loaded, " << refused.size() << " refused:\n";
  for (const auto& r : refused) std::cout << "  " << r << "\n";
  EXPECT_GT(loaded, 40);
}

TEST(SampleModels, CamerasLightsAndExtensionsComeThrough) {
  const fs::path root = fs::path(kAssets) / "gltf";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no sample models at " << root << " (shared assets absent)";
  const Scene cams = load_gltf((root / "Cameras/glTF/Cameras.gltf").string());
  EXPECT_EQ(cams.cameras.size(), 2u);
  const Scene lamp = load_gltf((root / "LightsPunctualLamp/glTF/LightsPunctualLamp.gltf").string());
  EXPECT_FALSE(lamp.lights.empty());
  const Scene inst = load_gltf((root / "SimpleInstancing/glTF/SimpleInstancing.gltf").string());
  EXPECT_EQ(inst.meshes.size(), 1u);
  EXPECT_EQ(inst.instances.size(), 125u);  // EXT_mesh_gpu_instancing
  const Scene tt = load_gltf((root / "TextureTransformTest/glTF/TextureTransformTest.gltf").string());
  bool transformed = false;
  for (const Material& m : tt.materials) transformed |= m.base_color_texture.transform != glm::mat3(1.0f);
  EXPECT_TRUE(transformed);
  const Scene tr = load_gltf((root / "TransmissionTest/glTF/TransmissionTest.gltf").string());
  bool transmissive = false;
  for (const Material& m : tr.materials) transmissive |= m.transmission > 0.0f;
  EXPECT_TRUE(transmissive);
  LoadOptions opt;
  opt.scene_index = 0;
  const Scene ms0 = load_gltf((root / "MultipleScenes/glTF/MultipleScenes.gltf").string(), opt);
  opt.scene_index = 1;
  const Scene ms1 = load_gltf((root / "MultipleScenes/glTF/MultipleScenes.gltf").string(), opt);
  ASSERT_EQ(ms0.instances.size(), 1u);
  ASSERT_EQ(ms1.instances.size(), 1u);
  EXPECT_NE(ms0.instances[0].node_name, ms1.instances[0].node_name);
}

TEST(ValidatorFiles, BrokenFilesNeverCrash) {
  const fs::path root = fs::path(kAssets) / "gltf-invalid";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no validator files at " << root << " (shared assets absent)";
  int loaded = 0, refused = 0;
  for (const auto& f : fs::recursive_directory_iterator(root)) {
    const std::string ext = f.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    try {
      load_gltf(f.path().string());
      ++loaded;
    } catch (const InputError& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find(f.path().string()), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << f.path() << ": not an InputError: " << e.what();
    }
  }
  std::cout << "[ validator files ] " << loaded << " loaded, " << refused << " refused with InputError\n";
  EXPECT_GT(loaded + refused, 100);
}

}  // namespace

// =============================================================================
// load_gltf_from_memory: the same scene as from the file, URIs resolved
// against the base folder; with no base folder every file URI is refused.
// =============================================================================
namespace {

std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST_F(LoaderTest, FromMemoryResolvesUrisAgainstTheBaseFolder) {
  MaterialDoc m(dir, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})");
  const std::string text = m.d.json();
  gltf_test::write_file(dir.path / "t.gltf", text);
  const Scene file = load_gltf(dir.file("t.gltf"));
  const Scene mem = load_gltf_from_memory(text.data(), text.size(), dir.path.string(), {}, "mem.gltf");
  EXPECT_EQ(mem.source_path, "mem.gltf");
  ASSERT_EQ(mem.images.size(), file.images.size());
  ASSERT_EQ(mem.images.size(), 1u);
  EXPECT_EQ(mem.images[0].texels, file.images[0].texels);
  EXPECT_EQ(mem.content_hash(), file.content_hash());

  const std::string no_base = input_error_of([&] { load_gltf_from_memory(text.data(), text.size(), ""); });
  EXPECT_NE(no_base.find("<memory>: "), std::string::npos) << no_base;
  EXPECT_NE(no_base.find("rgb.png"), std::string::npos) << no_base;
  EXPECT_NE(no_base.find("without a base folder"), std::string::npos) << no_base;
}

TEST_F(LoaderTest, FromMemoryEnvironmentMapNeedsABaseFolder) {
  fs::create_directories(dir.path / "env");
  gltf_test::write_file(dir.path / "env" / "sky.exr", "not really an EXR: only its existence is checked here");
  Doc d = quad_doc();
  d.root_extensions = R"("ODRAZ_environment":{"map":"env/sky.exr"})";
  const std::string text = d.json();
  const Scene sc = load_gltf_from_memory(text.data(), text.size(), dir.path.string() + "/");
  EXPECT_EQ(sc.environment.type, Environment::Type::Map);
  EXPECT_EQ(fs::path(sc.environment.map_path), (dir.path / "env" / "sky.exr").lexically_normal());
  const std::string e = input_error_of([&] { load_gltf_from_memory(text.data(), text.size(), ""); });
  EXPECT_NE(e.find("map \"env/sky.exr\": the scene was loaded from memory without a base folder"),
            std::string::npos) << e;
  // GLB bytes in memory need no base folder: the buffer is in the BIN chunk.
  const std::string glb = quad_doc().glb();
  EXPECT_EQ(load_gltf_from_memory(glb.data(), glb.size(), "").meshes.size(), 1u);
  EXPECT_NE(input_error_of([&] { load_gltf_from_memory(nullptr, 0, ""); }).find("<memory>: the scene data is empty"),
            std::string::npos);
}

}  // namespace
