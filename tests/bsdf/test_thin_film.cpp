// Tests of the thin-film Fresnel (odraz/thin_film.h) and of the iridescent
// lobe (odraz/lobes/iridescent.h).
#include <odraz/lobe_factory.h>
#include <odraz/lobes/iridescent.h>
#include <odraz/thin_film.h>

#include "bsdf/lobe_checks.h"

#include <cmath>
#include <complex>

using namespace odraz;

namespace {

// Independent reference: the Airy reflectance of a non-absorbing film at
// normal incidence (Born & Wolf 1999, section 1.6.4, with real r):
//   R = (r12^2 + r23^2 + 2 r12 r23 cos delta) / (1 + r12^2 r23^2 + 2 r12 r23 cos delta),
//   r_ij = (n_i - n_j) / (n_i + n_j),  delta = 4 pi n2 d / lambda.
double airy_normal(double n1, double n2, double n3, double d, double lambda) {
  const double r12 = (n1 - n2) / (n1 + n2), r23 = (n2 - n3) / (n2 + n3);
  const double c = std::cos(4.0 * M_PI * n2 * d / lambda);
  return (r12 * r12 + r23 * r23 + 2.0 * r12 * r23 * c) / (1.0 + r12 * r12 * r23 * r23 + 2.0 * r12 * r23 * c);
}

const float kCosines[] = {1.0f, 0.9f, 0.7f, 0.5f, 0.3f, 0.1f, 0.02f, 1e-3f};

}  // namespace

// The Airy sum agrees with the textbook formula at normal incidence to
// double rounding (1e-12), for films thinner and thicker than a wavelength.
TEST(ThinFilm, NormalIncidenceMatchesAiry) {
  for (double n2 : {1.2, 1.33, 2.0})
    for (double n3 : {1.0, 1.5, 3.0})
      for (double d : {50.0, 200.0, 550.0, 3000.0})
        for (double lambda : {400.0, 550.0, 700.0})
          EXPECT_NEAR(thin_film_reflectance(1.0, lambda, d, 1.0, n2, {n3, 0.0}), airy_normal(1.0, n2, n3, d, lambda),
                      1e-12)
              << "n2=" << n2 << " n3=" << n3 << " d=" << d << " lambda=" << lambda;
}

// Thickness 0: the film vanishes, R = the bare interface's exact Fresnel
// (dielectric and conductor), to 1e-6 (float reference).
TEST(ThinFilm, ZeroThicknessIsPlainFresnel) {
  for (float c : kCosines)
    for (float n2 : {1.3f, 2.0f, 0.8f})
      for (double lambda : {420.0, 610.0}) {
        for (float n3 : {1.5f, 1.2f, 0.7f})
          EXPECT_NEAR(thin_film_reflectance(c, lambda, 0.0, 1.0, n2, {n3, 0.0}), fresnel_dielectric(c, n3), 2e-6)
              << "cos=" << c << " n2=" << n2 << " n3=" << n3;
        EXPECT_NEAR(thin_film_reflectance(c, lambda, 0.0, 1.0, n2, {0.2, 3.5}),
                    lobetest::reference_conductor_fresnel(c, 0.2, 3.5), 1e-9)
            << "cos=" << c << " n2=" << n2;
      }
}

// n_film = n_outside (= 1): no first interface, R = Fresnel(base) whatever
// the thickness. n_film = n_base: no second interface, R = Fresnel(film).
TEST(ThinFilm, IndexMatchedFilm) {
  for (float c : kCosines)
    for (double d : {120.0, 480.0}) {
      EXPECT_NEAR(thin_film_reflectance(c, 550.0, d, 1.0, 1.0, {1.5, 0.0}), fresnel_dielectric(c, 1.5f), 2e-6);
      EXPECT_NEAR(thin_film_reflectance(c, 550.0, d, 1.0, 1.0, {0.2, 3.5}),
                  lobetest::reference_conductor_fresnel(c, 0.2, 3.5), 1e-9);
      EXPECT_NEAR(thin_film_reflectance(c, 550.0, d, 1.0, 1.4, {1.4, 0.0}), fresnel_dielectric(c, 1.4f), 2e-6);
    }
}

// R in [0, 1] and finite on a grid of angles, thicknesses, film and base
// indices, including a film of lower index than the outside (total internal
// reflection inside the film: frustrated for thin films), conductors and
// absurd inputs. Energy: a non-absorbing stack reflects at most everything.
TEST(ThinFilm, ReflectanceInUnitIntervalEverywhere) {
  const double nan = std::nan("");
  for (double c : {0.0, 1e-9, 1e-4, 0.05, 0.2, 0.5, 0.8, 1.0, -0.5, 2.0, nan})
    for (double d : {0.0, 1.0, 80.0, 400.0, 1e4, -5.0, nan})
      for (double n1 : {1.0, 1.6})
        for (double n2 : {0.5, 1.0, 1.3, 2.5, 0.0, nan})
          for (std::complex<double> n3 : {std::complex<double>(1.5, 0.0), {1.0, 0.0}, {0.3, 4.0}, {1e6, 0.0},
                                          {nan, 0.0}, {-1.0, -2.0}}) {
            const double r = thin_film_reflectance(c, 550.0, d, n1, n2, n3);
            ASSERT_TRUE(std::isfinite(r) && r >= 0.0 && r <= 1.0)
                << "R=" << r << " cos=" << c << " d=" << d << " n1=" << n1 << " n2=" << n2 << " n3=" << n3;
          }
  // Total internal reflection at the film with a thick film: R -> 1 (the
  // evanescent wave dies before the base) for n1 sin theta > n2.
  EXPECT_NEAR(thin_film_reflectance(0.5, 550.0, 5000.0, 1.6, 1.0, {1.5, 0.0}), 1.0, 1e-9);
  // Grazing: total reflection.
  EXPECT_EQ(thin_film_reflectance(0.0, 550.0, 300.0, 1.0, 1.3, {1.5, 0.0}), 1.0);
}

// The RGB integral: a flat spectrum (d = 0: R independent of lambda) comes
// out as the same value in every channel (the weights sum to 1 per channel
// to float rounding, 1e-6); a film gives colour in [0, 1].
TEST(ThinFilm, RgbIntegralOfFlatSpectrumIsExact) {
  const ThinFilm bare = ThinFilm::dielectric(0.0f, 1.3f, 1.5f);
  for (float c : kCosines) {
    const Spectrum f = bare.reflectance_rgb(c);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], fresnel_dielectric(c, 1.5f), 1e-6f) << "cos=" << c;
  }
  for (float d : {100.0f, 250.0f, 400.0f, 800.0f})
    for (float c : kCosines) {
      const Spectrum f = ThinFilm::dielectric(d, 1.3f, 1.5f).reflectance_rgb(c);
      const Spectrum g = ThinFilm::from_f0(d, 1.8f, Spectrum(0.9f, 0.6f, 0.3f)).reflectance_rgb(c);
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(f[k] >= 0.0f && f[k] <= 1.0f);
        EXPECT_TRUE(g[k] >= 0.0f && g[k] <= 1.0f);
      }
    }
  // A 300 nm soap-like film (n 1.33 on 1.5) is visibly coloured: its channels
  // differ by more than 0.005 (the bare interface's by 1e-6).
  const Spectrum col = ThinFilm::dielectric(300.0f, 1.33f, 1.5f).reflectance_rgb(1.0f);
  EXPECT_GT(max_component(col) - min_component(col), 0.005f) << col.r << " " << col.g << " " << col.b;
}

// The RGB integral against an independent quadrature: 1 nm steps of the
// textbook Airy formula weighted by the sensor (sensor_rgb), normalised per
// channel. The 5 nm trapezoid matches it to 2e-3 at d = 400 nm, n 1.3 / 1.5.
TEST(ThinFilm, RgbIntegralAgreesWithFineQuadrature) {
  for (float d : {150.0f, 400.0f}) {
    DVec3 num(0.0), den(0.0);
    for (int l = 360; l <= 830; ++l) {
      const DVec3 w(sensor_rgb(float(l)));
      num += w * airy_normal(1.0, 1.3, 1.5, d, l);
      den += w;
    }
    const Spectrum f = ThinFilm::dielectric(d, 1.3f, 1.5f).reflectance_rgb(1.0f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], num[k] / den[k], 2e-3) << "d=" << d << " channel " << k;
  }
}

// The lobe: weight 0 or thickness 0 gives the plain Fresnel's lobe
// (TorranceSparrow with the same Fresnel) to float rounding.
TEST(Iridescent, ReducesToTorranceSparrow) {
  Iridescent ir;
  ir.distribution = MicrofacetDistribution::ggx(0.3f);
  ir.film = ThinFilm::dielectric(350.0f, 1.3f, 1.5f);
  ir.plain = Fresnel::dielectric(1.5f);
  TorranceSparrow ts;
  ts.distribution = ir.distribution;
  ts.fresnel = ir.plain;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 0) ir.weight = 0.0f;
    else {
      ir.weight = 1.0f;
      ir.film.thickness_nm = 0.0f;
    }
    for (Vec3 wo : lobetest::sphere_directions(40, 3))
      for (Vec3 wi : lobetest::sphere_directions(40, 5)) {
        const Spectrum a = ir.eval(wo, wi), b = ts.eval(wo, wi);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-5f * std::max(1.0f, b[k])) << "pass " << pass;
      }
  }
}

// The four checks (as `odraz bsdf iridescent --check`): reciprocity to
// float rounding, energy <= 1 + 4 sigma, chi-square, sample weights.
TEST(Iridescent, PassesLobeChecks) {
  const AnyLobe a = make_lobe("iridescent", {{"thickness", parse_param_value("380")}, {"alpha", parse_param_value("0.3")}});
  const Iridescent ir = std::get<Iridescent>(a);
  lobetest::expect_reciprocal(ir, 1e-5, 1.0f, 4000);
  lobetest::expect_energy_conserving(ir, 20000);
  lobetest::expect_chi2(ir, glm::normalize(Vec3(0.5f, 0.1f, 0.8f)), 4, 100000);
  const AnyLobe m = make_lobe("iridescent", {{"base", parse_param_value("conductor")},
                                             {"metal", parse_param_value("gold")},
                                             {"film_eta", parse_param_value("1.6")}});
  const Iridescent irm = std::get<Iridescent>(m);
  lobetest::expect_reciprocal(irm, 1e-5, 1.0f, 4000);
  lobetest::expect_energy_conserving(irm, 20000);
  lobetest::expect_chi2(irm, glm::normalize(Vec3(-0.3f, 0.4f, 0.5f)), 4, 100000);
  lobetest::expect_finite_everywhere(ir, "iridescent");
  Iridescent smooth = ir;
  smooth.distribution = MicrofacetDistribution::ggx(0.0f);
  lobetest::expect_finite_everywhere(smooth, "iridescent smooth");
  // The smooth lobe's delta weight is F(cos theta_o): the film's RGB value.
  const Vec3 wo = glm::normalize(Vec3(0.3f, 0.0f, 0.9f));
  const BsdfSample s = smooth.sample(wo, 0.5f, {0.5f, 0.5f});
  ASSERT_TRUE(s.valid());
  const Spectrum f = smooth.film.reflectance_rgb(wo.z);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.weight[k], f[k], 1e-6f);
  EXPECT_THROW(make_lobe("iridescent", {{"base", parse_param_value("glass")}}), ParamError);
  EXPECT_THROW(make_lobe("iridescent", {{"thickness", parse_param_value("-1")}}), ParamError);
}

// The RGB path of a coloured base (each node upsamples the base, the phase
// shared) agrees with the single-wavelength path integrated on 1 nm steps,
// to 2e-3 (the 2-11 nm wavenumber nodes' quadrature error; measured <= 5e-4), for
// the F0 base (glTF metal) and a conductor, at three angles.
TEST(ThinFilm, ColouredBaseRgbMatchesSpectralPath) {
  const ThinFilm films[] = {ThinFilm::from_f0(350.0f, 1.5f, Spectrum(0.95f, 0.64f, 0.54f)),
                            ThinFilm::conductor(250.0f, 1.8f, Spectrum(0.2f, 0.9f, 1.1f), Spectrum(3.9f, 2.4f, 1.9f))};
  for (const ThinFilm& f : films)
    for (float c : {1.0f, 0.6f, 0.2f}) {
      DVec3 num(0.0), den(0.0);
      for (int l = 360; l <= 830; ++l) {
        const DVec3 w(sensor_rgb(float(l)));
        num += w * double(f.reflectance(c, float(l)));
        den += w;
      }
      const Spectrum rgb = f.reflectance_rgb(c);
      // A channel above 1 (out of gamut: 1.013 for the F0 base at cos 0.2) is clamped to 1.
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(rgb[k], std::min(num[k] / den[k], 1.0), 2e-3) << "cos " << c << " channel " << k;
    }
}
