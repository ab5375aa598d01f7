// common/hash.h: FNV-1a, 64 bit, for fingerprints and checksums (checkpoint
// files, the scene fingerprint of a checkpoint key). Not cryptographic:
// it detects accidental changes, not deliberate ones.
//   h = (h ^ byte) * 1099511628211, from 14695981039346656037.
#pragma once

#include <cstddef>
#include <cstdint>

namespace odraz {

inline constexpr uint64_t kFnvOffset = 14695981039346656037ull;

inline uint64_t fnv1a(const void* data, size_t n, uint64_t h = kFnvOffset) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace odraz
