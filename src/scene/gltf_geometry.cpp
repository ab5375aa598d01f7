// scene/gltf_geometry.cpp: accessors (checked against their buffer views and
// buffers before a byte is read), and glTF meshes into triangle lists.
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "scene/gltf_internal.h"

namespace odraz::scene::detail {

namespace {

// Guard: glTF allows byteStride 4..252; anything larger is refused before it
// can take part in (count x stride) size arithmetic.
constexpr size_t kMaxByteStride = 252;
// Guard: accessors without a buffer view (all zeros, possibly sparse) cost
// no file bytes, so their count is bounded here: 2^28 elements.
constexpr size_t kMaxZeroAccessorCount = size_t(1) << 28;


const char* component_name(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    default: return "an unknown component type";
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;  // matrices: never used by the attributes we read
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "an unknown type";
  }
}

// One component as float. Normalised integers map to [0, 1] (unsigned) or
// [-1, 1] (signed, c / (2^(b-1) - 1) clamped at -1), as glTF specifies.
float read_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? float(v) / 255.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? float(double(v) / 4294967295.0) : float(v);
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

uint32_t read_index(const unsigned char* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

bool is_index_type(int t) {
  return t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

// The checked layout of an accessor: where element i starts, or no data
// (all zeros) when it has no buffer view; plus its sparse substitutions.
struct Layout {
  const tinygltf::Accessor* acc = nullptr;
  std::string elem;
  const unsigned char* base = nullptr;  // null: zeros
  size_t stride = 0, elem_size = 0, csize = 0, count = 0;
  int ncomp = 0;
  // sparse
  size_t sparse_count = 0;
  const unsigned char* sparse_indices = nullptr;
  int sparse_index_type = 0;
  const unsigned char* sparse_values = nullptr;
};

Layout layout_of(LoadContext& ctx, int index, const std::string& role) {
  const auto& accs = ctx.model->accessors;
  if (index < 0 || size_t(index) >= accs.size())
    ctx.fail(role, "accessor index " + std::to_string(index) + " does not exist (the file has " +
                       std::to_string(accs.size()) + " accessors)");
  const tinygltf::Accessor& a = accs[size_t(index)];
  Layout L;
  L.acc = &a;
  L.elem = element_name("accessor", index, a.name) + " (" + role + ")";
  L.csize = component_size(a.componentType);
  if (L.csize == 0)
    ctx.fail(L.elem, std::string("component type ") + component_name(a.componentType) + " (" +
                         std::to_string(a.componentType) + ") is not a glTF 2.0 vertex or index type");
  L.ncomp = type_components(a.type);
  if (L.ncomp == 0) ctx.fail(L.elem, std::string("type ") + type_name(a.type) + " is not used for this");
  L.elem_size = L.csize * size_t(L.ncomp);
  L.count = a.count;
  // Guard: size arithmetic below stays far from overflow: count < 2^32 and
  // stride <= 252.
  if (L.count > size_t(std::numeric_limits<uint32_t>::max()))
    ctx.fail(L.elem, "count " + std::to_string(L.count) + " exceeds 2^32 - 1");

  if (a.bufferView >= 0) {
    const ByteRange r = buffer_view_bytes(ctx, a.bufferView, L.elem);
    const tinygltf::BufferView& v = ctx.model->bufferViews[size_t(a.bufferView)];
    L.stride = v.byteStride ? v.byteStride : L.elem_size;
    if (L.stride > kMaxByteStride)
      ctx.fail(L.elem, "buffer view " + std::to_string(a.bufferView) + " has byteStride " +
                           std::to_string(L.stride) + " (glTF allows at most 252)");
    if (L.stride < L.elem_size)
      ctx.fail(L.elem, "byteStride " + std::to_string(L.stride) + " of buffer view " + std::to_string(a.bufferView) +
                           " is smaller than the element size " + std::to_string(L.elem_size));
    if (a.byteOffset > r.size)
      ctx.fail(L.elem, "byteOffset " + std::to_string(a.byteOffset) + " lies beyond buffer view " +
                           std::to_string(a.bufferView) + " (" + std::to_string(r.size) + " bytes)");
    if (L.count > 0) {
      const size_t need = a.byteOffset + (L.count - 1) * L.stride + L.elem_size;
      if (need > r.size) {
        std::ostringstream os;
        os << "byteOffset " << a.byteOffset << " + count " << L.count << " x stride " << L.stride << " needs " << need
           << " bytes, more than buffer view " << a.bufferView << " holds (" << r.size << " bytes)";
        ctx.fail(L.elem, os.str());
      }
    }
    L.base = r.data + a.byteOffset;
  } else if (L.count > kMaxZeroAccessorCount) {
    ctx.fail(L.elem, "count " + std::to_string(L.count) + " is too large for an accessor without a buffer view");
  }

  if (a.sparse.isSparse) {
    const auto& s = a.sparse;
    if (s.count < 1 || size_t(s.count) > L.count)
      ctx.fail(L.elem, "sparse.count " + std::to_string(s.count) + " must lie in [1, count = " +
                           std::to_string(L.count) + "]");
    if (!is_index_type(s.indices.componentType))
      ctx.fail(L.elem, std::string("sparse.indices.componentType ") + component_name(s.indices.componentType) +
                           " must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0) ctx.fail(L.elem, "sparse byteOffset is negative");
    L.sparse_count = size_t(s.count);
    L.sparse_index_type = s.indices.componentType;
    const size_t isize = component_size(s.indices.componentType);
    const ByteRange ri = buffer_view_bytes(ctx, s.indices.bufferView, L.elem + " sparse.indices");
    if (size_t(s.indices.byteOffset) + L.sparse_count * isize > ri.size)
      ctx.fail(L.elem, "sparse.indices (" + std::to_string(L.sparse_count) + " x " + std::to_string(isize) +
                           " bytes at offset " + std::to_string(s.indices.byteOffset) + ") overflow buffer view " +
                           std::to_string(s.indices.bufferView) + " (" + std::to_string(ri.size) + " bytes)");
    const ByteRange rv = buffer_view_bytes(ctx, s.values.bufferView, L.elem + " sparse.values");
    if (size_t(s.values.byteOffset) + L.sparse_count * L.elem_size > rv.size)
      ctx.fail(L.elem, "sparse.values (" + std::to_string(L.sparse_count) + " x " + std::to_string(L.elem_size) +
                           " bytes at offset " + std::to_string(s.values.byteOffset) + ") overflow buffer view " +
                           std::to_string(s.values.bufferView) + " (" + std::to_string(rv.size) + " bytes)");
    L.sparse_indices = ri.data + s.indices.byteOffset;
    L.sparse_values = rv.data + s.values.byteOffset;
  }
  return L;
}

// The sparse substitutions: calls f(element index, pointer to its packed value).
template <class F>
void for_each_sparse(LoadContext& ctx, const Layout& L, F&& f) {
  const size_t isize = component_size(L.sparse_index_type);
  for (size_t k = 0; k < L.sparse_count; ++k) {
    const uint32_t i = read_index(L.sparse_indices + k * isize, L.sparse_index_type);
    if (i >= L.count)
      ctx.fail(L.elem, "sparse index " + std::to_string(i) + " (entry " + std::to_string(k) + ") >= count " +
                           std::to_string(L.count));
    f(i, L.sparse_values + k * L.elem_size);
  }
}

}  // namespace

void check_index_view_stride(const LoadContext& ctx, const tinygltf::Accessor& a, const std::string& elem) {
  if (a.bufferView < 0 || size_t(a.bufferView) >= ctx.model->bufferViews.size()) return;
  const tinygltf::BufferView& v = ctx.model->bufferViews[size_t(a.bufferView)];
  if (v.byteStride != 0)
    ctx.fail(elem, "its buffer view " + std::to_string(a.bufferView) + " has byteStride " +
                       std::to_string(v.byteStride) +
                       ", which glTF allows only for vertex attributes, not indices (BUFFER_VIEW_INVALID_BYTE_STRIDE)");
}

ByteRange buffer_view_bytes(LoadContext& ctx, int index, const std::string& role) {
  const auto& views = ctx.model->bufferViews;
  if (index < 0 || size_t(index) >= views.size())
    ctx.fail(role, "buffer view " + std::to_string(index) + " does not exist (the file has " +
                       std::to_string(views.size()) + " buffer views)");
  const tinygltf::BufferView& v = views[size_t(index)];
  const std::string elem = element_name("buffer view", index, v.name);
  if (v.buffer < 0 || size_t(v.buffer) >= ctx.model->buffers.size())
    ctx.fail(elem, "buffer " + std::to_string(v.buffer) + " does not exist (the file has " +
                       std::to_string(ctx.model->buffers.size()) + " buffers)");
  const auto& data = ctx.model->buffers[size_t(v.buffer)].data;
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) {
    std::ostringstream os;
    os << "byteOffset " << v.byteOffset << " + byteLength " << v.byteLength << " exceeds buffer " << v.buffer << " ("
       << data.size() << " bytes)";
    ctx.fail(elem, os.str());
  }
  return {data.data() + v.byteOffset, v.byteLength};
}

FloatArray read_float_accessor(LoadContext& ctx, int index, const std::string& role) {
  const Layout L = layout_of(ctx, index, role);
  FloatArray out;
  out.components = L.ncomp;
  out.count = L.count;
  ctx.charge(L.count * size_t(L.ncomp) * sizeof(float), L.elem);
  out.values.assign(L.count * size_t(L.ncomp), 0.0f);
  const int ct = L.acc->componentType;
  const bool norm = L.acc->normalized;
  auto put = [&](size_t i, const unsigned char* p) {
    for (int c = 0; c < L.ncomp; ++c) out.values[i * size_t(L.ncomp) + size_t(c)] = read_component(p + size_t(c) * L.csize, ct, norm);
  };
  if (L.base)
    for (size_t i = 0; i < L.count; ++i) put(i, L.base + i * L.stride);
  if (L.sparse_count) for_each_sparse(ctx, L, put);
  if (ct == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    for (size_t k = 0; k < out.values.size(); ++k)
      if (!std::isfinite(out.values[k]))
        ctx.fail(L.elem, "element " + std::to_string(k / size_t(L.ncomp)) + " is not finite (NaN or infinity)");
  }
  return out;
}

std::vector<uint32_t> read_index_accessor(LoadContext& ctx, int index, const std::string& role) {
  const Layout L = layout_of(ctx, index, role);
  if (L.ncomp != 1) ctx.fail(L.elem, std::string("indices must be SCALAR (got ") + type_name(L.acc->type) + ")");
  check_index_view_stride(ctx, *L.acc, L.elem);
  if (!is_index_type(L.acc->componentType))
    ctx.fail(L.elem, std::string("indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT (got ") +
                         component_name(L.acc->componentType) + ")");
  ctx.charge(L.count * sizeof(uint32_t), L.elem);
  std::vector<uint32_t> out(L.count, 0u);
  const int ct = L.acc->componentType;
  auto put = [&](size_t i, const unsigned char* p) { out[i] = read_index(p, ct); };
  if (L.base)
    for (size_t i = 0; i < L.count; ++i) put(i, L.base + i * L.stride);
  if (L.sparse_count) for_each_sparse(ctx, L, put);
  return out;
}

// ============================================================================
// Meshes
// ============================================================================
namespace {

const char* mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return "unknown";
  }
}

// Reads attribute `name` (an accessor of `want_type`) with `count` elements;
// false when absent.
bool read_attribute(LoadContext& ctx, const tinygltf::Primitive& p, const std::string& name, int want_type,
                    size_t count, const std::string& prim_elem, FloatArray* out) {
  auto it = p.attributes.find(name);
  if (it == p.attributes.end()) return false;
  const std::string role = name + " of " + prim_elem;
  if (it->second >= 0 && size_t(it->second) < ctx.model->accessors.size()) {
    const auto& a = ctx.model->accessors[size_t(it->second)];
    if (a.type != want_type)
      ctx.fail(element_name("accessor", it->second, a.name) + " (" + role + ")",
               std::string("must be ") + type_name(want_type) + " (got " + type_name(a.type) + ")");
  }
  *out = read_float_accessor(ctx, it->second, role);
  if (count != size_t(-1) && out->count != count)
    ctx.fail(prim_elem, name + " has " + std::to_string(out->count) + " elements but POSITION has " +
                            std::to_string(count));
  return true;
}

// COLOR_0 (core glTF): VEC3 or VEC4 of FLOAT, or of normalised UNSIGNED_BYTE
// or UNSIGNED_SHORT (c / 255, c / 65535); alpha 1 for VEC3. Anything else
// is refused naming the accessor (the spec allows only these).
void read_colors(LoadContext& ctx, const tinygltf::Primitive& p, size_t count, const std::string& prim_elem,
                 std::vector<Vec4>* out) {
  auto it = p.attributes.find("COLOR_0");
  if (it == p.attributes.end()) return;
  const std::string role = "COLOR_0 of " + prim_elem;
  if (it->second >= 0 && size_t(it->second) < ctx.model->accessors.size()) {
    const auto& acc = ctx.model->accessors[size_t(it->second)];
    const std::string elem = element_name("accessor", it->second, acc.name) + " (" + role + ")";
    if (acc.type != TINYGLTF_TYPE_VEC3 && acc.type != TINYGLTF_TYPE_VEC4)
      ctx.fail(elem, std::string("must be VEC3 or VEC4 (got ") + type_name(acc.type) + ")");
    const int ct = acc.componentType;
    const bool ok = ct == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                    (acc.normalized && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                        ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    if (!ok)
      ctx.fail(elem, std::string("must be FLOAT, or UNSIGNED_BYTE or UNSIGNED_SHORT with \"normalized\": true (got ") +
                         component_name(ct) + (acc.normalized ? ", normalized" : "") + ")");
  }
  const FloatArray a = read_float_accessor(ctx, it->second, role);
  if (a.count != count)
    ctx.fail(prim_elem, "COLOR_0 has " + std::to_string(a.count) + " elements but POSITION has " +
                            std::to_string(count));
  out->assign(a.count, Vec4(1.0f));
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < a.components; ++c) (*out)[i][c] = a.values[i * size_t(a.components) + size_t(c)];
}

template <class V, int N>
std::vector<V> to_vectors(const FloatArray& a) {
  std::vector<V> out(a.count);
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < N; ++c) out[i][c] = a.values[i * size_t(N) + size_t(c)];
  return out;
}

// glTF's triangle lists from the index sequence `seq` of a primitive of
// `mode`: TRIANGLE_STRIP triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}) (the
// winding alternates so every triangle keeps the strip's orientation),
// TRIANGLE_FAN triangle i = (v_{i+1}, v_{i+2}, v_0). Degenerate triangles of
// strips and fans (two equal indices, used to stitch strips) are dropped.
std::vector<uint32_t> triangulate(LoadContext& ctx, int mode, const std::vector<uint32_t>& seq,
                                  const std::string& prim_elem) {
  std::vector<uint32_t> out;
  const size_t n = seq.size();
  auto degenerate = [](uint32_t a, uint32_t b, uint32_t c) { return a == b || b == c || a == c; };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0) ctx.warn(prim_elem + ": " + std::to_string(n) + " indices is not a multiple of 3; the last " +
                             std::to_string(n % 3) + " are ignored");
    out.assign(seq.begin(), seq.begin() + std::ptrdiff_t(n - n % 3));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    out.reserve(n >= 3 ? 3 * (n - 2) : 0);
    for (size_t i = 0; i + 2 < n; ++i) {
      const uint32_t a = seq[i], b = seq[i + 1 + i % 2], c = seq[i + 2 - i % 2];
      if (!degenerate(a, b, c)) out.insert(out.end(), {a, b, c});
    }
  } else {  // fan
    out.reserve(n >= 3 ? 3 * (n - 2) : 0);
    for (size_t i = 0; i + 2 < n; ++i) {
      const uint32_t a = seq[i + 1], b = seq[i + 2], c = seq[0];
      if (!degenerate(a, b, c)) out.insert(out.end(), {a, b, c});
    }
  }
  return out;
}

}  // namespace

int convert_mesh(LoadContext& ctx, int index) {
  if (auto it = ctx.mesh_map.find(index); it != ctx.mesh_map.end()) return it->second;
  const tinygltf::Mesh& gm = ctx.model->meshes[size_t(index)];
  const std::string mesh_elem = element_name("mesh", index, gm.name);
  Mesh mesh;
  mesh.name = !gm.name.empty() ? gm.name : "mesh " + std::to_string(index);

  for (size_t k = 0; k < gm.primitives.size(); ++k) {
    const tinygltf::Primitive& gp = gm.primitives[k];
    const std::string prim_elem = mesh_elem + " primitive " + std::to_string(k);
    const int mode = gp.mode;
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP)
      ctx.fail(prim_elem, std::string("mode ") + mode_name(mode) + " (" + std::to_string(mode) +
                              ") is not supported: odraz renders surfaces (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN)");
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN)
      ctx.fail(prim_elem, "mode " + std::to_string(mode) + " is not a glTF primitive mode");
    if (!gp.targets.empty()) ctx.warn("morph targets are ignored: meshes are drawn in their base shape");

    Primitive prim;
    FloatArray a;
    if (!read_attribute(ctx, gp, "POSITION", TINYGLTF_TYPE_VEC3, size_t(-1), prim_elem, &a)) {
      ctx.warn(prim_elem + ": no POSITION attribute; the primitive is skipped");
      continue;
    }
    const size_t nv = a.count;
    prim.positions = to_vectors<Vec3, 3>(a);
    if (read_attribute(ctx, gp, "NORMAL", TINYGLTF_TYPE_VEC3, nv, prim_elem, &a)) prim.normals = to_vectors<Vec3, 3>(a);
    if (read_attribute(ctx, gp, "TANGENT", TINYGLTF_TYPE_VEC4, nv, prim_elem, &a)) prim.tangents = to_vectors<Vec4, 4>(a);
    for (int t = 0; t < 2; ++t)
      if (read_attribute(ctx, gp, "TEXCOORD_" + std::to_string(t), TINYGLTF_TYPE_VEC2, nv, prim_elem, &a))
        prim.texcoords[t] = to_vectors<Vec2, 2>(a);
    read_colors(ctx, gp, nv, prim_elem, &prim.colors);

    std::vector<uint32_t> seq;
    if (gp.indices >= 0) {
      const std::string role = "indices of " + prim_elem;
      seq = read_index_accessor(ctx, gp.indices, role);
      for (size_t i = 0; i < seq.size(); ++i)
        if (seq[i] >= nv) {
          const auto& acc = ctx.model->accessors[size_t(gp.indices)];
          ctx.fail(element_name("accessor", gp.indices, acc.name) + " (" + role + ")",
                   "index " + std::to_string(seq[i]) + " at position " + std::to_string(i) +
                       " is out of range (POSITION has " + std::to_string(nv) + " vertices)");
        }
    } else {
      // Non-indexed: vertices in order (nv < 2^32 is checked by the accessor).
      seq.resize(nv);
      for (size_t i = 0; i < nv; ++i) seq[i] = uint32_t(i);
    }
    prim.indices = triangulate(ctx, mode, seq, prim_elem);
    if (prim.indices.empty()) {
      ctx.warn(prim_elem + ": no triangles; the primitive is skipped");
      continue;
    }
    int material = gp.material;
    // KHR_materials_variants: {"mappings": [{"material": m, "variants": [v...]}, ...]}.
    if (auto it = gp.extensions.find("KHR_materials_variants"); it != gp.extensions.end()) {
      const std::string e = prim_elem + " KHR_materials_variants";
      const tinygltf::Value& v = it->second;
      if (!v.IsObject() || !v.Has("mappings") || !v.Get("mappings").IsArray())
        ctx.fail(e, "needs \"mappings\": an array of {\"material\": m, \"variants\": [...]}");
      const tinygltf::Value& maps = v.Get("mappings");
      for (size_t i = 0; i < maps.ArrayLen(); ++i) {
        const tinygltf::Value& mp = maps.Get(int(i));
        if (!mp.IsObject() || !mp.Has("material") || !mp.Get("material").IsInt() || !mp.Has("variants") ||
            !mp.Get("variants").IsArray())
          ctx.fail(e, "mapping " + std::to_string(i) + " needs an integer \"material\" and a \"variants\" array");
        const tinygltf::Value& vs = mp.Get("variants");
        for (size_t k = 0; k < vs.ArrayLen(); ++k) {
          const tinygltf::Value& x = vs.Get(int(k));
          if (!x.IsInt() || x.GetNumberAsInt() < 0 || size_t(x.GetNumberAsInt()) >= ctx.scene->variants.size())
            ctx.fail(e, "mapping " + std::to_string(i) + " names a variant that does not exist (the file has " +
                            std::to_string(ctx.scene->variants.size()) + ")");
          if (x.GetNumberAsInt() == ctx.variant) material = mp.Get("material").GetNumberAsInt();
        }
      }
    }
    if (material >= 0) {
      if (size_t(material) >= ctx.model->materials.size())
        ctx.fail(prim_elem, "material " + std::to_string(material) + " does not exist (the file has " +
                                std::to_string(ctx.model->materials.size()) + " materials)");
      prim.material = convert_material(ctx, material);
    }
    mesh.primitives.push_back(std::move(prim));
  }
  ctx.scene->meshes.push_back(std::move(mesh));
  const int out = int(ctx.scene->meshes.size() - 1);
  ctx.mesh_map[index] = out;
  return out;
}

}  // namespace odraz::scene::detail
