// render/exchange.cpp: see exchange.h.
#include "render/exchange.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace odraz::render {

// Share of rank r: [b_r, b_(r+1)) with b_r = s0 + 2 round((s1 - s0) c_r / 2),
// c_r the cumulative rate fraction of the ranks before r, so the boundaries
// are even offsets from s0 and the last is s1.
std::vector<uint32_t> split_samples(uint32_t s0, uint32_t s1, const std::vector<double>& rates) {
  const size_t n = rates.size() ? rates.size() : 1;
  double known = 0.0;
  int k = 0;
  for (double r : rates)
    if (std::isfinite(r) && r > 0.0) known += r, ++k;
  const double fill = k ? known / k : 1.0;
  std::vector<double> w(n, fill);
  for (size_t i = 0; i < rates.size(); ++i)
    if (std::isfinite(rates[i]) && rates[i] > 0.0) w[i] = rates[i];
  double total = 0.0;
  for (double x : w) total += x;
  std::vector<uint32_t> b(n + 1, s0);
  const double len = double(s1 - s0);
  double cum = 0.0;
  for (size_t i = 1; i < n; ++i) {
    cum += w[i - 1];
    const double at = 2.0 * std::round(len * (cum / total) / 2.0);
    b[i] = std::max(b[i - 1], std::min(s1, s0 + uint32_t(std::min(at, len))));
  }
  b[n] = s1;
  return b;
}

int launched_ranks() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* s = std::getenv(v)) {
      const long n = std::strtol(s, nullptr, 10);
      if (n >= 1) return int(std::min(n, 1L << 20));
    }
  }
  return 1;
}

}  // namespace odraz::render

namespace odraz::render {
bool mpi_launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace odraz::render
