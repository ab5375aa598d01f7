// render/merge.cpp: see merge.h.
#include "render/merge.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "common/error.h"
#include "render/renderer.h"

namespace odraz::render {

std::string format_ranges(std::vector<SampleRange> r) {
  std::sort(r.begin(), r.end());
  std::vector<SampleRange> joined;
  for (const SampleRange& x : r) {
    if (!joined.empty() && joined.back().seed == x.seed && joined.back().last + 1 == x.first) joined.back().last = x.last;
    else joined.push_back(x);
  }
  std::string out;
  for (const SampleRange& x : joined)
    out += (out.empty() ? "" : ",") + std::to_string(x.seed) + ":" + std::to_string(x.first) + "-" +
           std::to_string(x.last);
  return out;
}

std::vector<SampleRange> parse_ranges(const std::string& text, const std::string& path) {
  std::vector<SampleRange> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    SampleRange r;
    char colon = 0, dash = 0;
    std::istringstream is(item);
    if (!(is >> r.seed >> colon >> r.first >> dash >> r.last) || colon != ':' || dash != '-' || r.first < 0 ||
        r.last < r.first || !(is >> std::ws).eof())
      throw InputError(path + ": odraz:sampleRanges is malformed ('" + text + "')");
    out.push_back(r);
  }
  if (out.empty()) throw InputError(path + ": odraz:sampleRanges is empty");
  return out;
}

namespace {

// Attributes that differ between the jobs of one render and are made anew
// for the merge; every other odraz:* attribute, and the camera matrices,
// must be equal.
const std::set<std::string> kPerJob = {
    "odraz:spp",          "odraz:sppRequested",   "odraz:partial",          "odraz:renderTimeSeconds",
    "odraz:relativeRmseEstimate", "odraz:relativeRmseUpper", "odraz:stoppedBy", "odraz:seed",
    "odraz:sampleOffset", "odraz:sampleRanges",   "odraz:timeBudgetSeconds", "odraz:targetError",
    "odraz:scene",        "odraz:nonFiniteValues"};

bool compared(const std::string& name) {
  if (kPerJob.count(name)) return false;
  return name.rfind("odraz:", 0) == 0 || name == "worldToCamera" || name == "worldToNDC" || name == "chromaticities";
}
bool carried(const std::string& name) { return compared(name) || kPerJob.count(name); }

std::string text_of(const image::Attribute& a) {
  if (const int* i = std::get_if<int>(&a)) return std::to_string(*i);
  if (const float* f = std::get_if<float>(&a)) return std::to_string(*f);
  if (const std::string* s = std::get_if<std::string>(&a)) return "'" + *s + "'";
  return "(a matrix)";
}

template <class T>
const T& need(const MergeInput& in, const std::string& name) {
  const auto it = in.attrs.find(name);
  if (it == in.attrs.end())
    throw InputError(in.path + ": no attribute " + name + " (not an EXR of odraz render " + version() +
                     " or later, cannot merge)");
  const T* v = std::get_if<T>(&it->second);
  if (!v) throw InputError(in.path + ": attribute " + name + " has the wrong type");
  return *v;
}

int channel(const MergeInput& in, const std::string& name, bool required) {
  const auto& n = in.image.channel_names;
  const auto it = std::find(n.begin(), n.end(), name);
  if (it == n.end()) {
    if (required)
      throw InputError(in.path + ": no channel " + name +
                       " (written with --half, or not by odraz render: merging needs the float merge channels)");
    return -1;
  }
  return int(it - n.begin());
}

}  // namespace

Merged merge_renders(const std::vector<MergeInput>& inputs) {
  if (inputs.empty()) throw InputError("odraz merge: no input files");
  const MergeInput& a = inputs.front();
  std::vector<SampleRange> all;
  std::vector<std::pair<SampleRange, const MergeInput*>> owner;
  const MergeInput* odd = nullptr;
  for (const MergeInput& in : inputs) {
    need<std::string>(in, "odraz:settingsKey");
    if (need<int>(in, "odraz:adaptive") != 0)
      throw InputError(in.path + ": odraz:adaptive is 1: an adaptive render's per-pixel sample counts follow its "
                       "image, not a sample range, so it cannot be merged");
    for (const char* c : kMergeChannels) channel(in, c, true);
    if (in.image.width != a.image.width || in.image.height != a.image.height)
      throw InputError(in.path + ": the image is " + std::to_string(in.image.width) + "x" +
                       std::to_string(in.image.height) + ", " + a.path + " is " + std::to_string(a.image.width) + "x" +
                       std::to_string(a.image.height));
    // The same channels (in any order).
    for (const std::string& c : in.image.channel_names)
      if (channel(a, c, false) < 0) throw InputError(in.path + ": channel " + c + " is not in " + a.path);
    for (const std::string& c : a.image.channel_names)
      if (channel(in, c, false) < 0) throw InputError(in.path + ": no channel " + c + " (" + a.path + " has it)");
    // The same settings, scene, version, camera.
    std::set<std::string> names;
    for (const auto& [k, v] : a.attrs) if (compared(k)) names.insert(k);
    for (const auto& [k, v] : in.attrs) if (compared(k)) names.insert(k);
    for (const std::string& k : names) {
      const auto ia = a.attrs.find(k), ib = in.attrs.find(k);
      if (ia == a.attrs.end() || ib == in.attrs.end())
        throw InputError(in.path + ": attribute " + k + (ib == in.attrs.end() ? " is missing, " : " is present, ") +
                         a.path + (ia == a.attrs.end() ? " has none" : " has it"));
      if (ia->second == ib->second) continue;
      if (k == "odraz:settingsKey") {
        std::istringstream la(std::get<std::string>(ia->second)), lb(std::get<std::string>(ib->second));
        std::string x, y;
        while (std::getline(la, x) && std::getline(lb, y))
          if (x != y)
            throw InputError(in.path + ": odraz:settingsKey differs from " + a.path + "'s: " + y + ", there " + x +
                             (x.rfind("scene=", 0) == 0 ? " (another scene or scene options)" : ""));
      }
      throw InputError(in.path + ": attribute " + k + " is " + text_of(ib->second) + ", in " + a.path + " " +
                       text_of(ia->second));
    }
    // Disjoint sample ranges (of one seed).
    for (const SampleRange& r : parse_ranges(need<std::string>(in, "odraz:sampleRanges"), in.path)) {
      for (const auto& [o, who] : owner)
        if (o.seed == r.seed && r.first <= o.last && o.first <= r.last)
          throw InputError(in.path + ": odraz:sampleRanges " + format_ranges({r}) + " overlaps " + who->path +
                           "'s " + format_ranges({o}) + " (the same samples twice)");
      owner.emplace_back(r, &in);
      all.push_back(r);
    }
    if (need<int>(in, "odraz:spp") % 2 != 0) {
      if (odd)
        throw InputError(in.path + ": odraz:spp " + std::to_string(need<int>(in, "odraz:spp")) + " is odd, as is " +
                         odd->path + "'s: the batch pairs of the error estimate would not line up (give every job "
                         "but one an even --spp)");
      odd = &in;
    }
  }

  // The settings film_image needs, from the first file.
  RenderSettings rs;
  rs.width = a.image.width;
  rs.height = a.image.height;
  rs.merge_channels = true;
  const auto sampler = parse_sampler(need<std::string>(a, "odraz:sampler"));
  if (!sampler) throw InputError(a.path + ": odraz:sampler '" + need<std::string>(a, "odraz:sampler") + "' is unknown");
  rs.sampler = *sampler;
  const bool spectral = need<std::string>(a, "odraz:transport") == "spectral";
  struct AovChannels {
    Aov aov;
    std::vector<const char*> names;
  };
  const AovChannels layout[] = {{Aov::Albedo, {"albedo.R", "albedo.G", "albedo.B"}},
                                {Aov::Normal, {"normal.X", "normal.Y", "normal.Z"}},
                                {Aov::Depth, {"depth.Z"}},
                                {Aov::Variance, {"variance.R", "variance.G", "variance.B"}}};
  bool film_aovs = false;
  for (const AovChannels& l : layout)
    if (channel(a, l.names[0], false) >= 0) {
      rs.aovs.push_back(l.aov);
      film_aovs |= l.aov != Aov::Variance;
    }

  // Each file's sums, rebuilt (merge.h), added pixel by pixel.
  Film film(rs.width, rs.height, film_aovs);
  int spp = 0, spp_requested = 0, partial = 0;
  float seconds = 0.0f;
  std::set<std::string> stopped;
  std::set<int> seeds;
  for (const MergeInput& in : inputs) {
    const int nc = in.image.channels();
    int ch[10];
    for (int k = 0; k < 10; ++k) ch[k] = channel(in, kMergeChannels[size_t(k)], true);
    const int rgb[3] = {channel(in, "R", true), channel(in, "G", true), channel(in, "B", true)};
    // The AOV channels by name (read_image may reorder them); -1: absent (its sums stay 0).
    int aov[7];
    const char* aov_names[7] = {"albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y", "normal.Z", "depth.Z"};
    for (int k = 0; k < 7; ++k) aov[k] = channel(in, aov_names[k], false);
    for (int y = 0; y < rs.height; ++y)
      for (int x = 0; x < rs.width; ++x) {
        const float* px = in.image.pixels.data() + (size_t(y) * size_t(rs.width) + size_t(x)) * size_t(nc);
        const double n = px[ch[9]];
        if (!(n >= 0.0)) throw InputError(in.path + ": channel odraz.count is negative");
        Film::PixelSums p;
        p.count = n;
        const double n1 = std::floor(n / 2.0), n0 = n - n1;
        for (int k = 0; k < 3; ++k) {
          const double m = double(px[rgb[k]]) + double(px[ch[k]]);
          const double d = px[ch[3 + k]], v = px[ch[6 + k]];
          p.sum[k] = n * m;
          p.sum_odd[k] = n >= 2.0 ? n1 * (m - n0 * d / n) : 0.0;
          p.sum2[k] = n >= 2.0 ? (n - 1.0) * n * v + n * m * m : n * m * m;
        }
        if (film_aovs) {
          // A mean over all n samples (a miss counting 0): its sum is n x mean.
          auto sum = [&](int k) { return aov[k] >= 0 ? n * double(px[aov[k]]) : 0.0; };
          p.albedo = DVec3(sum(0), sum(1), sum(2));
          p.normal = DVec3(sum(3), sum(4), sum(5));
          p.depth = sum(6);
        }
        film.add_sums(x, y, p);
      }
    spp += need<int>(in, "odraz:spp");
    spp_requested += need<int>(in, "odraz:sppRequested");
    partial |= need<int>(in, "odraz:partial");
    seconds += need<float>(in, "odraz:renderTimeSeconds");
    stopped.insert(need<std::string>(in, "odraz:stoppedBy"));
    seeds.insert(need<int>(in, "odraz:seed"));
  }

  Merged out;
  const ErrorEstimate err = film.error_estimate(rs.sampler == SamplerKind::Sobol);
  out.image = film_image(film, rs, spectral, err);
  for (const auto& [k, v] : a.attrs)
    if (carried(k)) out.attrs[k] = v;
  out.attrs.erase("odraz:nonFiniteValues");  // write_exr counts them anew
  out.attrs["odraz:spp"] = spp;
  out.attrs["odraz:sppRequested"] = spp_requested;
  out.attrs["odraz:partial"] = partial;
  out.attrs["odraz:renderTimeSeconds"] = seconds;
  out.attrs["odraz:relativeRmseEstimate"] = float(err.relative_rmse);
  out.attrs["odraz:relativeRmseUpper"] = float(err.upper_relative_rmse);
  out.attrs["odraz:stoppedBy"] = stopped.size() == 1 ? *stopped.begin() : std::string("mixed");
  out.attrs["odraz:seed"] = seeds.size() == 1 ? *seeds.begin() : -1;
  out.attrs["odraz:sampleRanges"] = format_ranges(all);
  int64_t first = all.front().first;
  for (const SampleRange& r : all) first = std::min(first, r.first);
  out.attrs["odraz:sampleOffset"] = int(first);
  // Budgets: kept when every job had the same.
  for (const char* k : {"odraz:timeBudgetSeconds", "odraz:targetError"})
    for (const MergeInput& in : inputs) {
      const auto i = in.attrs.find(k), j = a.attrs.find(k);
      if ((i == in.attrs.end()) != (j == a.attrs.end()) || (i != in.attrs.end() && !(i->second == j->second)))
        out.attrs.erase(k);
    }
  return out;
}

}  // namespace odraz::render
