// mpi/supervisor.h: a rank that dies of a signal ends the job with exit 1
// and one message naming it, instead of mpirun's 128 + signal.
//
// mpirun owns a job's exit status: when a rank is killed (SIGKILL by the OOM
// killer, SIGSEGV, `kill -9`) it ends the job with that rank's status, e.g.
// 137, and the other ranks never learn why. So each rank forks before MPI
// starts: the parent (the process mpirun started, which never touches MPI)
// waits for its child, the rank proper (the same program and arguments,
// executed anew: MPI_Init, the render), and turns a
// death of the child by a signal into one message naming the rank, its host
// and its pid, and exit code 1; mpirun then ends the job with exit 1 (its
// first non-zero status) before rank 0 could write anything.
//
// The parent forwards the stop signals (SIGINT, SIGTERM, SIGHUP) and
// SIGQUIT, SIGUSR1, SIGUSR2, SIGCONT to the child, so a partial EXR on
// Ctrl-C or a batch system's SIGTERM works as without it; a child ended by a
// signal so forwarded is not a failure of the rank: the parent then dies of
// the same signal, as the rank would have. The child dies with its parent
// (PR_SET_PDEATHSIG: SIGKILL), so mpirun's own SIGKILL of a rank ends both.
// Open MPI's bookkeeping is unaffected: the child connects to the launcher
// (PMIx) with the rank's environment, as it would itself.
//
// What it cannot catch: a SIGKILL of the parent itself, which mpirun sees
// directly (exit 137; docs/distributed.md).
#pragma once

namespace odraz::mpi {

// Under an MPI launcher (render::mpi_launched(): mpirun, srun), in the
// process the launcher started: forks and executes this program again with
// `argv` (main's) as the rank proper, which returns at once (its environment
// says ODRAZ_SUPERVISED_RANK=1); the parent never returns (it exits with the
// child's status). Without a launcher it returns at once. Call it before MPI
// starts. `program` prefixes the message ("odraz render").
void supervise_rank(const char* program, char** argv);

}  // namespace odraz::mpi
