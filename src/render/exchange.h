// render/exchange.h: the render loop's view of the other processes of one
// distributed render (`mpirun -n N odraz render ...`; the MPI implementation
// is src/mpi/, the only code that knows MPI). Without one the render loop
// runs alone, unchanged.
//
// The protocol, per pass (docs/distributed.md):
//   1. agree():  rank 0 decides the pass (its sample indices [s0, s1), or a
//                stop and its reason) and every rank receives that order and
//                its own share of [s0, s1): disjoint, contiguous, in rank
//                order, sized by the ranks' measured rates (split_samples).
//   2. each rank renders its share into a pass film, with all its threads.
//   3. reduce(): the pass films are summed (doubles, Film::add_state) onto
//                rank 0's film, which alone holds the render's sums, decides
//                the budgets, reports progress, writes checkpoints and the EXR.
// Each pixel's samples are the samples of one process's sequence (seed,
// pixel, index), so the image equals the single-process one up to the order
// of the sums (relative 1e-15).
#pragma once

#include <cstdint>
#include <vector>

#include "render/film.h"

namespace odraz::render {

enum class StopReason;

// Rank 0's decision at the start of a pass.
struct PassOrder {
  bool stop = false;
  int reason = 0;           // a StopReason when stop
  uint32_t s0 = 0, s1 = 0;  // the pass's sample indices [s0, s1)
};

// What one rank measured on its share of a pass.
struct PassReport {
  double seconds = 0.0;   // rendering its share (not the exchange)
  double samples = 0.0;   // samples per pixel in its share
  double rays = 0.0;
};

class PassExchange {
 public:
  virtual ~PassExchange() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Collective. Rank 0's `order` is every rank's result (the others'
  // argument is ignored); *begin, *end: this rank's share of [s0, s1).
  // Throws odraz::RuntimeError when a rank does not answer in time.
  virtual PassOrder agree(const PassOrder& order, uint32_t* begin, uint32_t* end) = 0;
  // Collective. Adds every rank's `pass` onto rank 0's `*sum` (the others'
  // untouched) and returns, on rank 0, the rays of all ranks; `report` feeds
  // the rates of the next split.
  virtual double reduce(const Film& pass, const PassReport& report, Film* sum) = 0;
  // Collective, after the last pass and before rank 0 writes: every rank is
  // still there (throws RuntimeError when one is not).
  virtual void finish() = 0;
};

// The shares of [s0, s1) for ranks of the given rates (samples per second;
// a rate <= 0 or non-finite counts as the mean of the others, 1 when none
// is known): contiguous, in rank order, proportional to the rates, each
// starting at an even offset from s0 (whole batch pairs, film.h; a share
// starting at an odd index swaps its batch sums, Film::began_at_odd_index).
// Returns ranks + 1 boundaries, first s0, last s1.
std::vector<uint32_t> split_samples(uint32_t s0, uint32_t s1, const std::vector<double>& rates);

// The number of processes an MPI launcher started, as far as its
// environment says (OMPI_COMM_WORLD_SIZE of mpirun, PMI_SIZE; 1 when none),
// and whether one started this process at all (those, PMIX_RANK of srun).
int launched_ranks();
bool mpi_launched();

}  // namespace odraz::render
