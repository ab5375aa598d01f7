// odraz/problem.h: the one wording of a lobe's parameter problem, used by
// every check() and by ParamReader: "lobe: what", numbers printed as %g,
// e.g. "ward: rho_d + rho_s = 1.1 exceeds 1 in channel g". An empty string
// means no problem.
#pragma once

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>
#include <string_view>

#include "odraz/spectrum.h"

namespace odraz {

// "lobe: " followed by the printf-formatted text.
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
inline std::string problem(std::string_view lobe, const char* format, ...) {
  char buf[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return std::string(lobe) + ": " + buf;
}

// Empty when x is finite and lo <= x <= hi.
inline std::string check_range(std::string_view lobe, const char* what, float x, float lo, float hi) {
  if (std::isfinite(x) && x >= lo && x <= hi) return {};
  return problem(lobe, "%s = %g must be in [%g, %g]", what, double(x), double(lo), double(hi));
}

// Empty when x is finite and > 0.
inline std::string check_positive(std::string_view lobe, const char* what, float x) {
  if (std::isfinite(x) && x > 0.0f) return {};
  return problem(lobe, "%s = %g must be finite and > 0", what, double(x));
}

// Empty when every channel of s is finite and in [0, 1].
inline std::string check_unit(std::string_view lobe, const char* what, Spectrum s) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(s[c]) || s[c] < 0.0f || s[c] > 1.0f)
      return problem(lobe, "%s channel %d = %g is outside [0, 1]", what, c, double(s[c]));
  return {};
}

// The first of several checks that reports a problem, or empty.
template <class... S>
std::string first_problem(const S&... problems) {
  std::string out;
  ((out.empty() ? void(out = problems) : void()), ...);
  return out;
}

}  // namespace odraz
