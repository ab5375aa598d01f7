#include "goniometric.h"
#include "data_dir.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

extern char** environ;

namespace odraz::cli {
namespace {

const char* kColors[] = {"#1b6ca8", "#d1495b", "#2a9d8f", "#e9a03b"};

void atomic_write(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    if (!out.good()) {
      std::filesystem::remove(tmp);
      throw RuntimeError(path + ": cannot write the plot");
    }
  }
  std::filesystem::rename(tmp, path);
}

// Runs args[0] (searched in PATH when it has no '/') with these arguments,
// without a shell, so that any character in a file name is passed as is.
// Returns its exit status, or -1 when it could not be started or was killed.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

void write_goniometric_svg(const std::vector<GonioCurve>& curves, const std::string& title, bool transmissive,
                           const std::string& path) {
  float vmax = 0.0f;
  for (const auto& c : curves) {
    for (auto [t, v] : c.points) vmax = std::max(vmax, v);
    for (auto [t, v] : c.spikes) vmax = std::max(vmax, v);
  }
  if (!(vmax > 0.0f)) vmax = 1.0f;
  const float W = 720, R = 280, cx = 360, cy = transmissive ? 400 : 360;
  const float H = transmissive ? 780 : 440;
  auto X = [&](float ang_deg, float v) { return cx + R * (v / vmax) * std::sin(ang_deg * kPi / 180.0f); };
  auto Y = [&](float ang_deg, float v) { return cy - R * (v / vmax) * std::cos(ang_deg * kPi / 180.0f); };
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << cx << "\" y=\"22\" text-anchor=\"middle\" font-size=\"16\">Goniometric diagram: " << title
    << "</text>\n"
    << "<text x=\"" << cx << "\" y=\"40\" text-anchor=\"middle\" fill=\"#555\">f(wo,wi) |cos theta_o| in the plane "
       "of incidence, light from the left; radial axis 0 to "
    << vmax << " 1/sr</text>\n";
  // Grid: quarter circles and angle rays every 30 degrees.
  for (int k = 1; k <= 4; ++k) {
    const float r = R * k / 4;
    if (transmissive)
      s << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"" << r << "\" fill=\"none\" stroke=\"#ddd\"/>\n";
    else
      s << "<path d=\"M " << cx - r << " " << cy << " A " << r << " " << r << " 0 0 1 " << cx + r << " " << cy
        << "\" fill=\"none\" stroke=\"#ddd\"/>\n";
    s << "<text x=\"" << cx + 4 << "\" y=\"" << cy - r - 2 << "\" fill=\"#888\" font-size=\"10\">" << vmax * k / 4
      << "</text>\n";
  }
  for (int a = -90; a <= (transmissive ? 270 : 90); a += 30) {
    s << "<line x1=\"" << cx << "\" y1=\"" << cy << "\" x2=\"" << X(float(a), vmax) << "\" y2=\"" << Y(float(a), vmax)
      << "\" stroke=\"#eee\"/>\n";
    const float la = float(a);
    const int label = a <= 90 ? a : 180 - a;
    s << "<text x=\"" << X(la, vmax * 1.08f) << "\" y=\"" << Y(la, vmax * 1.08f) + 4
      << "\" text-anchor=\"middle\" fill=\"#888\" font-size=\"10\">" << label << "&#176;</text>\n";
  }
  // The surface and the normal.
  s << "<line x1=\"" << cx - R - 20 << "\" y1=\"" << cy << "\" x2=\"" << cx + R + 20 << "\" y2=\"" << cy
    << "\" stroke=\"#333\" stroke-width=\"2\"/>\n"
    << "<text x=\"" << cx + R << "\" y=\"" << cy + 18 << "\" fill=\"#333\">surface</text>\n";
  int idx = 0;
  for (const auto& c : curves) {
    const char* col = kColors[idx % 4];
    s << "<polyline fill=\"none\" stroke=\"" << col << "\" stroke-width=\"1.8\" points=\"";
    for (auto [t, v] : c.points) s << X(t, v) << "," << Y(t, v) << " ";
    s << "\"/>\n";
    for (auto [t, v] : c.spikes)
      s << "<line x1=\"" << cx << "\" y1=\"" << cy << "\" x2=\"" << X(t, v) << "\" y2=\"" << Y(t, v)
        << "\" stroke=\"" << col << "\" stroke-width=\"3\"/>\n";
    // Incident direction marker (dashed, towards the light).
    s << "<line x1=\"" << cx << "\" y1=\"" << cy << "\" x2=\"" << X(-c.theta_i_deg, vmax) << "\" y2=\""
      << Y(-c.theta_i_deg, vmax) << "\" stroke=\"" << col << "\" stroke-dasharray=\"4 4\"/>\n";
    s << "<rect x=\"20\" y=\"" << 60 + 18 * idx << "\" width=\"14\" height=\"4\" fill=\"" << col << "\"/>"
      << "<text x=\"40\" y=\"" << 66 + 18 * idx << "\">theta_i = " << int(std::lround(c.theta_i_deg))
      << "&#176;</text>\n";
    ++idx;
  }
  s << "<text x=\"20\" y=\"" << 66 + 18 * idx << "\" fill=\"#555\">dashed: towards the light</text>\n";
  s << "</svg>\n";
  atomic_write(path, s.str());
}

void write_goniometric_png(const std::vector<GonioCurve>& curves, const std::string& title, bool transmissive,
                           const std::string& path) {
  // Data as CSV for scripts/plot_goniometric.py (matplotlib, Debian's python3).
  const std::string csv = path + ".tmp-" + std::to_string(::getpid()) + ".data.csv";
  {
    std::ofstream out(csv);
    out << "# title=" << title << " transmissive=" << (transmissive ? 1 : 0) << "\n";
    out << "theta_i_deg,theta_o_deg,value,kind\n";
    for (const auto& c : curves) {
      for (auto [t, v] : c.points) out << c.theta_i_deg << "," << t << "," << v << ",curve\n";
      for (auto [t, v] : c.spikes) out << c.theta_i_deg << "," << t << "," << v << ",spike\n";
    }
    out.flush();
    if (!out.good()) {
      std::error_code ec;
      std::filesystem::remove(csv, ec);
      throw RuntimeError(path + ": cannot write the plot: cannot create its data file '" + csv + "'");
    }
  }
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string script = data_file("scripts/plot_goniometric.py");
  const int rc = run_program({python, script, csv, path});
  std::filesystem::remove(csv);
  if (rc != 0)
    throw RuntimeError(path + ": the PNG plot needs matplotlib (Debian: python3-matplotlib; scripts/install-deps "
                       "installs it); write an .svg instead");
}

}  // namespace odraz::cli
