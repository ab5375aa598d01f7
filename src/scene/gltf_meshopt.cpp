// scene/gltf_meshopt.cpp: EXT_meshopt_compression, decoded with
// meshoptimizer (Debian: libmeshoptimizer-dev) into plain buffers before any
// mesh is converted.
//
// The extension works on buffer views (Khronos, EXT_meshopt_compression):
// {"buffer", "byteOffset" (0), "byteLength", "byteStride", "count", "mode",
// "filter" ("NONE")} names the compressed bytes; they decode to count x
// byteStride bytes, which replace the view's content (the view's own buffer
// is the fallback: uncompressed data for readers without the extension, or a
// placeholder without a URI). Modes: ATTRIBUTES (meshopt_decodeVertexBuffer),
// TRIANGLES (meshopt_decodeIndexBuffer), INDICES (meshopt_decodeIndexSequence);
// filters, applied in place after ATTRIBUTES: OCTAHEDRAL (unit vectors,
// meshopt_decodeFilterOct), QUATERNION (meshopt_decodeFilterQuat),
// EXPONENTIAL (2^e m floats, meshopt_decodeFilterExp). The validity rules of
// the specification's "JSON schema updates" are checked before decoding.
// Compiled only with ODRAZ_WITH_MESHOPT (its library found; CMakeLists.txt).
#if ODRAZ_WITH_MESHOPT
#include <algorithm>
#include <cstring>

#include <meshoptimizer.h>

#include "scene/gltf_internal.h"

namespace odraz::scene::detail {

namespace {

constexpr const char* kExt = "EXT_meshopt_compression";

}  // namespace

void decode_meshopt(LoadContext& ctx, tinygltf::Model& m, const std::vector<int>& placeholders) {
  for (size_t i = 0; i < m.bufferViews.size(); ++i) {
    tinygltf::BufferView& v = m.bufferViews[i];
    auto it = v.extensions.find(kExt);
    if (it == v.extensions.end()) continue;
    const std::string elem = element_name("buffer view", int(i), v.name) + ": " + kExt;
    const tinygltf::Value& e = it->second;
    ValueReader rd{ctx, elem};
    if (!e.IsObject()) ctx.fail(elem, "must be an object");
    for (const char* key : {"buffer", "byteLength", "byteStride", "count", "mode"})
      if (!e.Has(key)) ctx.fail(elem, std::string("the required property \"") + key + "\" is missing");
    const double maxd = 4294967295.0;
    const int buffer = int(rd.number(e, "buffer", 0, "buffer", 0, double(m.buffers.size()) - 1));
    const size_t offset = size_t(rd.number(e, "byteOffset", 0, "byteOffset", 0, maxd));
    const size_t length = size_t(rd.number(e, "byteLength", 0, "byteLength", 1, maxd));
    const size_t stride = size_t(rd.number(e, "byteStride", 0, "byteStride", 1, 256));
    const size_t count = size_t(rd.number(e, "count", 0, "count", 0, maxd));
    const std::string mode = rd.string(e, "mode", "", "mode");
    const std::string filter = rd.string(e, "filter", "NONE", "filter");
    if (std::find(placeholders.begin(), placeholders.end(), buffer) != placeholders.end())
      ctx.fail(elem, "buffer " + std::to_string(buffer) + " is a fallback placeholder without data; the compressed "
                     "data must come from another buffer");

    // The specification's validity rules.
    if (v.byteStride != 0 && v.byteStride != stride)
      ctx.fail(elem, "byteStride " + std::to_string(stride) + " differs from the buffer view's " +
                         std::to_string(v.byteStride));
    if (v.byteLength != stride * count)
      ctx.fail(elem, "byteStride " + std::to_string(stride) + " x count " + std::to_string(count) +
                         " differs from the buffer view's byteLength " + std::to_string(v.byteLength));
    if (mode == "ATTRIBUTES") {
      if (stride % 4 != 0) ctx.fail(elem, "mode ATTRIBUTES needs a byteStride divisible by 4, not " + std::to_string(stride));
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (mode == "TRIANGLES" && count % 3 != 0)
        ctx.fail(elem, "mode TRIANGLES needs a count divisible by 3, not " + std::to_string(count));
      if (stride != 2 && stride != 4) ctx.fail(elem, "mode " + mode + " needs byteStride 2 or 4, not " + std::to_string(stride));
      if (filter != "NONE") ctx.fail(elem, "mode " + mode + " allows no filter (found \"" + filter + "\")");
    } else {
      ctx.fail(elem, "mode \"" + mode + "\" is none of ATTRIBUTES, TRIANGLES, INDICES");
    }
    if (filter == "OCTAHEDRAL") {
      if (stride != 4 && stride != 8) ctx.fail(elem, "filter OCTAHEDRAL needs byteStride 4 or 8, not " + std::to_string(stride));
    } else if (filter == "QUATERNION") {
      if (stride != 8) ctx.fail(elem, "filter QUATERNION needs byteStride 8, not " + std::to_string(stride));
    } else if (filter != "NONE" && filter != "EXPONENTIAL") {
      ctx.fail(elem, "filter \"" + filter + "\" is none of NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL");
    }

    const auto& src = m.buffers[size_t(buffer)].data;
    if (offset > src.size() || length > src.size() - offset)
      ctx.fail(elem, "byteOffset " + std::to_string(offset) + " + byteLength " + std::to_string(length) +
                         " exceeds buffer " + std::to_string(buffer) + " (" + std::to_string(src.size()) + " bytes)");
    ctx.charge(count * stride, elem);
    std::vector<unsigned char> out(count * stride);
    const unsigned char* in = src.data() + offset;
    int rc = 0;
    if (mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out.data(), count, stride, in, length);
    else if (mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out.data(), count, stride, in, length);
    else rc = meshopt_decodeIndexSequence(out.data(), count, stride, in, length);
    if (rc != 0)
      ctx.fail(elem, "the compressed data (buffer " + std::to_string(buffer) + ", " + std::to_string(length) +
                         " bytes) is not a valid meshoptimizer " + mode + " stream of " + std::to_string(count) +
                         " x " + std::to_string(stride) + " bytes (code " + std::to_string(rc) + ")");
    if (count > 0) {
      if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
      else if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
      else if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
    }

    // The decoded bytes become the view's content, in a buffer of their own.
    tinygltf::Buffer decoded;
    decoded.name = "decoded " + elem;
    decoded.data = std::move(out);
    m.buffers.push_back(std::move(decoded));
    v.buffer = int(m.buffers.size() - 1);
    v.byteOffset = 0;
  }
  // A placeholder holds no data: only views decoded above may name it.
  for (size_t i = 0; i < m.bufferViews.size(); ++i)
    if (std::find(placeholders.begin(), placeholders.end(), m.bufferViews[i].buffer) != placeholders.end())
      ctx.fail(element_name("buffer view", int(i), m.bufferViews[i].name),
               "names buffer " + std::to_string(m.bufferViews[i].buffer) +
                   ", which has no URI (a fallback placeholder of EXT_meshopt_compression), but has no "
                   "EXT_meshopt_compression data of its own");
}

}  // namespace odraz::scene::detail

#endif  // ODRAZ_WITH_MESHOPT
