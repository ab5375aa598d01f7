// api/render_api.cpp: odraz/render.h, the renderer as a shared library: the
// public types mapped onto scene::load_gltf*, geometry::Geometry,
// render::render and image::write_exr. Only the functions declared in
// odraz/render.h are exported (ODRAZ_RENDER_API; everything else is built
// with hidden visibility).
#include "odraz/render.h"

#include <algorithm>
#include <type_traits>
#include <exception>
#include <new>
#include <utility>

#include "common/error.h"
#include "common/hash.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/scene.h"

namespace odraz::renderer {

Error::~Error() = default;
InputError::~InputError() = default;
RuntimeError::~RuntimeError() = default;

const char* version() { return render::version(); }

struct Scene::Impl {
  scene::Scene scene;
  // For the scene's fingerprint (render::scene_fingerprint): the hash of the
  // file's or the in-memory glTF's bytes, and the options it was loaded with.
  std::string source_hash;
  scene::LoadOptions options;
  // Built from `scene`, which it references: declared after it, destroyed first.
  std::unique_ptr<geometry::Geometry> geometry;
};

namespace {

// An exception thrown by the caller's progress callback, carried through the
// renderer unchanged.
struct CallbackException {
  std::exception_ptr error;
};

// Runs `f`, turning the renderer's exceptions into the public ones.
template <class F>
auto translate(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const CallbackException& c) {
    std::rethrow_exception(c.error);
  } catch (const odraz::InputError& e) {
    throw InputError(e.what());
  } catch (const odraz::RuntimeError& e) {
    throw RuntimeError(e.what());
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw RuntimeError("out of memory");
  } catch (const std::exception& e) {
    throw RuntimeError(e.what());
  }
}

scene::LoadOptions load_options(const LoadOptions& o) {
  scene::LoadOptions lo;
  lo.scene_index = o.scene_index;
  lo.allowed_dirs = o.allowed_dirs;
  lo.light_units = o.light_units == LoadOptions::LightUnits::Raw ? scene::LightUnits::Raw : scene::LightUnits::Photometric;
  return lo;
}

render::IntegratorKind to_internal(Integrator i) {
  switch (i) {
    case Integrator::Path: return render::IntegratorKind::Path;
    case Integrator::Direct: return render::IntegratorKind::Direct;
    case Integrator::Albedo: return render::IntegratorKind::Albedo;
    case Integrator::Normal: return render::IntegratorKind::Normal;
    case Integrator::Depth: return render::IntegratorKind::Depth;
  }
  throw InputError("settings: integrator " + std::to_string(int(i)) + " is not one of the Integrator values");
}

render::SamplerKind to_internal(Sampler s) {
  switch (s) {
    case Sampler::Sobol: return render::SamplerKind::Sobol;
    case Sampler::Independent: return render::SamplerKind::Independent;
  }
  throw InputError("settings: sampler " + std::to_string(int(s)) + " is not one of the Sampler values");
}

render::PixelFilter to_internal(Filter f) {
  switch (f) {
    case Filter::Box: return render::PixelFilter::Box;
    case Filter::Gaussian: return render::PixelFilter::Gaussian;
  }
  throw InputError("settings: filter " + std::to_string(int(f)) + " is not one of the Filter values");
}

render::RenderSettings internal_settings(const Settings& s) {
  render::RenderSettings rs;
  rs.width = s.width;
  rs.height = s.height;
  rs.spp = s.spp;
  rs.max_depth = s.max_depth;
  rs.rr_depth = s.rr_depth;
  rs.seed = s.seed;
  rs.threads = s.threads;
  rs.integrator = to_internal(s.integrator);
  rs.sampler = to_internal(s.sampler);
  rs.filter = to_internal(s.filter);
  rs.camera = s.camera;
  rs.spectral = s.spectral;
  rs.adaptive = s.adaptive;
  rs.time_budget = s.time_budget;
  rs.target_error = s.target_error;
  rs.default_light = s.default_light;
  rs.texture_filtering = s.texture_filtering;
  rs.sample_offset = s.sample_offset;
  rs.merge_channels = s.merge_channels;
  return rs;
}

}  // namespace

// ---- Scene ------------------------------------------------------------------
Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;
Scene::~Scene() = default;

const Scene::Impl& Scene::impl() const {
  if (!impl_) throw InputError("the scene was moved from: it holds nothing to render or describe");
  return *impl_;
}

Scene Scene::from_file(const std::string& path, const LoadOptions& options) {
  return translate([&] {
    auto impl = std::make_unique<Impl>();
    impl->options = load_options(options);
    impl->scene = scene::load_gltf(path, impl->options);
    impl->source_hash = render::file_hash(path);  // as `odraz render` does: their EXRs merge
    impl->geometry = std::make_unique<geometry::Geometry>(impl->scene);
    return Scene(std::move(impl));
  });
}

Scene Scene::from_memory(std::string_view data, const std::string& base_dir, const LoadOptions& options,
                         const std::string& name) {
  return translate([&] {
    auto impl = std::make_unique<Impl>();
    impl->options = load_options(options);
    impl->scene = scene::load_gltf_from_memory(data.data(), data.size(), base_dir, impl->options, name);
    impl->source_hash = std::to_string(fnv1a(data.data(), data.size()));
    impl->geometry = std::make_unique<geometry::Geometry>(impl->scene);
    return Scene(std::move(impl));
  });
}

const std::string& Scene::name() const { return impl().scene.source_path; }
const std::vector<std::string>& Scene::warnings() const { return impl().scene.warnings; }

std::vector<std::string> Scene::camera_names() const {
  std::vector<std::string> names;
  for (const scene::Camera& c : impl().scene.cameras) names.push_back(c.name);
  return names;
}

size_t Scene::triangle_count() const { return impl().geometry->triangle_count(); }

double Scene::aspect_ratio(int camera) const {
  const auto& cams = impl().scene.cameras;
  if (camera < -1 || (camera >= 0 && size_t(camera) >= cams.size()))
    throw InputError(name() + ": camera " + std::to_string(camera) + " does not exist (the file has " +
                     std::to_string(cams.size()) + ")");
  if (cams.empty()) return 1.0;
  const scene::Camera& c = cams[size_t(camera < 0 ? 0 : camera)];
  if (c.type == scene::Camera::Type::Orthographic && c.ymag > 0.0f) return double(c.xmag) / double(c.ymag);
  if (c.aspect && *c.aspect > 0.0f) return double(*c.aspect);
  return 1.0;
}

// ---- render -----------------------------------------------------------------
Image render(const Scene& scene, const Settings& settings, const ProgressCallback& progress,
             const std::atomic<bool>* cancel) {
  return translate([&] {
    const Scene::Impl& s = scene.impl();
    const render::RenderSettings rs = internal_settings(settings);
    render::ProgressCallback on_pass;
    if (progress) {
      on_pass = [&progress](const render::RenderProgress& p) {
        Progress q;
        q.samples_done = p.samples_done;
        q.samples_total = p.samples_total;
        q.seconds = p.seconds;
        q.relative_rmse = p.relative_rmse;
        try {
          progress(q);
        } catch (...) {
          throw CallbackException{std::current_exception()};
        }
      };
    }
    render::RenderResult r = render::render(s.scene, *s.geometry, rs, on_pass, cancel);
    Image img;
    img.width = r.image.width;
    img.height = r.image.height;
    // R, G, B (no AOVs are requested), then the merge channels when asked for.
    const size_t nc = size_t(r.image.channels()), px = size_t(r.image.width) * size_t(r.image.height);
    if (nc == 3) {
      img.rgb = std::move(r.image.pixels);
    } else {
      img.rgb.resize(px * 3);
      img.merge_channel_names.assign(r.image.channel_names.begin() + 3, r.image.channel_names.end());
      img.merge_channels.resize(px * (nc - 3));
      for (size_t i = 0; i < px; ++i) {
        std::copy_n(r.image.pixels.begin() + std::ptrdiff_t(i * nc), 3, img.rgb.begin() + std::ptrdiff_t(i * 3));
        std::copy_n(r.image.pixels.begin() + std::ptrdiff_t(i * nc + 3), nc - 3,
                    img.merge_channels.begin() + std::ptrdiff_t(i * (nc - 3)));
      }
    }
    img.samples = r.samples;
    img.partial = r.partial;
    img.stopped_by = render::to_string(r.stopped);
    img.relative_rmse = r.relative_rmse;
    img.relative_rmse_upper = r.upper_relative_rmse;
    img.render_seconds = r.render_seconds;
    img.setup_seconds = r.setup_seconds;
    img.rays = r.rays;
    img.default_light_used = r.default_light_used;
    // odraz:settingsKey, as `odraz render` writes it (odraz merge compares it).
    const std::string settings_key = render::settings_key(
        rs, render::scene_fingerprint(s.source_hash, s.scene, s.options.scene_index, s.options.light_units));
    for (auto& [key, value] : render::exr_attributes(s.scene.source_path, rs, r, settings_key))
      img.attributes.emplace(key, std::visit(
                                      [](const auto& v) -> Attribute {
                                        using T = std::decay_t<decltype(v)>;
                                        if constexpr (std::is_same_v<T, image::Matrix44>) return Matrix44{v.m};
                                        else if constexpr (std::is_same_v<T, image::Chromaticities>)
                                          return Chromaticities{v.xy};
                                        else return v;
                                      },
                                      value));
    return img;
  });
}

void write_exr(const std::string& path, const Image& image, bool half) {
  translate([&] {
    if (image.width <= 0 || image.height <= 0 ||
        image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
      throw InputError(path + ": cannot write the image: it holds " + std::to_string(image.rgb.size()) +
                       " floats, not width x height x 3 = " + std::to_string(image.width) + " x " +
                       std::to_string(image.height) + " x 3");
    const size_t px = size_t(image.width) * size_t(image.height), extra = image.merge_channel_names.size();
    if (image.merge_channels.size() != px * extra)
      throw InputError(path + ": cannot write the image: it holds " + std::to_string(image.merge_channels.size()) +
                       " merge channel floats, not width x height x " + std::to_string(extra));
    image::FloatImage fi;
    fi.width = image.width;
    fi.height = image.height;
    fi.channel_names = {"R", "G", "B"};
    // The merge channels are float (render/merge.h): none in a half file, as `odraz render --half`.
    if (half || extra == 0) {
      fi.pixels = image.rgb;
    } else {
      fi.channel_names.insert(fi.channel_names.end(), image.merge_channel_names.begin(), image.merge_channel_names.end());
      fi.pixels.resize(px * (3 + extra));
      for (size_t i = 0; i < px; ++i) {
        std::copy_n(image.rgb.begin() + std::ptrdiff_t(i * 3), 3, fi.pixels.begin() + std::ptrdiff_t(i * (3 + extra)));
        std::copy_n(image.merge_channels.begin() + std::ptrdiff_t(i * extra), extra,
                    fi.pixels.begin() + std::ptrdiff_t(i * (3 + extra) + 3));
      }
    }
    image::Attributes attrs;
    for (const auto& [key, value] : image.attributes)
      attrs.emplace(key, std::visit(
                             [](const auto& v) -> image::Attribute {
                               using T = std::decay_t<decltype(v)>;
                               if constexpr (std::is_same_v<T, Matrix44>) return image::Matrix44{v.m};
                               else if constexpr (std::is_same_v<T, Chromaticities>) return image::Chromaticities{v.xy};
                               else return v;
                             },
                             value));
    image::write_exr(path, fi, attrs, half ? image::PixelType::Half : image::PixelType::Float);
  });
}

}  // namespace odraz::renderer
