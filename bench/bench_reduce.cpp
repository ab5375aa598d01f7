// bench/bench_reduce.cpp: what one pass's reduction costs, for the model of
// time per pass in docs/distributed.md ("The model"), with the ranks as
// processes on one machine.
//
//   bench_reduce --local [--sizes WxH,...] [--reps R]
//       one process: per size, the seconds of Film::export_state (every rank
//       copies its pass film into doubles), Film::add_state (rank 0 adds the
//       sum into its film) and of y[i] += x[i] over the film's doubles (the
//       loop MPI_SUM runs at each level of the reduction tree).
//   mpirun -n N bench_reduce [--sizes WxH,...] [--reps R]
//       per size, the seconds of mpi::Session::reduce on rank 0 (the code
//       `odraz render` runs after every pass: export, MPI_Ireduce polled
//       with a deadline, MPI_Igather of the rates, add_state), each
//       repetition after a barrier (Session::finish) so that no rank waits
//       for another's compute.
//   mpirun -n N bench_reduce --raw [--sizes WxH,...] [--reps R]
//       the same doubles through a plain blocking MPI_Reduce (MPI_SUM onto
//       rank 0, after MPI_Barrier): the transport and MPI's adds alone,
//       without odraz's copies and polling.
// One line per size: "reduce N W H MB median min" ("raw ..." for --raw) or
// "local W H MB export add sum" (medians over R repetitions, seconds). bench/fit_reduce.py fits
// the model's constants to these lines.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "mpi/mpi_exchange.h"
#include "render/film.h"

namespace {

using Clock = std::chrono::steady_clock;
using odraz::render::Film;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// A pass film with a sample in every pixel (the values do not matter for
// the time; they are finite and not denormal).
Film pass_film(int w, int h) {
  Film f(w, h, false);
  Film::PixelSums p;
  p.count = 1.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      p.sum = odraz::DVec3(0.5 + x * 1e-3, 0.25, 0.125 + y * 1e-3);
      p.sum2 = p.sum * p.sum;
      p.sum_odd = p.sum;
      f.add_sums(x, y, p);
    }
  return f;
}

std::vector<std::pair<int, int>> parse_sizes(const char* text) {
  std::vector<std::pair<int, int>> out;
  std::string s = text;
  size_t at = 0;
  while (at < s.size()) {
    const size_t comma = s.find(',', at);
    const std::string item = s.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    int w = 0, h = 0;
    if (std::sscanf(item.c_str(), "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 16384 || h > 16384) {
      std::fprintf(stderr, "bench_reduce: --sizes expects WxH,... (1..16384), got '%s'\n", item.c_str());
      std::exit(2);
    }
    out.emplace_back(w, h);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::pair<int, int>> sizes = {{256, 256}, {1024, 576}, {1920, 1080}};
  int reps = 7;
  bool local = false, raw = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--local")) local = true;
    else if (!std::strcmp(argv[i], "--raw")) raw = true;
    else if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) sizes = parse_sizes(argv[++i]);
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: [mpirun -n N] bench_reduce [--local | --raw] [--sizes WxH,...] [--reps R]\n");
      return 2;
    }
  }

  if (local) {
    for (const auto& [w, h] : sizes) {
      const Film pass = pass_film(w, h);
      Film sum(w, h, false);
      std::vector<double> a(pass.state_size()), b(pass.state_size(), 1.0);
      std::vector<double> te, ta, ts;
      for (int r = 0; r < reps; ++r) {
        auto t0 = Clock::now();
        pass.export_state(a.data());
        te.push_back(seconds_since(t0));
        t0 = Clock::now();
        sum.add_state(a.data());
        ta.push_back(seconds_since(t0));
        t0 = Clock::now();
        for (size_t i = 0; i < a.size(); ++i) b[i] += a[i];
        ts.push_back(seconds_since(t0));
      }
      volatile double keep = b[b.size() / 2];  // the loop's result is used
      (void)keep;
      std::printf("local %d %d %.3f %.6f %.6f %.6f\n", w, h, double(a.size()) * 8e-6, median(te), median(ta),
                  median(ts));
      std::fflush(stdout);
    }
    return 0;
  }

  odraz::mpi::Session session(&argc, &argv, 600.0);
  for (const auto& [w, h] : sizes) {
    const Film pass = pass_film(w, h);
    Film sum(w, h, false);
    odraz::render::PassReport report;
    report.seconds = 1.0;
    report.samples = 2.0;
    std::vector<double> t;
    if (raw) {
      std::vector<double> send(pass.state_size()), recv(session.rank() == 0 ? send.size() : 0);
      pass.export_state(send.data());
      for (int r = 0; r <= reps; ++r) {  // r = 0: warm-up
        MPI_Barrier(MPI_COMM_WORLD);
        const auto t0 = Clock::now();
        MPI_Reduce(send.data(), session.rank() == 0 ? recv.data() : nullptr, int(send.size()), MPI_DOUBLE, MPI_SUM, 0,
                   MPI_COMM_WORLD);
        if (r > 0) t.push_back(seconds_since(t0));
      }
    } else {
      session.reduce(pass, report, &sum);  // warm-up: buffers allocated, pages touched
      for (int r = 0; r < reps; ++r) {
        session.finish();  // a barrier: every rank starts the reduction together
        const auto t0 = Clock::now();
        session.reduce(pass, report, &sum);
        t.push_back(seconds_since(t0));
      }
    }
    if (session.rank() == 0) {
      std::printf("%s %d %d %d %.3f %.6f %.6f\n", raw ? "raw" : "reduce", session.ranks(), w, h, double(pass.state_size()) * 8e-6,
                  median(t), *std::min_element(t.begin(), t.end()));
      std::fflush(stdout);
    }
  }
  session.finish();
  return 0;
}
