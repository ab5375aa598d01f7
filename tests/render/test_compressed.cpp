// tests/render/test_compressed.cpp: compressed glTF (KHR_draco_mesh_compression,
// EXT_meshopt_compression, EXT_texture_webp), each written by the test with
// the library's own encoder beside the same scene uncompressed; the decoded
// mesh or texture must equal the uncompressed one (exactly for the lossless
// codecs, within the quantisation step for the lossy ones), and so must the
// renders.
//
// Scene: a convex polyhedron (an octahedron subdivided once and pushed onto
// the unit sphere: 32 triangles with their own three vertices and the face
// normal, so shading and geometric normals agree) seen by a perspective
// camera, under the default white sky of radiance 1, in a white Lambert
// material (specular off). Every path then has the weight rho (cosine
// sampling) and escapes after one bounce (the body is convex), so a pixel is
// 1 where it sees the sky and rho where it sees the body: the render depends
// on the geometry only through which camera samples hit it, and two scenes
// with the same triangles render the same to float rounding, whatever order
// the triangles come in (Draco reorders them).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#if ODRAZ_WITH_DRACO
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#endif
#if ODRAZ_WITH_MESHOPT
#include <meshoptimizer.h>
#endif
#if ODRAZ_WITH_WEBP
#include <webp/encode.h>
#endif

#include "render/gltf_test_util.h"
#include "render/render_test_util.h"
#include "scene/gltf_loader.h"

namespace {

using namespace odraz;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace fs = std::filesystem;

const fs::path kAssets = fs::path(ODRAZ_SOURCE_DIR) / ".." / "shared" / "assets";

// ---- the test body ------------------------------------------------------------
struct Body {
  std::vector<float> positions, normals, uvs;  // 3 vertices per triangle
  size_t vertices() const { return positions.size() / 3; }
};

Body make_body() {
  const std::array<std::array<float, 3>, 6> v{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
  const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  auto norm = [](std::array<float, 3> a) {
    const float l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return std::array<float, 3>{a[0] / l, a[1] / l, a[2] / l};
  };
  auto mid = [&](std::array<float, 3> a, std::array<float, 3> b) {
    return norm({a[0] + b[0], a[1] + b[1], a[2] + b[2]});
  };
  Body b;
  auto tri = [&](std::array<float, 3> p0, std::array<float, 3> p1, std::array<float, 3> p2) {
    const float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    const auto n = norm({e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]});
    for (const auto& p : {p0, p1, p2}) {
      b.positions.insert(b.positions.end(), p.begin(), p.end());
      b.normals.insert(b.normals.end(), n.begin(), n.end());
      b.uvs.push_back(0.5f + 0.5f * p[0]);
      b.uvs.push_back(0.5f - 0.5f * p[1]);
    }
  };
  for (const auto& f : faces) {
    const auto a = v[size_t(f[0])], c = v[size_t(f[1])], d = v[size_t(f[2])];
    const auto ab = mid(a, c), bc = mid(c, d), ca = mid(d, a);
    tri(a, ab, ca);
    tri(ab, c, bc);
    tri(ca, bc, d);
    tri(ab, bc, ca);
  }
  return b;
}

const char* kWhiteLambert = R"({"pbrMetallicRoughness":{"baseColorFactor":[0.6,0.6,0.6,1],"metallicFactor":0},
    "extensions":{"KHR_materials_specular":{"specularFactor":0}}})";

// Camera 4 m out on +z, looking at the body; one mesh, two nodes.
void finish(Doc& d, const std::string& primitive) {
  if (d.materials.empty()) d.add(d.materials, kWhiteLambert);
  d.add(d.meshes, "{\"primitives\":[" + primitive + "]}");
  d.add(d.cameras, R"({"type":"perspective","perspective":{"yfov":0.6,"znear":0.01}})");
  d.add(d.nodes, "{\"mesh\":0,\"rotation\":[0.2,0.3,0.1,0.927]}");
  d.add(d.nodes, "{\"camera\":0,\"translation\":[0,0,4]}");
  d.scenes = {"{\"nodes\":[0,1]}"};
}

// The body uncompressed (POSITION, NORMAL, TEXCOORD_0, u32 indices 0..n-1).
std::string plain_gltf(const Body& b) {
  Doc d;
  const int pos = d.floats(b.positions, "VEC3"), nrm = d.floats(b.normals, "VEC3"), uv = d.floats(b.uvs, "VEC2");
  std::vector<uint32_t> idx(b.vertices());
  for (uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
  const int ind = d.indices_u32(idx);
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"NORMAL\":" + std::to_string(nrm) +
                ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"indices\":" + std::to_string(ind) + ",\"material\":0}");
  return d.json();
}

std::string write(TempDir& dir, const std::string& name, const std::string& data) {
  gltf_test::write_file(dir.path / name, data);
  return dir.file(name);
}

// A triangle as its three vertices (position, normal, uv), rotated so that
// the smallest vertex comes first (the winding kept): Draco may start a
// triangle at another corner and reorder the triangles and points.
using Vertex = std::array<float, 8>;
using Triangle = std::array<Vertex, 3>;
std::vector<Triangle> triangles(const scene::Primitive& p) {
  std::vector<Triangle> out;
  for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
    Triangle tr;
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = p.indices[t + size_t(c)];
      const auto& P = p.positions[i];
      const Vec3 N = p.normals.empty() ? Vec3(0.0f) : p.normals[i];
      const Vec2 T = p.texcoords[0].empty() ? Vec2(0.0f) : p.texcoords[0][i];
      tr[size_t(c)] = {P.x, P.y, P.z, N.x, N.y, N.z, T.x, T.y};
    }
    std::rotate(tr.begin(), std::min_element(tr.begin(), tr.end()), tr.end());
    out.push_back(tr);
  }
  std::sort(out.begin(), out.end());
  return out;
}

render_test::Rendered render(const scene::Scene& sc) {
  // 24 x 24 at 4 spp, one seed for both scenes: the same camera samples.
  return render_test::render_scene(sc, render_test::settings_with_variance(24, 24, 4, 11));
}

// The largest difference of R, G, B between two renders.
float max_diff(const render_test::Rendered& a, const render_test::Rendered& b) {
  float m = 0.0f;
  for (int y = 0; y < a.h(); ++y)
    for (int x = 0; x < a.w(); ++x)
      for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(a.value(x, y, c) - b.value(x, y, c)));
  return m;
}

// The number of pixels whose R differs by more than 1e-5 (float rounding).
int pixels_differing(const render_test::Rendered& a, const render_test::Rendered& b) {
  int n = 0;
  for (int y = 0; y < a.h(); ++y)
    for (int x = 0; x < a.w(); ++x) n += std::abs(a.value(x, y, 0) - b.value(x, y, 0)) > 1e-5f;
  return n;
}

// =============================================================================
// KHR_draco_mesh_compression
// =============================================================================
#if ODRAZ_WITH_DRACO
struct DracoFile {
  std::string data;
  size_t points = 0, faces = 0;
  int id_position = -1, id_normal = -1, id_uv = -1;
};

// The body through Draco's encoder (edgebreaker, the exporters' default);
// position_bits 0: no quantisation (lossless). The attributes are added in
// the order NORMAL, TEXCOORD_0, POSITION, so their ids differ from the
// order a reader might assume.
DracoFile draco_encode(const Body& b, int position_bits) {
  const int nf = int(b.vertices() / 3);
  draco::TriangleSoupMeshBuilder mb;
  mb.Start(nf);
  const int an = mb.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  const int at = mb.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  const int ap = mb.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (int f = 0; f < nf; ++f) {
    const size_t v = size_t(f) * 3;
    mb.SetAttributeValuesForFace(ap, draco::FaceIndex(f), &b.positions[v * 3], &b.positions[v * 3 + 3],
                                 &b.positions[v * 3 + 6]);
    mb.SetAttributeValuesForFace(an, draco::FaceIndex(f), &b.normals[v * 3], &b.normals[v * 3 + 3],
                                 &b.normals[v * 3 + 6]);
    mb.SetAttributeValuesForFace(at, draco::FaceIndex(f), &b.uvs[v * 2], &b.uvs[v * 2 + 2], &b.uvs[v * 2 + 4]);
  }
  std::unique_ptr<draco::Mesh> mesh = mb.Finalize();
  draco::Encoder enc;
  if (position_bits > 0) enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
  draco::EncoderBuffer buf;
  EXPECT_TRUE(enc.EncodeMeshToBuffer(*mesh, &buf).ok());
  DracoFile out;
  out.data.assign(buf.data(), buf.size());
  out.id_normal = int(mesh->attribute(an)->unique_id());
  out.id_uv = int(mesh->attribute(at)->unique_id());
  out.id_position = int(mesh->attribute(ap)->unique_id());
  // The counts the accessors declare: those of the mesh a decoder gets (an
  // exporter writes them from the mesh it encoded).
  draco::DecoderBuffer in;
  in.Init(buf.data(), buf.size());
  draco::Decoder dec;
  auto m = dec.DecodeMeshFromBuffer(&in);
  EXPECT_TRUE(m.ok());
  out.points = m.value()->num_points();
  out.faces = m.value()->num_faces();
  return out;
}

// The glTF of a Draco-compressed body: accessors without buffer views, as
// exporters write them; `fallback`: with uncompressed data too (optional
// extension), `garbage_fallback` filling that data with zeros instead.
std::string draco_gltf(const Body& b, const DracoFile& f, bool required, bool glb = false) {
  Doc d;
  const int view = d.view(f.data);
  const int pos = d.accessor(-1, gltf_test::kFloat, f.points, "VEC3", 0, false,
                             ",\"min\":[-1,-1,-1],\"max\":[1,1,1]");
  const int nrm = d.accessor(-1, gltf_test::kFloat, f.points, "VEC3");
  const int uv = d.accessor(-1, gltf_test::kFloat, f.points, "VEC2");
  const int ind = d.accessor(-1, gltf_test::kUShort, f.faces * 3, "SCALAR");
  (void)b;
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"NORMAL\":" + std::to_string(nrm) +
                ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"indices\":" + std::to_string(ind) +
                ",\"material\":0,\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":" +
                std::to_string(view) + ",\"attributes\":{\"POSITION\":" + std::to_string(f.id_position) +
                ",\"NORMAL\":" + std::to_string(f.id_normal) + ",\"TEXCOORD_0\":" + std::to_string(f.id_uv) + "}}}}");
  d.extensions_used = {"KHR_draco_mesh_compression"};
  if (required) d.extensions_required = d.extensions_used;
  return glb ? d.glb() : d.json();
}

// Lossless Draco: the same triangles (every float equal), in .gltf and .glb,
// and the same render to float rounding.
TEST(Draco, LosslessMeshDecodesToTheUncompressedTrianglesAndRendersTheSame) {
  TempDir dir;
  const Body b = make_body();
  const DracoFile f = draco_encode(b, 0);
  EXPECT_LT(f.data.size(), b.positions.size() * 4 * 3);  // it did compress (three float attributes)
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  const auto want = triangles(plain.meshes[0].primitives[0]);
  ASSERT_EQ(want.size(), 32u);
  for (bool glb : {false, true}) {
    SCOPED_TRACE(glb);
    const scene::Scene sc = scene::load_gltf(write(dir, glb ? "d.glb" : "d.gltf", draco_gltf(b, f, true, glb)));
    ASSERT_EQ(sc.meshes.size(), 1u);
    EXPECT_EQ(triangles(sc.meshes[0].primitives[0]), want);
    EXPECT_TRUE(sc.warnings.empty()) << sc.warnings[0];
    const auto r0 = render(plain), r1 = render(sc);
    EXPECT_LE(max_diff(r0, r1), 1e-5f);
  }
}

// Quantised positions (11 bits, Draco's default for exporters): each decoded
// position lies within half a quantisation step per axis of the original
// vertex it stands for (Draco's quantiser: step = range / (2^11 - 1), range
// the largest extent, here 2), and normals and UVs stay exact; the render
// differs only where a camera sample falls within that distance of the
// silhouette: with a step of 1e-3 m at 4 m, a pixel of 24 spans 0.1 m, so
// about 1 % of the silhouette's ~70 samples, i.e. at most a few pixels.
TEST(Draco, QuantisedPositionsStayWithinHalfAStep) {
  TempDir dir;
  const Body b = make_body();
  const DracoFile f = draco_encode(b, 11);
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  const scene::Scene sc = scene::load_gltf(write(dir, "q.gltf", draco_gltf(b, f, true)));
  const auto want = triangles(plain.meshes[0].primitives[0]);
  auto got = triangles(sc.meshes[0].primitives[0]);
  ASSERT_EQ(got.size(), want.size());
  const float half_step = 0.5f * 2.0f / float((1 << 11) - 1) * 1.0001f;
  // Matched by normal and UV, which are exact, in any of the three
  // rotations of the corners (the smallest-first rotation may differ once
  // the positions moved).
  int matched = 0;
  for (Triangle g : got)
    for (int rot = 0; rot < 3; ++rot, std::rotate(g.begin(), g.begin() + 1, g.end()))
      for (const Triangle& w : want) {
        bool same = true;
        for (int c = 0; c < 3 && same; ++c)
          for (int k = 3; k < 8; ++k) same = same && g[size_t(c)][size_t(k)] == w[size_t(c)][size_t(k)];
        if (!same) continue;
        ++matched;
        for (int c = 0; c < 3; ++c)
          for (int k = 0; k < 3; ++k)
            EXPECT_LE(std::abs(g[size_t(c)][size_t(k)] - w[size_t(c)][size_t(k)]), half_step);
      }
  EXPECT_EQ(matched, 32);
  EXPECT_LE(pixels_differing(render(plain), render(sc)), 4);
}

// Optional Draco with uncompressed fallback accessors: the Draco data wins
// (the fallback here is zeros, which would render nothing), so a reader with
// the extension and one without see the same when the fallback is real.
TEST(Draco, OptionalExtensionIsDecodedOverTheFallback) {
  TempDir dir;
  const Body b = make_body();
  const DracoFile f = draco_encode(b, 0);
  Doc d;
  const int view = d.view(f.data);
  const int zeros = d.view(std::string(f.points * 12, '\0'));
  const int zeros_uv = d.view(std::string(f.points * 8, '\0'));
  const int zeros_ind = d.view(std::string(f.faces * 3 * 2, '\0'));
  const int pos = d.accessor(zeros, gltf_test::kFloat, f.points, "VEC3");
  const int nrm = d.accessor(zeros, gltf_test::kFloat, f.points, "VEC3");
  const int uv = d.accessor(zeros_uv, gltf_test::kFloat, f.points, "VEC2");
  const int ind = d.accessor(zeros_ind, gltf_test::kUShort, f.faces * 3, "SCALAR");
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"NORMAL\":" + std::to_string(nrm) +
                ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"indices\":" + std::to_string(ind) +
                ",\"material\":0,\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":" +
                std::to_string(view) + ",\"attributes\":{\"POSITION\":" + std::to_string(f.id_position) +
                ",\"NORMAL\":" + std::to_string(f.id_normal) + ",\"TEXCOORD_0\":" + std::to_string(f.id_uv) + "}}}}");
  d.extensions_used = {"KHR_draco_mesh_compression"};
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  const scene::Scene sc = scene::load_gltf(write(dir, "opt.gltf", d.json()));
  EXPECT_EQ(triangles(sc.meshes[0].primitives[0]), triangles(plain.meshes[0].primitives[0]));
}

// Broken Draco data and a wrong attribute id are refused naming the primitive.
TEST(Draco, BrokenDataAndUnknownIdsAreRefusedNamingThePrimitive) {
  TempDir dir;
  const Body b = make_body();
  DracoFile f = draco_encode(b, 0);
  auto refusal = [&](const std::string& name, const std::string& text) -> std::string {
    try {
      scene::load_gltf(write(dir, name, text));
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << name << " loaded";
    return {};
  };
  DracoFile junk = f;
  junk.data = std::string(f.data.size(), 'x');
  const std::string m1 = refusal("junk.gltf", draco_gltf(b, junk, true));
  EXPECT_NE(m1.find("mesh 0 primitive 0: KHR_draco_mesh_compression"), std::string::npos) << m1;
  EXPECT_NE(m1.find("is not Draco data"), std::string::npos) << m1;
  DracoFile bad_id = f;
  bad_id.id_uv = 17;
  const std::string m2 = refusal("id.gltf", draco_gltf(b, bad_id, true));
  EXPECT_NE(m2.find("attribute TEXCOORD_0: Draco attribute id 17 does not exist"), std::string::npos) << m2;
  DracoFile bad_count = f;
  bad_count.points += 1;
  const std::string m3 = refusal("count.gltf", draco_gltf(b, bad_count, true));
  EXPECT_NE(m3.find("but the Draco mesh has " + std::to_string(f.points) + " points"), std::string::npos) << m3;
}
#endif  // ODRAZ_WITH_DRACO

// =============================================================================
// EXT_meshopt_compression
// =============================================================================
#if ODRAZ_WITH_MESHOPT
std::string encode_vertices(const void* data, size_t count, size_t stride) {
  std::vector<unsigned char> out(meshopt_encodeVertexBufferBound(count, stride));
  out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), data, count, stride));
  return std::string(out.begin(), out.end());
}

struct MeshoptOptions {
  std::string index_mode = "TRIANGLES";  // or INDICES
  bool fallback_data = false;            // the fallback buffer holds the uncompressed data (else: a placeholder)
  bool zero_fallback = false;            // ... but zeros, to tell which was read
  bool filters = false;                  // NORMAL octahedral (SHORT, 16 bits), POSITION exponential (16-bit mantissa)
  bool glb = false;
};

// The Doc's output (.gltf JSON or .glb) with a second buffer `fb` (JSON)
// spliced in after its own.
std::string with_second_buffer(std::string out, const std::string& fb, bool glb) {
  const std::string key = "\"buffers\":[";
  size_t at = out.find(key);
  at = out.find("}]", at);
  out.insert(at + 1, "," + fb);
  if (glb) {
    // Re-pad the JSON chunk and fix the lengths (12-byte header, 8-byte chunk header).
    uint32_t jlen;
    std::memcpy(&jlen, out.data() + 12, 4);
    const size_t grown = fb.size() + 1;
    std::string js = out.substr(20, jlen + grown);
    while (!js.empty() && js.back() == ' ') js.pop_back();
    while (js.size() % 4) js += ' ';
    const std::string rest = out.substr(20 + jlen + grown);
    const uint32_t nj = uint32_t(js.size()), total = uint32_t(20 + js.size() + rest.size());
    out = out.substr(0, 20) + js + rest;
    std::memcpy(out.data() + 8, &total, 4);
    std::memcpy(out.data() + 12, &nj, 4);
  }
  return out;
}

// The body with every buffer view compressed (buffer 0: compressed data;
// buffer 1: the fallback). Without fallback data the extension is required.
std::string meshopt_gltf(const Body& b, const MeshoptOptions& o) {
  const size_t n = b.vertices();
  std::vector<uint32_t> idx32(n);
  for (uint32_t i = 0; i < n; ++i) idx32[i] = i;
  std::vector<uint16_t> idx(idx32.begin(), idx32.end());
  // Uncompressed views: positions, normals (float or SHORT x4), uvs, indices.
  struct View {
    std::string raw, compressed;
    size_t stride, count;
    std::string mode, filter;
  };
  std::vector<View> views;
  std::vector<float> pos = b.positions;
  if (o.filters) {
    std::vector<unsigned char> e(n * 12);
    meshopt_encodeFilterExp(e.data(), n, 12, 16, b.positions.data());
    views.push_back({std::string(e.begin(), e.end()), "", 12, n, "ATTRIBUTES", "EXPONENTIAL"});
    std::vector<float> n4;
    for (size_t i = 0; i < n; ++i) n4.insert(n4.end(), {b.normals[i * 3], b.normals[i * 3 + 1], b.normals[i * 3 + 2], 0.0f});
    std::vector<unsigned char> on(n * 8);
    meshopt_encodeFilterOct(on.data(), n, 8, 16, n4.data());
    views.push_back({std::string(on.begin(), on.end()), "", 8, n, "ATTRIBUTES", "OCTAHEDRAL"});
  } else {
    views.push_back({gltf_test::bytes_of(b.positions), "", 12, n, "ATTRIBUTES", "NONE"});
    views.push_back({gltf_test::bytes_of(b.normals), "", 12, n, "ATTRIBUTES", "NONE"});
  }
  views.push_back({gltf_test::bytes_of(b.uvs), "", 8, n, "ATTRIBUTES", "NONE"});
  views.push_back({gltf_test::bytes_of(idx), "", 2, n, o.index_mode, "NONE"});
  for (View& v : views) {
    if (v.mode == "ATTRIBUTES") {
      // Filtered data is stored as filtered (the filter's output is what is encoded).
      v.compressed = encode_vertices(v.raw.data(), v.count, v.stride);
    } else {
      std::vector<unsigned char> out(v.mode == "TRIANGLES" ? meshopt_encodeIndexBufferBound(n, n)
                                                           : meshopt_encodeIndexSequenceBound(n, n));
      out.resize(v.mode == "TRIANGLES" ? meshopt_encodeIndexBuffer(out.data(), out.size(), idx32.data(), n)
                                       : meshopt_encodeIndexSequence(out.data(), out.size(), idx32.data(), n));
      v.compressed.assign(out.begin(), out.end());
    }
  }
  // Buffer 0 (the Doc's): compressed data; buffer 1: the fallback.
  Doc d;
  std::string fallback;
  std::vector<int> view_ids;
  for (const View& v : views) {
    while (d.bin.size() % 4) d.bin += '\0';
    const size_t coff = d.bin.size();
    d.bin += v.compressed;
    while (fallback.size() % 4) fallback += '\0';
    const size_t foff = fallback.size();
    fallback += o.zero_fallback ? std::string(v.raw.size(), '\0') : v.raw;
    std::string j = "{\"buffer\":1,\"byteOffset\":" + std::to_string(foff) + ",\"byteLength\":" +
                    std::to_string(v.raw.size());
    if (v.mode == "ATTRIBUTES") j += ",\"byteStride\":" + std::to_string(v.stride);
    j += ",\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,\"byteOffset\":" + std::to_string(coff) +
         ",\"byteLength\":" + std::to_string(v.compressed.size()) + ",\"byteStride\":" + std::to_string(v.stride) +
         ",\"count\":" + std::to_string(v.count) + ",\"mode\":\"" + v.mode + "\"" +
         (v.filter != "NONE" ? ",\"filter\":\"" + v.filter + "\"" : std::string()) + "}}}";
    view_ids.push_back(d.add(d.buffer_views, j));
  }
  const int apos = o.filters ? d.accessor(view_ids[0], gltf_test::kFloat, n, "VEC3")
                             : d.accessor(view_ids[0], gltf_test::kFloat, n, "VEC3");
  const int anrm = o.filters ? d.accessor(view_ids[1], gltf_test::kShort, n, "VEC3", 0, true)
                             : d.accessor(view_ids[1], gltf_test::kFloat, n, "VEC3");
  const int auv = d.accessor(view_ids[2], gltf_test::kFloat, n, "VEC2");
  const int aind = d.accessor(view_ids[3], gltf_test::kUShort, n, "SCALAR");
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(apos) + ",\"NORMAL\":" + std::to_string(anrm) +
                ",\"TEXCOORD_0\":" + std::to_string(auv) + "},\"indices\":" + std::to_string(aind) + ",\"material\":0}");
  d.extensions_used = {"EXT_meshopt_compression"};
  if (o.filters) d.extensions_used.push_back("KHR_mesh_quantization");
  if (!o.fallback_data) d.extensions_required = d.extensions_used;
  // The second buffer, spliced into the Doc's JSON.
  std::string fb = "{\"byteLength\":" + std::to_string(fallback.size());
  if (o.fallback_data) fb += ",\"uri\":\"data:application/octet-stream;base64," + gltf_test::base64(fallback) + "\"";
  else fb += ",\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}";
  fb += "}";
  return with_second_buffer(o.glb ? d.glb() : d.json(), fb, o.glb);
}

// Lossless meshopt (no filters): the decoded buffers equal the uncompressed
// ones byte for byte, so the mesh is the same in the same order and the
// render is bitwise the same; for both index modes, both fallback kinds
// (placeholder without data, real uncompressed data) and .gltf/.glb.
TEST(Meshopt, LosslessModesDecodeToTheUncompressedMeshAndRenderBitwiseTheSame) {
  TempDir dir;
  const Body b = make_body();
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  const auto r0 = render(plain);
  const scene::Primitive& p0 = plain.meshes[0].primitives[0];
  for (const char* mode : {"TRIANGLES", "INDICES"})
    for (bool fallback : {false, true})
      for (bool glb : {false, true}) {
        SCOPED_TRACE(std::string(mode) + (fallback ? " fallback" : " placeholder") + (glb ? " glb" : " gltf"));
        MeshoptOptions o;
        o.index_mode = mode;
        o.fallback_data = fallback;
        o.glb = glb;
        const scene::Scene sc = scene::load_gltf(write(dir, glb ? "m.glb" : "m.gltf", meshopt_gltf(b, o)));
        const scene::Primitive& p = sc.meshes[0].primitives[0];
        EXPECT_EQ(p.indices, p0.indices);
        EXPECT_EQ(p.positions, p0.positions);
        EXPECT_EQ(p.normals, p0.normals);
        EXPECT_EQ(p.texcoords[0], p0.texcoords[0]);
        const auto r1 = render(sc);
        EXPECT_EQ(r1.r.image.pixels, r0.r.image.pixels);
      }
}

// With a fallback of zeros, the mesh is still the real one: the compressed
// data is what is read when the extension is supported.
TEST(Meshopt, CompressedDataIsPreferredOverTheFallback) {
  TempDir dir;
  const Body b = make_body();
  MeshoptOptions o;
  o.fallback_data = o.zero_fallback = true;
  const scene::Scene sc = scene::load_gltf(write(dir, "z.gltf", meshopt_gltf(b, o)));
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  EXPECT_EQ(sc.meshes[0].primitives[0].positions, plain.meshes[0].primitives[0].positions);
}

// Filters: EXPONENTIAL positions with a 16-bit mantissa keep each component
// within 2^-15 of its magnitude's power of two (meshopt_encodeFilterExp
// rounds the mantissa to 16 bits, signed: relative error <= 2^-16 of
// 2^ceil(log2 |x|) <= 2^-15 |x|, plus the exponent of 0); OCTAHEDRAL normals
// (16-bit, stored as normalised SHORT) within 2^-13 per component (the
// octahedral grid step 2^-15 times the map's stretch, at most 2, rounded to
// SHORT: 2 x 2^-15 + 2^-15 < 2^-13). The render differs at most where a
// camera sample meets the silhouette within 2^-15 m: none of 2304 expected.
TEST(Meshopt, FiltersDecodeWithinTheirPrecision) {
  TempDir dir;
  const Body b = make_body();
  MeshoptOptions o;
  o.filters = true;
  const scene::Scene sc = scene::load_gltf(write(dir, "f.gltf", meshopt_gltf(b, o)));
  const scene::Scene plain = scene::load_gltf(write(dir, "plain.gltf", plain_gltf(b)));
  const scene::Primitive &p = sc.meshes[0].primitives[0], &p0 = plain.meshes[0].primitives[0];
  ASSERT_EQ(p.positions.size(), p0.positions.size());
  float pos_err = 0.0f, nrm_err = 0.0f;
  for (size_t i = 0; i < p.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const float x = p0.positions[i][k];
      const float tol = std::ldexp(1.0f, -15) * std::max(std::abs(x), 1e-30f);
      pos_err = std::max(pos_err, std::abs(p.positions[i][k] - x) / std::max(std::abs(x), 1e-30f));
      EXPECT_LE(std::abs(p.positions[i][k] - x), tol) << "vertex " << i;
      nrm_err = std::max(nrm_err, std::abs(p.normals[i][k] - p0.normals[i][k]));
      EXPECT_LE(std::abs(p.normals[i][k] - p0.normals[i][k]), std::ldexp(1.0f, -13)) << "vertex " << i;
    }
  std::cout << "[ meshopt filters ] position relative error " << pos_err << ", normal error " << nrm_err << "\n";
  EXPECT_GT(nrm_err, 0.0f);  // the filter did quantise (the test would pass on raw data too otherwise)
  EXPECT_EQ(pixels_differing(render(plain), render(sc)), 0);
}

// QUATERNION: EXT_mesh_gpu_instancing rotations stored as normalised SHORT
// x4 through meshopt_encodeFilterQuat (16 bits), against the same
// rotations as floats: each instance matrix within 1e-3 per element (the
// filter keeps three components on a grid of step sqrt(2) / (2^15 - 1) =
// 4.3e-5 and rebuilds the fourth, then rounds to SHORT, 3e-5; a rotation
// matrix element is quadratic in q, so its error is at most ~4 x 7e-5 =
// 3e-4); q and -q are the same rotation, so matrices are compared.
TEST(Meshopt, QuaternionFilterRotationsOfInstances) {
  TempDir dir;
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  const size_t n = 6;
  std::vector<float> q(4 * n);
  for (size_t i = 0; i < n; ++i) {
    float l = 0.0f;
    for (int k = 0; k < 4; ++k) l += (q[4 * i + size_t(k)] = g(rng)) * q[4 * i + size_t(k)];
    for (int k = 0; k < 4; ++k) q[4 * i + size_t(k)] /= std::sqrt(l);
  }
  std::vector<float> t;
  for (size_t i = 0; i < n; ++i) t.insert(t.end(), {float(i) * 3.0f, 0.0f, 0.0f});
  auto scene_with = [&](bool compressed) {
    Doc d;
    const int pos = d.floats({-1, -1, 0, 1, -1, 0, -1, 1, 0}, "VEC3");
    d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}]}");
    const int tr = d.floats(t, "VEC3");
    int rot = -1;
    std::string fb;
    if (compressed) {
      std::vector<unsigned char> enc(n * 8);
      meshopt_encodeFilterQuat(enc.data(), n, 8, 16, q.data());
      const std::string c = encode_vertices(enc.data(), n, 8);
      while (d.bin.size() % 4) d.bin += '\0';
      const size_t off = d.bin.size();
      d.bin += c;
      const int v = d.add(d.buffer_views,
                          "{\"buffer\":1,\"byteLength\":" + std::to_string(n * 8) +
                              ",\"byteStride\":8,\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,\"byteOffset\":" +
                              std::to_string(off) + ",\"byteLength\":" + std::to_string(c.size()) +
                              ",\"byteStride\":8,\"count\":" + std::to_string(n) +
                              ",\"mode\":\"ATTRIBUTES\",\"filter\":\"QUATERNION\"}}}");
      rot = d.accessor(v, gltf_test::kShort, n, "VEC4", 0, true);
      fb = "{\"byteLength\":" + std::to_string(n * 8) + "}";
      d.extensions_used = d.extensions_required = {"EXT_mesh_gpu_instancing", "EXT_meshopt_compression",
                                                   "KHR_mesh_quantization"};
    } else {
      rot = d.floats(q, "VEC4");
      d.extensions_used = {"EXT_mesh_gpu_instancing"};
    }
    d.add(d.nodes, "{\"mesh\":0,\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":" +
                       std::to_string(tr) + ",\"ROTATION\":" + std::to_string(rot) + "}}}}");
    const std::string text = compressed ? with_second_buffer(d.json(), fb, false) : d.json();
    return scene::load_gltf(write(dir, compressed ? "q.gltf" : "p.gltf", text));
  };
  const scene::Scene a = scene_with(false), b = scene_with(true);
  ASSERT_EQ(a.instances.size(), n);
  ASSERT_EQ(b.instances.size(), n);
  float err = 0.0f;
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        err = std::max(err, std::abs(a.instances[i].object_to_world[c][r] - b.instances[i].object_to_world[c][r]));
  std::cout << "[ meshopt quaternion ] largest matrix element error " << err << "\n";
  EXPECT_LE(err, 1e-3f);
  EXPECT_GT(err, 0.0f);  // the filter did quantise
}

// The specification's validity rules and broken streams, named.
TEST(Meshopt, InvalidExtensionObjectsAreRefusedNamingTheBufferView) {
  TempDir dir;
  const Body b = make_body();
  const std::string good = meshopt_gltf(b, MeshoptOptions{});
  auto refusal = [&](const std::string& text) -> std::string {
    try {
      scene::load_gltf(write(dir, "bad.gltf", text));
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "loaded";
    return {};
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? s : s.replace(at, from.size(), to);
  };
  const std::string m1 = refusal(replaced("\"mode\":\"TRIANGLES\"", "\"mode\":\"STRIPS\""));
  EXPECT_NE(m1.find("buffer view 3: EXT_meshopt_compression: mode \"STRIPS\" is none of"), std::string::npos) << m1;
  const std::string m2 = refusal(replaced("\"mode\":\"ATTRIBUTES\"", "\"mode\":\"ATTRIBUTES\",\"filter\":\"QUATERNION\""));
  EXPECT_NE(m2.find("filter QUATERNION needs byteStride 8, not 12"), std::string::npos) << m2;
  // A stream cut short: the byteLength one less than written.
  const size_t at = good.find("\"byteLength\":", good.find("EXT_meshopt_compression\":{\"buffer\":0")) + 13;
  const size_t len = std::stoul(good.substr(at));
  std::string cut = good;
  cut.replace(at, std::to_string(len).size(), std::to_string(len - 1));
  const std::string m3 = refusal(cut);
  EXPECT_NE(m3.find("is not a valid meshoptimizer ATTRIBUTES stream"), std::string::npos) << m3;
}
#endif  // ODRAZ_WITH_MESHOPT

// =============================================================================
// EXT_texture_webp
// =============================================================================
#if ODRAZ_WITH_WEBP
// An 8 x 8 texture of random colours (fixed seed), RGB or RGBA.
std::vector<uint8_t> texels(int channels) {
  std::mt19937 rng(5);
  std::vector<uint8_t> t(size_t(64 * channels));
  for (auto& v : t) v = uint8_t(rng() & 0xFF);
  if (channels == 4)
    for (size_t i = 3; i < t.size(); i += 4) t[i] = uint8_t(64 + (t[i] & 0x7F));
  return t;
}

std::string webp_lossless(const std::vector<uint8_t>& t, int channels) {
  uint8_t* out = nullptr;
  const size_t n = channels == 4 ? WebPEncodeLosslessRGBA(t.data(), 8, 8, 8 * 4, &out)
                                 : WebPEncodeLosslessRGB(t.data(), 8, 8, 8 * 3, &out);
  std::string s(reinterpret_cast<const char*>(out), n);
  WebPFree(out);
  return s;
}

// The body textured (nearest filtering) by image `core` (-1: none) as the
// texture's source and, if `webp` >= 0, image `webp` through the extension.
std::string textured_gltf(const Body& b, const std::vector<std::string>& image_files, int core, int webp,
                          bool required) {
  Doc d;
  const int pos = d.floats(b.positions, "VEC3"), nrm = d.floats(b.normals, "VEC3"), uv = d.floats(b.uvs, "VEC2");
  for (const std::string& f : image_files) {
    const bool is_webp = f.size() > 5 && f.substr(f.size() - 5) == ".webp";
    d.add(d.images, "{\"uri\":\"" + f + "\"" + (is_webp ? ",\"mimeType\":\"image/webp\"" : "") + "}");
  }
  d.add(d.samplers, R"({"magFilter":9728,"minFilter":9728})");
  std::string t = "{\"sampler\":0";
  if (core >= 0) t += ",\"source\":" + std::to_string(core);
  if (webp >= 0) t += ",\"extensions\":{\"EXT_texture_webp\":{\"source\":" + std::to_string(webp) + "}}";
  d.add(d.textures, t + "}");
  d.add(d.materials, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0},"metallicFactor":0},
      "extensions":{"KHR_materials_specular":{"specularFactor":0}}})");
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"NORMAL\":" + std::to_string(nrm) +
                ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"material\":0}");
  if (webp >= 0) d.extensions_used = {"EXT_texture_webp"};
  if (required) d.extensions_required = d.extensions_used;
  return d.json();
}

// Lossless WebP decodes to exactly the PNG's texels (RGB and RGBA), whether
// the extension is required (no fallback) or optional (a PNG fallback, which
// here is a different, flat grey picture, to show which one is read), and
// the renders are bitwise the same as with the PNG.
TEST(WebP, LosslessTexturesEqualThePngAndRenderBitwiseTheSame) {
  TempDir dir;
  const Body b = make_body();
  for (int channels : {3, 4}) {
    SCOPED_TRACE(channels);
    const std::vector<uint8_t> t = texels(channels);
    write(dir, "t.png", gltf_test::png(8, 8, channels, t));
    write(dir, "t.webp", webp_lossless(t, channels));
    write(dir, "grey.png", gltf_test::png(8, 8, 3, std::vector<uint8_t>(192, 128)));
    const scene::Scene png = scene::load_gltf(write(dir, "png.gltf", textured_gltf(b, {"t.png"}, 0, -1, false)));
    const scene::Scene req = scene::load_gltf(write(dir, "req.gltf", textured_gltf(b, {"t.webp"}, -1, 0, true)));
    const scene::Scene opt =
        scene::load_gltf(write(dir, "opt.gltf", textured_gltf(b, {"grey.png", "t.webp"}, 0, 1, false)));
    ASSERT_EQ(png.images.size(), 1u);
    for (const scene::Scene* s : {&req, &opt}) {
      ASSERT_EQ(s->images.size(), 1u);
      EXPECT_EQ(s->images[0].width, 8);
      EXPECT_EQ(s->images[0].channels, png.images[0].channels);
      EXPECT_EQ(s->images[0].texels, png.images[0].texels);
      EXPECT_TRUE(s->warnings.empty()) << s->warnings[0];
    }
    const auto r0 = render(png);
    EXPECT_EQ(render(req).r.image.pixels, r0.r.image.pixels);
    EXPECT_EQ(render(opt).r.image.pixels, r0.r.image.pixels);
  }
}

// Lossy WebP (VP8, quality 100) of a smooth picture (red along x, green
// along y, 32 levels a texel) decodes close to it: its mean texel error must
// stay below a third of the error a one-texel shift would make (1/3 x
// 2 channels x 32/255 / 3 channels = 0.028), so the decoder reads lossy
// streams and puts each texel in its place. (Random texels would not do:
// VP8 halves the chroma resolution.)
TEST(WebP, LossyTexturesDecodeCloseToTheOriginal) {
  TempDir dir;
  const Body b = make_body();
  std::vector<uint8_t> t;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) t.insert(t.end(), {uint8_t(16 + 32 * x), uint8_t(16 + 32 * y), 128});
  uint8_t* out = nullptr;
  const size_t n = WebPEncodeRGB(t.data(), 8, 8, 24, 100.0f, &out);
  write(dir, "l.webp", std::string(reinterpret_cast<const char*>(out), n));
  WebPFree(out);
  const scene::Scene sc = scene::load_gltf(write(dir, "l.gltf", textured_gltf(b, {"l.webp"}, -1, 0, true)));
  ASSERT_EQ(sc.images.size(), 1u);
  ASSERT_EQ(sc.images[0].texels.size(), t.size());
  double err = 0.0;
  for (size_t i = 0; i < t.size(); ++i) err += std::abs(sc.images[0].texels[i] - float(t[i]) / 255.0f);
  err /= double(t.size());
  std::cout << "[ lossy webp ] mean texel error " << err << "\n";
  EXPECT_LT(err, 2.0 * 32.0 / 255.0 / 3.0 / 3.0);
}

// The same image as a data:image/webp URI (which tinygltf leaves to the
// loader) and from a buffer view with mimeType image/webp.
TEST(WebP, DataUrisAndBufferViewsDecodeToo) {
  TempDir dir;
  const Body b = make_body();
  const std::vector<uint8_t> t = texels(3);
  const std::string w = webp_lossless(t, 3);
  write(dir, "t.png", gltf_test::png(8, 8, 3, t));
  const scene::Scene png = scene::load_gltf(write(dir, "png.gltf", textured_gltf(b, {"t.png"}, 0, -1, false)));
  std::string uri = textured_gltf(b, {"t.webp"}, -1, 0, true);
  uri.replace(uri.find("\"uri\":\"t.webp\""), 14, "\"uri\":\"data:image/webp;base64," + gltf_test::base64(w) + "\"");
  const scene::Scene from_uri = scene::load_gltf(write(dir, "uri.gltf", uri));
  ASSERT_EQ(from_uri.images.size(), 1u);
  EXPECT_EQ(from_uri.images[0].texels, png.images[0].texels);
  // Buffer view: the Doc's own buffer, by hand.
  Doc d;
  const int view = d.view(w);
  const int pos = d.floats(b.positions, "VEC3"), uv = d.floats(b.uvs, "VEC2");
  d.add(d.images, "{\"bufferView\":" + std::to_string(view) + ",\"mimeType\":\"image/webp\"}");
  d.add(d.textures, R"({"extensions":{"EXT_texture_webp":{"source":0}}})");
  d.add(d.materials, R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})");
  finish(d, "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"TEXCOORD_0\":" + std::to_string(uv) +
                "},\"material\":0}");
  d.extensions_used = d.extensions_required = {"EXT_texture_webp"};
  const scene::Scene from_view = scene::load_gltf(write(dir, "view.glb", d.glb()));
  ASSERT_EQ(from_view.images.size(), 1u);
  EXPECT_EQ(from_view.images[0].texels, png.images[0].texels);
}

// On a texture a material uses, a broken extension object is refused
// naming the texture (on an unused one it is never read:
// docs/robustness.md).
TEST(WebP, ABrokenSourceOfAUsedTextureIsRefusedNamingIt) {
  TempDir dir;
  const Body b = make_body();
  write(dir, "t.webp", webp_lossless(texels(3), 3));
  for (const char* ext : {R"("EXT_texture_webp":{})", R"("EXT_texture_webp":{"source":7})"}) {
    std::string text = textured_gltf(b, {"t.webp"}, -1, 0, true);
    text.replace(text.find(R"("EXT_texture_webp":{"source":0})"), 31, ext);
    try {
      scene::load_gltf(write(dir, "b.gltf", text));
      ADD_FAILURE() << ext << " loaded";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("texture 0"), std::string::npos) << m;
      EXPECT_TRUE(m.find("needs \"source\"") != std::string::npos || m.find("image 7 does not exist") != std::string::npos)
          << m;
    }
  }
}

TEST(WebP, CorruptDataIsRefusedNamingTheImage) {
  TempDir dir;
  const Body b = make_body();
  std::string w = webp_lossless(texels(3), 3);
  w.resize(w.size() / 2);
  write(dir, "half.webp", w);
  try {
    scene::load_gltf(write(dir, "c.gltf", textured_gltf(b, {"half.webp"}, -1, 0, true)));
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("image 0 (URI \"half.webp\")"), std::string::npos) << m;
    EXPECT_NE(m.find("the WebP data is corrupt or truncated"), std::string::npos) << m;
  }
}
#endif  // ODRAZ_WITH_WEBP

// Every decoder built is in the one list of supported extensions (what
// `odraz info --extensions` prints), and only those.
TEST(Compressed, TheSupportedListNamesTheDecodersBuilt) {
  const auto& s = scene::supported_required_extensions();
  auto has = [&](const char* e) { return std::find(s.begin(), s.end(), e) != s.end(); };
  EXPECT_EQ(has("KHR_draco_mesh_compression"), bool(ODRAZ_WITH_DRACO));
  EXPECT_EQ(has("EXT_meshopt_compression"), bool(ODRAZ_WITH_MESHOPT));
  EXPECT_EQ(has("EXT_texture_webp"), bool(ODRAZ_WITH_WEBP));
  EXPECT_FALSE(has("KHR_texture_basisu"));
}

// A file requiring each extension loads when the decoder is built, and is
// refused naming the CMake option and the package otherwise (a build with
// ODRAZ_WITH_*=OFF runs the second branch).
TEST(Compressed, RequiredDecodersAreAcceptedOrRefusedNamingTheOption) {
  TempDir dir;
  const struct {
    const char* ext;
    bool built;
    const char* option;
  } cases[] = {{"KHR_draco_mesh_compression", bool(ODRAZ_WITH_DRACO), "ODRAZ_WITH_DRACO, libdraco-dev"},
               {"EXT_meshopt_compression", bool(ODRAZ_WITH_MESHOPT), "ODRAZ_WITH_MESHOPT, libmeshoptimizer-dev"},
               {"EXT_texture_webp", bool(ODRAZ_WITH_WEBP), "ODRAZ_WITH_WEBP, libwebp-dev"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.ext);
    Doc d;
    d.triangle_mesh({-1, -1, 0, 1, -1, 0, -1, 1, 0});
    d.add(d.nodes, "{\"mesh\":0}");
    d.extensions_used = d.extensions_required = {c.ext};
    const std::string f = write(dir, "r.gltf", d.json());
    if (c.built) {
      EXPECT_EQ(scene::load_gltf(f).meshes.size(), 1u);
    } else {
      try {
        scene::load_gltf(f);
        ADD_FAILURE() << "loaded";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(c.option), std::string::npos) << e.what();
      }
    }
  }
}

// The Khronos Box in its glTF-Draco variant (positions quantised by its
// exporter: its accessor bounds are 0.50049 for a box of half-size 0.5)
// against the uncompressed glTF variant: the same 12 triangles, each vertex
// within 1e-3 of the original, and renders whose means agree within 1 %
// (the box is 0.1 % larger: its silhouette covers ~0.2 % more samples).
TEST(Compressed, KhronosBoxDracoMatchesTheUncompressedBox) {
  const fs::path dir = kAssets / "gltf" / "Box";
  if (!fs::is_regular_file(dir / "glTF-Draco" / "Box.gltf"))
    GTEST_SKIP() << "no Box/glTF-Draco at " << dir << " (shared assets absent)";
  if (!ODRAZ_WITH_DRACO) GTEST_SKIP() << "built without Draco (ODRAZ_WITH_DRACO OFF)";
  const scene::Scene d = scene::load_gltf((dir / "glTF-Draco" / "Box.gltf").string());
  const scene::Scene p = scene::load_gltf((dir / "glTF" / "Box.gltf").string());
  const scene::Primitive &pd = d.meshes.at(0).primitives.at(0), &pp = p.meshes.at(0).primitives.at(0);
  ASSERT_EQ(pd.triangle_count(), pp.triangle_count());
  for (const auto& v : pd.positions) {
    float best = 1e30f;
    for (const auto& w : pp.positions) best = std::min(best, glm::length(v - w));
    EXPECT_LE(best, 1e-3f);
  }
  auto mean = [](const render_test::Rendered& r) {
    double s = 0.0;
    for (int y = 0; y < r.h(); ++y)
      for (int x = 0; x < r.w(); ++x) s += r.lum(x, y);
    return s / double(r.w() * r.h());
  };
  render::RenderSettings st = render_test::settings_with_variance(16, 16, 4, 3);
  const double md = mean(render_test::render_scene(d, st)), mp = mean(render_test::render_scene(p, st));
  EXPECT_NEAR(md / mp, 1.0, 0.01);
}

}  // namespace
