// tests/mpi/test_mpi_render.cpp: `mpirun -n 2 odraz render` end to end
// (mpirun as a child process, cli_runner.h), on a tiny scene (a floor, a
// sphere, a point light; 24 x 16 pixels). Skipped, saying so, when odraz was
// built without MPI (-DODRAZ_WITH_MPI=OFF).
//
// The ranks run with --oversubscribe (more ranks than the cores mpirun
// counts), --bind-to none (the ranks share the machine's cores like the
// other tests) and the shared-memory transport only (btl self,vader). The
// environment (tests/CMakeLists.txt) allows mpirun as root (CI) and turns
// LeakSanitizer off for the ranks: Open MPI's own allocations outlive
// MPI_Finalize and would fail every sanitized rank at exit.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "image/image_io.h"
#include "render/gltf_test_util.h"
#include "render/sphere_floor_scene.h"

namespace {

namespace fs = std::filesystem;
using cli_test::RunOptions;
using cli_test::RunResult;
using gltf_test::Doc;
using gltf_test::TempDir;
namespace img = odraz::image;

using gltf_test::sphere_on_floor_json;

#ifdef ODRAZ_MPIEXEC
constexpr bool kWithMpi = true;
const char* const kMpiexec = ODRAZ_MPIEXEC;
#else
constexpr bool kWithMpi = false;
const char* const kMpiexec = "";
#endif

// The pids of the children of `parent`.
std::vector<pid_t> children(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::ifstream st(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(st)), std::istreambuf_iterator<char>());
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    int ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(pid_t(std::stoi(name)));
  }
  return out;
}

// The pid of the process that renders as MPI rank `rank` of the mpirun
// `parent`, or -1: mpirun's child whose environment says
// OMPI_COMM_WORLD_RANK=rank is the rank's supervisor (mpi/supervisor.h);
// its child is the rank proper, which runs MPI and the render (without a
// supervisor, the process itself).
pid_t rank_pid(pid_t parent, int rank) {
  for (pid_t p : children(parent)) {
    std::ifstream env("/proc/" + std::to_string(p) + "/environ", std::ios::binary);
    const std::string vars((std::istreambuf_iterator<char>(env)), std::istreambuf_iterator<char>());
    if (vars.find(std::string("OMPI_COMM_WORLD_RANK=") + std::to_string(rank) + '\0') == std::string::npos) continue;
    const std::vector<pid_t> worker = children(p);
    // Guard: an unsupervised rank (no child: it runs MPI itself) is its own renderer.
    return worker.size() == 1 ? worker[0] : worker.empty() ? p : -1;
  }
  return -1;
}

class Mpi : public ::testing::Test {
 protected:
  TempDir dir;
  std::string scene;
  void SetUp() override {
    if (!kWithMpi) GTEST_SKIP() << "odraz was built without MPI (ODRAZ_WITH_MPI=OFF): nothing to test";
    ASSERT_TRUE(fs::exists(cli_test::odraz_binary())) << cli_test::odraz_binary() << " has not been built";
    scene = dir.file("scene.gltf");
    gltf_test::write_file(scene, sphere_on_floor_json());
    // As the CTest ENVIRONMENT does (tests/CMakeLists.txt), also when the
    // binary runs on its own: mpirun as root (CI), no LeakSanitizer in the
    // ranks (Open MPI's allocations outlive MPI_Finalize).
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    const char* asan = std::getenv("ASAN_OPTIONS");
    ::setenv("ASAN_OPTIONS", (std::string(asan ? asan : "") + (asan && *asan ? ":" : "") + "detect_leaks=0").c_str(), 1);
  }
  // `mpirun -n ranks odraz args...`
  RunResult mpirun(int ranks, const std::vector<std::string>& args, RunOptions opt = {}) {
    std::vector<std::string> a = {"--oversubscribe", "--bind-to", "none", "--mca", "btl", "self,vader",
                                  "--mca", "btl_vader_single_copy_mechanism", "none", "-n", std::to_string(ranks),
                                  cli_test::odraz_binary()};
    a.insert(a.end(), args.begin(), args.end());
    opt.program = kMpiexec;
    opt.cwd = dir.path.string();
    return cli_test::run_odraz(a, opt);
  }
  std::vector<std::string> small(const std::string& out, std::vector<std::string> extra, const char* w = "24",
                                 const char* h = "16") {
    std::vector<std::string> a = {"render", scene, "-o", out, "--width", w, "--height", h, "--seed", "3",
                                  "--threads", "1", "--aov", "albedo,depth,variance"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // No output and no temporary file of it in the folder.
  void expect_no_output(const std::string& out) {
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir.path))
      EXPECT_EQ(e.path().filename().string().find(fs::path(out).filename().string()), std::string::npos)
          << e.path();
  }
};

template <class T>
T attr(const img::Attributes& a, const std::string& k) {
  const auto it = a.find(k);
  if (it == a.end() || !std::get_if<T>(&it->second)) {
    ADD_FAILURE() << "no attribute " << k;
    return T{};
  }
  return std::get<T>(it->second);
}

// Two ranks render the image of one process of the same spp and seed: the
// same samples, summed in another order (the reduction tree), so every
// channel agrees to float rounding (relative 1e-6; the spread-derived
// variance and merge channels to 1e-5, as in test_merge_cli). 12 spp in
// passes of 4 (a sample pair per rank to start), each split between the ranks.
TEST_F(Mpi, TwoRanksEqualOneProcess) {
  const std::string one = dir.file("one.exr"), two = dir.file("two.exr");
  const RunResult r1 = cli_test::run_odraz(small(one, {"--spp", "12", "-q"}));
  ASSERT_EQ(r1.exit_code, 0) << r1.describe();
  const RunResult r2 = mpirun(2, small(two, {"--spp", "12"}));
  ASSERT_EQ(r2.exit_code, 0) << r2.describe();
  // Rank 0 alone prints: one summary line.
  size_t summaries = 0;
  for (size_t at = r2.err.find("odraz render: wrote"); at != std::string::npos; at = r2.err.find("odraz render: wrote", at + 1))
    ++summaries;
  EXPECT_EQ(summaries, 1u) << r2.describe();
  img::Attributes a1, a2;
  const img::FloatImage i1 = img::read_image(one, &a1), i2 = img::read_image(two, &a2);
  ASSERT_EQ(i1.channel_names, i2.channel_names);
  ASSERT_EQ(i1.pixels.size(), i2.pixels.size());
  const size_t nc = size_t(i1.channels());
  for (size_t c = 0; c < nc; ++c) {
    const std::string& name = i1.channel_names[c];
    if (name.rfind("odraz.meanLo", 0) == 0) continue;  // the part below float resolution: summation order shows
    const double rel = name.rfind("variance", 0) == 0 || name.rfind("odraz.", 0) == 0 ? 1e-5 : 1e-6;
    double top = 0.0;
    for (size_t i = c; i < i1.pixels.size(); i += nc) top = std::max(top, std::fabs(double(i1.pixels[i])));
    int bad = 0;
    for (size_t i = c; i < i1.pixels.size(); i += nc) {
      const double a = i1.pixels[i], b = i2.pixels[i];
      if (std::fabs(a - b) > rel * std::max(std::fabs(a), 1e-6 * top) && bad++ < 3)
        ADD_FAILURE() << name << " value " << i / nc << ": one process " << a << ", two ranks " << b;
    }
  }
  EXPECT_EQ(attr<int>(a2, "odraz:spp"), 12);
  EXPECT_EQ(attr<std::string>(a2, "odraz:sampleRanges"), "3:0-11");
  EXPECT_NEAR(attr<float>(a2, "odraz:relativeRmseEstimate"), attr<float>(a1, "odraz:relativeRmseEstimate"),
              1e-5 * attr<float>(a1, "odraz:relativeRmseEstimate"));
}

// --time across ranks: rank 0 plans every pass to end by the deadline from
// the measured rate of the whole pass (both ranks and the reduction), so the
// passes end by it; the margin is one short pass (passes of a tiny image
// take milliseconds; 0.3 s covers a loaded machine's scheduling).
TEST_F(Mpi, TimeBudgetHoldsAcrossRanks) {
  const std::string out = dir.file("timed.exr");
  const RunResult r = mpirun(2, small(out, {"--time", "1", "-q"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  img::Attributes a;
  img::read_image(out, &a);
  EXPECT_EQ(attr<std::string>(a, "odraz:stoppedBy"), "time");
  EXPECT_LE(attr<float>(a, "odraz:renderTimeSeconds"), 1.0f + 0.3f);
  EXPECT_GE(attr<float>(a, "odraz:renderTimeSeconds"), 0.7f);  // it used the time
  EXPECT_GT(attr<int>(a, "odraz:spp"), 8);
}

// --checkpoint and --resume under MPI: rank 0 holds the sums and writes the
// checkpoint. A stop signal to rank 0 alone (the others ignore theirs: rank
// 0 decides) ends the job at a pass with a partial EXR and the checkpoint;
// resumed by two ranks to S + 8 spp it is the one-process render of S + 8
// spp (tolerances as above).
TEST_F(Mpi, CheckpointOfRankZeroResumes) {
  const std::string out = dir.file("ck.exr");
  RunOptions opt;
  opt.timeout_s = 60.0;
  bool sent = false;
  opt.on_poll = [&](pid_t mpirun_pid, double t) {
    if (sent || t < 0.5) return;
    const pid_t root = rank_pid(mpirun_pid, 0);
    if (root > 0 && cli_test::catches_signal(root, SIGTERM)) {
      ::usleep(200000);
      ::kill(root, SIGTERM);
      sent = true;
    }
  };
  const RunResult r = mpirun(2, small(out, {"--spp", "16000000", "-q", "--checkpoint", "100"}, "8", "6"), opt);
  ASSERT_TRUE(sent) << r.describe();
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  img::Attributes pa;
  img::read_image(out, &pa);
  EXPECT_EQ(attr<int>(pa, "odraz:partial"), 1);
  const int s = attr<int>(pa, "odraz:spp");
  ASSERT_TRUE(fs::exists(out + ".checkpoint"));
  const std::string n = std::to_string(s + 8);
  const RunResult resumed = mpirun(2, small(out, {"--spp", n, "-q", "--resume"}, "8", "6"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
  EXPECT_FALSE(fs::exists(out + ".checkpoint"));  // complete: removed
  const std::string one = dir.file("one.exr");
  ASSERT_EQ(cli_test::run_odraz(small(one, {"--spp", n, "-q"}, "8", "6")).exit_code, 0);
  img::Attributes a1, a2;
  const img::FloatImage i1 = img::read_image(one, &a1), i2 = img::read_image(out, &a2);
  EXPECT_EQ(attr<int>(a2, "odraz:spp"), s + 8);
  EXPECT_EQ(attr<int>(a2, "odraz:partial"), 0);
  const size_t nc = size_t(i1.channels());
  ASSERT_EQ(i1.channel_names, i2.channel_names);
  for (size_t c = 0; c < nc; ++c) {
    const std::string& name = i1.channel_names[c];
    if (name.rfind("odraz.", 0) == 0 || name.rfind("variance", 0) == 0) continue;
    for (size_t i = c; i < i1.pixels.size(); i += nc)
      ASSERT_NEAR(i2.pixels[i], i1.pixels[i], 1e-6 * std::max(std::fabs(i1.pixels[i]), 1e-3f)) << name;
  }
  EXPECT_NEAR(attr<float>(a2, "odraz:relativeRmseEstimate"), attr<float>(a1, "odraz:relativeRmseEstimate"),
              1e-5 * attr<float>(a1, "odraz:relativeRmseEstimate"));
}

// A rank killed mid-render (SIGKILL, as the OOM killer sends) ends the job
// with exit 1 and one message naming the rank, its host and pid, before rank
// 0 could write anything: the rank's supervisor sees its death and exits 1,
// and mpirun ends the job with that status (mpi/supervisor.h).
TEST_F(Mpi, KilledRankEndsTheJobWithExit1AndNoOutput) {
  const std::string out = dir.file("killed.exr");
  RunOptions opt;
  opt.timeout_s = 60.0;
  pid_t killed = -1;
  opt.on_poll = [&](pid_t mpirun_pid, double t) {
    if (killed > 0 || t < 0.5) return;
    const pid_t victim = rank_pid(mpirun_pid, 1);
    if (victim > 0 && cli_test::catches_signal(victim, SIGTERM)) {  // rendering: its handlers are in place
      ::kill(victim, SIGKILL);
      killed = victim;
    }
  };
  const RunResult r = mpirun(2, small(out, {"--spp", "16000000", "-q"}), opt);
  ASSERT_GT(killed, 0) << r.describe();
  EXPECT_FALSE(r.timed_out) << r.describe();
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_NE(r.err.find("odraz render: error: rank 1 (host "), std::string::npos) << r.describe();
  EXPECT_NE(r.err.find("pid " + std::to_string(killed) + ") was killed by signal 9"), std::string::npos)
      << r.describe();
  EXPECT_NE(r.err.find("the job ends without output"), std::string::npos) << r.describe();
  expect_no_output(out);
}

// A rank that hangs (stopped): rank 0 waits --rank-timeout seconds beyond
// its own share, then ends the job with exit 1 and one message; no output.
TEST_F(Mpi, HungRankEndsTheJobWithExit1AndNoOutput) {
  const std::string out = dir.file("hung.exr");
  RunOptions opt;
  opt.timeout_s = 60.0;
  pid_t stopped = -1;
  opt.on_poll = [&](pid_t mpirun_pid, double t) {
    if (stopped > 0 || t < 0.5) return;
    const pid_t victim = rank_pid(mpirun_pid, 1);
    if (victim > 0 && cli_test::catches_signal(victim, SIGTERM)) {
      ::kill(victim, SIGSTOP);
      stopped = victim;
    }
  };
  const RunResult r = mpirun(2, small(out, {"--spp", "16000000", "-q", "--rank-timeout", "2"}), opt);
  if (stopped > 0) ::kill(stopped, SIGKILL);  // Guard: never leave it stopped
  ASSERT_GT(stopped, 0) << r.describe();
  EXPECT_FALSE(r.timed_out) << r.describe();
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_NE(r.err.find("rank 0 of 2"), std::string::npos) << r.describe();
  EXPECT_NE(r.err.find("did not answer within"), std::string::npos) << r.describe();
  expect_no_output(out);
}

}  // namespace
