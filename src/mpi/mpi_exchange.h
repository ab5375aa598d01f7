// mpi/mpi_exchange.h: render::PassExchange over MPI (the only code that
// knows MPI; built with -DODRAZ_WITH_MPI=ON, the default when CMake finds
// an MPI). See render/exchange.h for the protocol, docs/distributed.md for
// its use.
//
// One Session per process: MPI_Init_thread (MPI_THREAD_FUNNELED: only the
// thread that renders calls MPI, TBB's workers never do) when it starts,
// MPI_Finalize when it ends. Errors return (MPI_ERRORS_RETURN) instead of
// aborting inside the library, and every collective is non-blocking and
// waited for with a deadline: `timeout` seconds plus twice the time this
// rank spent on its own share of the pass. A failed or overdue collective
// (a rank died, hangs, or its link broke) prints one message naming this
// rank and ends the whole job with MPI_Abort(exit code 1) before anything is
// written. (A rank killed outright is noticed by its supervisor,
// mpi/supervisor.h, which ends the job with exit 1 and a message.)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/exchange.h"

namespace odraz::mpi {

class Session final : public render::PassExchange {
 public:
  // Starts MPI. Throws RuntimeError when MPI cannot start.
  Session(int* argc, char*** argv, double timeout_seconds);
  ~Session() override;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  render::PassOrder agree(const render::PassOrder& order, uint32_t* begin, uint32_t* end) override;
  double reduce(const render::Film& pass, const render::PassReport& report, render::Film* sum) override;
  void finish() override;

  // Ends the whole job: prints `message` (when not empty) and calls
  // MPI_Abort(exit_code), which makes mpirun exit with that code.
  [[noreturn]] void abort(int exit_code, const std::string& message);

 private:
  void wait(void* request, const char* what);
  void check(int rc, const char* what);

  int rank_ = 0, size_ = 1;
  double timeout_ = 60.0;
  double share_seconds_ = 0.0;      // this rank's own time on the last share
  std::vector<double> rates_;       // rank 0: samples per pixel per second of each rank
  std::vector<double> send_, recv_; // the pass film as doubles
};

// A Session when an MPI launcher started this process with more than one
// rank, else nullptr (and MPI is not started at all).
std::unique_ptr<Session> start_if_launched(int* argc, char*** argv, double timeout_seconds);

}  // namespace odraz::mpi
