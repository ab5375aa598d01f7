// tests/cli/test_robustness_cli.cpp: nothing lost. Checkpoints and --resume
// (a render killed with SIGKILL and resumed gives the uninterrupted image,
// bitwise), SIGINT with checkpoints, SIGKILL during the EXR write, a full
// disk, paths that cannot be written (docs/robustness.md). Each test runs
// the odraz binary as a child process on a tiny scene (the Cornell box at
// 12 x 12 pixels, a few hundred samples: about a second in Release).
//
// Disk-full is simulated with RLIMIT_FSIZE (writes past the limit fail with
// EFBIG, SIGXFSZ ignored), which works without root; the tests run as root
// here, so a read-only folder would not stop the writes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "cli/cli_runner.h"
#include "image/image_io.h"
#include "render/gltf_test_util.h"

namespace {

namespace fs = std::filesystem;
using cli_test::RunOptions;
using cli_test::RunResult;
using cli_test::run_odraz;

const std::string kBox = ODRAZ_SOURCE_DIR "/scenes/cornell-box.gltf";

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// The render every test uses: 12 x 12, one thread (deterministic either way,
// but one thread makes the passes long enough to interrupt).
// Options are given once each (a repeated one is refused): `seed` replaces the default seed 3.
std::vector<std::string> box_args(const std::string& out, int spp, std::vector<std::string> more = {},
                                  int seed = 3) {
  std::vector<std::string> a = {"render", kBox, "-o", out, "--width", "12", "--height", "12", "--spp",
                                std::to_string(spp), "--seed", std::to_string(seed), "--threads", "1",
                                "--max-depth", "6", "--quiet"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// Starts odraz with `args`; optionally with a file-size limit (bytes, SIGXFSZ
// ignored so writes fail with EFBIG). Returns the pid.
pid_t spawn(const std::vector<std::string>& args, long fsize_limit = -1) {
  const std::string bin = cli_test::odraz_binary();
  std::vector<std::string> argv_s{bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_RDWR);
    ::dup2(devnull, 0);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    if (fsize_limit >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      rlimit rl{rlim_t(fsize_limit), rlim_t(fsize_limit)};
      ::setrlimit(RLIMIT_FSIZE, &rl);
    }
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

struct Exit {
  int code = -1, signal = 0;
};
Exit wait_for(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  Exit e;
  if (WIFEXITED(st)) e.code = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) e.signal = WTERMSIG(st);
  return e;
}

// The pixels of an EXR (all channels).
std::vector<float> pixels_of(const std::string& path) { return odraz::image::read_image(path).pixels; }

class Robust : public ::testing::Test {
 protected:
  gltf_test::TempDir dir;
  void SetUp() override {
    ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
    ASSERT_TRUE(fs::exists(kBox)) << kBox;
  }
  RunResult run(const std::vector<std::string>& args) {
    RunOptions o;
    o.cwd = dir.path.string();
    o.timeout_s = 120.0;
    return run_odraz(args, o);
  }
};

constexpr int kSpp = 2000;  // about 0.5 s of rendering after about 1 s of start-up

TEST_F(Robust, RenderKilledWithCheckpointsResumesToTheUninterruptedImageBitwise) {
  const std::string ref = dir.file("ref.exr"), out = dir.file("out.exr"), ck = out + ".checkpoint";
  const RunResult r0 = run(box_args(ref, kSpp));
  ASSERT_EQ(r0.exit_code, 0) << r0.describe();

  // Checkpoints every 0.05 s; SIGKILL as soon as one exists (mid-render).
  const pid_t pid = spawn(box_args(out, kSpp, {"--checkpoint", "0.05"}));
  const auto t0 = std::chrono::steady_clock::now();
  bool seen = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    if (fs::exists(ck)) {
      seen = true;
      break;
    }
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) break;  // finished (or failed) before a checkpoint
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  wait_for(pid);
  ASSERT_TRUE(seen) << "no checkpoint was written before the render ended";
  EXPECT_FALSE(fs::exists(out)) << "a killed render wrote its output";

  // Resuming with other settings is refused, naming the difference.
  const RunResult bad = run(box_args(out, kSpp, {"--resume"}, 4));
  EXPECT_EQ(bad.exit_code, 2) << bad.describe();
  EXPECT_NE(bad.err.find("seed=3, now seed=4"), std::string::npos) << bad.describe();

  const RunResult r1 = run(box_args(out, kSpp, {"--resume", "--checkpoint", "0.05"}));
  ASSERT_EQ(r1.exit_code, 0) << r1.describe();
  EXPECT_FALSE(fs::exists(ck)) << "the checkpoint of a completed render is kept";
  odraz::image::Attributes a;
  const auto img = odraz::image::read_image(out, &a);
  EXPECT_EQ(std::get<int>(a.at("odraz:spp")), kSpp);
  EXPECT_EQ(std::get<int>(a.at("odraz:partial")), 0);
  const std::vector<float> want = pixels_of(ref);
  ASSERT_EQ(img.pixels.size(), want.size());
  EXPECT_EQ(std::memcmp(img.pixels.data(), want.data(), want.size() * sizeof(float)), 0)
      << "the resumed image differs from the uninterrupted one";
}

TEST_F(Robust, SigintWritesThePartialImageAndACheckpointThatResumes) {
  const std::string ref = dir.file("ref.exr"), out = dir.file("out.exr"), ck = out + ".checkpoint";
  const int spp = 1 << 20;  // never finishes before the SIGINT
  RunOptions o;
  o.cwd = dir.path.string();
  o.sigint_after_s = 0.3;
  o.timeout_s = 60.0;
  const RunResult r = run_odraz(box_args(out, spp, {"--checkpoint", "1000"}), o);
  ASSERT_TRUE(r.sigint_sent) << r.describe();
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  odraz::image::Attributes a;
  odraz::image::read_image(out, &a);
  EXPECT_EQ(std::get<int>(a.at("odraz:partial")), 1);
  const int done = std::get<int>(a.at("odraz:spp"));
  ASSERT_GT(done, 0);
  ASSERT_TRUE(fs::exists(ck)) << "Ctrl-C with --checkpoint keeps no checkpoint";
  // Resume to a few more samples than were done: equal to a render of that many.
  const int target = done + 5;
  const RunResult r1 = run(box_args(out, target, {"--resume"}));
  ASSERT_EQ(r1.exit_code, 0) << r1.describe();
  const RunResult r0 = run(box_args(ref, target));
  ASSERT_EQ(r0.exit_code, 0) << r0.describe();
  const std::vector<float> got = pixels_of(out), want = pixels_of(ref);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(std::memcmp(got.data(), want.data(), want.size() * sizeof(float)), 0);
}

TEST_F(Robust, BadCheckpointsAndOptionsAreExit2) {
  const std::string out = dir.file("out.exr"), ck = out + ".checkpoint";
  RunResult r = run(box_args(out, 4, {"--resume"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("no checkpoint"), std::string::npos) << r.describe();
  for (const char* v : {"0", "soon"}) {
    r = run(box_args(out, 4, {"--checkpoint", v}));
    EXPECT_EQ(r.exit_code, 2) << v << "\n" << r.describe();
    EXPECT_NE(r.err.find("--checkpoint"), std::string::npos) << r.describe();
  }
  // A checkpoint: made by a SIGINT-ed run, then damaged.
  RunOptions o;
  o.cwd = dir.path.string();
  o.sigint_after_s = 0.2;
  r = run_odraz(box_args(out, 1 << 20, {"--checkpoint", "1000"}), o);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  ASSERT_TRUE(fs::exists(ck));
  std::string bytes = read_bytes(ck);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  gltf_test::write_file(ck, flipped);
  r = run(box_args(out, 1 << 20, {"--resume"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("corrupt"), std::string::npos) << r.describe();
  gltf_test::write_file(ck, bytes.substr(0, bytes.size() / 3));
  r = run(box_args(out, 1 << 20, {"--resume"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  gltf_test::write_file(ck, "not a checkpoint at all");
  r = run(box_args(out, 1 << 20, {"--resume"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find(".checkpoint"), std::string::npos) << r.describe();
}

// A checkpoint belongs to the scene's data, not only to its .gltf: after the
// external buffer changes (same size, one vertex of the floor moved, the
// .gltf untouched) --resume refuses the checkpoint, naming the scene line of
// the key; with the buffer restored it resumes.
TEST_F(Robust, ResumeRefusesACheckpointWhoseBufferChanged) {
  gltf_test::Doc d;
  d.add(d.materials, R"({"name":"floor","pbrMetallicRoughness":{"baseColorFactor":[0.6,0.6,0.6,1],"metallicFactor":0}})");
  d.triangle_mesh({-4, 0, 4, 4, 0, 4, 4, 0, -4, -4, 0, -4}, {0, 1, 2, 0, 2, 3}, 0, "floor");
  d.add(d.lights, R"({"name":"bulb","type":"point","color":[1,1,1],"intensity":27320})");  // 40 W/sr x 683 lm/W
  d.add(d.cameras, R"({"name":"eye","type":"perspective","perspective":{"yfov":0.8,"znear":0.01}})");
  d.add(d.nodes, R"({"name":"floor","mesh":0})");
  d.add(d.nodes, R"({"name":"bulb","translation":[0,3,0],"extensions":{"KHR_lights_punctual":{"light":0}}})");
  d.add(d.nodes, R"({"name":"eye","translation":[0,2,6],"camera":0})");
  d.scenes = {R"({"nodes":[0,1,2]})"};
  d.extensions_used = {"KHR_lights_punctual"};
  const fs::path gltf = dir.path / "external.gltf", bin = dir.path / "external.bin";
  gltf_test::write_file(gltf, d.json("external.bin"));
  gltf_test::write_file(bin, d.bin);
  const std::string out = dir.file("out.exr"), ck = out + ".checkpoint";
  auto args = [&](std::vector<std::string> more) {
    std::vector<std::string> a = {"render", gltf.string(), "-o", out, "--width", "12", "--height", "12",
                                  "--spp", std::to_string(1 << 20), "--seed", "3", "--threads", "1", "--quiet"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  RunOptions o;
  o.cwd = dir.path.string();
  o.sigint_after_s = 0.3;
  o.timeout_s = 60.0;
  RunResult r = run_odraz(args({"--checkpoint", "1000"}), o);
  ASSERT_TRUE(r.sigint_sent) << r.describe();
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  ASSERT_TRUE(fs::exists(ck)) << r.describe();
  const std::string ck_bytes = read_bytes(ck);
  // Move vertex 0 of the floor (the first float of the buffer: x = -4 -> -3.5).
  std::string edited = d.bin;
  const float x = -3.5f;
  std::memcpy(edited.data(), &x, sizeof x);
  gltf_test::write_file(bin, edited);
  r = run(args({"--resume"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("another render: scene="), std::string::npos) << r.describe();
  // The same buffer again: the checkpoint is accepted (the render resumes and is then interrupted).
  gltf_test::write_file(bin, d.bin);
  gltf_test::write_file(ck, ck_bytes);
  r = run_odraz(args({"--resume", "--checkpoint", "1000"}), o);
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.err.find("another render"), std::string::npos) << r.describe();
}

TEST_F(Robust, SigkillDuringTheWriteLeavesTheOldFileOrTheNewOne) {
  // The previous output, then renders killed at delays spread over the end
  // of a run (t = its measured duration; kills at 0.8 t .. 1.1 t, around
  // the write): out.exr is always a whole, readable EXR, either the old one
  // or the new one. Which of the two each kill leaves depends on timing.
  const std::string out = dir.file("out.exr");
  const RunResult first = run(box_args(out, 2));
  ASSERT_EQ(first.exit_code, 0) << first.describe();
  const double t = first.seconds;
  const std::string old_bytes = read_bytes(out);
  int old_seen = 0, new_seen = 0;
  for (int k = 0; k < 6; ++k) {
    const pid_t pid = spawn(box_args(out, 3 + k % 2));
    std::this_thread::sleep_for(std::chrono::duration<double>(t * (0.8 + 0.06 * k)));
    ::kill(pid, SIGKILL);
    wait_for(pid);
    ASSERT_TRUE(fs::exists(out)) << "kill " << k << " left no output";
    const std::string now = read_bytes(out);
    if (now == old_bytes) {
      ++old_seen;
    } else {
      ++new_seen;
      EXPECT_NO_THROW(odraz::image::read_image(out)) << "kill " << k << " left a damaged EXR";
    }
  }
  std::cout << "[ sigkill ] old file kept " << old_seen << " times, new file complete " << new_seen << " times\n";
  // Temporaries of killed writers may stay beside it (SIGKILL cannot be
  // handled); they never replace the output.
}

TEST_F(Robust, FullDiskIsExit1AndKeepsThePreviousOutput) {
  const std::string out = dir.file("out.exr");
  ASSERT_EQ(run(box_args(out, 2)).exit_code, 0);
  const std::string old_bytes = read_bytes(out);
  const std::set<std::string> before = entries(dir.path);
  // 1 KiB may be written per file: the EXR (a few KiB) cannot be.
  Exit e = wait_for(spawn(box_args(out, 2), 1024));
  EXPECT_EQ(e.code, 1);
  EXPECT_EQ(read_bytes(out), old_bytes) << "the previous output was replaced";
  EXPECT_EQ(entries(dir.path), before) << "a temporary file was left";
  // The checkpoint (12 x 12 x 60 bytes) cannot be written either: exit 1 too.
  e = wait_for(spawn(box_args(out, 1 << 20, {"--checkpoint", "0.01"}), 4096));
  EXPECT_EQ(e.code, 1);
  EXPECT_EQ(read_bytes(out), old_bytes);
  EXPECT_EQ(entries(dir.path), before) << "a temporary file was left";
}

TEST_F(Robust, EmptySceneWarnsAndACorruptEnvironmentMapIsExit2) {
  gltf_test::write_file(dir.path / "empty.gltf", "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[]}]}");
  std::vector<std::string> a = {"render", dir.file("empty.gltf"), "-o", dir.file("e.exr"), "--width", "4", "--height", "4",
                                "--spp", "1"};
  RunResult r = run(a);
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(r.err.find("warning: the scene places no meshes"), std::string::npos) << r.describe();
  // A corrupt EXR: random bytes after a valid magic number.
  std::string junk = "\x76\x2f\x31\x01";
  for (int i = 0; i < 3000; ++i) junk += char((i * 7919) & 0xFF);
  gltf_test::write_file(dir.path / "sky.exr", junk);
  a.insert(a.end(), {"--env", dir.file("sky.exr")});
  a[3] = dir.file("e2.exr");
  r = run(a);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("sky.exr"), std::string::npos) << r.describe();
  EXPECT_FALSE(fs::exists(dir.path / "e2.exr"));
}

TEST_F(Robust, UnwritablePathsAreReportedBeforeRendering) {
  gltf_test::write_file(dir.path / "file.txt", "x");
  const RunResult r = run(box_args(dir.file("file.txt/out.exr"), 4));
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.describe();
  EXPECT_LT(r.seconds, 20.0);
}

}  // namespace
