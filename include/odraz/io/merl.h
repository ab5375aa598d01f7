// odraz/io/merl.h: reading measured isotropic BRDFs into a MeasuredBrdf
// (odraz/lobes/measured.h). Standard library only (std::ifstream).
//
// MERL .binary (Matusik et al. 2003): three int32 dims (90, 90, 180 = theta_h,
// theta_d, phi_d), then 3 x 90 x 90 x 180 doubles: all red samples, then
// green, then blue, each channel indexed (i 90 + j) 180 + k as in
// MeasuredBrdf. A stored value times the channel scale 1/1500, 1.15/1500,
// 1.66/1500 (R, G, B) is the BRDF in 1/sr; negative values mark missing
// samples (read as 0). Little-endian, as the database's files are.
//
// odraz CSV (the project's plain format, for data from any goniometer):
//   # comment lines start with '#'
//   theta_i,theta_o,delta_phi,r,g,b        <- this header, exactly
//   0,0,0,0.3183,0.3183,0.3183
//   ...
// angles in degrees (theta in [0, 90], delta_phi = |phi_i - phi_o| in
// [0, 180]), r, g, b the BRDF in 1/sr (negative = missing, read as 0). The
// rows must fill a regular grid: every combination of the distinct theta_i,
// theta_o and delta_phi values exactly once, at least 2 values of each theta
// and 1 of delta_phi, any order. The grid is interpolated trilinearly
// (clamped at its ends) at the MERL layout's sample positions: the table is
// reciprocal by construction even if the data are not.
//
// Errors are BrdfFileError with one message naming the file and the
// problem (truncated, wrong dims, a NaN and where, a missing grid point...).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "odraz/lobes/measured.h"

namespace odraz::io {

struct BrdfFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr double kMerlScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

namespace detail {
[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw BrdfFileError(path + ": " + what);
}
inline std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
// Writes `path` through `path.tmp`, renamed into place once `body(out)` has
// written everything, so no half-written file is left under the real name;
// on any failure the temporary file is removed and BrdfFileError names path.
template <class Body>
void write_atomically(const std::string& path, std::ios::openmode mode, Body&& body) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, mode | std::ios::trunc);
    if (!out) fail(path, "cannot create the file");
    body(out);
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      fail(path, "write error");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    fail(path, "cannot rename the temporary file into place");
  }
}
}  // namespace detail

// ---- MERL binary ---------------------------------------------------------------
inline MeasuredBrdf read_merl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::fail(path, "cannot open the file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 12) detail::fail(path, "truncated MERL file: " + std::to_string(size) + " bytes, not even the 12-byte header");
  int32_t dims[3];
  in.read(reinterpret_cast<char*>(dims), sizeof dims);
  const MeasuredBrdf::Dims d;
  if (dims[0] != d.theta_h || dims[1] != d.theta_d || dims[2] != d.phi_d)
    detail::fail(path, "wrong MERL dimensions " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                           std::to_string(dims[2]) + " (an isotropic MERL file has 90 x 90 x 180)");
  const size_t n = d.count();
  const std::streamoff expect = 12 + std::streamoff(3 * n * sizeof(double));
  if (size < expect)
    detail::fail(path, "truncated MERL file: " + std::to_string(size) + " bytes, expected " + std::to_string(expect));
  if (size > expect)
    detail::fail(path, "MERL file has " + std::to_string(size - expect) + " bytes after the " + std::to_string(expect) +
                           " expected (not an isotropic MERL file?)");
  std::vector<double> raw(3 * n);
  in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(double)));
  if (!in) detail::fail(path, "read error");
  std::vector<Spectrum> values(n);
  const char* names[3] = {"red", "green", "blue"};
  for (int c = 0; c < 3; ++c) {
    for (size_t s = 0; s < n; ++s) {
      const double v = raw[size_t(c) * n + s];
      if (!std::isfinite(v)) {
        const size_t i = s / (size_t(d.theta_d) * d.phi_d), j = (s / d.phi_d) % d.theta_d, k = s % d.phi_d;
        detail::fail(path, std::string(names[c]) + " sample (theta_h " + std::to_string(i) + ", theta_d " +
                               std::to_string(j) + ", phi_d " + std::to_string(k) + ") is " +
                               (std::isnan(v) ? "NaN" : "infinite"));
      }
      // Negative: missing (kept negative; MeasuredBrdf reads it as 0).
      const double f = v < 0.0 ? -1.0 : v * kMerlScale[c];
      values[s][c] = float(std::min(f, double(kFloatMax)));
    }
  }
  return MeasuredBrdf(d, std::move(values), path);
}

// Writes a MeasuredBrdf of MERL dims as a MERL .binary (values / scale);
// through a temporary file renamed into place, so no half-written file stays.
inline void write_merl(const std::string& path, const MeasuredBrdf& b) {
  const MeasuredBrdf::Dims d = b.dims();
  if (d.theta_h != MeasuredBrdf::kMerlThetaH || d.theta_d != MeasuredBrdf::kMerlThetaD ||
      d.phi_d != MeasuredBrdf::kMerlPhiD)
    detail::fail(path, "only a 90 x 90 x 180 table can be written as a MERL file");
  detail::write_atomically(path, std::ios::binary, [&](std::ofstream& out) {
    const int32_t dims[3] = {d.theta_h, d.theta_d, d.phi_d};
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    const size_t n = d.count();
    std::vector<double> raw(n);
    for (int c = 0; c < 3; ++c) {
      for (size_t s = 0; s < n; ++s) raw[s] = double(b.values()[s][c]) / kMerlScale[c];
      out.write(reinterpret_cast<const char*>(raw.data()), std::streamsize(n * sizeof(double)));
    }
  });
}

// ---- odraz CSV ------------------------------------------------------------------
inline constexpr const char* kCsvHeader = "theta_i,theta_o,delta_phi,r,g,b";

// The grid of a CSV file, before resampling.
struct BrdfGrid {
  std::vector<double> theta_i, theta_o, delta_phi;  // degrees, increasing
  std::vector<Spectrum> values;                     // [(a n_o + b) n_p + c]
  Spectrum at(size_t a, size_t b, size_t c) const {
    return values[(a * theta_o.size() + b) * delta_phi.size() + c];
  }
  // Trilinear, clamped at the ends of each axis; angles in degrees.
  Spectrum lookup(double ti, double to, double dp) const {
    auto locate = [](const std::vector<double>& axis, double x, size_t* i0, size_t* i1, float* f) {
      if (axis.size() == 1 || x <= axis.front()) {
        *i0 = *i1 = 0;
        *f = 0.0f;
        return;
      }
      if (x >= axis.back()) {
        *i0 = *i1 = axis.size() - 1;
        *f = 0.0f;
        return;
      }
      const size_t hi = size_t(std::upper_bound(axis.begin(), axis.end(), x) - axis.begin());
      *i1 = hi;
      *i0 = hi - 1;
      *f = float((x - axis[*i0]) / (axis[*i1] - axis[*i0]));
    };
    size_t a0, a1, b0, b1, c0, c1;
    float fa, fb, fc;
    locate(theta_i, ti, &a0, &a1, &fa);
    locate(theta_o, to, &b0, &b1, &fb);
    locate(delta_phi, dp, &c0, &c1, &fc);
    auto lerp_c = [&](size_t a, size_t b) { return glm::mix(at(a, b, c0), at(a, b, c1), fc); };
    return glm::mix(glm::mix(lerp_c(a0, b0), lerp_c(a0, b1), fb), glm::mix(lerp_c(a1, b0), lerp_c(a1, b1), fb), fa);
  }
};

inline BrdfGrid read_brdf_csv_grid(const std::string& path) {
  std::ifstream in(path);
  if (!in) detail::fail(path, "cannot open the file");
  std::string line;
  int line_no = 0;
  bool header = false;
  struct Row {
    double ti, to, dp;
    Spectrum v;
  };
  std::vector<Row> rows;
  auto trim = [](std::string s) {
    std::string out;
    for (char c : s)
      if (c != ' ' && c != '\t' && c != '\r') out += c;
    return out;
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = "line " + std::to_string(line_no);
    if (!header) {
      if (t != kCsvHeader)
        detail::fail(path, where + ": expected the header \"" + std::string(kCsvHeader) + "\", got \"" + t + "\"");
      header = true;
      continue;
    }
    double x[6];
    const char* p = t.c_str();
    for (int k = 0; k < 6; ++k) {
      char* end = nullptr;
      x[k] = std::strtod(p, &end);
      if (end == p || (k < 5 && *end != ',') || (k == 5 && *end != '\0'))
        detail::fail(path, where + ": expected 6 comma-separated numbers (" + kCsvHeader + ")");
      if (std::isnan(x[k])) detail::fail(path, where + ": value " + std::to_string(k + 1) + " is NaN");
      if (!std::isfinite(x[k])) detail::fail(path, where + ": value " + std::to_string(k + 1) + " is infinite");
      p = end + (k < 5 ? 1 : 0);
    }
    if (x[0] < 0.0 || x[0] > 90.0 || x[1] < 0.0 || x[1] > 90.0)
      detail::fail(path, where + ": theta_i and theta_o must lie in [0, 90] degrees");
    if (x[2] < 0.0 || x[2] > 180.0) detail::fail(path, where + ": delta_phi must lie in [0, 180] degrees");
    Spectrum v;
    for (int c = 0; c < 3; ++c) v[c] = x[3 + c] < 0.0 ? -1.0f : float(std::min(x[3 + c], double(kFloatMax)));
    rows.push_back({x[0], x[1], x[2], v});
  }
  if (!header) detail::fail(path, "no header line \"" + std::string(kCsvHeader) + "\" (empty file?)");
  BrdfGrid g;
  auto axis = [&](auto member) {
    std::vector<double> a;
    for (const Row& r : rows) a.push_back(r.*member);
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    return a;
  };
  g.theta_i = axis(&Row::ti);
  g.theta_o = axis(&Row::to);
  g.delta_phi = axis(&Row::dp);
  if (g.theta_i.size() < 2 || g.theta_o.size() < 2 || g.delta_phi.empty())
    detail::fail(path, "the grid needs at least 2 values of theta_i and of theta_o (has " +
                           std::to_string(g.theta_i.size()) + " and " + std::to_string(g.theta_o.size()) + ")");
  const size_t n = g.theta_i.size() * g.theta_o.size() * g.delta_phi.size();
  if (n > 50'000'000) detail::fail(path, "grid of " + std::to_string(n) + " points is too large");
  g.values.assign(n, Spectrum(0.0f));
  std::vector<uint8_t> seen(n, 0);
  auto idx = [](const std::vector<double>& a, double x) {
    return size_t(std::lower_bound(a.begin(), a.end(), x) - a.begin());
  };
  for (const Row& r : rows) {
    const size_t s = (idx(g.theta_i, r.ti) * g.theta_o.size() + idx(g.theta_o, r.to)) * g.delta_phi.size() +
                     idx(g.delta_phi, r.dp);
    if (seen[s]) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "grid point (theta_i %g, theta_o %g, delta_phi %g) appears twice", r.ti, r.to,
                    r.dp);
      detail::fail(path, buf);
    }
    seen[s] = 1;
    g.values[s] = glm::max(r.v, Spectrum(0.0f));  // missing reads as 0
  }
  if (rows.size() != n) {
    const size_t s = size_t(std::find(seen.begin(), seen.end(), 0) - seen.begin());
    const size_t np = g.delta_phi.size(), no = g.theta_o.size();
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "grid point (theta_i %g, theta_o %g, delta_phi %g) is missing: the rows must cover every "
                  "combination of the %zu x %zu x %zu distinct values",
                  g.theta_i[s / (no * np)], g.theta_o[(s / np) % no], g.delta_phi[s % np], g.theta_i.size(), no, np);
    detail::fail(path, buf);
  }
  return g;
}

// The grid resampled at the MERL layout's sample positions.
inline MeasuredBrdf resample_grid(const BrdfGrid& g, MeasuredBrdf::Dims dims = {}, std::string source = {}) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return MeasuredBrdf::tabulate(
      [&](Vec3 wo, Vec3 wi) {
        const double ti = std::acos(std::clamp(double(wi.z), -1.0, 1.0)) * kDeg;
        const double to = std::acos(std::clamp(double(wo.z), -1.0, 1.0)) * kDeg;
        double dp = std::abs(std::atan2(double(wi.y), double(wi.x)) - std::atan2(double(wo.y), double(wo.x))) * kDeg;
        if (dp > 180.0) dp = 360.0 - dp;
        return g.lookup(ti, to, dp);
      },
      dims, std::move(source));
}

inline MeasuredBrdf read_brdf_csv(const std::string& path) { return resample_grid(read_brdf_csv_grid(path), {}, path); }

// Writes f (callable (Vec3 wo, Vec3 wi) -> Spectrum) on a regular grid of
// n_theta values of each theta over [0, 90] and n_phi of delta_phi over
// [0, 180] as an odraz CSV file (temporary file renamed into place).
template <class F>
void write_brdf_csv(const std::string& path, const F& f, int n_theta, int n_phi) {
  detail::write_atomically(path, std::ios::out, [&](std::ofstream& out) {
    out << "# odraz measured BRDF, isotropic: angles in degrees, BRDF in 1/sr\n" << kCsvHeader << "\n";
    char buf[200];
    const double kRad = 3.14159265358979323846 / 180.0;
    for (int a = 0; a < n_theta; ++a)
      for (int b = 0; b < n_theta; ++b)
        for (int c = 0; c < n_phi; ++c) {
          const double ti = 90.0 * a / std::max(n_theta - 1, 1), to = 90.0 * b / std::max(n_theta - 1, 1);
          const double dp = n_phi > 1 ? 180.0 * c / (n_phi - 1) : 0.0;
          const Vec3 wo(float(std::sin(to * kRad)), 0.0f, float(std::cos(to * kRad)));
          const Vec3 wi(float(std::sin(ti * kRad) * std::cos(dp * kRad)), float(std::sin(ti * kRad) * std::sin(dp * kRad)),
                        float(std::cos(ti * kRad)));
          const Spectrum v = wo.z > 0.0f && wi.z > 0.0f ? f(wo, wi) : Spectrum(0.0f);
          std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", ti, to, dp, double(v.r), double(v.g),
                        double(v.b));
          out << buf;
        }
  });
}

// A measured file by its extension: .binary (MERL) or .csv (odraz CSV).
inline MeasuredBrdf read_measured(const std::string& path) {
  const std::string e = detail::lower_extension(path);
  if (e == "binary") return read_merl(path);
  if (e == "csv") return read_brdf_csv(path);
  detail::fail(path, "unknown measured-BRDF format (expected a MERL .binary or an odraz .csv file)");
}

}  // namespace odraz::io
