// render/sampler.h: the random numbers of the estimator.
//
// Two samplers with the same interface (a compile-time choice in the render
// loop, no virtual calls):
//   SobolSampler        Owen-scrambled Sobol points, "padded" in 2D pairs
//                       (Burley 2020, "Practical hash-based Owen scrambling"):
//                       each 1D or 2D request ("slot") takes dimensions 0 and 1
//                       of the Sobol sequence at a shuffled index, with its own
//                       hash-based nested uniform (Owen) scrambling.
//   IndependentSampler  PCG32 numbers, one stream per (pixel, sample index).
//
// Determinism: a number depends only on (seed, pixel, sample index, slot).
// Nothing depends on the thread, tile or pass that computes it, so the image
// depends only on the seed and the sample count.
//
// Usage per camera sample:
//   s.start_pixel_sample(x, y, index);   // slot counter back to 0
//   Vec2 film = s.get_2d();              // slot 0
//   float uc = s.get_1d();               // slot 1 ...
#pragma once

#include <array>
#include <cstdint>

#include "odraz/enum_names.h"
#include "odraz/math.h"
#include "odraz/rng.h"

namespace odraz::render {

enum class SamplerKind { Sobol, Independent };
inline constexpr EnumNames<SamplerKind, 2> kSamplerNames{
    {{{SamplerKind::Sobol, "sobol"}, {SamplerKind::Independent, "independent"}}}};
inline const char* to_string(SamplerKind k) { return kSamplerNames.name(k); }
inline std::optional<SamplerKind> parse_sampler(std::string_view name) { return kSamplerNames.parse(name); }

namespace sobol {

// Reverses the 32 bits of x (bytes by one bswap, then nibbles, pairs, bits).
inline uint32_t reverse_bits(uint32_t x) {
  x = __builtin_bswap32(x);
  x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
  x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
  x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
  return x;
}

// A hash-based permutation of 32-bit words in which bit k of the output
// depends only on bits 0..k of the input (and the seed): additions and
// multiplications by even constants carry only upwards. Applied to
// bit-reversed values it flips each binary digit of a [0,1) number according
// to the digits before it, which is Owen's nested uniform scrambling
// (Laine & Karras 2011; constants from Burley 2020).
inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Owen scrambling of a 0.32 fixed-point number (most significant bit first).
inline uint32_t nested_uniform_scramble(uint32_t x, uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

// Generator matrix of Sobol dimension 1 (primitive polynomial x + 1): the
// direction numbers v_0 = 1/2, v_k = v_{k-1} xor (v_{k-1} >> 1), i.e. the
// Pascal matrix mod 2. Dimension 0 is the identity (van der Corput).
constexpr std::array<uint32_t, 32> make_dim1_matrix() {
  std::array<uint32_t, 32> v{};
  v[0] = 0x80000000u;
  for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
  return v;
}
inline constexpr std::array<uint32_t, 32> kDim1 = make_dim1_matrix();

// The matrix applied a byte at a time: kDim1Bytes[k][b] is the XOR of the
// columns of bits 8k..8k+7 selected by b, so a point costs four lookups.
constexpr std::array<std::array<uint32_t, 256>, 4> make_dim1_bytes() {
  std::array<std::array<uint32_t, 256>, 4> t{};
  for (int k = 0; k < 4; ++k)
    for (int b = 0; b < 256; ++b) {
      uint32_t r = 0;
      for (int i = 0; i < 8; ++i)
        if (b & (1 << i)) r ^= kDim1[size_t(8 * k + i)];
      t[size_t(k)][size_t(b)] = r;
    }
  return t;
}
inline constexpr std::array<std::array<uint32_t, 256>, 4> kDim1Bytes = make_dim1_bytes();

inline uint32_t sobol_dim0(uint32_t index) { return reverse_bits(index); }
inline uint32_t sobol_dim1(uint32_t index) {
  return kDim1Bytes[0][index & 0xffu] ^ kDim1Bytes[1][(index >> 8) & 0xffu] ^ kDim1Bytes[2][(index >> 16) & 0xffu] ^
         kDim1Bytes[3][index >> 24];
}

// The same tables with every entry bit-reversed: bit reversal is linear over
// XOR, so sobol_dim1_reversed(i) == reverse_bits(sobol_dim1(i)).
constexpr uint32_t reverse_bits_constexpr(uint32_t x) {
  uint32_t r = 0;
  for (int i = 0; i < 32; ++i) r |= ((x >> i) & 1u) << (31 - i);
  return r;
}
constexpr std::array<std::array<uint32_t, 256>, 4> make_dim1_reversed_bytes() {
  std::array<std::array<uint32_t, 256>, 4> t = make_dim1_bytes();
  for (auto& row : t)
    for (uint32_t& v : row) v = reverse_bits_constexpr(v);
  return t;
}
inline constexpr std::array<std::array<uint32_t, 256>, 4> kDim1ReversedBytes = make_dim1_reversed_bytes();
inline uint32_t sobol_dim1_reversed(uint32_t index) {
  return kDim1ReversedBytes[0][index & 0xffu] ^ kDim1ReversedBytes[1][(index >> 8) & 0xffu] ^
         kDim1ReversedBytes[2][(index >> 16) & 0xffu] ^ kDim1ReversedBytes[3][index >> 24];
}

// A cheap 32-bit finaliser (for deriving further seeds from a hash).
inline uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// 0.32 fixed point -> float in [0, 1): the top 24 bits, so never exactly 1.
inline float to_unit_float(uint32_t x) { return float(x >> 8) * 0x1p-24f; }

inline uint32_t hash32(uint64_t a, uint64_t b) {
  return static_cast<uint32_t>(mix64(a ^ mix64(b + 0x9e3779b97f4a7c15ULL)) >> 32);
}

}  // namespace sobol

// Seed of one pixel: hash(pixel, seed). Shared by both samplers.
inline uint64_t pixel_seed(int x, int y, uint64_t seed) {
  const uint64_t p = (uint64_t(uint32_t(y)) << 32) | uint64_t(uint32_t(x));
  return mix64(mix64(p) ^ mix64(seed + 0x632be59bd9b4e019ULL));
}

// Error batches (render/film.h): sample index s of a pixel is sample
// j = s / 2 of batch b = s % 2, and each batch has its own seed, so the two
// batches are independent randomisations of the same point set.
inline constexpr int kErrorBatches = 2;
inline uint64_t batch_seed(uint64_t seed, uint32_t batch) { return 2 * seed + batch; }

class SobolSampler {
 public:
  explicit SobolSampler(uint64_t seed = 0) : seed_(seed) {}

  void start_pixel_sample(int x, int y, uint32_t sample_index) {
    pixel_ = pixel_seed(x, y, seed_);
    index_ = sample_index;
    reversed_index_ = sobol::reverse_bits(sample_index);
    slot_ = 0;
  }
  // Continue a pixel sample at a given slot (tests, or skipping ahead).
  void set_slot(uint32_t slot) { slot_ = slot; }
  uint32_t slot() const { return slot_; }

  // Both are O(1) per dimension, no tables but the 4 KB of constexpr ones,
  // no heap. The values are
  //   1D: scramble(sobol_dim0(i), h),  2D: (scramble(sobol_dim0(i), sx), scramble(sobol_dim1(i), sy))
  // with scramble = reverse o permutation o reverse and i the shuffled index;
  // the reversals that cancel are skipped (sobol_dim0 is itself a reversal,
  // dimension 1 is read from the bit-reversed table, the index's reversal is
  // kept from start_pixel_sample), which gives the same bits with half the
  // reversals (SamplerTest checks the identity).
  [[gnu::always_inline]] float get_1d() {
    const uint64_t h = mix64(pixel_ ^ (uint64_t(slot_++) * 0x9e3779b97f4a7c15ULL));
    const uint32_t i = shuffled_index(h);
    return sobol::to_unit_float(sobol::reverse_bits(sobol::laine_karras_permutation(i, uint32_t(h))));
  }

  [[gnu::always_inline]] Vec2 get_2d() {
    const uint64_t h = mix64(pixel_ ^ (uint64_t(slot_++) * 0x9e3779b97f4a7c15ULL));
    const uint32_t i = shuffled_index(h);
    const uint32_t sx = uint32_t(h), sy = sobol::mix32(uint32_t(h) ^ uint32_t(h >> 32));
    return {sobol::to_unit_float(sobol::reverse_bits(sobol::laine_karras_permutation(i, sx))),
            sobol::to_unit_float(
                sobol::reverse_bits(sobol::laine_karras_permutation(sobol::sobol_dim1_reversed(i), sy)))};
  }

 private:
  // Padding: every slot sees the sample indices in its own order. The
  // permutation is itself a nested uniform scramble of the index digits, so
  // the first 2^k samples of a slot are an aligned block of 2^k Sobol points:
  // still a (0, k, 2)-net, hence stratified, whatever the slot.
  //   = nested_uniform_scramble(index_, seed), with reverse_bits(index_) cached.
  uint32_t shuffled_index(uint64_t h) const {
    return sobol::reverse_bits(sobol::laine_karras_permutation(reversed_index_, uint32_t(h >> 32) ^ 0x5bd1e995u));
  }

  uint64_t seed_ = 0;
  uint64_t pixel_ = 0;
  uint32_t index_ = 0;
  uint32_t reversed_index_ = 0;
  uint32_t slot_ = 0;
};

class IndependentSampler {
 public:
  explicit IndependentSampler(uint64_t seed = 0) : seed_(seed) {}

  // One PCG32 stream per (pixel, sample index): slot k is the k-th number
  // drawn (a 2D request draws two), so the same (pixel, index, slot, seed)
  // always gives the same value.
  void start_pixel_sample(int x, int y, uint32_t sample_index) {
    const uint64_t p = pixel_seed(x, y, seed_);
    rng_.seed(mix64(p + sample_index), p | 1u);
    slot_ = 0;
  }
  uint32_t slot() const { return slot_; }

  float get_1d() {
    ++slot_;
    return rng_.next_float();
  }
  Vec2 get_2d() {
    ++slot_;
    const float a = rng_.next_float();
    return {a, rng_.next_float()};
  }

 private:
  uint64_t seed_ = 0;
  Pcg32 rng_;
  uint32_t slot_ = 0;
};

}  // namespace odraz::render
