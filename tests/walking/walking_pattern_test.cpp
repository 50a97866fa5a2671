#include <cmath>
#include <cstdio>
#include <limits>

#include <gmock/gmock.h>
#include <Eigen/Geometry>

#include "tests/walking/walk_util.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking {
namespace {

using test::error_of;
using ::testing::HasSubstr;

struct ZmpErrors {
  double corrected = 0.0, uncorrected = 0.0, cart = 0.0;
};

ZmpErrors zmp_errors(const WalkingPatternGenerator& g) {
  ZmpErrors e;
  const auto& S = g.samples();
  for (std::size_t k = 0; k < S.size(); ++k) {
    e.corrected = std::max(e.corrected, (S[k].zmp - S[k].zmp_ref).norm());
    e.uncorrected = std::max(e.uncorrected, (S[k].zmp_uncorrected - S[k].zmp_ref).norm());
    e.cart = std::max(e.cart, (g.cart_zmp(static_cast<int>(k)) - S[k].zmp_ref).norm());
  }
  return e;
}

Eigen::Matrix3d rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

class TenStepWalk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    steps_ = new std::vector<Footstep>(test::ten_steps());
    walk_ = new WalkingPatternGenerator();
    test::plan_all(*walk_, *steps_);
  }
  static void TearDownTestSuite() {
    delete walk_;
    delete steps_;
  }
  static std::vector<Footstep>* steps_;
  static WalkingPatternGenerator* walk_;
};
std::vector<Footstep>* TenStepWalk::steps_ = nullptr;
WalkingPatternGenerator* TenStepWalk::walk_ = nullptr;

TEST_F(TenStepWalk, SamplesEvery2msWithoutNaN) {
  const auto& S = walk_->samples();
  ASSERT_EQ(steps_->size(), 10u);
  ASSERT_GT(S.size(), 5000u);
  for (std::size_t k = 0; k < S.size(); ++k) {
    EXPECT_NEAR(S[k].t, 0.002 * k, 1e-12);
    bool finite = S[k].p_WCm.allFinite() && S[k].v_WCm.allFinite() && S[k].zmp.allFinite() &&
                  S[k].zmp_ref.allFinite();
    for (int f = 0; f < 2; ++f) {
      finite = finite && S[k].p_WF[f].allFinite() && S[k].v_WF[f].allFinite() &&
               S[k].rpy_WF[f].allFinite() && S[k].w_WF[f].allFinite();
    }
    ASSERT_TRUE(finite) << "sample " << k;
  }
}

TEST_F(TenStepWalk, ThreeMassZmpStaysInsideTheSupportPolygonWithMargin) {
  double margin = std::numeric_limits<double>::infinity();
  double ref_margin = margin;
  for (const TaskSample& s : walk_->samples()) {
    const ConvexPolygon poly = walk_->support_polygon(s);
    margin = std::min(margin, signed_distance(poly, s.zmp));
    ref_margin = std::min(ref_margin, signed_distance(poly, s.zmp_ref));
  }
  std::printf("10-step walk: min ZMP margin %.1f mm (reference %.1f mm)\n", margin * 1e3,
              ref_margin * 1e3);
  EXPECT_GT(margin, 0.04);  // the sole is 0.14 m wide: 7 cm from the centre to the edge
}

TEST_F(TenStepWalk, ThreeMassCorrectionReducesTheZmpError) {
  WalkingOptions off;
  off.three_mass_correction = false;
  WalkingPatternGenerator plain(off);
  test::plan_all(plain, *steps_);
  const ZmpErrors with = zmp_errors(*walk_), without = zmp_errors(plain);
  std::printf(
      "three-mass ZMP error, max: %.2f mm corrected, %.2f mm cart-table only (its own cart-table "
      "ZMP tracks to %.2f mm)\n",
      with.corrected * 1e3, without.corrected * 1e3, without.cart * 1e3);
  EXPECT_DOUBLE_EQ(without.corrected, without.uncorrected);
  EXPECT_DOUBLE_EQ(with.uncorrected, without.uncorrected);  // the same first pass
  EXPECT_LT(with.corrected, 0.2 * without.corrected);
  EXPECT_LT(with.corrected, 0.006);
  EXPECT_LT(without.cart, 0.006);  // cart-table tracking, 1.6 s preview, 1 s steps
}

// Positions' central differences match the reported velocities (the swing foot, its yaw rate as
// an angular velocity, and the CoM).
TEST_F(TenStepWalk, VelocitiesAreTheDerivativesOfThePositions) {
  const auto& S = walk_->samples();
  const double dt = 0.002;
  double worst_com = 0, worst_foot = 0, worst_w = 0;
  for (std::size_t k = 1; k + 1 < S.size(); ++k) {
    const Eigen::Vector3d v_com = (S[k + 1].p_WCm - S[k - 1].p_WCm) / (2 * dt);
    worst_com = std::max(worst_com, (v_com - S[k].v_WCm).norm());
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d v = (S[k + 1].p_WF[f] - S[k - 1].p_WF[f]) / (2 * dt);
      worst_foot = std::max(worst_foot, (v - S[k].v_WF[f]).norm());
      const Eigen::Matrix3d dR =
          (rotation(S[k + 1].rpy_WF[f]) - rotation(S[k - 1].rpy_WF[f])) / (2 * dt);
      const Eigen::Matrix3d W = dR * rotation(S[k].rpy_WF[f]).transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      worst_w = std::max(worst_w, (w - S[k].w_WF[f]).norm());
    }
  }
  // Central differences err by O(dt^2) times the third derivative (CoM jerk, swing jerk).
  EXPECT_LT(worst_com, 1e-4) << worst_com;
  EXPECT_LT(worst_foot, 2e-3) << worst_foot;
  EXPECT_LT(worst_w, 1e-3) << worst_w;
}

TEST_F(TenStepWalk, FeetRestAtLiftOffAndTouchDownAndNeverGoBelowTheFloor) {
  const auto& S = walk_->samples();
  double lowest = 1.0;
  int swings = 0;
  for (std::size_t k = 1; k < S.size(); ++k) {
    for (int f = 0; f < 2; ++f) {
      lowest = std::min(lowest, S[k].p_WF[f].z());
      const bool was_swing = !S[k - 1].double_support && index(S[k - 1].stance) != f;
      const bool is_swing = !S[k].double_support && index(S[k].stance) != f;
      if (was_swing != is_swing) {
        ++swings;
        // Zero velocity and acceleration at lift-off and touch-down: the swing's first sample is
        // at rest, and one cycle inside the swing the velocity is still O(dt^2).
        const std::size_t inside = is_swing ? k + 1 : k - 1;
        if (is_swing) {
          EXPECT_LT(S[k].v_WF[f].norm(), 1e-12) << "sample " << k;
        }
        EXPECT_LT(S[inside].v_WF[f].norm(), 2e-3) << "sample " << inside;
        EXPECT_LT(S[inside].w_WF[f].norm(), 2e-3) << "sample " << inside;
      }
    }
  }
  EXPECT_EQ(swings, 20);  // lift-off and touch-down of 10 swings
  EXPECT_GE(lowest, 0.0);
}

TEST_F(TenStepWalk, EndsAtRestAboveTheFeetMidpoint) {
  const TaskSample& last = walk_->samples().back();
  const Eigen::Vector3d mid = 0.5 * (last.p_WF[0] + last.p_WF[1]);
  EXPECT_LT(last.v_WCm.norm(), 2e-4);
  EXPECT_LT((last.p_WCm.head<2>() - mid.head<2>()).norm(), 1e-3);
  EXPECT_NEAR(last.p_WCm.z(), 0.90, 1e-12);
  EXPECT_NEAR(last.p_WF[0].x(), 2.7, 1e-12);
  EXPECT_NEAR(last.p_WF[1].x(), 2.7, 1e-12);
  EXPECT_TRUE(last.double_support);
  // The first sample stands at rest too.
  const TaskSample& first = walk_->samples().front();
  EXPECT_EQ(first.v_WCm.norm(), 0.0);
  EXPECT_EQ(first.p_WCm.head<2>().norm(), 0.0);
}

TEST_F(TenStepWalk, StanceFollowsTheDocumentedRule) {
  for (const TaskSample& s : walk_->samples()) {
    if (s.step >= 0 && s.step < 10 && !s.double_support) {
      EXPECT_EQ(s.stance, other((*steps_)[s.step].swing));
    } else if (s.step >= 0 && s.step < 9) {
      EXPECT_EQ(s.stance, other((*steps_)[s.step + 1].swing));  // supports next
    } else if (s.step == -1) {
      EXPECT_EQ(s.stance, other((*steps_)[0].swing));
    } else {
      EXPECT_EQ(s.stance, (*steps_)[9].swing);  // landed last
    }
  }
}

// A second correction pass removes part of what the first leaves (the leg's ZMP error is not
// quite linear in the CoM correction).
TEST(WalkingPattern, ASecondCorrectionPassReducesTheErrorFurther) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingOptions two;
  two.correction_passes = 2;
  WalkingPatternGenerator one_pass, two_passes(two);
  test::plan_all(one_pass, steps);
  test::plan_all(two_passes, steps);
  double e1 = 0, e2 = 0;
  for (std::size_t k = 0; k < one_pass.samples().size(); ++k) {
    const TaskSample &a = one_pass.samples()[k], &b = two_passes.samples()[k];
    if (a.t < 2.2) continue;  // the walk, after the standing start
    e1 = std::max(e1, (a.zmp - a.zmp_ref).norm());
    e2 = std::max(e2, (b.zmp - b.zmp_ref).norm());
  }
  std::printf(
      "three-mass ZMP error while walking: %.2f mm with one correction pass, %.2f mm with two\n",
      e1 * 1e3, e2 * 1e3);
  EXPECT_LT(e2, 0.8 * e1);
}

// Feeding footsteps one at a time, just in time, gives exactly the batch result.
TEST(WalkingPattern, IncrementalPlanningEqualsBatch) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator batch;
  test::plan_all(batch, steps);

  WalkingPatternGenerator g;
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  std::size_t next = 0;
  int phases = 0;
  while (!g.done()) {
    auto out = g.plan_step();
    if (out.empty()) {
      if (next < steps.size()) {
        g.add_footstep(steps[next++]);
      } else {
        g.finish();
      }
      continue;
    }
    ++phases;
  }
  EXPECT_EQ(phases, 12);  // start, 10 steps, end
  ASSERT_EQ(g.samples().size(), batch.samples().size());
  for (std::size_t k = 0; k < g.samples().size(); ++k) {
    ASSERT_EQ(g.samples()[k].p_WCm, batch.samples()[k].p_WCm) << k;
    ASSERT_EQ(g.samples()[k].zmp, batch.samples()[k].zmp) << k;
  }
}

// Feeds `steps` just in time (from next on) until at least `samples` samples are planned.
void plan_until(WalkingPatternGenerator& g, const std::vector<Footstep>& steps, std::size_t& next,
                std::size_t samples) {
  while (g.samples().size() < samples && !g.done()) {
    if (!g.plan_step().empty()) continue;
    if (next < steps.size()) {
      g.add_footstep(steps[next++]);
    } else {
      g.finish();
    }
  }
}

void plan_rest(WalkingPatternGenerator& g, const std::vector<Footstep>& steps, std::size_t next) {
  plan_until(g, steps, next, std::numeric_limits<std::size_t>::max());
}

// A rewind that re-adds the footsteps it dropped plans exactly what was planned without it, from
// any sample: standing at the start, in a single support, in a double support's ramp, at a
// phase's first sample. The servos go on from the states they had.
TEST(WalkingPattern, RewindingAndAddingTheSameFootstepsChangesNothing) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator batch;
  test::plan_all(batch, steps);
  const auto& B = batch.samples();
  // 0.5 s standing; steps 2 and 5 in single support and in the double support; step 4's first
  // sample (its phase starts where step 3's ends).
  int phase_start = 0;
  for (std::size_t k = 1; k < B.size(); ++k) {
    if (B[k].step == 4 && B[k - 1].step == 3) phase_start = static_cast<int>(k);
  }
  ASSERT_GT(phase_start, 0);
  std::vector<int> at{250, phase_start};
  for (int want : {2, 5}) {
    int single = -1, dbl = -1;
    for (std::size_t k = 0; k < B.size(); ++k) {
      if (B[k].step != want) continue;
      if (!B[k].double_support && single < 0 && B[k].swing_phase > 0.5) single = int(k);
      if (B[k].double_support) dbl = int(k) - 20;  // inside the ramp, before its last sample
    }
    at.push_back(single);
    at.push_back(dbl);
  }
  for (int sample : at) {
    SCOPED_TRACE("rewind at sample " + std::to_string(sample));
    WalkingPatternGenerator g;
    g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
    std::size_t next = 0;
    plan_until(g, steps, next, sample + 1);
    const int first = g.first_unstarted_step(sample);
    ASSERT_LE(first, static_cast<int>(next));
    EXPECT_EQ(first, std::max(0, B[sample].step + 1));
    g.rewind(first, sample);
    EXPECT_EQ(g.samples().size(), static_cast<std::size_t>(sample));
    EXPECT_EQ(g.footsteps().size(), static_cast<std::size_t>(first));
    plan_rest(g, steps, first);
    ASSERT_EQ(g.samples().size(), B.size());
    for (std::size_t k = 0; k < B.size(); ++k) {
      ASSERT_EQ(g.samples()[k].p_WCm, B[k].p_WCm) << k;
      ASSERT_EQ(g.samples()[k].zmp, B[k].zmp) << k;
      ASSERT_EQ(g.samples()[k].zmp_ref, B[k].zmp_ref) << k;
      ASSERT_EQ(g.samples()[k].p_WF[1], B[k].p_WF[1]) << k;
    }
  }
}

// What a rewind is for: the walk's future changes while it walks. Planned to walk 2.7 m, at
// step 3's swing the robot is told to stop after its next step (a closing step beside it). The
// motion before the rewind is kept, the CoM goes on without a jump in position, velocity or
// acceleration, the ZMP stays inside the support polygon, and the robot ends at rest over its
// feet.
TEST(WalkingPattern, ARewindToAnEarlierStopKeepsTheMotionContinuousAndBalanced) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator batch;
  test::plan_all(batch, steps);
  const auto& B = batch.samples();
  int sample = -1;
  for (std::size_t k = 0; k < B.size(); ++k) {
    if (B[k].step == 3 && !B[k].double_support && B[k].swing_phase > 0.3) {
      sample = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GT(sample, 0);
  WalkingPatternGenerator g;
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  std::size_t next = 0;
  plan_until(g, steps, next, sample + 1);
  const int first = g.first_unstarted_step(sample);
  ASSERT_EQ(first, 4);
  g.rewind(first, sample);
  // After step 3 the feet are staggered by a step; one more footstep of the walk, then the
  // trailing foot closes beside it.
  g.add_footstep(steps[4]);
  Footstep close = steps[4];
  close.swing = other(steps[4].swing);
  close.target = {steps[4].target.x, -steps[4].target.y, 0.0};
  g.add_footstep(close);
  g.finish();
  while (!g.done()) ASSERT_FALSE(g.plan_step().empty());
  const auto& S = g.samples();
  ASSERT_GT(S.size(), static_cast<std::size_t>(sample) + 100);
  for (int k = 0; k < sample; ++k) ASSERT_EQ(S[k].p_WCm, B[k].p_WCm) << k;
  // Continuity at the rewind: the second difference of the CoM (its acceleration) does not jump.
  const double dt = 0.002;
  double worst_jump = 0.0;
  for (int k = sample - 50; k < sample + 50; ++k) {
    const Eigen::Vector3d a0 = (S[k + 1].p_WCm - 2.0 * S[k].p_WCm + S[k - 1].p_WCm) / (dt * dt);
    const Eigen::Vector3d a1 = (S[k + 2].p_WCm - 2.0 * S[k + 1].p_WCm + S[k].p_WCm) / (dt * dt);
    worst_jump = std::max(worst_jump, (a1 - a0).norm());
  }
  double margin = std::numeric_limits<double>::infinity();
  for (const TaskSample& s : S) {
    margin = std::min(margin, signed_distance(g.support_polygon(s), s.zmp));
    ASSERT_TRUE(s.p_WCm.allFinite());
  }
  std::printf("rewound at %.3f s: CoM acceleration changes by at most %.3f m/s^2 per cycle, "
              "min ZMP margin %.1f mm\n",
              sample * dt, worst_jump, margin * 1e3);
  EXPECT_LT(worst_jump, 0.05);
  EXPECT_GT(margin, 0.02);
  const TaskSample& last = S.back();
  EXPECT_LT(last.v_WCm.norm(), 1e-3);
  EXPECT_NEAR(last.p_WF[0].x(), steps[4].target.x, 1e-12);
  EXPECT_NEAR(last.p_WF[1].x(), steps[4].target.x, 1e-12);
  EXPECT_LT((last.p_WCm.head<2>() - 0.5 * (last.p_WF[0] + last.p_WF[1]).head<2>()).norm(), 2e-3);
}

// A rewind 0.9 s before the first changed foothold (standing, as the ZMP shifts onto the first
// stance foot; 0.25 m steps instead of 0.3 m): the servos' previews fade from the old future to
// the new one, so the planned motion's ZMP stays well inside the feet. (Switching the previews
// at once put the three-mass ZMP 3.7 cm outside the sole for a few cycles.)
TEST(WalkingPattern, ARewindShortlyBeforeAChangedFootholdKeepsTheZmpInside) {
  const std::vector<Footstep> steps = test::ten_steps();
  const std::vector<Footstep> shorter = test::footsteps({WalkCommand::walk_steps(2.5, 0.25)});
  const int sample = 1050;  // 2.1 s; the first swing begins at 2.2 s
  WalkingPatternGenerator g;
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  std::size_t next = 0;
  plan_until(g, steps, next, sample + 1);
  ASSERT_EQ(g.first_unstarted_step(sample), 0);
  g.rewind(0, sample);
  plan_rest(g, shorter, 0);
  double margin = std::numeric_limits<double>::infinity();
  for (const TaskSample& s : g.samples()) {
    margin = std::min(margin, signed_distance(g.support_polygon(s), s.zmp));
  }
  WalkingPatternGenerator batch;
  test::plan_all(batch, shorter);
  double batch_margin = std::numeric_limits<double>::infinity();
  for (const TaskSample& s : batch.samples()) {
    batch_margin = std::min(batch_margin, signed_distance(batch.support_polygon(s), s.zmp));
  }
  std::printf("rewound 0.9 s before the first changed foothold: min ZMP margin %.1f mm (planned "
              "so from the start: %.1f mm)\n",
              margin * 1e3, batch_margin * 1e3);
  EXPECT_GT(margin, 0.04);
  EXPECT_NEAR(g.samples().back().p_WF[0].x(), 2.5, 1e-9);
}

// With two correction passes a rewind re-adding the same footsteps is as exact; two rewinds at
// the same sample (the second before any footstep is added again) are one.
TEST(WalkingPattern, RewindsWithTwoPassesAndRewindsRepeatedAtASampleAreExact) {
  WalkingOptions two;
  two.correction_passes = 2;
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator batch(two);
  test::plan_all(batch, steps);
  for (int sample : {1500, 2731}) {
    SCOPED_TRACE(sample);
    WalkingPatternGenerator g(two);
    g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
    std::size_t next = 0;
    plan_until(g, steps, next, sample + 1);
    const int first = g.first_unstarted_step(sample);
    g.rewind(first + 1 <= static_cast<int>(next) ? first + 1 : first, sample);
    g.rewind(first, sample);
    EXPECT_EQ(g.first_unstarted_step(sample), first);
    plan_rest(g, steps, first);
    ASSERT_EQ(g.samples().size(), batch.samples().size());
    for (std::size_t k = 0; k < g.samples().size(); ++k) {
      ASSERT_EQ(g.samples()[k].p_WCm, batch.samples()[k].p_WCm) << k;
    }
  }
}

// A second rewind 40 ms into the first one's fade goes on from what the servos previewed then
// (a mix of the old and the new future), not from the new future alone: the ZMP stays inside
// (69.8 mm, as after one rewind; fading from the new future alone put it 13 cm outside the sole).
TEST(WalkingPattern, ARewindDuringAnotherRewindsFadeKeepsTheZmpInside) {
  const std::vector<Footstep> steps = test::ten_steps();
  const std::vector<Footstep> shorter = test::footsteps({WalkCommand::walk_steps(2.5, 0.25)});
  WalkingPatternGenerator g;
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  std::size_t next = 0;
  plan_until(g, steps, next, 1051);
  g.rewind(0, 1050);
  std::size_t again = 0;
  plan_until(g, shorter, again, 1071);
  ASSERT_EQ(g.first_unstarted_step(1070), 0);
  g.rewind(0, 1070);
  plan_rest(g, shorter, 0);
  double margin = std::numeric_limits<double>::infinity();
  for (const TaskSample& s : g.samples()) {
    margin = std::min(margin, signed_distance(g.support_polygon(s), s.zmp));
  }
  std::printf("two rewinds 40 ms apart: min ZMP margin %.1f mm\n", margin * 1e3);
  EXPECT_GT(margin, 0.04);
}

TEST(WalkingPattern, ARewindIntoAFootstepUnderWayOrBeyondThePlanIsRefused) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator g;
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  std::size_t next = 0;
  plan_until(g, steps, next, 2000);
  const int n = static_cast<int>(g.samples().size());
  const int first = g.first_unstarted_step(1500);
  EXPECT_THAT(error_of([&] { g.rewind(first - 1, 1500); }), HasSubstr("not begun before sample"));
  EXPECT_THAT(error_of([&] { g.rewind(first, n + 1); }), HasSubstr("the samples planned"));
  // A swing whose samples stay planned after a rewind cannot be edited any more.
  g.rewind(first, 1500);
  EXPECT_THAT(error_of([&] { g.set_swing_points(first - 1, g.swing_points(first - 1)); }),
              HasSubstr("already planned"));
}

// SSTA's case: raising one swing's supporting points to 0.161 m changes the three-mass ZMP of the
// cart-table motion during that swing, and the correction compensates it.
TEST(WalkingPattern, ASwingEditShowsUpInTheZmpAndIsCompensated) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator base;
  test::plan_all(base, steps);

  WalkingPatternGenerator edited;
  edited.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  for (const Footstep& s : steps) edited.add_footstep(s);
  SwingSupportPoints p = edited.swing_points(4);
  for (std::size_t i = 1; i + 1 < p.w.size(); ++i) p.w[i](2) = 0.161;  // step over exp1's box
  p.w[2](2) = 0.20;
  edited.set_swing_points(4, p);
  edited.finish();
  while (!edited.done()) ASSERT_FALSE(edited.plan_step().empty());

  double changed = 0, apex = 0;
  for (std::size_t k = 0; k < base.samples().size(); ++k) {
    const TaskSample &a = base.samples()[k], &b = edited.samples()[k];
    changed = std::max(changed, (a.zmp_uncorrected - b.zmp_uncorrected).norm());
    if (b.step == 4) apex = std::max(apex, b.p_WF[index(steps[4].swing)].z());
  }
  const ZmpErrors e = zmp_errors(edited);
  double margin = 1.0;
  for (const TaskSample& s : edited.samples()) {
    margin = std::min(margin, signed_distance(edited.support_polygon(s), s.zmp));
  }
  std::printf(
      "raised swing: three-mass ZMP moves by up to %.1f mm; error %.2f mm corrected, "
      "%.2f mm uncorrected; min ZMP margin %.1f mm\n",
      changed * 1e3, e.corrected * 1e3, e.uncorrected * 1e3, margin * 1e3);
  EXPECT_GT(margin, 0.03);
  EXPECT_GE(apex, 0.20 - 1e-9);  // through the raised apex point, not far above it
  EXPECT_LT(apex, 0.23);
  EXPECT_GT(changed, 0.005);
  EXPECT_LT(e.corrected, 0.2 * e.uncorrected);
}

TEST(WalkingPattern, SwingEditsAfterPlanningAndBadEndsAreRejected) {
  const std::vector<Footstep> steps = test::ten_steps();
  WalkingPatternGenerator g;
  test::plan_all(g, steps);
  EXPECT_THAT(
      error_of([&] { g.set_swing_points(2, g.swing_points(2)); }),
      HasSubstr(
          "logic_error: WalkingPatternGenerator::set_swing_points: step 2 is already planned"));
  WalkingPatternGenerator h;
  h.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
  for (const Footstep& s : steps) h.add_footstep(s);
  SwingSupportPoints p = h.swing_points(3);
  p.w.back()(0) += 0.05;
  EXPECT_THAT(error_of([&] { h.set_swing_points(3, p); }), HasSubstr("must stay"));
  p = h.swing_points(3);
  p.w[2](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of([&] { h.set_swing_points(3, p); }), HasSubstr("point 2 must be finite"));
  p = h.swing_points(3);
  p.w[1](2) = -0.01;
  EXPECT_THAT(error_of([&] { h.set_swing_points(3, p); }), HasSubstr("above the floor"));
}

TEST(WalkingPattern, BadFootstepsAndOptionsThrowNamingTheValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  WalkingPatternGenerator g;
  Footstep s{Side::kRight, {0.3, -0.09, 0.0}, 0.05, 1.0};
  Footstep bad = s;
  bad.target.x = nan;
  EXPECT_THAT(error_of([&] { g.add_footstep(bad); }), HasSubstr("target must be finite, got (nan"));
  bad = s;
  bad.step_time = -1.0;
  EXPECT_THAT(error_of([&] { g.add_footstep(bad); }),
              HasSubstr("step_time [s] must be in [0.22, 60], got -1"));
  bad = s;
  bad.step_height = 2.0;
  EXPECT_THAT(error_of([&] { g.add_footstep(bad); }),
              HasSubstr("step_height [m] must be in [0, 1], got 2"));
  EXPECT_THAT(error_of([&] { g.reset({nan, 0, 0}, {0, 0, 0}); }), HasSubstr("feet must be finite"));
  g.finish();
  EXPECT_THAT(error_of([&] { g.add_footstep(s); }), HasSubstr("the walk is finished"));

  auto with = [](auto edit) {
    WalkingOptions o;
    edit(o);
    return error_of([&] { WalkingPatternGenerator x(o); });
  };
  EXPECT_THAT(with([](WalkingOptions& o) { o.sample_time = 0; }),
              HasSubstr("sample_time [s] must be in"));
  EXPECT_THAT(with([&](WalkingOptions& o) { o.com_height = nan; }),
              HasSubstr("com_height [m] must be in [0.1, 5], got nan"));
  EXPECT_THAT(
      with([](WalkingOptions& o) { o.start_hold_time = 0.5; }),
      HasSubstr("start_hold_time [s] (at least preview_horizon) must be in [1.6, 60], got 0.5"));
  EXPECT_THAT(with([](WalkingOptions& o) { o.torso_mass = -1; }), HasSubstr("torso_mass"));
  EXPECT_THAT(with([](WalkingOptions& o) { o.r_input = 0; }), HasSubstr("r_input"));
  EXPECT_THAT(with([](WalkingOptions& o) { o.correction_passes = 0; }),
              HasSubstr("correction_passes must be in [1, 4], got 0"));
}

TEST(WalkingPattern, StandingStillStaysAtRest) {
  WalkingPatternGenerator g;
  test::plan_all(g, {});
  for (const TaskSample& s : g.samples()) {
    ASSERT_EQ(s.p_WCm.head<2>().norm(), 0.0);
    ASSERT_EQ(s.zmp.norm(), 0.0);
  }
}

// A long step from feet side by side (the step over an obstacle): during its single support the
// ZMP reference moves along the stance sole from its centre to long_step_zmp_shift in front, and
// the CoM ends that support further forward than without the shift. The trailing step (lifting
// off 0.48 m behind its stance sole) starts as far behind the centre and ends at it.
TEST(WalkingPattern, ALongStepMovesTheZmpReferenceAlongTheStanceSole) {
  Footstep over;
  over.swing = Side::kRight;
  over.target = {0.48, -0.09, 0.0};
  Footstep trail = over;
  trail.swing = Side::kLeft;
  trail.target = {0.48, 0.09, 0.0};
  WalkingOptions plain_options;
  plain_options.long_step_zmp_shift = 0.0;
  WalkingPatternGenerator shifted, plain(plain_options);
  test::plan_all(shifted, {over, trail});
  test::plan_all(plain, {over, trail});
  const double d = WalkingOptions{}.long_step_zmp_shift;
  ASSERT_GT(d, 0.0);
  std::array<double, 2> first{1e9, 1e9}, last{-1e9, -1e9};
  double com_at_touch_down = 0.0, plain_com_at_touch_down = 0.0;
  for (std::size_t k = 0; k < shifted.samples().size(); ++k) {
    const TaskSample& s = shifted.samples()[k];
    if (s.double_support || s.step < 0 || s.step > 1) continue;
    // Stance: the left sole at (0, 0.09), then the right one at (0.48, -0.09).
    const double centre = s.step == 0 ? 0.0 : 0.48;
    first[s.step] = std::min(first[s.step], s.zmp_ref.x() - centre);
    last[s.step] = std::max(last[s.step], s.zmp_ref.x() - centre);
    EXPECT_NEAR(s.zmp_ref.y(), s.step == 0 ? 0.09 : -0.09, 1e-12);
    if (s.step == 0) {
      com_at_touch_down = s.p_WCm.x();
      plain_com_at_touch_down = plain.samples()[k].p_WCm.x();
    }
  }
  EXPECT_NEAR(first[0], 0.0, 1e-3);
  EXPECT_NEAR(last[0], d, 1e-3);
  EXPECT_NEAR(first[1], -d, 1e-3);
  EXPECT_NEAR(last[1], 0.0, 1e-3);
  std::printf("CoM at the long step's touch-down: x %.4f m with the shift, %.4f m without\n",
              com_at_touch_down, plain_com_at_touch_down);
  EXPECT_GT(com_at_touch_down, plain_com_at_touch_down + 0.15 * d);  // measured: 7.6 mm of 40
  // Ordinary steps (0.3 m) see no shift: the ten-step walk's references are unchanged.
  WalkingPatternGenerator ten, ten_plain(plain_options);
  test::plan_all(ten, test::ten_steps());
  test::plan_all(ten_plain, test::ten_steps());
  ASSERT_EQ(ten.samples().size(), ten_plain.samples().size());
  for (std::size_t k = 0; k < ten.samples().size(); ++k) {
    ASSERT_LT((ten.samples()[k].zmp_ref - ten_plain.samples()[k].zmp_ref).norm(), 1e-12) << k;
  }
  plain_options.long_step_zmp_shift = 0.1;  // more than a third of the 0.22 m sole
  EXPECT_THROW(WalkingPatternGenerator{plain_options}, std::invalid_argument);
}

// A walk with turns and side steps: the support-polygon margin and the rest at the end hold too.
TEST(WalkingPattern, TurnsAndSideStepsKeepTheZmpInside) {
  const std::vector<Footstep> steps =
      test::footsteps({WalkCommand::walk(1.2, 0.3), WalkCommand::turn(M_PI / 2),
                       WalkCommand::side(-0.3), WalkCommand::walk(0.8, 0.4)});
  WalkingPatternGenerator g;
  test::plan_all(g, steps);
  double margin = 1.0;
  for (const TaskSample& s : g.samples()) {
    margin = std::min(margin, signed_distance(g.support_polygon(s), s.zmp));
  }
  const TaskSample& last = g.samples().back();
  std::printf("walk-turn-side-walk (%zu footsteps): min ZMP margin %.1f mm, max error %.2f mm\n",
              steps.size(), margin * 1e3, zmp_errors(g).corrected * 1e3);
  EXPECT_GT(margin, 0.03);
  EXPECT_LT(last.v_WCm.norm(), 2e-4);
  EXPECT_NEAR(last.rpy_WF[0].z(), M_PI / 2, 1e-9);
}

}  // namespace
}  // namespace hurdle::walking
