#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>

#include "tests/walking/walk_util.hpp"
#include "walking/preview_control.hpp"

namespace hurdle::walking {
namespace {

PreviewOptions reference_options() {
  PreviewOptions o;
  o.sample_time = 0.005;
  o.height = 0.814;
  o.gravity = 9.8;
  o.q_error = 1.0;
  o.q_state = 0.0;
  o.r_input = 1e-6;
  o.horizon = 1.6;
  return o;
}

// Published values of a public implementation's test at the reference settings.
TEST(PreviewGains, ReproduceThePublishedReference) {
  const PreviewOptions o = reference_options();
  ASSERT_EQ(o.preview_samples(), 320);
  const PreviewGains g = preview_gains(o);
  EXPECT_NEAR(g.Gi / 618.5585, 1.0, 1e-4) << "Gi = " << g.Gi;
  const double gd[5] = {-618.56, -777.45, -952.24, -1082.2, -1155.2};
  for (int j = 0; j < 5; ++j) {
    EXPECT_NEAR(g.Gd(j) / gd[j], 1.0, 1e-4) << "Gd(" << j + 1 << ") = " << g.Gd(j);
  }
  EXPECT_LT(g.riccati_residual, 1e-8);
}

TEST(PreviewGains, BadSettingsThrowNamingTheValue) {
  using ::testing::HasSubstr;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto with = [](auto edit) {
    PreviewOptions o;
    edit(o);
    return test::error_of([&] { preview_gains(o); });
  };
  EXPECT_THAT(with([](PreviewOptions& o) { o.sample_time = 0.0; }),
              HasSubstr("sample_time [s] must be in [1e-05, 1], got 0"));
  EXPECT_THAT(with([](PreviewOptions& o) { o.sample_time = -0.002; }), HasSubstr("got -0.002"));
  EXPECT_THAT(with([&](PreviewOptions& o) { o.height = nan; }), HasSubstr("height [m] must be"));
  EXPECT_THAT(with([](PreviewOptions& o) { o.r_input = 0.0; }), HasSubstr("r_input"));
  EXPECT_THAT(with([](PreviewOptions& o) { o.horizon = 0.0; }), HasSubstr("horizon [s]"));
  EXPECT_THAT(with([](PreviewOptions& o) { o.q_error = -1.0; }), HasSubstr("q_error"));
}

// At the walking settings (2 ms, 1.6 s = 800 samples) the preview gains have decayed to a small
// fraction of their peak (0.5 %) by the end of the horizon, so a longer preview changes little.
TEST(PreviewGains, TwoMillisecondGainsDecayOverTheHorizon) {
  PreviewOptions o;  // 2 ms, zc 0.9, 1.6 s
  const PreviewGains g = preview_gains(o);
  ASSERT_EQ(g.Gd.size(), 800);
  EXPECT_DOUBLE_EQ(g.Gd(0), -g.Gi);
  const double peak = g.Gd.cwiseAbs().maxCoeff();
  EXPECT_LT(std::abs(g.Gd(799)) / peak, 1e-2) << "Gd(N) / peak = " << std::abs(g.Gd(799)) / peak;
  EXPECT_LT(g.riccati_residual, 1e-8);
}

// A ZMP reference of 1 s steps (0.3 m forward, +-0.09 m sideways) with 0.2 s double-support
// ramps after 1.6 s of standing: the cart-table ZMP follows it within about 2 mm.
TEST(PreviewController, CartTableZmpTracksTheReference) {
  PreviewOptions o;
  const PreviewGains g = preview_gains(o);
  const int N = o.preview_samples();
  const int per_step = 500, ramp = 100, steps = 10, hold = 800;
  const int n = (steps + 2) * per_step + hold + 1000;
  std::vector<double> rx(n + N + 1), ry(n + N + 1);
  for (int k = 0; k < static_cast<int>(rx.size()); ++k) {
    const int kk = std::max(k - hold, 0);
    const int i = std::min(kk / per_step, steps + 1), r = k < hold ? 0 : kk % per_step;
    // Step i holds (x_i, y_i) then ramps to step i+1's in its last `ramp` samples.
    auto at = [&](int j) {
      j = std::min(j, steps);
      const double x = 0.3 * std::max(0, j - 1);
      const double y = (j == 0 || j == steps) ? 0.0 : (j % 2 ? 0.09 : -0.09);
      return Eigen::Vector2d(x, y);
    };
    double s = r < per_step - ramp ? 0.0 : double(r - (per_step - ramp) + 1) / ramp;
    s = s * s * s * (10 - 15 * s + 6 * s * s);
    const Eigen::Vector2d z = at(i) + s * (at(i + 1) - at(i));
    rx[k] = z.x();
    ry[k] = z.y();
  }
  PreviewController c(g);
  c.reset({0.0, 0.0});
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    worst = std::max(worst, (c.zmp() - Eigen::Vector2d(rx[k], ry[k])).norm());
    c.step({rx[k], ry[k]}, &rx[k + 1], &ry[k + 1]);
  }
  std::printf("cart-table ZMP tracking, 1 s steps, 1.6 s preview: max error %.3f mm\n",
              worst * 1e3);
  EXPECT_LT(worst, 0.003);
  EXPECT_LT(c.state().row(1).norm(), 1e-4);  // at rest at the end
}

}  // namespace
}  // namespace hurdle::walking
