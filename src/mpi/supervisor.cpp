// mpi/supervisor.cpp: see supervisor.h.
#include "mpi/supervisor.h"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "render/exchange.h"

namespace odraz::mpi {

namespace {

volatile pid_t g_child = -1;
volatile sig_atomic_t g_forwarded = 0;  // the last signal forwarded to the child

// Set in the rank proper's environment: it is supervised, it does not fork again.
constexpr const char* kSupervisedVar = "ODRAZ_SUPERVISED_RANK";

constexpr int kForwarded[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGCONT};

extern "C" void forward(int sig) {
  if (sig != SIGCONT) g_forwarded = sig;
  if (g_child > 0) ::kill(g_child, sig);
}

// The rank's number as the launcher's environment says (Open MPI, PMIx, PMI).
const char* rank_text() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* s = std::getenv(v)) return s;
  return "?";
}

}  // namespace

void supervise_rank(const char* program, char** argv) {
  if (!render::mpi_launched() || std::getenv(kSupervisedVar)) return;
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child < 0) return;  // Guard: no fork, no supervisor: the rank runs as mpirun started it
  if (child == 0) {
    // Dies with the parent (kept across exec); guard: the parent may have
    // died before prctl.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) std::_Exit(1);
    // A fresh process image: a forked copy would inherit the state of the
    // threads some libraries start when loaded (log4cplus's, without the
    // threads themselves) and hang at exit waiting for them.
    ::setenv(kSupervisedVar, "1", 1);
    ::execv("/proc/self/exe", argv);
    std::fprintf(stderr, "%s: error: rank %s cannot start its renderer (exec /proc/self/exe: %s)\n", program,
                 rank_text(), std::strerror(errno));
    std::_Exit(1);
  }
  g_child = child;
  struct sigaction sa {};
  sa.sa_handler = forward;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : kForwarded) ::sigaction(sig, &sa, nullptr);

  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    if (errno != EINTR) std::_Exit(1);  // Guard: cannot happen for our own child
  if (WIFEXITED(status)) std::_Exit(WEXITSTATUS(status));
  const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : SIGKILL;
  if (sig == g_forwarded) {
    // Ended by the signal the job was sent (mpirun ending the job, a
    // batch system's stop): die of it too, as the rank would have.
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    std::_Exit(128 + sig);
  }
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  const char* name = ::strsignal(sig);
  std::fprintf(stderr,
               "%s: error: rank %s (host %s, pid %d) was killed by signal %d (%s); the job ends without output\n",
               program, rank_text(), host, int(child), sig, name ? name : "unknown");
  std::fflush(stderr);
  std::_Exit(1);
}

}  // namespace odraz::mpi
