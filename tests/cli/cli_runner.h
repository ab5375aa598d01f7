// tests/cli/cli_runner.h: runs the `odraz` binary as a child process
// (fork + execv, no shell), with stdin from /dev/null, stdout and stderr
// captured through pipes, an optional working directory, a wall-clock
// timeout (SIGKILL when exceeded) and an optional signal (SIGINT, SIGTERM,
// ...) sent once the child has installed its own handler for it (read from
// /proc/<pid>/status, so the signal never hits the default action while the
// binary is still starting), after a delay or once its stdout holds a text.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace cli_test {

inline std::string odraz_binary() { return std::string(ODRAZ_BINARY_DIR) + "/apps/odraz/odraz"; }

struct RunOptions {
  std::string cwd;              // "" : the test's own working directory
  double timeout_s = 60.0;      // then SIGKILL, timed_out = true
  // >= 0: send one `signal` this many seconds after the child is first seen
  // catching it (the render loop is running by then) and, when
  // signal_after_stdout is not empty, its stdout contains that text.
  double sigint_after_s = -1.0;
  int signal = SIGINT;
  std::string signal_after_stdout;
  // Another program than odraz (e.g. mpirun), and a call on every poll of
  // the running child (pid, seconds since the fork), e.g. to signal one of
  // its own children.
  std::string program;
  std::function<void(pid_t, double)> on_poll;
};

struct RunResult {
  int exit_code = -1;    // exit status when the child exited normally, else -1
  int term_signal = 0;   // the signal that killed it, else 0
  bool timed_out = false;
  bool sigint_sent = false;  // the signal of RunOptions::signal was sent
  double seconds = 0.0;  // wall clock from fork to reaping
  std::string out, err;

  // For failure messages.
  std::string describe() const {
    std::ostringstream s;
    s << "exit " << exit_code << ", signal " << term_signal << (timed_out ? ", TIMED OUT" : "") << ", " << seconds
      << " s\n--- stdout ---\n" << out << "--- stderr ---\n" << err << "---";
    return s.str();
  }
};

// True when process `pid` catches `sig` (SigCgt mask of /proc/<pid>/status).
inline bool catches_signal(pid_t pid, int sig) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("SigCgt:", 0) != 0) continue;
    const unsigned long long mask = std::strtoull(line.c_str() + 7, nullptr, 16);
    return (mask >> (sig - 1)) & 1ull;
  }
  return false;
}

// Runs `odraz args...` (or `program args...`).
inline RunResult run_odraz(const std::vector<std::string>& args, const RunOptions& opt = {}) {
  using Clock = std::chrono::steady_clock;
  RunResult r;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) {
    r.err = "pipe2 failed";
    return r;
  }
  const std::string bin = opt.program.empty() ? odraz_binary() : opt.program;
  std::vector<std::string> argv_s{bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: only async-signal-safe calls until execv.
    if (!opt.cwd.empty() && ::chdir(opt.cwd.c_str()) != 0) ::_exit(126);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    r.err = "fork failed";
    return r;
  }

  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  bool open_fd[2] = {true, true};
  bool reaped = false;
  int status = 0;
  double handler_seen_at = -1.0;
  while (open_fd[0] || open_fd[1] || !reaped) {
    if (!reaped) {
      const pid_t w = ::waitpid(pid, &status, WNOHANG);
      if (w == pid) reaped = true;
    }
    if (!reaped && opt.sigint_after_s >= 0.0 && !r.sigint_sent) {
      const bool text_seen =
          opt.signal_after_stdout.empty() || r.out.find(opt.signal_after_stdout) != std::string::npos;
      if (handler_seen_at < 0.0 && text_seen && catches_signal(pid, opt.signal)) handler_seen_at = elapsed();
      if (handler_seen_at >= 0.0 && elapsed() - handler_seen_at >= opt.sigint_after_s) {
        ::kill(pid, opt.signal);
        r.sigint_sent = true;
      }
    }
    if (!reaped && opt.on_poll) opt.on_poll(pid, elapsed());
    if (!reaped && !r.timed_out && elapsed() > opt.timeout_s) {
      ::kill(pid, SIGKILL);
      r.timed_out = true;
    }
    // Guard: a grandchild holding the pipes open must not hang the test.
    if (reaped && elapsed() > opt.timeout_s + 5.0) break;
    if (open_fd[0] || open_fd[1]) {
      pollfd active[2];
      int map[2], n = 0;
      for (int i = 0; i < 2; ++i)
        if (open_fd[i]) active[n] = fds[i], map[n++] = i;
      const int pr = ::poll(active, nfds_t(n), 20);
      if (pr > 0) {
        for (int k = 0; k < n; ++k) {
          if (!(active[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
          char buf[4096];
          const ssize_t got = ::read(active[k].fd, buf, sizeof buf);
          if (got > 0) sinks[map[k]]->append(buf, size_t(got));
          else if (got == 0 || errno != EINTR) open_fd[map[k]] = false;
        }
      }
    } else if (!reaped) {
      ::usleep(10000);
    }
  }
  ::close(out_pipe[0]);
  ::close(err_pipe[0]);
  r.seconds = elapsed();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  return r;
}

// Non-empty lines of a text.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream s(text);
  std::string line;
  while (std::getline(s, line))
    if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace cli_test
