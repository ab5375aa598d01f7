// odraz/lobes/lafortune.h: the generalised cosine lobes of Lafortune, Foo,
// Torrance & Greenberg (1997), "Non-linear approximation of reflectance
// functions".
//
//   f(u, v) = rho_d / pi + sum_k rho_k [Cx,k ux vx + Cy,k uy vy + Cz,k uz vz]^(n_k)
//
// u = wo, v = wi, local frame; a negative bracket contributes 0. Each lobe
// has scalar coefficients Cx, Cy, Cz, an exponent n and a Spectrum weight rho.
// The bracket is evaluated as Cx (ux vx) + Cy (uy vy) + Cz (uz vz): the
// products ux vx commute exactly in float, so f(u, v) == f(v, u) bit for bit
// (reciprocal by construction). Flipping both z leaves it unchanged.
//
// For a fixed u the bracket is a . v with the axis a = (Cx ux, Cy uy, Cz uz),
// i.e. |a| cos(beta), beta the angle between v and a: every lobe is exactly a
// cosine-power lobe |a|^n cos^n(beta) about a / |a|, whatever the C (not only
// when |Cx| = |Cy|). So:
//   - sampling picks lobe k (or the diffuse term) with probability
//     proportional to its unclipped albedo avg(rho_k) |a_k|^n 2 pi / (n + 2)
//     (avg(rho_d) for the diffuse term), then draws v from the cosine-power
//     density (n+1)/(2 pi) cos^n(beta) about a_k / |a_k| (rejected below the
//     horizon) or the cosine hemisphere. The pdf is the mixture; the
//     probabilities depend on wo only, so sample() and pdf() agree exactly.
//   - albedo(wo) is exact: rho_d + sum_k rho_k |a_k|^n 2 pi / (n+2) A(a_k.z / |a_k|, n)
//     with A the clipped cosine-lobe albedo of odraz/lobes/modified_phong.h.
//
// Named configurations (unit-magnitude C; the 2 pi / (n + 2) normalisation
// that makes a lobe's albedo at normal incidence equal `albedo` is folded
// into rho analytically: rho = albedo (n + 2) / (2 pi)):
//   generalized_cosine: Cx = Cy = -1, Cz = 1, the modified Phong lobe
//     (a = mirror(u)): identical to ModifiedPhong's glossy term.
//   retroreflective:    Cx = Cy = Cz = 1 (a = u): peaks at v = u, the
//     back-scattering of the full moon / road signs.
//   off_specular(cz):   Cx = Cy = -1, Cz = cz in (0, 1): |Cx| > Cz tilts a
//     towards grazing and |a| grows from cz at normal incidence to 1 at
//     grazing, the increasing off-specular peak of rough dielectrics.
//     (Lafortune et al.'s condition is -Cx = -Cy > Cz.)
//
// Guard (large exponents): for a bracket b <= 1, b^n is pow() and underflows
// cleanly; for b > 1 (|C| > 1) it is exp(min(n log b, kMaxLogValue)), so
// e.g. C = 1.01 with n = 1e6 saturates at e^60 instead of overflowing. The
// named configurations never reach it (|a| <= 1).
#pragma once

#include <array>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/lobes/modified_phong.h"  // odraz::cosine_power

namespace odraz {

struct LafortuneLobe {
  float cx = -1.0f, cy = -1.0f, cz = 1.0f;  // scalar coefficients
  float n = 20.0f;                          // exponent >= 0
  Spectrum rho{0.0f};                       // weight (not an albedo: see the named constructors)
};

struct Lafortune {
  static constexpr std::string_view name = "lafortune";
  // A fixed capacity keeps the lobe a small trivially copyable value type
  // (about 100 bytes); fits in the literature rarely use more than 3 lobes.
  static constexpr int kMaxLobes = 4;
  static constexpr float kMaxLogValue = 60.0f;  // b^n <= e^60 = 1.1e26

  Spectrum rho_d{0.0f};
  std::array<LafortuneLobe, kMaxLobes> lobes{};
  int count = 0;

  static constexpr std::string_view summary =
      "sums of generalised cosine lobes (Lafortune et al. 1997): cosine, retroreflective, off-specular or custom";
  static Lafortune from_params(ParamReader& p);

  // Adds a lobe; false (and no change) when all kMaxLobes are in use.
  bool add(const LafortuneLobe& lobe) {
    if (count < 0 || count >= kMaxLobes) return false;
    lobes[count++] = lobe;
    return true;
  }

  // ---- named lobes: `albedo` is the lobe's albedo at normal incidence ----
  static float normalization(float n) { return (cosine_power::sanitize_exponent(n) + 2.0f) * kInv2Pi; }
  static LafortuneLobe generalized_cosine_lobe(Spectrum albedo, float n) {
    return {-1.0f, -1.0f, 1.0f, n, albedo * normalization(n)};
  }
  static LafortuneLobe retroreflective_lobe(Spectrum albedo, float n) {
    return {1.0f, 1.0f, 1.0f, n, albedo * normalization(n)};
  }
  // cz in (0, 1): smaller cz moves the peak further towards grazing. The
  // albedo at normal incidence is albedo * cz^n, rising towards grazing.
  static LafortuneLobe off_specular_lobe(Spectrum albedo, float n, float cz) {
    return {-1.0f, -1.0f, cz, n, albedo * normalization(n)};
  }

  static Lafortune with_lobe(Spectrum rho_d, const LafortuneLobe& lobe) {
    Lafortune l;
    l.rho_d = rho_d;
    l.add(lobe);
    return l;
  }
  static Lafortune generalized_cosine(Spectrum rho_d, Spectrum rho_s, float n) {
    return with_lobe(rho_d, generalized_cosine_lobe(rho_s, n));
  }
  static Lafortune retroreflective(Spectrum rho_d, Spectrum rho_s, float n) {
    return with_lobe(rho_d, retroreflective_lobe(rho_s, n));
  }
  static Lafortune off_specular(Spectrum rho_d, Spectrum rho_s, float n, float cz) {
    return with_lobe(rho_d, off_specular_lobe(rho_s, n, cz));
  }

  // Ranges only. Energy conservation is not implied by any simple condition
  // on general C; for the named lobes (|a| <= 1) rho_d + sum of the lobes'
  // `albedo` <= 1 suffices (test_lafortune.cpp measures it).
  static std::optional<std::string> validate(const Lafortune& l) {
    char buf[160];
    if (l.count < 0 || l.count > kMaxLobes) {
      std::snprintf(buf, sizeof buf, "lafortune: lobe count %d outside [0, %d]", l.count, kMaxLobes);
      return std::string(buf);
    }
    for (int c = 0; c < 3; ++c)
      if (!(l.rho_d[c] >= 0.0f) || !(l.rho_d[c] <= 1.0f))
        return std::string("lafortune: rho_d must be in [0, 1] in every channel");
    for (int k = 0; k < l.count; ++k) {
      const LafortuneLobe& b = l.lobes[k];
      if (!std::isfinite(b.cx) || !std::isfinite(b.cy) || !std::isfinite(b.cz)) {
        std::snprintf(buf, sizeof buf, "lafortune: lobe %d has a non-finite coefficient", k);
        return std::string(buf);
      }
      if (!(b.n >= 0.0f) || !std::isfinite(b.n)) {
        std::snprintf(buf, sizeof buf, "lafortune: lobe %d exponent n = %g must be finite and >= 0", k, b.n);
        return std::string(buf);
      }
      for (int c = 0; c < 3; ++c)
        if (!(b.rho[c] >= 0.0f) || !std::isfinite(b.rho[c])) {
          std::snprintf(buf, sizeof buf, "lafortune: lobe %d weight must be finite and >= 0", k);
          return std::string(buf);
        }
    }
    return std::nullopt;
  }
  std::string check() const { return validate(*this).value_or(std::string()); }

  int lobe_count() const { return std::clamp(count, 0, kMaxLobes); }  // Guard: a corrupt count

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (!is_black(rho_d)) f |= BsdfFlags::DiffuseReflection;
    for (int k = 0; k < lobe_count(); ++k)
      if (!is_black(lobes[k].rho)) f |= BsdfFlags::GlossyReflection;
    return f;
  }

  // The bracket Cx ux vx + Cy uy vy + Cz uz vz, symmetric in u and v.
  static float bracket(const LafortuneLobe& b, Vec3 u, Vec3 v) {
    return b.cx * (u.x * v.x) + b.cy * (u.y * v.y) + b.cz * (u.z * v.z);
  }
  // b^n with the overflow cap described above; Guard: b <= 0 (or NaN) is 0.
  static float power(float b, float n) {
    if (!(b > 0.0f)) return 0.0f;
    if (b <= 1.0f) return std::pow(b, n);
    return std::exp(std::min(n * std::log(b), kMaxLogValue));
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return Spectrum(0.0f);
    Spectrum f = rho_d * kInvPi;
    for (int k = 0; k < lobe_count(); ++k) {
      const LafortuneLobe& b = lobes[k];
      f += b.rho * power(bracket(b, wo, wi), cosine_power::sanitize_exponent(b.n));
    }
    // Guard: absurd weights (rho ~ 1e38) must not overflow to Inf.
    return glm::min(f, Spectrum(kFloatMax));
  }

  // The axis a_k for wo, and the mixture over {lobes, diffuse}.
  static Vec3 axis(const LafortuneLobe& b, Vec3 wo) { return {b.cx * wo.x, b.cy * wo.y, b.cz * wo.z}; }

  struct Mixture {
    std::array<float, kMaxLobes> p{};  // probability of each lobe
    std::array<Vec3, kMaxLobes> dir{};  // its unit axis
    float p_diffuse = 0.0f;
  };
  // Weights in log space (|a|^n may be huge or tiny): log avg(rho) +
  // n log|a| + log(2 pi / (n + 2)), normalised after subtracting the max.
  Mixture mixture(Vec3 wo) const {
    Mixture m;
    constexpr float kNone = -std::numeric_limits<float>::infinity();
    std::array<float, kMaxLobes + 1> lw;
    lw.fill(kNone);
    const float d = average(rho_d);
    if (d > 0.0f) lw[kMaxLobes] = std::log(d);
    for (int k = 0; k < lobe_count(); ++k) {
      const LafortuneLobe& b = lobes[k];
      const Vec3 a = axis(b, wo);
      const float len = std::sqrt(glm::dot(a, a));
      const float w = average(b.rho);
      // Guard: a zero axis (e.g. Cz = 0 at normal incidence) or a black lobe is never chosen.
      if (!(len > 0.0f) || !std::isfinite(len) || !(w > 0.0f)) continue;
      const float n = cosine_power::sanitize_exponent(b.n);
      m.dir[k] = a / len;
      lw[k] = std::log(w) + std::min(n * std::log(len), kMaxLogValue) + std::log(2.0f * kPi / (n + 2.0f));
    }
    float mx = kNone;
    for (float v : lw) mx = std::max(mx, v);
    if (mx == kNone) return m;  // nothing to sample
    float total = 0.0f;
    std::array<float, kMaxLobes + 1> w{};
    for (int k = 0; k <= kMaxLobes; ++k) {
      w[k] = lw[k] == kNone ? 0.0f : std::exp(lw[k] - mx);
      total += w[k];
    }
    for (int k = 0; k < kMaxLobes; ++k) m.p[k] = w[k] / total;
    m.p_diffuse = w[kMaxLobes] / total;
    return m;
  }

  // Guard: wo in the tangent plane, or nothing to sample, gives the empty sample.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f) return {};
    const Mixture m = mixture(wo);
    Vec3 wi;
    BsdfFlags component = BsdfFlags::DiffuseReflection;
    float acc = 0.0f;
    int chosen = -1;
    for (int k = 0; k < lobe_count(); ++k) {
      acc += m.p[k];
      if (m.p[k] > 0.0f && uc < acc) {
        chosen = k;
        break;
      }
    }
    // Guard: rounding can leave uc past the last lobe's cumulative sum when
    // there is no diffuse term; the last lobe with p > 0 then takes it.
    if (chosen < 0 && !(m.p_diffuse > 0.0f))
      for (int k = 0; k < lobe_count(); ++k)
        if (m.p[k] > 0.0f) chosen = k;
    if (chosen >= 0) {
      wi = cosine_power::sample(m.dir[chosen], u, cosine_power::sanitize_exponent(lobes[chosen].n));
      component = BsdfFlags::GlossyReflection;
    } else {
      if (!(m.p_diffuse > 0.0f)) return {};  // Guard: nothing to sample at all
      wi = sample_cosine_hemisphere(u);
      if (wo.z < 0.0f) wi.z = -wi.z;
    }
    // Guard: lobe directions below the horizon are rejected (empty sample).
    if (!same_hemisphere(wo, wi)) return {};
    return make_sample(eval(wo, wi, mode), wi, pdf_of(m, wi), component);
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return 0.0f;
    return pdf_of(mixture(wo), wi);
  }

  // Exact albedo (see the header comment); the cap on |a|^n mirrors eval's.
  Spectrum albedo(Vec3 wo) const {
    const double l2 = double(wo.x) * wo.x + double(wo.y) * wo.y + double(wo.z) * wo.z;
    // Guard: a zero or non-finite direction is treated as normal incidence.
    const Vec3 u = l2 > 0.0 && std::isfinite(l2) ? Vec3(DVec3(wo) / std::sqrt(l2)) : Vec3(0.0f, 0.0f, 1.0f);
    const float side = u.z < 0.0f ? -1.0f : 1.0f;
    Spectrum a = rho_d;
    for (int k = 0; k < lobe_count(); ++k) {
      const LafortuneLobe& b = lobes[k];
      const DVec3 ax(b.cx * double(u.x), b.cy * double(u.y), b.cz * double(u.z));
      const double len = glm::length(ax);
      if (!(len > 0.0) || !std::isfinite(len)) continue;
      const double n = cosine_power::sanitize_exponent(b.n);
      const double scale = std::exp(std::min(n * std::log(len), double(kMaxLogValue))) * 2.0 * M_PI / (n + 2.0);
      const double clip = cosine_power::clipped_albedo(side * ax.z / len, n);
      a += b.rho * float(scale * clip);
    }
    return glm::min(a, Spectrum(kFloatMax));
  }

 private:
  float pdf_of(const Mixture& m, Vec3 wi) const {
    float p = m.p_diffuse * cosine_hemisphere_pdf(std::abs(wi.z));
    for (int k = 0; k < lobe_count(); ++k) {
      if (!(m.p[k] > 0.0f)) continue;
      p += m.p[k] * cosine_power::pdf(glm::dot(m.dir[k], wi), cosine_power::sanitize_exponent(lobes[k].n));
    }
    return p;
  }
};

static_assert(Lobe<Lafortune>);
static_assert(HasAnalyticAlbedo<Lafortune>);

// config cosine | retroreflective | off-specular (rho_s, n, cz) or custom
// (lobe_1 .. lobe_4 = cx,cy,cz,n,rho or cx,cy,cz,n,r,g,b), over rho_d.
inline Lafortune Lafortune::from_params(ParamReader& p) {
  const Spectrum rho_d = lobe_params::albedo(p, {"rho_d", 0.0f, 0.0f, 1.0f, "diffuse albedo"});
  const int config = p.get(param::Choice{"config", p.has("lobe_1") || p.has("lobe_2") ? "custom" : "cosine",
                                         "cosine|retroreflective|off-specular|custom", "the lobe configuration"});
  if (config == 3 || p.describing()) {
    Lafortune l;
    l.rho_d = rho_d;
    for (int i = 1; i <= kMaxLobes; ++i) {
      const std::string key = "lobe_" + std::to_string(i);
      const ParamValue* v = p.get(param::Numbers{key, "custom lobe: cx,cy,cz,n,rho or cx,cy,cz,n,r,g,b"});
      if (!v) continue;
      const auto& x = v->numbers;
      if (x.size() != 5 && x.size() != 7) p.fail(key, "expects cx,cy,cz,n,rho or cx,cy,cz,n,r,g,b");
      for (float f : x)
        if (!std::isfinite(f)) p.fail(key, "must be finite");
      const Spectrum rho = x.size() == 5 ? Spectrum(x[4]) : Spectrum(x[4], x[5], x[6]);
      l.add({x[0], x[1], x[2], x[3], rho});
    }
    if (!p.describing()) return l;
  }
  const Spectrum rho_s = p.get(param::Colour{"rho_s", 0.5f, 0.0f, 1.0f, "specular weight (named configurations)"});
  const float n = p.get(param::Number{"n", 20.0f, 0.0f, 1e7f, "exponent (named configurations)"});
  if (config == 1) return retroreflective(rho_d, rho_s, n);
  if (config == 2) return off_specular(rho_d, rho_s, n, p.get(param::Number{"cz", 0.8f, 1e-3f, 1.0f, "off-specular: the z coefficient"}));
  if (p.describing()) p.get(param::Number{"cz", 0.8f, 1e-3f, 1.0f, "off-specular: the z coefficient"});
  return generalized_cosine(rho_d, rho_s, n);
}

}  // namespace odraz
