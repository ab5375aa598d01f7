// The full white furnace grids of the Kulla-Conty compensation, the figures
// quoted in docs/bsdf.md (label "heavy": ./scripts/test --heavy; the default
// run checks a few points of each, test_multiscatter.cpp).
#include "bsdf/multiscatter_furnace.h"

#include <gtest/gtest.h>

// Every roughness 0.05 to 1 for the default lobe (GGX, correlated, F = 1),
// alpha 0.5 and 1 for the others (Beckmann's numerically inverted sampler is
// ~5x slower; at alpha 0.1 its 1 - E_avg ~ 1e-3 and the rare cosine samples of
// its compensation lobe weigh ~50: sigma 1.3e-3 at 4e5 samples, too noisy for
// 0.5 %), at theta_o 0, 40, 70, 80 degrees.
TEST(MultiscatterSweeps, WhiteFurnaceEveryRoughnessAndAngle) {
  furnace_test::conductor_white_furnace({0.05f, 0.1f, 0.3f, 0.5f, 0.7f, 1.0f}, {0.0f, 40.0f, 70.0f, 80.0f});
}

// eta 1.5 (which also tests 1 / 1.5 from inside) at alpha 0.05, 0.3, 0.7, 1
// and 1.33 at 0.5, outside and inside, theta_o 0, 60, 80 degrees.
TEST(MultiscatterSweeps, DielectricWhiteFurnaceEveryRoughnessAndAngle) {
  furnace_test::dielectric_white_furnace({{1.5f, {0.05f, 0.3f, 0.7f, 1.0f}}, {1.33f, {0.5f}}}, {0.0f, 60.0f, 80.0f});
}
