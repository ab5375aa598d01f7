// examples/render/render_example.cpp: load a scene from memory, render it,
// report the error estimate, write an EXR; with a progress callback and
// cancellation (odraz/render.h, docs/library.md).
//
// The scene is a tiny glTF built here as a string: a copper-coloured quad
// under a uniform white sky (the project's ODRAZ_environment extension), its
// vertex and index data in a base64 data: URI, so it needs no base folder.
//
//   render_example [OUT.exr]     (default render_example.exr)
// Exits 0 on success, 2 for bad input, 1 for a failure while working.
#include <odraz/render.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint8_t(in[i + 2]);
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// A 2 x 2 quad in the z = 0 plane facing +z, seen by a camera at z = 3.
std::string tiny_gltf() {
  const float positions[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const uint16_t indices[] = {0, 1, 2, 0, 2, 3};
  std::string bin(reinterpret_cast<const char*>(positions), sizeof positions);
  bin.append(reinterpret_cast<const char*>(indices), sizeof indices);
  return R"({
  "asset": {"version": "2.0", "generator": "odraz render_example"},
  "extensionsUsed": ["ODRAZ_environment"],
  "extensions": {"ODRAZ_environment": {"radiance": [1, 1, 1]}},
  "scene": 0,
  "scenes": [{"nodes": [0, 1]}],
  "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 3]}],
  "cameras": [{"name": "front", "type": "perspective",
               "perspective": {"yfov": 0.8, "aspectRatio": 1.5, "znear": 0.01}}],
  "materials": [{"name": "copper",
                 "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.64, 0.54, 1],
                                          "metallicFactor": 1, "roughnessFactor": 0.4}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [-1, -1, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                  {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
  "buffers": [{"byteLength": 60, "uri": "data:application/octet-stream;base64,)" +
         base64(bin) + R"("}]
})";
}

}  // namespace

int main(int argc, char** argv) {
  namespace rd = odraz::renderer;
  const std::string out = argc > 1 ? argv[1] : "render_example.exr";
  try {
    // Load: no base folder, since the scene names no file.
    const rd::Scene scene = rd::Scene::from_memory(tiny_gltf(), {}, {}, "tiny-quad");
    std::printf("odraz %s: scene %s, %zu triangles, camera \"%s\"\n", rd::version(), scene.name().c_str(),
                scene.triangle_count(), scene.camera_names().at(0).c_str());
    for (const std::string& w : scene.warnings()) std::printf("  warning: %s\n", w.c_str());

    rd::Settings settings;
    settings.width = 96;
    settings.height = int(settings.width / scene.aspect_ratio());  // the camera's 1.5:1
    settings.spp = 16;
    settings.seed = 1;

    // 1. A whole render with a progress callback (called between passes, on
    // this thread).
    int reports = 0;
    const rd::Image image = rd::render(scene, settings, [&](const rd::Progress& p) {
      ++reports;
      std::printf("  %d/%d spp after %.3f s\n", p.samples_done, p.samples_total, p.seconds);
    });
    std::printf("rendered %dx%d, %d spp in %.3f s: estimated relative RMSE %.4f (upper bound %.4f)\n", image.width,
                image.height, image.samples, image.render_seconds, image.relative_rmse, image.relative_rmse_upper);
    rd::write_exr(out, image);
    std::printf("wrote %s (%zu odraz:* attributes)\n", out.c_str(), image.attributes.size());

    // 2. Cancellation: ask for far more samples than needed and cancel once
    // 8 spp are done. The flag may be set from any thread (a GUI's stop
    // button, a signal handler); the render ends at the end of the current
    // pass and returns a whole image of the passes done.
    std::atomic<bool> cancel{false};
    settings.spp = 1 << 20;
    const rd::Image partial = rd::render(
        scene, settings,
        [&](const rd::Progress& p) {
          if (p.samples_done >= 8) cancel.store(true);
        },
        &cancel);
    std::printf("cancelled: partial = %s, %d spp, stopped by %s, estimated relative RMSE %.4f\n",
                partial.partial ? "yes" : "no", partial.samples, partial.stopped_by.c_str(), partial.relative_rmse);

    // What the example promises, checked.
    const bool ok = reports >= 2 && image.samples == 16 && !image.partial && image.relative_rmse > 0.0 &&
                    partial.partial && partial.samples >= 8 && partial.samples < settings.spp;
    if (!ok) std::fprintf(stderr, "render_example: unexpected result\n");
    return ok ? 0 : 1;
  } catch (const rd::InputError& e) {
    std::fprintf(stderr, "render_example: %s\n", e.what());
    return 2;
  } catch (const rd::Error& e) {
    std::fprintf(stderr, "render_example: %s\n", e.what());
    return 1;
  }
}
