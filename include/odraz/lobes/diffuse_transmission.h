// odraz/lobes/diffuse_transmission.h: the diffuse base of
// KHR_materials_diffuse_transmission (leaves, paper, lamp shades): a
// Lambertian reflector mixed with a Lambertian transmitter by the factor t,
//
//   f(wo, wi) = (1 - t) rho_r / pi     wo, wi on the same side
//             =  t      rho_t / pi     wo, wi on opposite sides
//
// as the extension's mix(diffuse_brdf(baseColor), diffuse_btdf(
// diffuseTransmissionColor), diffuseTransmission). Thin: light passes the
// surface without bending (eta = 1), so reciprocity is f(wo, wi) = f(wi, wo).
//   a(wo) = (1 - t) rho_r + t rho_t  <= 1 for rho_r, rho_t, t in [0, 1].
// Sampling: the transmitted side with probability
//   P_t = t Y(rho_t) / ((1 - t) Y(rho_r) + t Y(rho_t))   (Y = luminance),
// cosine-weighted on the chosen side; pdf = (1 - P_t or P_t) |cos_i| / pi.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/sampling.h"

namespace odraz {

struct DiffuseTransmission {
  static constexpr std::string_view name = "diffuse-transmission";

  Spectrum rho_r{0.5f};        // reflection albedo (glTF: the base colour), [0, 1]
  Spectrum rho_t{1.0f};        // transmission albedo (diffuseTransmissionColor), [0, 1]
  float transmission = 0.5f;   // t (diffuseTransmissionFactor x texture A), [0, 1]

  static constexpr std::string_view summary =
      "Lambert reflection x (1 - t) and Lambert transmission x t (KHR_materials_diffuse_transmission)";
  static DiffuseTransmission from_params(ParamReader& p) {
    DiffuseTransmission d;
    d.rho_r = lobe_params::albedo(p, {"rho_r", 0.5f, 0.0f, 1.0f, "reflection albedo"});
    d.rho_t = lobe_params::albedo(p, {"rho_t", 1.0f, 0.0f, 1.0f, "transmission albedo"});
    d.transmission = p.get(param::Number{"transmission", 0.5f, 0.0f, 1.0f, "the share t transmitted"});
    return d;
  }

  std::string check() const {
    for (int c = 0; c < 3; ++c) {
      if (!(rho_r[c] >= 0.0f && rho_r[c] <= 1.0f)) return std::string(name) + ": rho_r must be in [0, 1] per channel";
      if (!(rho_t[c] >= 0.0f && rho_t[c] <= 1.0f)) return std::string(name) + ": rho_t must be in [0, 1] per channel";
    }
    if (!(transmission >= 0.0f && transmission <= 1.0f))
      return std::string(name) + ": transmission must be in [0, 1], got " + std::to_string(transmission);
    return {};
  }

  // t as the formulas use it. Guard: NaN reads as 0, values clamp to [0, 1].
  float t() const { return transmission > 0.0f ? std::min(transmission, 1.0f) : 0.0f; }
  Spectrum reflect_albedo() const { return (1.0f - t()) * rho_r; }
  Spectrum transmit_albedo() const { return t() * rho_t; }

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (!is_black(reflect_albedo())) f |= BsdfFlags::DiffuseReflection;
    if (!is_black(transmit_albedo())) f |= BsdfFlags::DiffuseTransmission;
    return f;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || wi.z == 0.0f) return Spectrum(0.0f);
    return (same_hemisphere(wo, wi) ? reflect_albedo() : transmit_albedo()) * kInvPi;
  }

  // P_t. Guard: both parts black gives 0.
  float transmit_probability() const {
    const float r = std::max(luminance(reflect_albedo()), 0.0f), tr = std::max(luminance(transmit_albedo()), 0.0f);
    const float total = r + tr;
    return total > 0.0f ? std::clamp(tr / total, 0.0f, 1.0f) : 0.0f;
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || wi.z == 0.0f || flags() == BsdfFlags::None) return 0.0f;
    const float pt = transmit_probability();
    return (same_hemisphere(wo, wi) ? 1.0f - pt : pt) * cosine_hemisphere_pdf(std::abs(wi.z));
  }

  // Guard: wo in the tangent plane or a black lobe gives the empty sample.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || flags() == BsdfFlags::None) return {};
    const float pt = transmit_probability();
    const bool through = uc < pt;
    Vec3 wi = sample_cosine_hemisphere(u);
    if ((wo.z < 0.0f) != through) wi.z = -wi.z;  // reflection: wo's side; transmission: the other
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode),
                       through ? BsdfFlags::DiffuseTransmission : BsdfFlags::DiffuseReflection, 1.0f);
  }

  Spectrum albedo(Vec3) const { return reflect_albedo() + transmit_albedo(); }
};

static_assert(Lobe<DiffuseTransmission>);
static_assert(HasAnalyticAlbedo<DiffuseTransmission>);

}  // namespace odraz
