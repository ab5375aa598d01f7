// bench/bench_util.h: what the plain-main() benchmarks (bench_render,
// bench_kernels) share: the source folder, integer flags, CPU time, medians.
#pragma once

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace odraz::bench {

// The repository: ODRAZ_SOURCE_DIR when the build defines it, else found from
// this file's own path (CMake compiles by absolute path), bench/..
#ifdef ODRAZ_SOURCE_DIR
inline const std::string kSourceDir = ODRAZ_SOURCE_DIR;
#else
inline const std::string kSourceDir = [] {
  std::string f = __FILE__;
  const size_t slash = f.find_last_of('/');
  return slash == std::string::npos ? std::string("..") : f.substr(0, slash) + "/..";
}();
#endif

// The value after flag `argv[*i]` (advancing *i); else the program's usage
// message `fail` with the reason, which does not return.
template <class Fail>
const char* string_flag(int argc, char** argv, int* i, Fail&& fail) {
  if (*i + 1 >= argc) fail("missing value after " + std::string(argv[*i]));
  return argv[++*i];
}

// The integer after flag `argv[*i]` (advancing *i), in [lo, hi]; else `fail`.
template <class Fail>
int integer_flag(int argc, char** argv, int* i, long lo, long hi, Fail&& fail) {
  const std::string a = argv[*i];
  const char* v = string_flag(argc, argv, i, fail);
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (end == v || *end || x < lo || x > hi) fail(a + ": bad value '" + v + "'");
  return int(x);
}

// CPU seconds used by the whole process (all threads) so far.
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace odraz::bench
