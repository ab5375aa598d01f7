// image/image_io.h: reading and writing images (the only code that knows
// OpenImageIO).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <array>
#include <variant>
#include <vector>

namespace odraz::image {

// A float image, row-major, top row first, interleaved channels.
struct FloatImage {
  int width = 0, height = 0;
  std::vector<std::string> channel_names;  // e.g. R G B, or R G B albedo.R ...
  std::vector<float> pixels;               // width * height * channels
  int channels() const { return int(channel_names.size()); }
};

// A 4x4 matrix as OpenEXR stores it (m44f, Imath's convention: row vectors,
// p' = p M, the translation in m[12..14]).
struct Matrix44 {
  std::array<float, 16> m{};
  bool operator==(const Matrix44&) const = default;
};
// CIE 1931 xy of the red, green and blue primaries and the white point, in
// that order (OpenEXR's standard "chromaticities" attribute).
struct Chromaticities {
  std::array<float, 8> xy{};
  bool operator==(const Chromaticities&) const = default;
};
// The primaries and D65 white of Rec.709 / linear sRGB, odraz's RGB space.
inline constexpr Chromaticities kRec709{{0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}};

using Attribute = std::variant<int, float, std::string, Matrix44, Chromaticities>;
using Attributes = std::map<std::string, Attribute>;

enum class PixelType { Float, Half };

// Writes an EXR atomically: to a temporary file in the same folder
// ("<path>.tmp-<pid>-<random>"), then rename. On failure throws
// odraz::RuntimeError naming the path and the reason (no such directory,
// permission denied, disk full...), removes the temporary file and leaves any
// previous file at `path` untouched. ZIP compression. Each attribute becomes
// EXR metadata under its key as given (e.g. "odraz:spp"). Guard: NaN values are
// written as 0, +-Inf and (for Half) values beyond +-65504 are clamped to the
// type's largest finite value; when any value was non-finite the attribute
// "odraz:nonFiniteValues" (int) counts them. Channel names must be unique.
void write_exr(const std::string& path, const FloatImage& img, const Attributes& attrs,
               PixelType type = PixelType::Float);

// Reads any image OpenImageIO can (EXR, HDR, PNG...), first subimage, as
// float: EXR/HDR values as stored (linear), 8/16-bit formats normalised to
// [0, 1] with NO colour decoding (a PNG's values stay sRGB-encoded). Channel
// names as OpenImageIO reports them (for EXR it may reorder: R G B A first).
// With `attrs`, every metadata entry: int, float, string, m44f and
// chromaticities as such, other types as their text. Throws odraz::InputError naming the file when it is
// missing, unreadable, corrupt, truncated or holds NaN/Inf (naming the pixel
// and channel).
FloatImage read_image(const std::string& path, Attributes* attrs = nullptr);

// Tone-mapped 8-bit sRGB PNG of the first three channels (one channel: grey;
// two: B = 0), written atomically like write_exr: value * 2^exposure, then
// clamp to [0, 1] (NaN and negatives -> 0), then the sRGB transfer function,
// rounded to the nearest byte.
void write_png_preview(const std::string& path, const FloatImage& img, float exposure = 0.0f);

// The byte write_png_preview stores for one linear channel value.
uint8_t preview_byte(float linear, float exposure = 0.0f);

}  // namespace odraz::image
