// render/checkpoint.h: a render's accumulated state on disk, so that a long
// render killed or stopped part-way can be continued (`odraz render
// --checkpoint SECONDS`, `--resume`) to the image it would have made
// uninterrupted: each pixel's sums continue from the stored doubles with the
// next sample index, so the resumed image is bitwise the uninterrupted one.
//
// File layout (host byte order, little-endian on every supported machine):
//   "ODRAZCKP" | u32 version | u32 key length | key | i32 width | i32 height |
//   u8 aovs | i32 samples | per pixel: sum (3 doubles), sum2 (3 doubles),
//   count (u32) | with aovs also albedo (3), normal (3), depth (1 double) |
//   u64 FNV-1a hash of all the bytes before it.
// The key is "name=value" lines naming everything the image depends on
// (scene fingerprint, size, seed, sampler, ...; checkpoint_key); resuming
// with a different key is refused, naming the first line that differs.
#pragma once

#include <cstdint>
#include <string>

#include "common/hash.h"
#include "render/film.h"
#include "render/renderer.h"

namespace odraz::render {

struct Checkpoint {
  std::string key;
  int samples = 0;  // per pixel
  Film film;
};

// The key for `settings` and a fingerprint of the scene's inputs (computed
// by the caller, e.g. a hash of the scene file and the environment options):
// settings_key (renderer.h) and the seed and the sample offset.
std::string checkpoint_key(const RenderSettings& settings, const std::string& scene_fingerprint);

// Writes atomically: a temporary file beside `path`, flushed to the disk,
// then renamed over it (a crash leaves the old checkpoint or the new one,
// never half of one). Throws RuntimeError (and removes the temporary) when
// it cannot be written.
void write_checkpoint(const std::string& path, const std::string& key, const Film& film, int samples);

// Reads `path`; throws InputError when it is missing, truncated, corrupt
// (hash mismatch) or made for another render (key differs from
// `expected_key`).
Checkpoint read_checkpoint(const std::string& path, const std::string& expected_key);

// (The file's checksum is odraz::fnv1a, common/hash.h.)
using odraz::fnv1a;

}  // namespace odraz::render
