// scene/gltf_draco.cpp: KHR_draco_mesh_compression, decoded with Google's
// Draco library (Debian: libdraco-dev) into plain buffers, before any mesh is
// converted, so that the accessor readers of gltf_geometry.cpp see an
// ordinary file.
//
// The extension on a primitive: {"bufferView": v, "attributes": {NAME: id}}.
// Buffer view v holds one Draco-encoded triangle mesh; its attribute with
// unique id `id` is the primitive's attribute NAME, and its faces are the
// primitive's indices (Khronos, KHR_draco_mesh_compression, "Conformance").
// The accessors the primitive names keep their count, type, componentType
// and normalized flag and receive the decoded values: Draco dequantises
// (its quantisation transform is undone by the decoder), and the value of
// point p is that of attribute value mapped_index(p), converted to the
// accessor's component type (normalised integers to/from float as Draco's
// ConvertValue does). Attributes the extension does not list are read
// uncompressed from their own accessors, as the specification allows.
// Compiled only with ODRAZ_WITH_DRACO (its library found; CMakeLists.txt).
#if ODRAZ_WITH_DRACO
#include <cstring>
#include <memory>

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

#include "scene/gltf_internal.h"

namespace odraz::scene::detail {

namespace {

constexpr const char* kExt = "KHR_draco_mesh_compression";


// Attribute value `v` of `a` as `n` components of the accessor's type,
// appended to `out`; false when Draco cannot convert (out of range).
template <class T>
bool put_value(const draco::PointAttribute& a, draco::AttributeValueIndex v, int n, std::vector<unsigned char>& out) {
  T tmp[16];
  if (!a.ConvertValue<T>(v, int8_t(n), tmp)) return false;
  const size_t at = out.size();
  out.resize(at + sizeof(T) * size_t(n));
  std::memcpy(out.data() + at, tmp, sizeof(T) * size_t(n));
  return true;
}

bool put_converted(const draco::PointAttribute& a, draco::AttributeValueIndex v, int n, int component_type,
                   std::vector<unsigned char>& out) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return put_value<int8_t>(a, v, n, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return put_value<uint8_t>(a, v, n, out);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return put_value<int16_t>(a, v, n, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return put_value<uint16_t>(a, v, n, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return put_value<uint32_t>(a, v, n, out);
    default: return put_value<float>(a, v, n, out);
  }
}

// One accessor gets a new, tightly packed buffer view over `bytes` (appended
// to buffer `buffer`, 4-byte aligned).
void attach(tinygltf::Model& m, int accessor, int buffer, const std::vector<unsigned char>& bytes) {
  auto& data = m.buffers[size_t(buffer)].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView v;
  v.buffer = buffer;
  v.byteOffset = data.size();
  v.byteLength = bytes.size();
  data.insert(data.end(), bytes.begin(), bytes.end());
  m.bufferViews.push_back(v);
  tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  a.bufferView = int(m.bufferViews.size() - 1);
  a.byteOffset = 0;
  a.sparse.isSparse = false;  // the decoded values are the accessor's whole content
}

void decode_primitive(LoadContext& ctx, tinygltf::Model& m, tinygltf::Primitive& p, const std::string& elem) {
  const tinygltf::Value& ext = p.extensions.at(kExt);
  const std::string where = elem + ": " + kExt;
  if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsInt())
    ctx.fail(where, "needs \"bufferView\": the index of the buffer view holding the Draco data");
  if (!ext.Has("attributes") || !ext.Get("attributes").IsObject())
    ctx.fail(where, "needs \"attributes\": an object mapping attribute names to Draco attribute ids");
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP && p.mode != -1)
    ctx.fail(where, "the primitive's mode must be TRIANGLES or TRIANGLE_STRIP (Draco stores triangle meshes), not " +
                        std::to_string(p.mode));
  const int view = ext.Get("bufferView").GetNumberAsInt();
  const ByteRange r = buffer_view_bytes(ctx, view, where);

  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(r.data), r.size);
  auto kind = draco::Decoder::GetEncodedGeometryType(&in);
  if (!kind.ok()) ctx.fail(where, "buffer view " + std::to_string(view) + " is not Draco data (" +
                                      kind.status().error_msg_string() + ")");
  if (kind.value() != draco::TRIANGULAR_MESH)
    ctx.fail(where, "buffer view " + std::to_string(view) + " holds a Draco point cloud, not a triangle mesh");
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok())
    ctx.fail(where, "the Draco data in buffer view " + std::to_string(view) + " cannot be decoded (" +
                        decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  const size_t points = mesh->num_points(), faces = mesh->num_faces();

  // The decoded data goes to a buffer of its own.
  m.buffers.emplace_back();
  const int buffer = int(m.buffers.size() - 1);

  const tinygltf::Value& attrs = ext.Get("attributes");
  for (const std::string& name : attrs.Keys()) {
    const std::string aelem = where + " attribute " + name;
    if (!attrs.Get(name).IsInt()) ctx.fail(aelem, "the Draco attribute id must be an integer");
    const int id = attrs.Get(name).GetNumberAsInt();
    auto it = p.attributes.find(name);
    if (it == p.attributes.end())
      ctx.fail(aelem, "is not among the primitive's attributes (each Draco attribute needs its accessor)");
    const int acc = it->second;
    if (acc < 0 || size_t(acc) >= m.accessors.size())
      ctx.fail(aelem, "accessor " + std::to_string(acc) + " does not exist (the file has " +
                          std::to_string(m.accessors.size()) + ")");
    const tinygltf::Accessor& a = m.accessors[size_t(acc)];
    const draco::PointAttribute* da = id >= 0 ? mesh->GetAttributeByUniqueId(uint32_t(id)) : nullptr;
    if (!da) ctx.fail(aelem, "Draco attribute id " + std::to_string(id) + " does not exist in the decoded mesh");
    const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const size_t cb = component_size(a.componentType);
    if (n <= 0 || n > 16 || cb == 0)
      ctx.fail(aelem, "accessor " + std::to_string(acc) + " has a type or component type Draco data cannot fill");
    if (a.count != points)
      ctx.fail(aelem, "accessor " + std::to_string(acc) + " declares count " + std::to_string(a.count) +
                          " but the Draco mesh has " + std::to_string(points) + " points");
    ctx.charge(points * size_t(n) * cb, aelem);
    std::vector<unsigned char> bytes;
    bytes.reserve(points * size_t(n) * cb);
    for (draco::PointIndex i(0); i < uint32_t(points); ++i)
      if (!put_converted(*da, da->mapped_index(i), n, a.componentType, bytes))
        ctx.fail(aelem, "a decoded value does not fit accessor " + std::to_string(acc) + "'s component type");
    attach(m, acc, buffer, bytes);
  }

  // Indices: the faces, in the indices accessor's type (a new UNSIGNED_INT
  // accessor when the primitive has none).
  if (p.indices < 0) {
    tinygltf::Accessor a;
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = faces * 3;
    m.accessors.push_back(a);
    p.indices = int(m.accessors.size() - 1);
  }
  if (size_t(p.indices) >= m.accessors.size())
    ctx.fail(where, "the indices accessor " + std::to_string(p.indices) + " does not exist");
  const tinygltf::Accessor& ia = m.accessors[size_t(p.indices)];
  const size_t ib = component_size(ia.componentType);
  if (ia.type != TINYGLTF_TYPE_SCALAR || ib == 0 || ia.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
      ia.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || ia.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
    ctx.fail(where, "the indices accessor must be a SCALAR of unsigned integers");
  if (ia.count != faces * 3)
    ctx.fail(where, "the indices accessor declares count " + std::to_string(ia.count) + " but the Draco mesh has " +
                        std::to_string(faces) + " triangles (" + std::to_string(faces * 3) + " indices)");
  const uint64_t max_index = ib == 1 ? 0xFFu : ib == 2 ? 0xFFFFu : 0xFFFFFFFFu;
  ctx.charge(faces * 3 * ib, where + " indices");
  std::vector<unsigned char> bytes(faces * 3 * ib);
  for (draco::FaceIndex f(0); f < uint32_t(faces); ++f)
    for (int c = 0; c < 3; ++c) {
      const uint64_t v = mesh->face(f)[c].value();
      if (v > max_index) ctx.fail(where, "a decoded index does not fit the indices accessor's component type");
      const uint32_t v32 = uint32_t(v);
      const uint16_t v16 = uint16_t(v);
      const uint8_t v8 = uint8_t(v);
      unsigned char* dst = bytes.data() + (size_t(f.value()) * 3 + size_t(c)) * ib;
      std::memcpy(dst, ib == 4 ? static_cast<const void*>(&v32) : ib == 2 ? static_cast<const void*>(&v16) : &v8, ib);
    }
  attach(m, p.indices, buffer, bytes);
  // Draco stores triangle lists whatever the original mode was.
  p.mode = TINYGLTF_MODE_TRIANGLES;
  m.buffers[size_t(buffer)].name = "decoded " + where;
}

}  // namespace

void decode_draco(LoadContext& ctx, tinygltf::Model& m) {
  for (size_t i = 0; i < m.meshes.size(); ++i)
    for (size_t k = 0; k < m.meshes[i].primitives.size(); ++k) {
      tinygltf::Primitive& p = m.meshes[i].primitives[k];
      if (p.extensions.count(kExt))
        decode_primitive(ctx, m, p, element_name("mesh", int(i), m.meshes[i].name) + " primitive " + std::to_string(k));
    }
}

}  // namespace odraz::scene::detail

#endif  // ODRAZ_WITH_DRACO
