// odraz/lobes/iridescent.h: the microfacet reflection lobe (Torrance-Sparrow,
// odraz/lobes/torrance_sparrow.h) with a thin-film interference Fresnel
// (Belcour and Barla 2017; odraz/thin_film.h), mixed with a plain Fresnel
// by a weight w as KHR_materials_iridescence's BRDF section writes it:
//
//   f(wo, wi) = tint F(wo.h) G(wo, wi, h) D(h) / (4 |cos theta_o| |cos theta_i|),
//   F(c)      = (1 - w) F_plain(c) + w F_film(c),
//
// F_film the film's RGB reflectance (integrated against the CIE sensor), or,
// with wavelength_nm > 0 (spectral transport), the film's reflectance at that
// one wavelength in all three channels (the renderer follows that wavelength
// alone at such a surface). F is a function of wo.h = wi.h, so the lobe is
// reciprocal, and 0 <= F <= 1 keeps a(wo) <= 1 as for TorranceSparrow.
// Smooth (both alphas below kSmoothAlpha): the mirror delta with F(cos theta_o).
// Sampling and pdf: TorranceSparrow's (visible normals by default); mirror
// symmetric below the surface. No multiple-scattering compensation.
#pragma once

#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/lobes/torrance_sparrow.h"
#include "odraz/thin_film.h"

namespace odraz {

struct Iridescent {
  static constexpr std::string_view name = "iridescent";

  MicrofacetDistribution distribution = MicrofacetDistribution::ggx(0.25f);
  MaskingKind masking = MaskingKind::SmithHeightCorrelated;
  MicrofacetSampling sampling = MicrofacetSampling::VisibleNormals;
  ThinFilm film;
  Fresnel plain = Fresnel::dielectric(1.5f);  // F_plain
  float weight = 1.0f;                        // w in [0, 1]
  Spectrum tint{1.0f};
  float wavelength_nm = 0.0f;  // > 0: spectral (see above)

  static constexpr std::string_view summary =
      "torrance-sparrow whose Fresnel is a thin film's interference (Belcour and Barla 2017; KHR_materials_iridescence)";
  // The base under the film: a dielectric (eta), a conductor (metal or n, k)
  // or a glTF metal known by its f0; the plain Fresnel the film mixes with
  // by `weight` is the bare base's.
  static Iridescent from_params(ParamReader& p) {
    Iridescent ir;
    ir.distribution = lobe_params::distribution(p, 0.25f);
    ir.masking = lobe_params::masking(p, true);
    ir.sampling = lobe_params::sampling(p);
    const float thickness = p.get(param::Number{"thickness", 400.0f, 0.0f, 1e5f, "film thickness, nm"});
    const float film_eta = p.get(param::Number{"film_eta", 1.3f, 1e-3f, 1e3f, "the film's IOR"});
    const int base = p.get(param::Choice{"base", "dielectric", "dielectric|conductor|f0", "the base under the film"});
    constexpr param::Number kEta{"eta", 1.5f, 1e-3f, 1e3f, "dielectric base: its IOR"};
    constexpr param::Colour kF0{"f0", 0.0f, 0.0f, 1.0f, "f0 base: reflectance at normal incidence (default 0.9,0.6,0.3)"};
    if (base == 0 || p.describing()) {
      const float eta = p.get(kEta);
      ir.film = ThinFilm::dielectric(thickness, film_eta, eta);
      ir.plain = Fresnel::dielectric(eta);
    }
    if (base == 1 || p.describing()) {
      const ConductorIor ior = lobe_params::conductor_ior(p, "gold");
      ir.film = ThinFilm::conductor(thickness, film_eta, ior.n, ior.k);
      ir.plain = Fresnel::conductor(ior.n, ior.k);
    }
    if (base == 2 || p.describing()) {
      const Spectrum f0 = p.has("f0") ? p.get(kF0) : (p.get(kF0), Spectrum(0.9f, 0.6f, 0.3f));
      ir.film = ThinFilm::from_f0(thickness, film_eta, f0);
      ir.plain = Fresnel::schlick(f0);
    }
    ir.weight = p.get(param::Number{"weight", 1.0f, 0.0f, 1.0f, "the film's share w of the Fresnel term"});
    ir.tint = p.get(param::Colour{"tint", 1.0f, 0.0f, 1.0f, "specular colour"});
    return ir;
  }

  std::string check() const {
    TorranceSparrow ts = lobe();
    ts.fresnel = plain;
    if (std::string e = ts.check(); !e.empty()) return std::string(name) + e.substr(ts.name.size());
    return first_problem(check_range(name, "weight", weight, 0.0f, 1.0f),
                         check_range(name, "film thickness (nm)", film.thickness_nm, 0.0f, kFloatMax),
                         check_positive(name, "film eta", film.eta_film));
  }

  // The geometry of the lobe: TorranceSparrow with F = 1 and tint 1.
  TorranceSparrow lobe() const {
    TorranceSparrow ts;
    ts.distribution = distribution;
    ts.masking = masking;
    ts.sampling = sampling;
    return ts;
  }

  // F(c) (above). Guard: w outside [0, 1] or NaN is clamped (NaN -> 0).
  Spectrum fresnel(float cos_h) const {
    const float w = weight > 0.0f ? std::min(weight, 1.0f) : 0.0f;
    Spectrum f = (1.0f - w) * plain.eval(cos_h);
    if (w > 0.0f) f += w * (wavelength_nm > 0.0f ? Spectrum(film.reflectance(cos_h, wavelength_nm))
                                                 : film.reflectance_rgb(cos_h));
    return f;
  }

  BsdfFlags flags() const {
    if (is_black(tint)) return BsdfFlags::None;
    return distribution.effectively_smooth() ? BsdfFlags::SpecularReflection : BsdfFlags::GlossyReflection;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    if (distribution.effectively_smooth() || !same_hemisphere(wo, wi)) return Spectrum(0.0f);
    const Spectrum g = lobe().eval(wo, wi, mode);
    if (is_black(g)) return g;
    // wo.h = wi.h, taken symmetrically (as TorranceSparrow) on the upper side.
    const Vec3 a(wo.x, wo.y, std::abs(wo.z)), b(wi.x, wi.y, std::abs(wi.z));
    const Vec3 h = glm::normalize(a + b);  // a + b != 0: TorranceSparrow returned non-zero
    const float cos_h = 0.5f * (glm::dot(a, h) + glm::dot(b, h));
    const Spectrum f = tint * fresnel(cos_h) * g;
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const { return lobe().pdf(wo, wi, mode); }

  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || is_black(tint)) return {};  // Guard: the tangent plane has no hemisphere
    if (distribution.effectively_smooth()) {
      const Vec3 wi(-wo.x, -wo.y, wo.z);
      return make_sample(tint * fresnel(std::abs(wo.z)) / std::abs(wi.z), wi, 1.0f, BsdfFlags::SpecularReflection);
    }
    const BsdfSample s = lobe().sample(wo, uc, u, mode);
    if (!s.valid()) return {};
    // f and pdf from eval() and pdf(), so weight, eval and pdf agree to
    // rounding. wi renormalised: where destructive interference takes a
    // channel of F_rgb to ~1e-6, the Fresnel's slope turns the few-ulp
    // length error of the reflected direction into a visible relative error.
    const Vec3 wi = glm::normalize(s.wi);
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), BsdfFlags::GlossyReflection);
  }
};

static_assert(Lobe<Iridescent>);

}  // namespace odraz
