// Resolved motion rate control: it settles the robot onto a standing reference, tracks a moving
// reference, keeps joints inside their limits, and one control cycle allocates nothing on the
// heap (global operator new and, outside sanitizer builds, malloc are counted).

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "tests/walking/walk_util.hpp"
#include "walking/rmrc.hpp"
#include "walking/walk.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

// For the other tests of this binary (walk_util.hpp): the hooks above count for them too.
namespace hurdle::walking::test {
long allocation_count() { return g_allocations.load(); }
void count_allocations(bool on) { g_counting = on; }
}  // namespace hurdle::walking::test

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  count();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

#if !defined(HURDLE_SANITIZED)
// Eigen allocates through malloc directly: count that too (glibc's real allocator underneath).
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t s) {
  count();
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
#endif

namespace hurdle::walking {
namespace {

Eigen::VectorXd posture(const RobotModel& m) { return nominal_posture(m); }

TaskReference standing(double com_height) {
  TaskReference r;
  r.X_WF[0].translation() = Eigen::Vector3d(0, 0.09, 0);
  r.X_WF[1].translation() = Eigen::Vector3d(0, -0.09, 0);
  r.p_WCm = Eigen::Vector3d(0, 0, com_height);
  return r;
}

struct Fixture : ::testing::Test {
  const RobotModel& model = test::lola();
  const CollisionModel& collision = test::lola_collision();
  ControllerOptions options;
  RobotState initial;
  Fixture() { initial.q = posture(model); }
};

TEST_F(Fixture, SettlesOntoAStandingReference) {
  RmrcController c(model, collision, options, initial, posture(model));
  const CycleReport r = c.settle(standing(0.85));
  EXPECT_TRUE(r.ok);
  EXPECT_LT(r.position_error, 1e-6);
  EXPECT_LT(r.orientation_error, 1e-6);
  EXPECT_GT(r.min_self_distance, 0.0);
  EXPECT_GT(r.min_limit_margin, 0.0);
}

TEST_F(Fixture, SetPostureRefusesAJointItDoesNotHaveAndAnAngleBeyondTheLimits) {
  RmrcController c(model, collision, options, initial, posture(model));
  const int j = model.joint_index("head_tilt");
  c.set_posture(j, -0.3);
  EXPECT_DOUBLE_EQ(c.posture(j), -0.3);
  EXPECT_THROW(c.set_posture(-1, 0.0), std::out_of_range);
  EXPECT_THROW(c.set_posture(model.joint_count(), 0.0), std::out_of_range);
  EXPECT_THROW(c.set_posture(j, model.joint(j).soft_lower - 0.01), std::invalid_argument);
  EXPECT_THROW(c.set_posture(j, std::nan("")), std::invalid_argument);
  EXPECT_DOUBLE_EQ(c.posture(j), -0.3);
}

TEST_F(Fixture, TracksASwayingCentreOfMassAndALiftedFoot) {
  RmrcController c(model, collision, options, initial, posture(model));
  ASSERT_TRUE(c.settle(standing(0.85)).ok);
  double worst_p = 0, worst_o = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * options.dt, w = 2.0 * M_PI * 0.5;
    TaskReference r = standing(0.85);
    r.p_WCm.y() = 0.06 * std::sin(w * t);
    r.v_WCm.y() = 0.06 * w * std::cos(w * t);
    // Lift the right foot 5 cm and back (smooth: 1 - cos).
    r.X_WF[1].translation().z() = 0.025 * (1.0 - std::cos(w * t));
    r.v_WF[1].z() = 0.025 * w * std::sin(w * t);
    const CycleReport& rep = c.step(r);
    ASSERT_TRUE(rep.ok) << "cycle " << k;
    if (k > 0) {
      worst_p = std::max(worst_p, rep.position_error);
      worst_o = std::max(worst_o, rep.orientation_error);
    }
    ASSERT_GT(rep.min_limit_margin, 0.0) << "cycle " << k;
  }
  EXPECT_LT(worst_p, 1e-3);
  EXPECT_LT(worst_o, 0.01);
}

TEST_F(Fixture, ControlCycleAllocatesNothing) {
  RmrcController c(model, collision, options, initial, posture(model));
  TaskReference r = standing(0.85);
  c.settle(r);
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) {
    r.p_WCm.y() = 0.001 * k;
    c.step(r);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST_F(Fixture, RcaCycleWithTenObstaclesAllocatesNothing) {
  ControllerOptions rca = options;
  rca.rca.enabled = true;
  RmrcController c(model, collision, rca, initial, posture(model));
  TaskReference r = standing(0.85);
  c.settle(r);
  // Ten boxes around the right foot, within the activation distance.
  const Eigen::Vector3d foot = c.achieved().X_WF[1].translation();
  for (int i = 0; i < 10; ++i) {
    const double a = 0.6 * i;
    const Eigen::Vector3d p = foot + Eigen::Vector3d(0.2 * std::cos(a), 0.2 * std::sin(a) - 0.05, 0.05);
    c.add_obstacle(static_cast<geometry::ObstacleId>(i + 1),
                   {geometry::Ssv::line(p, p + Eigen::Vector3d(0, 0.05, 0), 0.04)});
  }
  const SwingContext swing{1, 0.3, 0.5};
  c.step(r, swing);
  ASSERT_GT(c.self_collision().pairs_evaluated, 10);
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) c.step(r, swing);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(c.step(r, swing).rca.active_pairs, 0);
}

TEST_F(Fixture, ANanReferenceStopsSafely) {
  RmrcController c(model, collision, options, initial, posture(model));
  c.settle(standing(0.85));
  const RobotState before = c.state();
  TaskReference r = standing(0.85);
  r.v_WCm.x() = std::nan("");
  const CycleReport& rep = c.step(r);
  EXPECT_FALSE(rep.ok);
  EXPECT_TRUE(c.state().q.allFinite());
  EXPECT_LT((c.state().q - before.q).norm(), 1e-12);
}

TEST_F(Fixture, RejectsBadOptionsAndPostures) {
  ControllerOptions bad;
  bad.dt = 0.0;
  EXPECT_THROW(RmrcController(model, collision, bad, initial, posture(model)),
               std::invalid_argument);
  ControllerOptions stiff;  // a null-space step that would overshoot every cycle
  stiff.limit_weight = 50.0;
  EXPECT_THROW(RmrcController(model, collision, stiff, initial, posture(model)),
               std::invalid_argument);
  EXPECT_THROW(RmrcController(model, collision, options, initial, Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::walking
