// render/merge.h: independent renders merged exactly (`odraz merge`).
//
// Jobs that render disjoint sample ranges of one sequence (`odraz render
// --sample-offset K --spp N`: samples K..K+N-1, K even), or the same scene
// with different seeds, merge into the EXR one render of all their samples
// would have written: each pixel's sums are rebuilt from the file, added,
// and the image, the error estimate and the attributes are made from the
// sum as render() makes them (film_image, exr_attributes).
//
// What a file keeps for that (docs/output.md), per pixel, after the render's
// own channels, all float:
//   odraz.meanLo.R/G/B      the mean minus the stored R, G, B (so the
//                           mean is known to ~2^-48 relative, not 2^-24)
//   odraz.batchDiff.R/G/B   m0 - m1, the difference of the two batch means
//                           of the error estimate (film.h)
//   odraz.varianceOfMean.R/G/B   s^2 / n (the within-pixel variance of the mean)
//   odraz.count             n, the pixel's samples (exact: n <= 2^24)
// and the attributes odraz:settingsKey (everything the image depends on
// but the seed and the samples: renderer.h settings_key), odraz:sampleRanges
// ("SEED:FIRST-LAST" inclusive ranges of sample indices, comma-separated)
// and odraz:spp. From them, with n1 = floor(n / 2), n0 = n - n1, m the mean,
// d the batch difference, v = s^2 / n:
//   sum = n m,  sum_odd = n1 (m - n0 d / n),  sum2 = (n - 1) n v + n m^2
// (sum2 = n m^2 for n = 1), which are the film's sums up to the float
// rounding of d and v (relative 6e-8 of the spread, not of the mean).
//
// Refused, naming the file and the attribute or channel (InputError):
// files without these, of other sizes, channels, settings (the first line
// of odraz:settingsKey that differs), versions or cameras; overlapping
// sample ranges of one seed; adaptive renders (their per-pixel counts
// follow the image, not a range); and more than one input with an odd
// sample count (the batch pairs of the error estimate would not line up).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "image/image_io.h"

namespace odraz::render {

inline constexpr std::array<const char*, 10> kMergeChannels = {
    "odraz.meanLo.R",         "odraz.meanLo.G",         "odraz.meanLo.B",         "odraz.batchDiff.R",
    "odraz.batchDiff.G",      "odraz.batchDiff.B",      "odraz.varianceOfMean.R", "odraz.varianceOfMean.G",
    "odraz.varianceOfMean.B", "odraz.count"};

struct MergeInput {
  std::string path;  // for messages
  image::FloatImage image;
  image::Attributes attrs;
};

struct Merged {
  image::FloatImage image;
  image::Attributes attrs;
};

// Throws odraz::InputError naming the file and the attribute (see above).
Merged merge_renders(const std::vector<MergeInput>& inputs);

// A sample range of one seed, inclusive; and odraz:sampleRanges' text.
struct SampleRange {
  int64_t seed = 0, first = 0, last = 0;
  bool operator<(const SampleRange& o) const {
    return seed != o.seed ? seed < o.seed : first < o.first;
  }
};
std::string format_ranges(std::vector<SampleRange> ranges);  // sorted, adjacent ranges joined
// Throws InputError("<path>: odraz:sampleRanges ...") when malformed.
std::vector<SampleRange> parse_ranges(const std::string& text, const std::string& path);

}  // namespace odraz::render
