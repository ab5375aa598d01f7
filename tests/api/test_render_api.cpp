// tests/api/test_render_api.cpp: odraz/render.h, the shared library
// odraz::render, through its public API only (plus image::read_image to
// read written EXRs back, and the internal RenderSettings for its defaults).
#include <type_traits>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "image/image_io.h"
#include "odraz/render.h"
#include "render/gltf_test_util.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace {

namespace rd = odraz::renderer;
using gltf_test::Doc;
using gltf_test::TempDir;

// A grey quad facing the default camera under a uniform white sky, plus a
// named camera: nothing but data the loader reads from the buffer.
Doc quad_scene() {
  Doc d;
  const int mat = d.add(d.materials, R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.5,0.3,1],"metallicFactor":0}})");
  const int mesh = d.triangle_mesh({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, {0, 1, 2, 0, 2, 3}, mat, "quad");
  d.add(d.cameras, R"({"name":"front","type":"perspective","perspective":{"yfov":0.9,"znear":0.01,"aspectRatio":1.5}})");
  d.add(d.nodes, "{\"mesh\":" + std::to_string(mesh) + "}");
  d.add(d.nodes, R"({"camera":0,"translation":[0,0,2.5]})");
  d.scenes.push_back(R"({"nodes":[0,1]})");
  d.extensions_used.push_back("ODRAZ_environment");
  d.root_extensions = R"("ODRAZ_environment":{"radiance":[1,1,1]})";
  return d;
}

rd::Settings small_settings() {
  rd::Settings s;
  s.width = 24;
  s.height = 16;
  s.spp = 8;
  s.seed = 11;
  s.threads = 2;
  return s;
}

double mean(const std::vector<float>& v) {
  double sum = 0.0;
  for (float x : v) sum += x;
  return v.empty() ? 0.0 : sum / double(v.size());
}

// The same scene from a .gltf file with an external .bin, and from memory
// with the file's folder as base: bitwise the same image at a fixed seed.
TEST(RenderApi, FromMemoryEqualsFromFile) {
  TempDir dir;
  const Doc d = quad_scene();
  gltf_test::write_file(dir.path / "quad.bin", d.bin);
  const std::string text = d.json("quad.bin");
  gltf_test::write_file(dir.path / "quad.gltf", text);

  const rd::Scene from_file = rd::Scene::from_file(dir.file("quad.gltf"));
  const rd::Scene from_memory = rd::Scene::from_memory(text, dir.path.string(), {}, "quad-in-memory");
  EXPECT_EQ(from_memory.name(), "quad-in-memory");
  EXPECT_EQ(from_file.triangle_count(), 2u);
  EXPECT_EQ(from_memory.camera_names(), std::vector<std::string>{"front"});
  EXPECT_DOUBLE_EQ(from_memory.aspect_ratio(), 1.5);

  const rd::Image a = rd::render(from_file, small_settings());
  const rd::Image b = rd::render(from_memory, small_settings());
  ASSERT_EQ(a.rgb.size(), size_t(24 * 16 * 3));
  EXPECT_GT(mean(a.rgb), 0.05);  // not a black image: the comparison means something
  EXPECT_EQ(a.rgb, b.rgb);       // bitwise: the image depends only on scene, seed and spp
  EXPECT_EQ(a.samples, 8);
  EXPECT_FALSE(a.partial);
  EXPECT_EQ(a.stopped_by, "samples");
  EXPECT_GT(a.relative_rmse, 0.0);
  EXPECT_GE(a.relative_rmse_upper, a.relative_rmse);
  EXPECT_EQ(std::get<std::string>(b.attributes.at("odraz:scene")), "quad-in-memory");

  // A GLB in memory (its buffer in the BIN chunk, no base folder): the same image.
  const rd::Scene glb = rd::Scene::from_memory(d.glb());
  EXPECT_EQ(rd::render(glb, small_settings()).rgb, a.rgb);

  // Another seed gives another image (the equality above is not trivial).
  rd::Settings other = small_settings();
  other.seed = 12;
  EXPECT_NE(rd::render(from_memory, other).rgb, a.rgb);
}

// The public defaults are the renderer's own.
TEST(RenderApi, SettingsDefaultsAreTheRenderersDefaults) {
  const rd::Settings p;
  const odraz::render::RenderSettings r;
  EXPECT_EQ(p.width, r.width);
  EXPECT_EQ(p.height, r.height);
  EXPECT_EQ(p.spp, r.spp);
  EXPECT_EQ(p.max_depth, r.max_depth);
  EXPECT_EQ(p.rr_depth, r.rr_depth);
  EXPECT_EQ(p.seed, r.seed);
  EXPECT_EQ(p.threads, r.threads);
  EXPECT_EQ(p.camera, r.camera);
  EXPECT_EQ(p.spectral, r.spectral);
  EXPECT_EQ(p.adaptive, r.adaptive);
  EXPECT_EQ(p.time_budget, r.time_budget);
  EXPECT_EQ(p.target_error, r.target_error);
  EXPECT_EQ(p.default_light, r.default_light);
  EXPECT_EQ(p.sample_offset, r.sample_offset);
  EXPECT_EQ(p.merge_channels, r.merge_channels);
  EXPECT_EQ(int(rd::LoadOptions{}.light_units), int(odraz::scene::LoadOptions{}.light_units));
  EXPECT_EQ(r.integrator, odraz::render::IntegratorKind::Path);
  EXPECT_EQ(p.integrator, rd::Integrator::Path);
  EXPECT_EQ(r.sampler, odraz::render::SamplerKind::Sobol);
  EXPECT_EQ(p.sampler, rd::Sampler::Sobol);
  EXPECT_EQ(r.filter, odraz::render::PixelFilter::Box);
  EXPECT_EQ(p.filter, rd::Filter::Box);
}

TEST(RenderApi, ProgressIsReportedOnTheCallingThreadInOrder) {
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  rd::Settings s = small_settings();
  s.spp = 32;
  std::vector<int> done;
  const auto caller = std::this_thread::get_id();
  bool same_thread = true;
  const rd::Image img = rd::render(scene, s, [&](const rd::Progress& p) {
    done.push_back(p.samples_done);
    EXPECT_EQ(p.samples_total, 32);
    same_thread = same_thread && std::this_thread::get_id() == caller;
  });
  ASSERT_GE(done.size(), 2u);  // the passes 1, 1, 2, 4, ... : several reports
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_EQ(done.back(), 32);
  EXPECT_TRUE(same_thread);
  EXPECT_EQ(img.samples, 32);
}

TEST(RenderApi, ExceptionFromTheProgressCallbackPropagatesUnchanged) {
  struct Mine {
    int code;
  };
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  try {
    rd::render(scene, small_settings(), [](const rd::Progress&) { throw Mine{42}; });
    FAIL() << "no exception";
  } catch (const Mine& m) {
    EXPECT_EQ(m.code, 42);
  }
}

// Cancelled from the progress callback: the render stops at the end of the
// pass after the one reported, with the samples of the passes done.
TEST(RenderApi, CancelFromTheCallbackStopsAtThePassBoundary) {
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  rd::Settings s = small_settings();
  s.spp = 1 << 16;
  std::atomic<bool> cancel{false};
  int last = 0;
  const rd::Image img = rd::render(
      scene, s,
      [&](const rd::Progress& p) {
        last = p.samples_done;
        if (p.samples_done >= 4) cancel.store(true);
      },
      &cancel);
  EXPECT_TRUE(img.partial);
  EXPECT_EQ(img.stopped_by, "interrupted");
  EXPECT_EQ(img.samples, last);
  EXPECT_GE(img.samples, 4);
  EXPECT_LT(img.samples, s.spp);
  EXPECT_EQ(std::get<int>(img.attributes.at("odraz:partial")), 1);
  EXPECT_GT(mean(img.rgb), 0.05);  // a whole image of the passes done
}

// Cancelled from another thread while passes run: returns promptly.
// Passes are planned to last under about a second (renderer.h), so the
// bound is the cancel delay plus a few passes' worth, generous for the
// sanitizer build.
TEST(RenderApi, CancelFromAnotherThreadReturnsPromptly) {
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  rd::Settings s = small_settings();
  s.width = 96;
  s.height = 64;
  s.spp = 1 << 24;  // hours at this size: only the cancellation ends it
  std::atomic<bool> cancel{false};
  const auto t0 = std::chrono::steady_clock::now();
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    cancel.store(true);
  });
  const rd::Image img = rd::render(scene, s, {}, &cancel);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  canceller.join();
  EXPECT_TRUE(img.partial);
  EXPECT_GE(img.samples, 1);
  EXPECT_LT(img.samples, s.spp);
  EXPECT_GE(seconds, 0.3);
  EXPECT_LT(seconds, 8.0);
}

void expect_input_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    FAIL() << "no exception; expected one containing '" << needle << "'";
  } catch (const rd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(RenderApi, BadInputGivesAClearInputError) {
  expect_input_error([] { rd::Scene::from_memory("{ this is not json", {}, {}, "broken.gltf"); },
                     "broken.gltf: the JSON is malformed: parse error at line 1, column 4");
  expect_input_error([] { rd::Scene::from_memory(""); }, "<memory>: the scene data is empty");
  // Valid JSON, broken glTF: the message names the element.
  expect_input_error(
      [] {
        rd::Scene::from_memory(
            R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})");
      },
      "<memory>: POSITION of mesh 0 primitive 0: accessor index 5 does not exist");
  expect_input_error([] { rd::Scene::from_file("/nonexistent/odraz-scene.gltf"); },
                     "/nonexistent/odraz-scene.gltf: no such file");
  expect_input_error([] { rd::Scene::from_memory(quad_scene().json(), "/nonexistent/odraz-dir"); },
                     "base folder \"/nonexistent/odraz-dir\" does not exist");
  // A scene in memory without a base folder names no files.
  expect_input_error([] { rd::Scene::from_memory(quad_scene().json("quad.bin")); }, "without a base folder");

  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  rd::Settings s = small_settings();
  s.width = 0;
  expect_input_error([&] { rd::render(scene, s); }, "width must be within 1..65536, got 0");
  s = small_settings();
  s.camera = 5;
  expect_input_error([&] { rd::render(scene, s); }, "camera");
  expect_input_error([&] { scene.aspect_ratio(3); }, "camera 3 does not exist");
  // A moved-from scene is refused, not dereferenced.
  rd::Scene moved = rd::Scene::from_memory(quad_scene().json());
  const rd::Scene taker = std::move(moved);
  expect_input_error([&] { rd::render(moved, small_settings()); }, "moved from");  // NOLINT(bugprone-use-after-move)
  expect_input_error([&] { (void)moved.name(); }, "moved from");
  EXPECT_EQ(taker.triangle_count(), 2u);
  // Every error is an odraz::renderer::Error, a std::runtime_error.
  EXPECT_THROW(rd::Scene::from_memory("[]"), rd::Error);
  EXPECT_THROW(rd::Scene::from_memory("[]"), std::runtime_error);
}

TEST(RenderApi, WrittenExrHasThePixelsAndTheAttributes) {
  TempDir dir;
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json(), {}, {}, "quad-scene");
  rd::Settings s = small_settings();
  s.target_error = 0.5;  // met at once: recorded as odraz:targetError
  const rd::Image img = rd::render(scene, s);
  const std::string path = dir.file("out.exr");
  rd::write_exr(path, img);

  odraz::image::Attributes attrs;
  const odraz::image::FloatImage back = odraz::image::read_image(path, &attrs);
  ASSERT_EQ(back.width, 24);
  ASSERT_EQ(back.height, 16);
  ASSERT_EQ(back.channels(), 3);
  EXPECT_EQ(back.pixels, img.rgb);  // float pixels: bitwise
  // Every attribute of the result, as the result holds it.
  auto as_stored = [](const rd::Attribute& a) {
    return std::visit(
        [](const auto& v) -> odraz::image::Attribute {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, rd::Matrix44>) return odraz::image::Matrix44{v.m};
          else if constexpr (std::is_same_v<T, rd::Chromaticities>) return odraz::image::Chromaticities{v.xy};
          else return v;
        },
        a);
  };
  for (const auto& [key, value] : img.attributes) {
    ASSERT_TRUE(attrs.count(key)) << key;
    EXPECT_EQ(attrs.at(key), as_stored(value)) << key;
  }
  // OpenEXR's standard attributes (docs/output.md).
  EXPECT_EQ(std::get<odraz::image::Chromaticities>(attrs.at("chromaticities")), odraz::image::kRec709);
  ASSERT_TRUE(std::holds_alternative<odraz::image::Matrix44>(attrs.at("worldToCamera")));
  ASSERT_TRUE(std::holds_alternative<odraz::image::Matrix44>(attrs.at("worldToNDC")));
  EXPECT_EQ(std::get<std::string>(attrs.at("odraz:scene")), "quad-scene");
  EXPECT_EQ(std::get<std::string>(attrs.at("odraz:version")), std::string(rd::version()));
  EXPECT_EQ(std::get<int>(attrs.at("odraz:spp")), img.samples);
  EXPECT_EQ(std::get<int>(attrs.at("odraz:seed")), 11);
  EXPECT_EQ(std::get<std::string>(attrs.at("odraz:integrator")), "path");
  EXPECT_EQ(std::get<std::string>(attrs.at("odraz:stoppedBy")), img.stopped_by);
  EXPECT_FLOAT_EQ(std::get<float>(attrs.at("odraz:relativeRmseEstimate")), float(img.relative_rmse));
  EXPECT_FLOAT_EQ(std::get<float>(attrs.at("odraz:targetError")), 0.5f);

  // A seed beyond the renderer's range (0..2^31-1, an EXR int) is refused, naming it.
  s.seed = 0x123456789abcdefULL;
  s.target_error = 0.0;
  expect_input_error([&] { rd::render(scene, s); }, "seed must be within 0..2147483647");
  s.seed = 11;

  // Half pixels: within half precision (relative 2^-11) of the floats.
  rd::write_exr(dir.file("half.exr"), img, true);
  const odraz::image::FloatImage h = odraz::image::read_image(dir.file("half.exr"));
  ASSERT_EQ(h.pixels.size(), img.rgb.size());
  for (size_t i = 0; i < h.pixels.size(); ++i) EXPECT_NEAR(h.pixels[i], img.rgb[i], 1e-3f * (1.0f + img.rgb[i]));
}

TEST(RenderApi, WriteFailuresAreRuntimeErrorsAndLeaveNoFile) {
  TempDir dir;
  const rd::Scene scene = rd::Scene::from_memory(quad_scene().json());
  const rd::Image img = rd::render(scene, small_settings());
  const std::string bad = dir.file("no-such-dir/out.exr");
  try {
    rd::write_exr(bad, img);
    FAIL() << "no exception";
  } catch (const rd::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  rd::Image broken = img;
  broken.rgb.pop_back();
  EXPECT_THROW(rd::write_exr(dir.file("broken.exr"), broken), rd::InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("broken.exr")));
}

}  // namespace
