// examples/bsdf/bsdf_example.cpp: evaluate, sample and check a lobe with the
// header-only odraz::bsdf. A GGX Torrance-Sparrow lobe (Walter et al. 2007)
// with Schlick's Fresnel, in the local shading frame (z = the normal):
//   1. eval(wo, wi) and pdf(wo, wi) for one pair of directions;
//   2. sample(): the weight f |cos wi| / pdf that a path tracer multiplies by;
//   3. the physical checks of odraz/check.h: reciprocity, energy
//      (directional albedo <= 1) and a chi-square test of sample() against
//      pdf().
// Exits 0 when every check passes, 1 otherwise.
#include <odraz/albedo.h>
#include <odraz/check.h>
#include <odraz/lobes/torrance_sparrow.h>
#include <odraz/rng.h>

#include <cmath>
#include <cstdio>

int main() {
  odraz::TorranceSparrow lobe;
  lobe.distribution = odraz::MicrofacetDistribution::ggx(0.3f);
  lobe.fresnel = odraz::Fresnel::schlick(odraz::Spectrum(0.9f, 0.6f, 0.3f));
  if (const std::string e = lobe.check(); !e.empty()) {
    std::fprintf(stderr, "bsdf_example: %s\n", e.c_str());
    return 1;
  }

  // 1. Evaluate: 30 degrees out, the mirror direction in.
  const float t = 30.0f * odraz::kPi / 180.0f;
  const odraz::Vec3 wo(std::sin(t), 0.0f, std::cos(t));
  const odraz::Vec3 wi(-wo.x, -wo.y, wo.z);
  const odraz::Spectrum f = lobe.eval(wo, wi);
  std::printf("f(wo, wi) = (%.4f, %.4f, %.4f) sr^-1, pdf = %.4f sr^-1\n", f.r, f.g, f.b, lobe.pdf(wo, wi));

  // 2. Sample: uc picks a component (one here), u warps to a direction. A
  // microfacet sample may reflect below the horizon: then it is invalid
  // (pdf 0), and a path tracer ends the path.
  odraz::Pcg32 rng(1);
  for (int i = 0; i < 4; ++i) {
    const odraz::BsdfSample s = lobe.sample(wo, rng.next_float(), rng.next_vec2());
    if (s.valid())
      std::printf("sample %d: wi = (%.3f, %.3f, %.3f), pdf %.4f, weight (%.4f, %.4f, %.4f)\n", i, s.wi.x, s.wi.y,
                  s.wi.z, s.pdf, s.weight.r, s.weight.g, s.weight.b);
    else
      std::printf("sample %d: none (below the horizon)\n", i);
  }

  // 3. Check the lobe.
  bool ok = true;
  const odraz::check::ReciprocityResult rec = odraz::check::reciprocity(lobe, 20000);
  std::printf("reciprocity: max relative error %.2e over %d pairs\n", rec.max_rel_error, rec.pairs);
  ok = ok && rec.max_rel_error < 1e-4;

  // Directional albedo at 60 degrees; 65536 samples give a standard error
  // well under 1e-2, so 1 + 4 standard errors bounds it for an energy
  // conserving lobe.
  const float t60 = 60.0f * odraz::kPi / 180.0f;
  const odraz::AlbedoEstimate a =
      odraz::estimate_albedo(lobe, odraz::Vec3(std::sin(t60), 0.0f, std::cos(t60)), 1 << 16);
  std::printf("albedo at 60 degrees: (%.4f, %.4f, %.4f) +- %.4f\n", a.mean.r, a.mean.g, a.mean.b, a.std_error.r);
  for (int c = 0; c < 3; ++c) ok = ok && a.mean[c] <= 1.0f + 4.0f * a.std_error[c];

  odraz::check::ChiSquareOptions opt;
  opt.samples = 200000;
  const odraz::check::ChiSquareResult chi = odraz::check::chi_square(lobe, wo, opt);
  std::printf("chi-square: statistic %.1f, %d dof, p = %.3f (%s at alpha %.3f)\n", chi.statistic, chi.dof,
              chi.p_value, chi.pass ? "pass" : "FAIL", chi.alpha);
  ok = ok && chi.pass;

  std::printf("%s\n", ok ? "all checks pass" : "a check FAILED");
  return ok ? 0 : 1;
}
