// odraz/render.h: the path tracer as a library (CMake target odraz::render,
// libodraz_render.so; find_package(odraz COMPONENTS render)). Load a glTF 2.0
// scene from a file or from memory, render it into an in-memory float RGB
// image with a progress callback and cancellation, write it as OpenEXR with
// the same odraz:* attributes as `odraz render`. docs/library.md walks
// through it.
//
// This header uses the C++ standard library only: Embree, OpenImageIO,
// tinygltf and TBB are private dependencies of the shared library. The
// header-only lobe library (odraz::bsdf) never includes it.
//
// Errors: every function here throws odraz::renderer::InputError for the
// caller's input (a missing, malformed, unsupported or unsafe scene; bad
// settings: sizes, spp, camera index) and odraz::renderer::RuntimeError for
// failures while working (out of memory, Embree, a file that cannot be
// written), both derived from odraz::renderer::Error (a std::runtime_error);
// what() names the file or in-memory scene and the element, e.g.
// "box.gltf: accessor 3: count 10 x stride 12 exceeds buffer view 1 (96 bytes)".
// Nothing else escapes; a failed call leaves no half-written file.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#if defined(__GNUC__)
#define ODRAZ_RENDER_API __attribute__((visibility("default")))
#else
#define ODRAZ_RENDER_API
#endif

namespace odraz::renderer {

// ---- errors -----------------------------------------------------------------
class ODRAZ_RENDER_API Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~Error() override;
};
// The input's fault: the scene, a setting, a path argument (`odraz render` exits 2).
class ODRAZ_RENDER_API InputError : public Error {
 public:
  using Error::Error;
  ~InputError() override;
};
// A failure while working: out of memory, Embree, a file not writable (exit 1).
class ODRAZ_RENDER_API RuntimeError : public Error {
 public:
  using Error::Error;
  ~RuntimeError() override;
};

// The project version, e.g. "0.1.0" (the odraz:version attribute).
ODRAZ_RENDER_API const char* version();

// ---- loading ----------------------------------------------------------------
struct LoadOptions {
  // Which glTF scene of the file; -1: its default scene (or 0 when it names none).
  int scene_index = -1;
  // Resource URIs (buffers, images, environment map, measured BRDFs) must be
  // relative without ".." segments, or data: URIs. When non-empty, each file
  // a URI names must also resolve (links followed) inside the scene's folder
  // or one of these (docs/scene-format.md, docs/robustness.md).
  std::vector<std::string> allowed_dirs;
  // KHR_lights_punctual intensities: Photometric reads candela and lux with
  // 683 lm/W as Blender's importer does; Raw reads the number as W/sr or
  // W/m^2 (docs/scene-format.md, "Light units").
  enum class LightUnits { Photometric, Raw } light_units = LightUnits::Photometric;
};

// ---- settings ---------------------------------------------------------------
enum class Integrator { Path, Direct, Albedo, Normal, Depth };  // `odraz render --integrator`
enum class Sampler { Sobol, Independent };
enum class Filter { Box, Gaussian };

// The user-facing part of the renderer's settings; the defaults are the
// renderer's own (a test checks that they agree).
struct Settings {
  int width = 256, height = 256;
  int spp = 16;          // samples per pixel; with a time budget or target error the upper bound
  int max_depth = 64;    // maximum number of scattering events of a path
  int rr_depth = 5;      // Russian roulette from this bounce on
  uint64_t seed = 0;     // 0..2^31-1; the image depends only on the seed and the samples taken (bitwise)
  int threads = 0;       // worker threads of the render's own TBB arena; 0: all hardware threads
  Integrator integrator = Integrator::Path;
  Sampler sampler = Sampler::Sobol;
  Filter filter = Filter::Box;
  int camera = -1;       // index into Scene::camera_names(); -1: the first (or one framing the scene)
  bool spectral = false;     // hero-wavelength transport even without dispersive materials
  bool adaptive = false;     // after 16 uniform spp, place samples where the error is
  double time_budget = 0.0;  // seconds, whole passes; 0: none
  double target_error = 0.0; // stop when the relative RMSE's upper bound is <= this; 0: none
  bool default_light = true; // a scene with no light of any kind is lit by a uniform white sky of 1
  bool texture_filtering = true; // textures over the pixel footprint on mip pyramids; false: level 0 only
  // Render the samples sample_offset .. sample_offset + spp - 1 of the seed's
  // sequence (even: whole batch pairs of the error estimate), as `odraz render
  // --sample-offset`: renders of disjoint ranges (or of other seeds) combine
  // with `odraz merge` into the render of all their samples.
  int sample_offset = 0;
  // Keep in the Image what `odraz merge` needs (Image::merge_channels), so
  // that write_exr's file can be merged; the odraz:settingsKey and
  // odraz:sampleRanges attributes it compares are always there.
  bool merge_channels = false;
};

// ---- results ----------------------------------------------------------------
// Reported between passes (each pass adds samples to every pixel; passes are
// kept short, under about a second, so cancellation is served promptly).
struct Progress {
  int samples_done = 0;         // per pixel, completed passes
  int samples_total = 0;        // Settings::spp
  double seconds = 0.0;         // since the first pass started
  double relative_rmse = -1.0;  // estimate after this pass; -1 when not computed (no budget set)
};
// Called on the thread that called render(), never concurrently.
using ProgressCallback = std::function<void(const Progress&)>;

// OpenEXR's standard camera matrices (worldToCamera, worldToNDC: m44f in
// Imath's row-vector form, p' = p M, translation in m[12..14]) and the RGB
// primaries with the white point (chromaticities: CIE xy of red, green, blue,
// white); docs/output.md says what they hold.
struct Matrix44 {
  std::array<float, 16> m{};
};
struct Chromaticities {
  std::array<float, 8> xy{};
};
using Attribute = std::variant<int, float, std::string, Matrix44, Chromaticities>;

// A rendered image and what it took. Owned by the caller.
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;       // width * height * 3, row-major, top row first, scene-linear Rec.709
  int samples = 0;              // per pixel, taken (adaptive: the average, rounded down)
  bool partial = false;         // cancelled before Settings::spp
  std::string stopped_by;       // "samples" | "time" | "target-error" | "interrupted"
  double relative_rmse = 0.0;   // estimated relative RMSE of the image (docs/library.md)
  double relative_rmse_upper = 0.0;  // its ~97.5% upper confidence bound
  double render_seconds = 0.0;  // the passes (setup of textures, lights: setup_seconds)
  double setup_seconds = 0.0;
  uint64_t rays = 0;
  bool default_light_used = false;  // the scene had no light: Settings::default_light lit it
  // The metadata write_exr stores, the same list as `odraz render`'s: odraz:*
  // (odraz:spp, odraz:seed, odraz:relativeRmseEstimate, ...) and OpenEXR's
  // chromaticities, worldToCamera and worldToNDC.
  std::map<std::string, Attribute> attributes;
  // With Settings::merge_channels: the channels `odraz merge` rebuilds each
  // pixel's sums from (docs/output.md: odraz.meanLo.R, ..., odraz.count),
  // merge_channel_names.size() floats per pixel in the order of rgb's pixels;
  // write_exr writes them after R, G, B (float files only). Empty otherwise.
  std::vector<std::string> merge_channel_names;
  std::vector<float> merge_channels;
};

// ---- scenes and rendering -----------------------------------------------------
class Scene;
// Renders `scene` with `settings`. `progress` (optional) is called after
// each pass on this thread; `cancel` (optional) may be set to true from any
// thread (or a signal handler): the render then stops at the end of the
// current pass and returns the passes done so far (partial = true; at least
// the first pass, 1 sample per pixel). Throws InputError for bad settings
// (size, spp, depth, camera index out of range) or scene content found only
// now (an unknown ODRAZ lobe, an unreadable environment map); exceptions
// thrown by `progress` propagate unchanged.
ODRAZ_RENDER_API Image render(const Scene& scene, const Settings& settings, const ProgressCallback& progress = {},
                              const std::atomic<bool>* cancel = nullptr);

// A loaded scene with its ray-tracing acceleration structure (built once, at
// load). Move-only; it owns all its data (a scene from memory does not keep
// the caller's bytes). Rendering only reads it.
class ODRAZ_RENDER_API Scene {
 public:
  // A .gltf (external or embedded buffers) or .glb file.
  static Scene from_file(const std::string& path, const LoadOptions& options = {});
  // glTF JSON text or GLB bytes (told apart by the GLB magic "glTF").
  // Relative URIs resolve against `base_dir`, as for a file in that folder;
  // with `base_dir` empty the scene may name no file (data: URIs and a GLB's
  // own buffer only). `name` stands for the file in messages and in the
  // odraz:scene attribute.
  static Scene from_memory(std::string_view data, const std::string& base_dir = {}, const LoadOptions& options = {},
                           const std::string& name = "<memory>");

  // A moved-from Scene holds nothing: using it throws InputError.
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  ~Scene();

  const std::string& name() const;                // the path as given, or the in-memory name
  const std::vector<std::string>& warnings() const;  // what the loader ignored (unsupported extensions...)
  std::vector<std::string> camera_names() const;  // in file order ("" for an unnamed camera)
  size_t triangle_count() const;                  // counted per instance
  // width / height of camera `index` (-1: the first), 1 when the file has no
  // camera or it declares no aspect ratio: for choosing the image size.
  double aspect_ratio(int camera = -1) const;

  struct Impl;  // internal: the renderer's scene and its geometry

 private:
  explicit Scene(std::unique_ptr<Impl> impl);
  const Impl& impl() const;  // throws InputError when moved from
  friend Image render(const Scene&, const Settings&, const ProgressCallback&, const std::atomic<bool>*);
  std::unique_ptr<Impl> impl_;
};

// ---- writing ----------------------------------------------------------------
// Writes `image` as an OpenEXR file (channels R, G, B, then the merge
// channels when the image has them and `half` is false; float or half
// pixels) with its attributes, atomically (a temporary file, then rename:
// a failure leaves any previous file untouched). Throws RuntimeError naming
// the path when it cannot be written, InputError when `image` is not whole
// (rgb.size() != width * height * 3, or merge_channels not
// width * height * merge_channel_names.size()).
ODRAZ_RENDER_API void write_exr(const std::string& path, const Image& image, bool half = false);

}  // namespace odraz::renderer
