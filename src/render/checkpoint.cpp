// render/checkpoint.cpp: see checkpoint.h.
#include "render/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "common/error.h"
#include "scene/gltf_loader.h"

namespace odraz::render {

namespace {
constexpr char kMagic[8] = {'O', 'D', 'R', 'A', 'Z', 'C', 'K', 'P'};
constexpr uint32_t kVersion = 1;
}  // namespace

std::string settings_key(const RenderSettings& s, const std::string& scene_fingerprint) {
  std::ostringstream k;
  k << "scene=" << scene_fingerprint << "\n"
    << "size=" << s.width << "x" << s.height << "\n"
    << "integrator=" << to_string(s.integrator) << "\n"
    << "sampler=" << to_string(s.sampler) << "\n"
    << "filter=" << to_string(s.filter) << "\n"
    << "max_depth=" << s.max_depth << "\n"
    << "rr_depth=" << s.rr_depth << "\n"
    << "camera=" << s.camera << "\n"
    << "default_light=" << (s.default_light ? 1 : 0) << "\n"
    << "texture_filtering=" << (s.texture_filtering ? 1 : 0) << "\n"
    << "spectral=" << (s.spectral ? 1 : 0) << "\n"
    << "aovs=";
  for (size_t i = 0; i < s.aovs.size(); ++i) k << (i ? "," : "") << to_string(s.aovs[i]);
  k << "\n";
  return k.str();
}

std::string file_hash(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return std::to_string(fnv1a(bytes.data(), bytes.size()));
}

std::string scene_fingerprint(const std::string& source_hash, const scene::Scene& scene, int scene_index,
                              scene::LightUnits light_units) {
  std::string fp = source_hash + " scene " + std::to_string(scene_index) + " units " + scene::to_string(light_units) +
                   " variant " + std::to_string(scene.variant) + " content " + std::to_string(scene.content_hash());
  const scene::Environment& e = scene.environment;
  fp += " env " + std::to_string(int(e.type)) + " " + e.map_path + " " + std::to_string(e.scale) + " " +
        std::to_string(e.rotation_deg) + " " + std::to_string(e.radiance.x) + "," + std::to_string(e.radiance.y) +
        "," + std::to_string(e.radiance.z);
  if (e.type == scene::Environment::Type::Map) fp += " map " + file_hash(e.map_path);
  for (const scene::Material& m : scene.materials) {
    const auto it = m.lobe_params.find("file");
    if (m.lobe == "measured" && it != m.lobe_params.end()) fp += " measured " + file_hash(it->second.text);
  }
  return fp;
}

std::string checkpoint_key(const RenderSettings& s, const std::string& scene_fingerprint) {
  return settings_key(s, scene_fingerprint) + "seed=" + std::to_string(s.seed) + "\n" +
         "sample_offset=" + std::to_string(s.sample_offset) + "\n";
}

// The Film's private arrays, in file order.
struct FilmIo {
  template <class F>
  static void arrays(Film& f, F&& visit) {
    visit(f.sum_.data(), f.sum_.size() * sizeof(DVec3));
    visit(f.sum2_.data(), f.sum2_.size() * sizeof(DVec3));
    visit(f.sum_odd_.data(), f.sum_odd_.size() * sizeof(DVec3));  // batch 1 of the error estimate (film.h)
    visit(f.count_.data(), f.count_.size() * sizeof(uint32_t));
    if (f.has_aovs()) {
      visit(f.albedo_.data(), f.albedo_.size() * sizeof(DVec3));
      visit(f.normal_.data(), f.normal_.size() * sizeof(DVec3));
      visit(f.depth_.data(), f.depth_.size() * sizeof(double));
    }
  }
};

void write_checkpoint(const std::string& path, const std::string& key, const Film& film, int samples) {
  std::string buf(kMagic, sizeof kMagic);
  auto put = [&](const void* p, size_t n) { buf.append(static_cast<const char*>(p), n); };
  const uint32_t key_len = uint32_t(key.size());
  const int32_t w = film.width(), h = film.height(), n = samples;
  const uint8_t aovs = film.has_aovs() ? 1 : 0;
  put(&kVersion, 4);
  put(&key_len, 4);
  put(key.data(), key.size());
  put(&w, 4);
  put(&h, 4);
  put(&aovs, 1);
  put(&n, 4);
  FilmIo::arrays(const_cast<Film&>(film), put);  // read only
  const uint64_t hash = fnv1a(buf.data(), buf.size());
  put(&hash, 8);

  // Atomic replacement: write + fsync a temporary in the same folder, rename.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  auto fail = [&](const char* what, int err) {
    ::unlink(tmp.c_str());
    throw RuntimeError(path + ": cannot write the checkpoint: " + what + ": " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) fail("open", errno);
  size_t off = 0;
  while (off < buf.size()) {
    const ssize_t k = ::write(fd, buf.data() + off, buf.size() - off);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      const int e = k < 0 ? errno : ENOSPC;
      ::close(fd);
      fail("write", e);
    }
    off += size_t(k);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    fail("fsync", e);
  }
  if (::close(fd) != 0) fail("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("rename", errno);
}

Checkpoint read_checkpoint(const std::string& path, const std::string& expected_key) {
  auto bad = [&](const std::string& why) -> InputError { return InputError(path + ": cannot resume: " + why); };
  std::ifstream f(path, std::ios::binary);
  if (!f) throw bad("no checkpoint file (render with --checkpoint SECONDS first)");
  const std::string buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  size_t pos = 0;
  auto get = [&](void* p, size_t n) {
    if (buf.size() < 8 || n > buf.size() - 8 - pos) throw bad("the checkpoint is truncated");
    std::memcpy(p, buf.data() + pos, n);
    pos += n;
  };
  char magic[8];
  get(magic, 8);
  if (std::memcmp(magic, kMagic, 8) != 0) throw bad("not an odraz checkpoint");
  uint64_t stored_hash = 0;
  std::memcpy(&stored_hash, buf.data() + buf.size() - 8, 8);
  if (fnv1a(buf.data(), buf.size() - 8) != stored_hash) throw bad("the checkpoint is corrupt (hash mismatch)");
  uint32_t version = 0, key_len = 0;
  get(&version, 4);
  if (version != kVersion) throw bad("checkpoint version " + std::to_string(version) + " is not supported");
  get(&key_len, 4);
  if (key_len > buf.size()) throw bad("the checkpoint is truncated");
  Checkpoint ck;
  ck.key.resize(key_len);
  get(ck.key.data(), key_len);
  if (ck.key != expected_key) {
    // Name the first setting that differs.
    std::istringstream a(ck.key), b(expected_key);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      if (la != lb) throw bad("it was made for another render: " + la + ", now " + lb);
    throw bad("it was made for another render");
  }
  int32_t w = 0, h = 0, n = 0;
  uint8_t aovs = 0;
  get(&w, 4);
  get(&h, 4);
  get(&aovs, 1);
  get(&n, 4);
  // Guard: sizes are checked against the key's (already equal) and the file
  // length before the film is allocated.
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536 || n < 0) throw bad("the checkpoint header is invalid");
  const size_t px = size_t(w) * size_t(h);
  const size_t need = px * (3 * sizeof(DVec3) + sizeof(uint32_t) + (aovs ? 2 * sizeof(DVec3) + sizeof(double) : 0));
  if (buf.size() - 8 - pos != need) throw bad("the checkpoint's size does not match its header");
  ck.samples = n;
  ck.film = Film(w, h, aovs != 0);
  FilmIo::arrays(ck.film, get);
  return ck;
}

}  // namespace odraz::render
