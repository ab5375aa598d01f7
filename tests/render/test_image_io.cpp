// Tests of image/: EXR round trips with metadata, atomic writes that never
// damage an existing file, refusal of corrupt and non-finite images, the PNG
// preview's tone mapping, and the real environment maps when present.
//
// Tolerances: float EXR round trips are exact; half ones are within half's
// rounding, a relative 2^-11 (10 stored mantissa bits, round to nearest).

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "common/error.h"
#include "image/image_io.h"
#include "odraz/rng.h"

using namespace odraz;
using namespace odraz::image;
namespace fs = std::filesystem;

namespace {

// A scratch directory per test, removed afterwards.
class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("odraz_image_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ / "ro", fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

FloatImage make_image(int w, int h, std::vector<std::string> channels, uint64_t seed, float lo = -2.0f,
                      float hi = 100.0f) {
  FloatImage img;
  img.width = w;
  img.height = h;
  img.channel_names = std::move(channels);
  Pcg32 rng(seed);
  img.pixels.resize(size_t(w) * h * img.channel_names.size());
  for (float& v : img.pixels) v = lo + (hi - lo) * rng.next_float();
  return img;
}

// Value of channel `name` at pixel (x, y).
float at(const FloatImage& img, int x, int y, const std::string& name) {
  for (int c = 0; c < img.channels(); ++c)
    if (img.channel_names[size_t(c)] == name)
      return img.pixels[(size_t(y) * img.width + x) * img.channels() + c];
  ADD_FAILURE() << "no channel " << name;
  return std::numeric_limits<float>::quiet_NaN();
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void spit(const std::string& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

// No temporary file of an atomic write may remain in `dir`.
int leftover_temps(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  return n;
}

// A minimal uncompressed scanline OpenEXR file written byte by byte (OpenEXR
// file layout: magic, version, attributes, offset table, scanline chunks), so
// the tests can hold values our writer would never produce (NaN, Inf). One
// FLOAT channel per name (names must be given in alphabetical order).
std::string raw_exr(int w, int h, const std::vector<std::string>& names, const std::vector<float>& planar) {
  std::string s;
  auto i32 = [&](int32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  auto u64 = [&](uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); };
  auto f32 = [&](float v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  auto str = [&](const std::string& t) { s.append(t); s.push_back('\0'); };
  i32(20000630);  // magic 0x762f3101
  i32(2);         // version 2, scanline file
  str("channels");
  str("chlist");
  int32_t size = 1;
  for (const auto& n : names) size += int32_t(n.size()) + 1 + 16;
  i32(size);
  for (const auto& n : names) {
    str(n);
    i32(2);  // FLOAT
    s.append(4, '\0');  // pLinear + reserved
    i32(1);
    i32(1);  // x/y sampling
  }
  s.push_back('\0');
  str("compression"); str("compression"); i32(1); s.push_back('\0');  // NO_COMPRESSION
  str("dataWindow"); str("box2i"); i32(16); i32(0); i32(0); i32(w - 1); i32(h - 1);
  str("displayWindow"); str("box2i"); i32(16); i32(0); i32(0); i32(w - 1); i32(h - 1);
  str("lineOrder"); str("lineOrder"); i32(1); s.push_back('\0');
  str("pixelAspectRatio"); str("float"); i32(4); f32(1.0f);
  str("screenWindowCenter"); str("v2f"); i32(8); f32(0.0f); f32(0.0f);
  str("screenWindowWidth"); str("float"); i32(4); f32(1.0f);
  s.push_back('\0');  // end of header
  const size_t table = s.size();
  const size_t chunk = 8 + size_t(w) * names.size() * 4;
  for (int y = 0; y < h; ++y) u64(table + size_t(h) * 8 + size_t(y) * chunk);
  for (int y = 0; y < h; ++y) {
    i32(y);
    i32(int32_t(size_t(w) * names.size() * 4));
    for (size_t c = 0; c < names.size(); ++c)
      for (int x = 0; x < w; ++x) f32(planar[(c * h + size_t(y)) * w + size_t(x)]);
  }
  return s;
}

// Runs `f` and returns the RuntimeError's message ("" when none was thrown).
template <class F>
std::string runtime_error_of(F&& f) {
  try {
    f();
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return {};
}

template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

// ---------------------------------------------------------------------------
TEST_F(ImageIo, ExrFloatRoundTripKeepsChannelsValuesAndAttributes) {
  const std::vector<std::string> names = {"R", "G", "B", "albedo.R", "albedo.G", "albedo.B",
                                          "N.X", "N.Y", "N.Z", "Z", "variance.R"};
  const FloatImage img = make_image(13, 7, names, 1);
  const Attributes attrs = {{"odraz:spp", 64},
                            {"odraz:renderTimeSeconds", 12.5f},
                            {"odraz:version", std::string("0.1.0")},
                            {"odraz:scene", std::string("scenes/box.gltf")},
                            {"odraz:integrator", std::string("path")},
                            {"odraz:partial", 0},
                            // OpenEXR's standard attributes, stored as their own types (m44f, chromaticities).
                            {"chromaticities", kRec709},
                            {"worldToCamera", Matrix44{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0.5f, 2, -3, 1}}},
                            {"worldToNDC", Matrix44{{0.9f, 0, 0, 0, 0, -1.2f, 0, 0, 0.5f, 0.5f, 0, 1, 0, 0, 1, 0}}}};
  const std::string p = path("out.exr");
  write_exr(p, img, attrs, PixelType::Float);
  Attributes back;
  const FloatImage r = read_image(p, &back);
  ASSERT_EQ(r.width, 13);
  ASSERT_EQ(r.height, 7);
  ASSERT_EQ(r.channels(), int(names.size()));
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x)
      for (const auto& n : names) ASSERT_EQ(at(r, x, y, n), at(img, x, y, n)) << n << " " << x << " " << y;
  for (const auto& [k, v] : attrs) {
    ASSERT_TRUE(back.count(k)) << k;
    EXPECT_EQ(back[k], v) << k;
  }
  EXPECT_EQ(leftover_temps(dir_), 0);
}

TEST_F(ImageIo, ExrHalfRoundTripWithinHalfPrecision) {
  FloatImage img = make_image(16, 9, {"R", "G", "B", "A"}, 2, 1e-3f, 1000.0f);
  img.pixels[0] = 1e6f;    // beyond half: clamped to 65504
  img.pixels[1] = -1e6f;
  img.pixels[2] = 0.0f;
  const std::string p = path("half.exr");
  write_exr(p, img, {{"odraz:spp", 4}}, PixelType::Half);
  write_exr(path("float.exr"), img, {}, PixelType::Float);
  EXPECT_LT(fs::file_size(p), fs::file_size(path("float.exr")));  // stored as 16 bits
  Attributes back;
  const FloatImage r = read_image(p, &back);
  ASSERT_EQ(r.channels(), 4);
  EXPECT_EQ(at(r, 0, 0, "R"), 65504.0f);
  EXPECT_EQ(at(r, 0, 0, "G"), -65504.0f);
  EXPECT_EQ(at(r, 0, 0, "B"), 0.0f);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 16; ++x)
      for (const char* n : {"R", "G", "B", "A"}) {
        if (y == 0 && x == 0) continue;
        const float want = at(img, x, y, n);
        ASSERT_NEAR(at(r, x, y, n), want, std::abs(want) * 0x1p-11f) << n;
      }
  EXPECT_EQ(std::get<int>(back["odraz:spp"]), 4);
}

TEST_F(ImageIo, NonFiniteValuesAreNotWrittenAndAreCounted) {
  FloatImage img = make_image(4, 4, {"R", "G", "B"}, 3, 0.0f, 1.0f);
  img.pixels[5] = std::numeric_limits<float>::quiet_NaN();
  img.pixels[6] = std::numeric_limits<float>::infinity();
  const std::string p = path("nf.exr");
  write_exr(p, img, {});
  Attributes back;
  const FloatImage r = read_image(p, &back);  // would throw on NaN/Inf
  EXPECT_EQ(r.pixels[5], 0.0f);
  EXPECT_EQ(r.pixels[6], std::numeric_limits<float>::max());
  EXPECT_EQ(std::get<int>(back["odraz:nonFiniteValues"]), 2);
}

TEST_F(ImageIo, FailedWriteInMissingDirectoryNamesItAndLeavesNothing) {
  const FloatImage img = make_image(4, 4, {"R", "G", "B"}, 4);
  const std::string p = path("no/such/dir/out.exr");
  const std::string msg = runtime_error_of([&] { write_exr(p, img, {}); });
  EXPECT_TRUE(contains(msg, p)) << msg;
  EXPECT_TRUE(contains(msg, "no such directory")) << msg;
  EXPECT_FALSE(fs::exists(p));
  EXPECT_EQ(leftover_temps(dir_), 0);
  // The same for the PNG preview.
  const std::string msg2 = runtime_error_of([&] { write_png_preview(path("missing/x.png"), img); });
  EXPECT_TRUE(contains(msg2, "no such directory")) << msg2;
  // A directory where the file should go is refused, not replaced.
  fs::create_directory(path("taken.exr"));
  const std::string msg3 = runtime_error_of([&] { write_exr(path("taken.exr"), img, {}); });
  EXPECT_TRUE(contains(msg3, "directory")) << msg3;
  EXPECT_TRUE(fs::is_directory(path("taken.exr")));
  EXPECT_EQ(leftover_temps(dir_), 0);
}

// Disk full, simulated with a file size limit (RLIMIT_FSIZE binds root too):
// the write fails half-way; the good file from before must be untouched and
// the temporary file gone.
TEST_F(ImageIo, FailedWriteMidFileKeepsTheOldFileAndRemovesTheTemp) {
  const std::string p = path("render.exr");
  write_exr(p, make_image(8, 8, {"R", "G", "B"}, 5), {{"odraz:spp", 1}});
  const std::string before = slurp(p);
  ASSERT_FALSE(before.empty());

  const FloatImage big = make_image(256, 256, {"R", "G", "B"}, 6);  // ~800 KB of noise: ZIP cannot shrink it
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 64 * 1024;
  auto old_handler = ::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG instead of killing us
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = runtime_error_of([&] { write_exr(p, big, {{"odraz:spp", 2}}); });
  const std::string msg_png = runtime_error_of([&] {
    write_png_preview(path("render.png"), make_image(1024, 1024, {"R", "G", "B"}, 7, 0.0f, 1.0f));
  });
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);

  EXPECT_TRUE(contains(msg, p)) << msg;
  EXPECT_FALSE(msg.empty());
  EXPECT_EQ(slurp(p), before);
  EXPECT_FALSE(msg_png.empty());
  EXPECT_FALSE(fs::exists(path("render.png")));
  EXPECT_EQ(leftover_temps(dir_), 0);
  std::printf("failure reported as: %s\n", msg.c_str());
  // And the old file still reads.
  Attributes a;
  read_image(p, &a);
  EXPECT_EQ(std::get<int>(a["odraz:spp"]), 1);
}

TEST_F(ImageIo, FailedWriteInReadOnlyDirectory) {
  fs::create_directory(path("ro"));
  const std::string p = path("ro/render.exr");
  write_exr(p, make_image(8, 8, {"R", "G", "B"}, 8), {});
  const std::string before = slurp(p);
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  {
    // Root (or CAP_DAC_OVERRIDE) writes into read-only directories anyway:
    // then this failure cannot be produced, and the mid-file and missing-
    // directory tests cover the failure paths instead.
    std::ofstream probe(path("ro/probe"));
    if (probe) {
      probe.close();
      fs::remove(path("ro/probe"));
      GTEST_SKIP() << "running with permission to write into a read-only directory (root?): not testable here";
    }
  }
  const std::string msg = runtime_error_of([&] { write_exr(p, make_image(8, 8, {"R", "G", "B"}, 9), {}); });
  EXPECT_TRUE(contains(msg, p)) << msg;
  EXPECT_TRUE(contains(msg, "Permission denied")) << msg;
  EXPECT_EQ(slurp(p), before);
  EXPECT_EQ(leftover_temps(dir_), 0);
}

TEST_F(ImageIo, CorruptTruncatedAndMissingFilesAreInputErrorsNamingTheFile) {
  const std::string good = path("good.exr");
  write_exr(good, make_image(64, 64, {"R", "G", "B"}, 10), {});
  const std::string bytes = slurp(good);

  const std::string truncated = path("truncated.exr");
  spit(truncated, bytes.substr(0, bytes.size() / 2));
  std::string msg = input_error_of([&] { read_image(truncated); });
  EXPECT_TRUE(contains(msg, truncated)) << msg;

  const std::string header_only = path("header_only.exr");
  spit(header_only, bytes.substr(0, 40));
  msg = input_error_of([&] { read_image(header_only); });
  EXPECT_TRUE(contains(msg, header_only)) << msg;

  const std::string garbage = path("garbage.exr");
  spit(garbage, std::string(1000, 'x'));
  msg = input_error_of([&] { read_image(garbage); });
  EXPECT_TRUE(contains(msg, garbage)) << msg;

  // Truncating the uncompressed raw file too (pixel data cut off).
  const std::string raw = raw_exr(8, 8, {"B", "G", "R"}, std::vector<float>(3 * 64, 0.5f));
  spit(path("raw.exr"), raw);
  EXPECT_EQ(read_image(path("raw.exr")).pixels.size(), 3u * 64u);  // the raw writer is right
  spit(path("raw_cut.exr"), raw.substr(0, raw.size() - 100));
  msg = input_error_of([&] { read_image(path("raw_cut.exr")); });
  EXPECT_TRUE(contains(msg, path("raw_cut.exr"))) << msg;

  msg = input_error_of([&] { read_image(path("absent.exr")); });
  EXPECT_TRUE(contains(msg, path("absent.exr"))) << msg;
  EXPECT_TRUE(contains(msg, "no such file")) << msg;
}

TEST_F(ImageIo, NanOrInfInAnImageIsRefusedNamingThePixel) {
  std::vector<float> planar(3 * 4 * 3, 1.0f);  // B, G, R planes of 4 x 3
  planar[2 * 12 + 1 * 4 + 2] = std::numeric_limits<float>::quiet_NaN();  // R at (2, 1)
  spit(path("nan.exr"), raw_exr(4, 3, {"B", "G", "R"}, planar));
  std::string msg = input_error_of([&] { read_image(path("nan.exr")); });
  EXPECT_TRUE(contains(msg, path("nan.exr"))) << msg;
  EXPECT_TRUE(contains(msg, "(2, 1)")) << msg;
  EXPECT_TRUE(contains(msg, "channel R")) << msg;
  EXPECT_TRUE(contains(msg, "NaN")) << msg;

  std::vector<float> inf(3 * 4 * 3, 1.0f);
  inf[0 * 12 + 2 * 4 + 3] = -std::numeric_limits<float>::infinity();  // B at (3, 2)
  spit(path("inf.exr"), raw_exr(4, 3, {"B", "G", "R"}, inf));
  msg = input_error_of([&] { read_image(path("inf.exr")); });
  EXPECT_TRUE(contains(msg, "(3, 2)")) << msg;
  EXPECT_TRUE(contains(msg, "infinite")) << msg;
}

TEST_F(ImageIo, PngPreviewIsExposedClampedAndSrgbEncoded) {
  // Expected bytes from the sRGB curve: 12.92 v below 0.0031308, else
  // 1.055 v^(1/2.4) - 0.055, times 255, rounded.
  struct Case {
    float linear, exposure;
    int byte;
  };
  const Case cases[] = {{0.0f, 0, 0},     {0.002f, 0, 7},  {0.18f, 0, 118}, {0.5f, 0, 188},
                        {1.0f, 0, 255},   {2.0f, 0, 255},  {0.25f, 1, 188}, {1.0f, -1, 188},
                        {-0.5f, 0, 0},    {std::numeric_limits<float>::quiet_NaN(), 0, 0}};
  for (const Case& c : cases) EXPECT_EQ(int(preview_byte(c.linear, c.exposure)), c.byte) << c.linear;

  FloatImage img;
  img.width = 4;
  img.height = 2;
  img.channel_names = {"R", "G", "B", "albedo.R"};
  img.pixels.assign(4 * 2 * 4, 0.0f);
  const float row0[4][3] = {{0.18f, 0.5f, 1.0f}, {0.0f, 2.0f, 0.002f}, {0.25f, 0.25f, 0.25f}, {1, 0, 0}};
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) img.pixels[size_t(x) * 4 + size_t(c)] = row0[x][c];
  const std::string p = path("preview.png");
  write_png_preview(p, img, 0.0f);
  const FloatImage r = read_image(p);
  ASSERT_EQ(r.width, 4);
  ASSERT_EQ(r.height, 2);
  ASSERT_EQ(r.channels(), 3);
  auto byte = [&](int x, int y, int c) { return int(std::lround(r.pixels[(size_t(y) * 4 + x) * 3 + c] * 255.0f)); };
  EXPECT_EQ(byte(0, 0, 0), 118);
  EXPECT_EQ(byte(0, 0, 1), 188);
  EXPECT_EQ(byte(0, 0, 2), 255);
  EXPECT_EQ(byte(1, 0, 0), 0);
  EXPECT_EQ(byte(1, 0, 1), 255);
  EXPECT_EQ(byte(1, 0, 2), 7);
  EXPECT_EQ(byte(3, 0, 0), 255);
  EXPECT_EQ(byte(0, 1, 0), 0);
  // Exposure +1 stop doubles the linear value: 0.25 -> 0.5 -> 188.
  write_png_preview(p, img, 1.0f);
  const FloatImage r2 = read_image(p);
  EXPECT_EQ(int(std::lround(r2.pixels[2 * 3] * 255.0f)), 188);
  EXPECT_EQ(leftover_temps(dir_), 0);

  // A single channel is shown as grey.
  FloatImage grey;
  grey.width = grey.height = 1;
  grey.channel_names = {"Y"};
  grey.pixels = {0.5f};
  write_png_preview(path("grey.png"), grey);
  const FloatImage g = read_image(path("grey.png"));
  for (int c = 0; c < 3; ++c) EXPECT_EQ(int(std::lround(g.pixels[size_t(c)] * 255.0f)), 188);
}

TEST_F(ImageIo, BadImagesAreRefusedBeforeWriting) {
  FloatImage img = make_image(4, 4, {"R", "G", "B"}, 11);
  img.pixels.pop_back();
  EXPECT_FALSE(runtime_error_of([&] { write_exr(path("a.exr"), img, {}); }).empty());
  FloatImage dup = make_image(2, 2, {"R", "R"}, 12);
  EXPECT_FALSE(runtime_error_of([&] { write_exr(path("b.exr"), dup, {}); }).empty());
  EXPECT_FALSE(runtime_error_of([&] { write_exr(path("c.exr"), FloatImage{}, {}); }).empty());
  EXPECT_FALSE(fs::exists(path("a.exr")));
  EXPECT_EQ(leftover_temps(dir_), 0);
}

TEST(ImageIoAssets, RealEnvironmentMapsRead) {
  const std::string root = ODRAZ_SOURCE_DIR "/../shared/assets/envmaps";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent";
  for (const std::string rel : {"/openexr-images/KernerEnvLatLong.exr", "/polyhaven/studio_small_03_1k.hdr"}) {
    const std::string p = root + rel;
    if (!fs::exists(p)) {
      ADD_FAILURE() << p << " missing although " << root << " exists";
      continue;
    }
    Attributes attrs;
    const FloatImage img = read_image(p, &attrs);
    EXPECT_GT(img.width, 0);
    EXPECT_EQ(img.width, 2 * img.height) << p << ": a lat-long map is twice as wide as high";
    ASSERT_GE(img.channels(), 3);
    EXPECT_EQ(img.channel_names[0], "R");
    double sum = 0.0;
    for (float v : img.pixels) sum += v;
    EXPECT_GT(sum, 0.0) << p;
    std::printf("%s: %d x %d, %d channels, mean %.4g, %zu attributes\n", rel.c_str(), img.width, img.height,
                img.channels(), sum / double(img.pixels.size()), attrs.size());
  }
}
