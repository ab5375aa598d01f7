// image/image_io.cpp: EXR/PNG writing (atomic) and image reading through
// OpenImageIO.
//
// Writes: OpenImageIO encodes the file into memory (an IOVecOutput proxy);
// this code then writes the bytes itself with POSIX write(), so that every
// I/O error is seen with its errno (OIIO's PNG writer, for one, silently
// truncates a file when the disk fills). The bytes go to
// "<path>.tmp-<pid>-<random hex>" in the same directory (created with
// O_CREAT | O_EXCL, so an existing file or directory of that name is never
// touched: another name is tried), are fsync'ed, and the temporary file is
// then renamed over `path` (std::filesystem::rename: atomic within a file
// system on POSIX). On any failure the temporary file is removed and
// odraz::RuntimeError names the path and the reason; the previous file at
// `path`, if any, is untouched. The cost is one encoded copy of the file in
// memory (compressed, so usually smaller than the pixels).
//
// EXR compression: ZIP (lossless, per 16 scanlines), good on both smooth and
// noisy float data and readable everywhere.

#include "image/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>

#include "common/error.h"

namespace odraz::image {
namespace {

namespace fs = std::filesystem;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

std::string errno_text(int e) { return std::strerror(e); }

// Removes a file, ignoring errors (used on failure paths only).
void remove_quietly(const std::string& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

// Creates a fresh, empty temporary file beside `path`; returns its name and
// an open descriptor. Throws RuntimeError naming `path` and the reason when
// that is impossible.
std::string create_temp_beside(const std::string& path, int* fd_out) {
  const fs::path target(path);
  if (target.filename().empty())
    throw RuntimeError(path + ": cannot write: the path names a directory, not a file");
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st))
    throw RuntimeError(path + ": cannot write: no such directory '" + dir.string() + "'");
  if (!fs::is_directory(st))
    throw RuntimeError(path + ": cannot write: '" + dir.string() + "' is not a directory");
  if (fs::is_directory(fs::status(target, ec)))
    throw RuntimeError(path + ": cannot write: a directory of that name exists");

  std::random_device rd;
  std::mt19937_64 rng((uint64_t(rd()) << 32) ^ rd() ^ uint64_t(::getpid()));
  int last_errno = 0;
  for (int attempt = 0; attempt < 16; ++attempt) {
    std::ostringstream name;
    name << path << ".tmp-" << ::getpid() << "-" << std::hex << (rng() & 0xffffffffffffull);
    const std::string tmp = name.str();
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      *fd_out = fd;
      return tmp;
    }
    last_errno = errno;
    if (last_errno != EEXIST) break;  // Guard: a name collision just tries another name
  }
  throw RuntimeError(path + ": cannot create a temporary file in '" + dir.string() +
                     "': " + errno_text(last_errno));
}

// Writes all of `bytes` to fd; returns "" or the reason of the failure.
std::string write_all(int fd, const std::vector<unsigned char>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno_text(errno);
    }
    if (n == 0) return "the device accepted no more data";
    done += size_t(n);
  }
  return {};
}

// The encoded file `bytes` to a fresh temporary file, then renamed over path.
void write_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  int fd = -1;
  const std::string tmp = create_temp_beside(path, &fd);
  std::string reason = write_all(fd, bytes);
  // Flush to the device so that a crash after the rename never exposes a file
  // whose data did not make it (and so that a late ENOSPC shows here).
  if (reason.empty() && ::fsync(fd) != 0) reason = "cannot flush the temporary file: " + errno_text(errno);
  if (::close(fd) != 0 && reason.empty()) reason = "cannot close the temporary file: " + errno_text(errno);
  if (reason.empty()) {
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) reason = "cannot rename the temporary file into place: " + ec.message();
  }
  if (!reason.empty()) {
    remove_quietly(tmp);
    throw RuntimeError(path + ": write failed: " + reason);
  }
}

// The reason an OIIO object failed, never empty.
template <class T>
std::string oiio_reason(T& obj, const char* fallback) {
  std::string e = obj.geterror();
  if (e.empty()) e = OIIO::geterror();
  return e.empty() ? std::string(fallback) : e;
}

// Encodes an image in `format` ("openexr", "png") into memory. Throws
// RuntimeError naming `path` when OpenImageIO fails.
std::vector<unsigned char> encode(const std::string& path, const char* format, const ImageSpec& spec,
                                  TypeDesc data_type, const void* data) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  std::unique_ptr<ImageOutput> out = ImageOutput::create(format);
  std::string reason;
  if (!out)
    reason = std::string("OpenImageIO has no ") + format + " writer: " + OIIO::geterror();
  else if (!out->supports("ioproxy") || !out->set_ioproxy(&proxy))
    reason = std::string("OpenImageIO's ") + format + " writer cannot write to memory";
  else if (!out->open(path, spec))
    reason = oiio_reason(*out, "cannot start the file");
  else if (!out->write_image(data_type, data)) {
    reason = oiio_reason(*out, "cannot encode the pixels");
    out->close();
  } else if (!out->close())
    reason = oiio_reason(*out, "cannot finish the file");
  if (!reason.empty()) throw RuntimeError(path + ": write failed: " + reason);
  return bytes;
}

void check_image(const std::string& path, const FloatImage& img) {
  if (img.width <= 0 || img.height <= 0 || img.channels() <= 0)
    throw RuntimeError(path + ": cannot write an empty image (" + std::to_string(img.width) + " x " +
                       std::to_string(img.height) + " x " + std::to_string(img.channels()) + ")");
  const size_t expected = size_t(img.width) * size_t(img.height) * size_t(img.channels());
  if (img.pixels.size() != expected)
    throw RuntimeError(path + ": image holds " + std::to_string(img.pixels.size()) + " values, expected " +
                       std::to_string(expected) + " (" + std::to_string(img.width) + " x " +
                       std::to_string(img.height) + " x " + std::to_string(img.channels()) + ")");
}

}  // namespace

void write_exr(const std::string& path, const FloatImage& img, const Attributes& attrs, PixelType type) {
  check_image(path, img);
  std::set<std::string> seen;
  for (const std::string& c : img.channel_names)
    if (c.empty() || !seen.insert(c).second)
      throw RuntimeError(path + ": channel names must be unique and non-empty (got '" + c + "')");

  // Guard: EXR viewers and our own reader refuse NaN/Inf, and half overflows
  // to Inf above 65504. Non-finite values are written as 0 (NaN) or the
  // largest finite value of the pixel type (+-Inf), large ones are clamped to
  // the half range, and the number of non-finite values replaced is recorded
  // as the attribute "odraz:nonFiniteValues" (only when non-zero).
  const float limit = type == PixelType::Half ? 65504.0f : std::numeric_limits<float>::max();
  std::vector<float> data = img.pixels;
  int non_finite = 0;
  for (float& v : data) {
    if (std::isnan(v)) {
      v = 0.0f;
      ++non_finite;
    } else {
      if (std::isinf(v)) ++non_finite;
      v = std::clamp(v, -limit, limit);
    }
  }

  ImageSpec spec(img.width, img.height, img.channels(), type == PixelType::Half ? TypeDesc::HALF : TypeDesc::FLOAT);
  spec.channelnames = img.channel_names;
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  for (int c = 0; c < img.channels(); ++c) {
    if (img.channel_names[size_t(c)] == "A") spec.alpha_channel = c;
    if (img.channel_names[size_t(c)] == "Z") spec.z_channel = c;
  }
  spec.attribute("compression", "zip");
  for (const auto& [key, value] : attrs) {
    if (const int* i = std::get_if<int>(&value))
      spec.attribute(key, *i);
    else if (const float* f = std::get_if<float>(&value))
      spec.attribute(key, *f);
    else if (const Matrix44* m = std::get_if<Matrix44>(&value))
      spec.attribute(key, OIIO::TypeMatrix44, m->m.data());
    else if (const Chromaticities* c = std::get_if<Chromaticities>(&value))
      spec.attribute(key, TypeDesc(TypeDesc::FLOAT, 8), c->xy.data());
    else
      spec.attribute(key, std::get<std::string>(value));
  }
  if (non_finite > 0) spec.attribute("odraz:nonFiniteValues", non_finite);
  write_atomically(path, encode(path, "openexr", spec, TypeDesc::FLOAT, data.data()));
}

FloatImage read_image(const std::string& path, Attributes* attrs) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": cannot read image: no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot read image: it is a directory");

  std::unique_ptr<ImageInput> in = ImageInput::open(path);
  if (!in) {
    std::string e = OIIO::geterror();
    throw InputError(path + ": cannot read image: " + (e.empty() ? "unknown format or corrupt file" : e));
  }
  const ImageSpec& spec = in->spec();
  FloatImage img;
  img.width = spec.width;
  img.height = spec.height;
  const int nch = spec.nchannels;
  // Guard: a header claiming an empty or absurd size is refused before allocating.
  if (img.width <= 0 || img.height <= 0 || nch <= 0 || spec.depth > 1 ||
      double(img.width) * img.height * nch > double(1u << 31)) {
    in->close();
    throw InputError(path + ": unsupported image size " + std::to_string(spec.width) + " x " +
                     std::to_string(spec.height) + " x " + std::to_string(nch) + " channels");
  }
  img.channel_names.resize(size_t(nch));
  for (int c = 0; c < nch; ++c) {
    std::string name = c < int(spec.channelnames.size()) ? spec.channelnames[size_t(c)] : std::string();
    if (name.empty()) name = "channel" + std::to_string(c);
    img.channel_names[size_t(c)] = name;
  }
  img.pixels.assign(size_t(img.width) * size_t(img.height) * size_t(nch), 0.0f);
  // Whole image (pixel data window only; a data window offset is ignored).
  if (!in->read_image(0, 0, 0, nch, TypeDesc::FLOAT, img.pixels.data())) {
    std::string e = oiio_reason(*in, "cannot decode the pixels");
    in->close();
    throw InputError(path + ": corrupt or truncated image: " + e);
  }
  // OIIO can report deferred decode errors without failing the call.
  if (in->has_error()) {
    std::string e = in->geterror();
    in->close();
    throw InputError(path + ": corrupt or truncated image: " + e);
  }

  // Environment maps and textures must be finite: name the first bad value.
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const float v = img.pixels[i];
    if (!std::isfinite(v)) {
      const size_t pixel = i / size_t(nch);
      const int x = int(pixel % size_t(img.width)), y = int(pixel / size_t(img.width));
      in->close();
      throw InputError(path + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                       img.channel_names[i % size_t(nch)] + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                       " (images must hold finite values)");
    }
  }

  if (attrs) {
    attrs->clear();
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
      const std::string name = p.name().string();
      const TypeDesc t = p.type();
      if (t == TypeDesc::INT)
        (*attrs)[name] = p.get_int();
      else if (t == TypeDesc::FLOAT)
        (*attrs)[name] = p.get_float();
      else if (t == TypeDesc::STRING)
        (*attrs)[name] = p.get_string();
      else if (t == OIIO::TypeMatrix44) {
        Matrix44 m;
        std::memcpy(m.m.data(), p.data(), sizeof m.m);
        (*attrs)[name] = m;
      } else if (t == TypeDesc(TypeDesc::FLOAT, 8) && name == "chromaticities") {
        Chromaticities c;
        std::memcpy(c.xy.data(), p.data(), sizeof c.xy);
        (*attrs)[name] = c;
      } else
        (*attrs)[name] = p.get_string(1024);  // other types (matrices, vectors...) as text
    }
  }
  in->close();
  return img;
}

namespace {

// sRGB encoding of a linear value in [0, 1] (IEC 61966-2-1).
float srgb_encode(float v) {
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

uint8_t preview_byte(float linear, float exposure) {
  // Exposure in stops, then the simplest tone map: clamp to [0, 1].
  float v = linear * std::exp2(exposure);
  if (!(v > 0.0f)) v = 0.0f;  // Guard: NaN and negatives show as black
  v = std::min(v, 1.0f);
  return uint8_t(std::lround(255.0f * srgb_encode(v)));
}

void write_png_preview(const std::string& path, const FloatImage& img, float exposure) {
  check_image(path, img);
  // Guard: a non-finite exposure would make every pixel NaN: use 0 stops.
  if (!std::isfinite(exposure)) exposure = 0.0f;
  const int nch = img.channels();
  const size_t n = size_t(img.width) * size_t(img.height);
  std::vector<uint8_t> bytes(n * 3);
  for (size_t i = 0; i < n; ++i) {
    const float* px = &img.pixels[i * size_t(nch)];
    for (int c = 0; c < 3; ++c) {
      // One channel: grey; two: R, G and B = 0; three or more: the first three.
      const float v = nch == 1 ? px[0] : (c < nch ? px[c] : 0.0f);
      bytes[i * 3 + size_t(c)] = preview_byte(v, exposure);
    }
  }
  ImageSpec spec(img.width, img.height, 3, TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  write_atomically(path, encode(path, "png", spec, TypeDesc::UINT8, bytes.data()));
}

}  // namespace odraz::image
