// mpi/mpi_exchange.cpp: see mpi_exchange.h.
#include "mpi/mpi_exchange.h"

#include <mpi.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace odraz::mpi {

namespace {
using Clock = std::chrono::steady_clock;
bool g_started = false;  // MPI was initialised by a Session of this process
}  // namespace

Session::Session(int* argc, char*** argv, double timeout_seconds) : timeout_(timeout_seconds) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw RuntimeError("MPI: cannot start (MPI_Init_thread failed)");
  g_started = true;
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  rates_.assign(size_t(size_), 0.0);
}

Session::~Session() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

void Session::abort(int exit_code, const std::string& message) {
  if (!message.empty()) std::fprintf(stderr, "odraz render: error: %s\n", message.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::_Exit(exit_code);  // Guard: MPI_Abort returned
}

void Session::check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING] = {0};
  int len = 0;
  MPI_Error_string(rc, text, &len);
  abort(1, "rank " + std::to_string(rank_) + " of " + std::to_string(size_) + ": " + what + " failed (" + text +
               "): a rank died or its link broke; the job ends without output");
}

// Polls the request until it completes or the deadline passes. (A blocking
// MPI_Wait would never return when a peer hangs.)
void Session::wait(void* request, const char* what) {
  MPI_Request* req = static_cast<MPI_Request*>(request);
  const double limit = timeout_ + 2.0 * share_seconds_;
  const auto t0 = Clock::now();
  for (;;) {
    int done = 0;
    check(MPI_Test(req, &done, MPI_STATUS_IGNORE), what);
    if (done) return;
    if (std::chrono::duration<double>(Clock::now() - t0).count() > limit) {
      char secs[32];
      std::snprintf(secs, sizeof secs, "%.0f", limit);
      abort(1, "rank " + std::to_string(rank_) + " of " + std::to_string(size_) + ": " + what +
                   ": the other ranks did not answer within " + secs +
                   " s (--rank-timeout): a rank died or hangs; the job ends without output");
    }
    // A non-blocking collective progresses only inside MPI calls, one
    // fragment of a large message at a time: poll without sleeping, as
    // MPI's blocking calls do, yielding the core to a rank still rendering
    // on an oversubscribed host. (Sleeping 0.1 to 1 ms between polls made
    // the reduction of a 166 MB film take 30 s on one machine.)
    ::sched_yield();
  }
}

render::PassOrder Session::agree(const render::PassOrder& order, uint32_t* begin, uint32_t* end) {
  // Rank 0's order and the shares: [stop, reason, s0, s1, b_0 .. b_size].
  std::vector<uint32_t> msg(4 + size_t(size_) + 1, 0);
  if (rank_ == 0) {
    msg[0] = order.stop ? 1u : 0u;
    msg[1] = uint32_t(order.reason);
    msg[2] = order.s0;
    msg[3] = order.s1;
    const std::vector<uint32_t> b = render::split_samples(order.s0, order.s1, rates_);
    std::copy(b.begin(), b.end(), msg.begin() + 4);
  }
  MPI_Request req;
  check(MPI_Ibcast(msg.data(), int(msg.size()), MPI_UINT32_T, 0, MPI_COMM_WORLD, &req), "sharing the pass");
  wait(&req, "sharing the pass");
  render::PassOrder out;
  out.stop = msg[0] != 0;
  out.reason = int(msg[1]);
  out.s0 = msg[2];
  out.s1 = msg[3];
  *begin = msg[4 + size_t(rank_)];
  *end = msg[5 + size_t(rank_)];
  return out;
}

double Session::reduce(const render::Film& pass, const render::PassReport& report, render::Film* sum) {
  share_seconds_ = report.seconds;
  send_.resize(pass.state_size());
  pass.export_state(send_.data());
  if (rank_ == 0) recv_.resize(send_.size());
  // The pass films, summed onto rank 0 (MPI_SUM of doubles: the reduction
  // tree's order, not a fixed one; the sums agree to ~1e-16 relative).
  // Guard: MPI counts are ints; a film of more than 2^30 doubles (a 10k x 10k
  // image) goes in several reductions.
  constexpr size_t kChunk = size_t(1) << 30;
  std::vector<MPI_Request> parts;
  for (size_t at = 0; at < send_.size(); at += kChunk) {
    const int n = int(std::min(kChunk, send_.size() - at));
    parts.emplace_back();
    check(MPI_Ireduce(send_.data() + at, rank_ == 0 ? recv_.data() + at : nullptr, n, MPI_DOUBLE, MPI_SUM, 0,
                      MPI_COMM_WORLD, &parts.back()),
          "summing the pass");
  }
  MPI_Request reqs[1];
  // Each rank's measurement, for the rates of the next split and the rays.
  const double mine[3] = {report.seconds, report.samples, report.rays};
  std::vector<double> all(rank_ == 0 ? 3 * size_t(size_) : 0);
  check(MPI_Igather(mine, 3, MPI_DOUBLE, rank_ == 0 ? all.data() : nullptr, 3, MPI_DOUBLE, 0, MPI_COMM_WORLD, &reqs[0]),
        "gathering the rates");
  for (MPI_Request& r : parts) wait(&r, "summing the pass");
  wait(&reqs[0], "gathering the rates");
  if (rank_ != 0) return 0.0;
  sum->add_state(recv_.data());
  double rays = 0.0;
  for (int r = 0; r < size_; ++r) {
    const double secs = all[3 * size_t(r)], spp = all[3 * size_t(r) + 1];
    // A rank's rate is measured on shares of at least one sample pair; a
    // share of nothing keeps the last rate.
    if (spp >= 2.0 && secs > 0.0) rates_[size_t(r)] = spp / secs;
    rays += all[3 * size_t(r) + 2];
  }
  return rays;
}

void Session::finish() {
  MPI_Request req;
  check(MPI_Ibarrier(MPI_COMM_WORLD, &req), "ending the render");
  wait(&req, "ending the render");
}

std::unique_ptr<Session> start_if_launched(int* argc, char*** argv, double timeout_seconds) {
  if (!render::mpi_launched()) return nullptr;
  auto s = std::make_unique<Session>(argc, argv, timeout_seconds);
  if (s->ranks() < 2) return nullptr;  // one rank: a render alone (MPI ends with the Session)
  return s;
}

}  // namespace odraz::mpi
