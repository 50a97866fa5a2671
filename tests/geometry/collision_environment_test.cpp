#include <gmock/gmock.h>

#include "geometry/collision_environment.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;

std::vector<Ssv> random_ssvs(test::Random& rnd, const Vector3d& c, double size) {
  std::vector<Ssv> out;
  const int n = rnd.integer(1, 3);
  for (int i = 0; i < n; ++i) {
    out.push_back(test::random_ssv(rnd, static_cast<SsvType>(rnd.integer(0, 2)), c, size)
                      .with_radius(rnd.uniform(0.0, 0.1)));
  }
  return out;
}

TEST(CollisionEnvironment, AddUpdateRemoveObstacles) {
  CollisionEnvironment env;
  const int s = env.add_segment("foot", {Ssv::line({0, 0, 0}, {0.2, 0, 0}, 0.03)});
  env.add_obstacle(7, {Ssv::point({1, 0, 0}, 0.1)});
  env.add_obstacle(9, {Ssv::point({0.5, 0, 0}, 0.1)});
  EXPECT_EQ(env.obstacle_count(), 2);
  EXPECT_TRUE(env.has_obstacle(7));
  EXPECT_THROW(env.add_obstacle(7, {Ssv::point({0, 0, 0}, 0.1)}), std::invalid_argument);
  EXPECT_THROW(env.add_obstacle(8, {}), std::invalid_argument);

  std::vector<Eigen::Isometry3d> X(1, Eigen::Isometry3d::Identity());
  CollisionResult r;
  env.evaluate(X, r);
  ASSERT_EQ(r.obstacle_pairs.size(), 2u);
  ASSERT_NE(r.closest_obstacle_pair(), nullptr);
  EXPECT_EQ(r.closest_obstacle_pair()->obstacle_id, 9u);
  EXPECT_NEAR(r.closest_obstacle_pair()->closest.distance, 0.3 - 0.13, 1e-12);
  EXPECT_EQ(r.closest_obstacle_pair()->segment, s);

  env.update_obstacle(9, {Ssv::point({0.2, 0.5, 0}, 0.1)});
  env.evaluate(X, r);
  EXPECT_NEAR(r.obstacle_pairs[1].closest.distance, 0.5 - 0.13, 1e-12);
  env.remove_obstacle(9);
  EXPECT_FALSE(env.has_obstacle(9));
  env.evaluate(X, r);
  ASSERT_EQ(r.obstacle_pairs.size(), 1u);
  EXPECT_EQ(r.obstacle_pairs[0].obstacle_id, 7u);
  EXPECT_THROW(env.remove_obstacle(9), std::out_of_range);
  EXPECT_THROW(env.update_obstacle(9, {Ssv::point({0, 0, 0}, 0.1)}), std::out_of_range);
}

TEST(CollisionEnvironment, RejectsBadTopologyAndPoses) {
  CollisionEnvironment env;
  EXPECT_THROW(env.add_segment("empty", {}), std::invalid_argument);
  env.add_segment("a", {Ssv::point({0, 0, 0}, 0.1)});
  env.add_segment("b", {Ssv::point({1, 0, 0}, 0.1)});
  EXPECT_THROW(env.add_self_pair(0, 0), std::invalid_argument);
  EXPECT_THROW(env.add_self_pair(0, 5), std::invalid_argument);
  env.add_self_pair(0, 1);
  EXPECT_THROW(env.add_self_pair(1, 0), std::invalid_argument);
  EXPECT_THROW(env.set_obstacle_segments({3}), std::invalid_argument);
  CollisionResult r;
  std::vector<Eigen::Isometry3d> X(1, Eigen::Isometry3d::Identity());
  try {
    env.evaluate(X, r);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected 2 segment poses, got 1"));
  }
  CollisionEnvironment::Options bad;
  bad.obstacle_activation_distance = -1;
  EXPECT_THROW(CollisionEnvironment{bad}, std::invalid_argument);
}

// Random robots and obstacles: culling must return exactly the distances of the full
// evaluation for every pair within its activation distance, and never cull a closer pair.
TEST(CollisionEnvironment, CullingMatchesAllPairsOnRandomConfigurations) {
  test::Random rnd(2024);
  int culled_total = 0, within = 0;
  for (int config = 0; config < 600; ++config) {
    CollisionEnvironment::Options opt;
    opt.self_activation_distance = rnd.uniform(0.0, 0.2);
    opt.obstacle_activation_distance = rnd.uniform(0.0, 0.5);
    CollisionEnvironment culled(opt);
    opt.culling = false;
    CollisionEnvironment full(opt);
    const int segments = rnd.integer(2, 12);
    for (int s = 0; s < segments; ++s) {
      auto ssvs = random_ssvs(rnd, Vector3d::Zero(), rnd.uniform(0.05, 0.4));
      culled.add_segment("s" + std::to_string(s), ssvs);
      full.add_segment("s" + std::to_string(s), ssvs);
    }
    for (int i = 0; i < segments; ++i) {
      for (int j = i + 1; j < segments; ++j) {
        if (rnd.chance(0.6)) {
          culled.add_self_pair(i, j);
          full.add_self_pair(i, j);
        }
      }
    }
    if (rnd.chance(0.5)) {
      std::vector<int> some;
      for (int s = 0; s < segments; ++s) {
        if (rnd.chance(0.5)) some.push_back(s);
      }
      culled.set_obstacle_segments(some);
      full.set_obstacle_segments(some);
    }
    const int obstacles = rnd.integer(0, 10);
    for (int k = 0; k < obstacles; ++k) {
      auto ssvs = random_ssvs(rnd, rnd.in_ball(1.5), rnd.uniform(0.05, 0.5));
      culled.add_obstacle(static_cast<ObstacleId>(100 + k), ssvs);
      full.add_obstacle(static_cast<ObstacleId>(100 + k), ssvs);
    }
    std::vector<Eigen::Isometry3d> X;
    for (int s = 0; s < segments; ++s) X.push_back(rnd.pose(0.6));
    CollisionResult rc, rf;
    culled.evaluate(X, rc);
    full.evaluate(X, rf);
    culled_total += rc.obstacles_culled;

    // The BBL encloses every posed SSV.
    for (const Ssv& s : rc.posed_ssvs) {
      for (int i = 0; i < s.vertex_count(); ++i) {
        const double d = test::naive_segment_distance(s.vertex(i), rc.bounding_line.vertex(0),
                                                      rc.bounding_line.vertex(1));
        ASSERT_LE(d + s.radius(), rc.bounding_line.radius() + 1e-9);
      }
    }

    auto compare = [&](const std::vector<PairDistance>& c, const std::vector<PairDistance>& f,
                       double activation) {
      ASSERT_EQ(c.size(), f.size());
      for (std::size_t p = 0; p < c.size(); ++p) {
        ASSERT_TRUE(f[p].evaluated);
        // The full result against an independent brute force over the posed SSVs.
        ASSERT_EQ(c[p].segment, f[p].segment);
        if (f[p].closest.distance <= activation) {
          ++within;
          ASSERT_TRUE(c[p].evaluated) << "pair " << p << " culled at " << f[p].closest.distance;
          ASSERT_EQ(c[p].closest.distance, f[p].closest.distance);
          ASSERT_EQ((c[p].closest.p_core_A - f[p].closest.p_core_A).norm(), 0.0);
        } else if (!c[p].evaluated) {
          ASSERT_LE(c[p].closest.distance, f[p].closest.distance + 1e-12);  // a lower bound
          ASSERT_GT(c[p].closest.distance, activation);
        } else {
          ASSERT_EQ(c[p].closest.distance, f[p].closest.distance);
        }
      }
    };
    compare(rc.self_pairs, rf.self_pairs, opt.self_activation_distance);
    compare(rc.obstacle_pairs, rf.obstacle_pairs, opt.obstacle_activation_distance);

    // The full evaluation equals the minimum over all posed SSV pairs.
    for (const PairDistance& p : rf.self_pairs) {
      double best = std::numeric_limits<double>::infinity();
      for (const Ssv& a : full.segment_ssvs(p.segment)) {
        for (const Ssv& b : full.segment_ssvs(p.other)) {
          best = std::min(best, distance(a.transformed(X[static_cast<std::size_t>(p.segment)]),
                                         b.transformed(X[static_cast<std::size_t>(p.other)]))
                                    .distance);
        }
      }
      ASSERT_NEAR(p.closest.distance, best, 1e-12);
    }
    for (const PairDistance& p : rf.obstacle_pairs) {
      double best = std::numeric_limits<double>::infinity();
      for (const Ssv& a : full.segment_ssvs(p.segment)) {
        for (const Ssv& b : full.obstacle_ssvs(p.obstacle_id)) {
          best = std::min(
              best, distance(a.transformed(X[static_cast<std::size_t>(p.segment)]), b).distance);
        }
      }
      ASSERT_NEAR(p.closest.distance, best, 1e-12);
    }
  }
  EXPECT_GT(culled_total, 100);  // culling happened
  EXPECT_GT(within, 1000);       // and there were close pairs to get right
}

}  // namespace
}  // namespace hurdle::geometry

namespace hurdle::geometry {
namespace {

// Every field of every evaluated pair is exactly what distance() gives for the first closest SSV
// pair, also for touching cores and line-point pairs.
TEST(CollisionEnvironment, EveryPairEqualsScalarDistanceExactly) {
  test::Random rnd(31337);
  int touching = 0, compared = 0;
  for (int config = 0; config < 300; ++config) {
    CollisionEnvironment::Options opt;
    opt.culling = false;
    CollisionEnvironment env(opt);
    const int segments = rnd.integer(1, 8);
    std::vector<Eigen::Isometry3d> X;
    for (int s = 0; s < segments; ++s) {
      env.add_segment("s", random_ssvs(rnd, Vector3d::Zero(), rnd.uniform(0.05, 0.4)));
      X.push_back(rnd.pose(0.6));
    }
    for (int i = 0; i < segments; ++i) {
      for (int j = i + 1; j < segments; ++j) {
        if (rnd.chance(0.6)) env.add_self_pair(i, j);
      }
    }
    const int obstacles = rnd.integer(0, 6);
    for (int k = 0; k < obstacles; ++k) {
      std::vector<Ssv> ssvs = random_ssvs(rnd, rnd.in_ball(1.0), rnd.uniform(0.05, 0.5));
      // Touching cores: a point or a segment end on a posed robot core.
      const int s = rnd.integer(0, segments - 1);
      const Ssv& r = env.segment_ssvs(s)[0];
      const Vector3d on = X[static_cast<std::size_t>(s)] *
                          (r.vertex(0) + (r.vertex(r.vertex_count() - 1) - r.vertex(0)) * 0.5);
      ssvs.push_back(rnd.chance(0.5) ? Ssv::point(on, 0.02)
                                     : Ssv::line(on, on + rnd.unit() * 0.2, 0.02));
      env.add_obstacle(static_cast<ObstacleId>(k), ssvs);
    }
    CollisionResult result;
    env.evaluate(X, result);
    auto check = [&](const PairDistance& p, std::span<const Ssv> b, bool posed_b) {
      SsvDistance best{};
      best.distance = std::numeric_limits<double>::infinity();
      int bi = -1, bj = -1;
      const auto& a = env.segment_ssvs(p.segment);
      for (std::size_t i = 0; i < a.size(); ++i) {
        for (std::size_t j = 0; j < b.size(); ++j) {
          const Ssv other = posed_b ? b[j].transformed(X[static_cast<std::size_t>(p.other)]) : b[j];
          const SsvDistance d =
              distance(a[i].transformed(X[static_cast<std::size_t>(p.segment)]), other);
          if (d.distance < best.distance) {
            best = d;
            bi = static_cast<int>(i);
            bj = static_cast<int>(j);
          }
        }
      }
      ASSERT_TRUE(p.evaluated);
      ASSERT_EQ(p.ssv, bi);
      ASSERT_EQ(p.other_ssv, bj);
      ASSERT_EQ(p.closest.distance, best.distance);
      ASSERT_EQ(p.closest.core_distance, best.core_distance);
      ASSERT_EQ(p.closest.p_core_A, best.p_core_A);
      ASSERT_EQ(p.closest.p_core_B, best.p_core_B);
      ASSERT_EQ(p.closest.p_surface_A, best.p_surface_A);
      ASSERT_EQ(p.closest.p_surface_B, best.p_surface_B);
      ASSERT_EQ(p.closest.n_BA, best.n_BA);
      if (best.core_distance <= kTouchingDistance) ++touching;
      ++compared;
    };
    for (const PairDistance& p : result.self_pairs) {
      SCOPED_TRACE(::testing::Message()
                   << "config " << config << ", self pair " << p.segment << "-" << p.other);
      check(p, env.segment_ssvs(p.other), true);
    }
    for (const PairDistance& p : result.obstacle_pairs) {
      SCOPED_TRACE(::testing::Message() << "config " << config << ", obstacle " << p.obstacle_id
                                        << ", segment " << p.segment);
      check(p, env.obstacle_ssvs(p.obstacle_id), false);
    }
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(touching, 50);  // the touching rule was exercised
}

}  // namespace
}  // namespace hurdle::geometry
