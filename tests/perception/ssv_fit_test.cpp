#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Min_sphere_of_spheres_d_traits_3.h>
#include <gtest/gtest.h>

#include "geometry/bounding_box.hpp"
#include "geometry/distance.hpp"
#include "geometry/tessellation.hpp"
#include "perception/obstacle_fit.hpp"
#include "perception/ssv_fit.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

bool encloses(const SsvCandidate& c, const Vector3d& p, double tol = 1e-9) {
  for (const auto& s : c.ssvs) {
    if (geometry::distance(geometry::Ssv::point(p, 0.0), s).distance <= tol) return true;
  }
  return false;
}

// The selection rule of fit_ssvs: less volume, and below 0.8 times with more SSVs.
bool beats(const SsvCandidate& c, const SsvCandidate& chosen) {
  return c.volume < (c.ssvs.size() > chosen.ssvs.size() ? 0.8 : 1.0) * chosen.volume;
}

std::vector<Vector3d> sample_box(std::mt19937& rng, const Vector3d& size, int n) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(size));
  return out;
}

TEST(SsvFit, EveryCandidateEnclosesEveryPointAndTheLeastVolumeWins) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Vector3d size(0.02 + u(rng), 0.02 + u(rng) * (k % 3 == 0 ? 0.01 : 1.0), 0.02 + u(rng));
    auto pts = sample_box(rng, size, 20 + static_cast<int>(u(rng) * 500));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(u(rng) * 6, Vector3d(u(rng), u(rng), u(rng) + 0.1).normalized())
            .toRotationMatrix();
    for (auto& p : pts) p = R * p + Vector3d(3, 1, 0.5);
    const double margin = 0.005;
    const SsvFit fit = fit_ssvs(pts, margin, 3, 0.0, Vector3d::Zero(), false);
    ASSERT_EQ(fit.candidates.size(), 5u);  // point, line, triangle, 2 SSVs, 3 SSVs
    // Sets fitted only where their fit on the cut search's points would win: the same choice.
    const SsvFit pruned = fit_ssvs(pts, margin);
    EXPECT_GE(pruned.candidates.size(), 3u);
    EXPECT_STREQ(pruned.best().kind, fit.best().kind) << "case " << k;
    EXPECT_DOUBLE_EQ(pruned.best().volume, fit.best().volume) << "case " << k;
    const SsvFit slabs = fit_ssvs(pts, margin, 3, 0.0, Vector3d::UnitZ(), false);
    const SsvFit slabs_pruned = fit_ssvs(pts, margin, 3, 0.0, Vector3d::UnitZ());
    EXPECT_STREQ(slabs_pruned.best().kind, slabs.best().kind) << "case " << k;
    EXPECT_DOUBLE_EQ(slabs_pruned.best().volume, slabs.best().volume) << "case " << k;
    // Both slabs (the least-area one and the one along x) on the turned boxes: every point at
    // least `margin` inside too.
    int slab_count = 0;
    for (const auto& c : slabs.candidates) {
      if (std::string(c.kind) != "slab") continue;
      ++slab_count;
      for (const auto& p : pts) ASSERT_TRUE(encloses(c, p, -margin + 1e-9)) << "slab, case " << k;
    }
    EXPECT_EQ(slab_count, 2) << "case " << k;
    for (const auto& c : fit.candidates) {
      for (const auto& p : pts) ASSERT_TRUE(encloses(c, p)) << c.kind << " case " << k;
      EXPECT_GT(c.volume, 0.0);
      EXPECT_FALSE(beats(c, fit.best())) << c.kind << " beats " << fit.best().kind;
      // The margin is really there: points lie at least `margin` inside.
      for (const auto& p : pts) {
        double inside = 1e9;
        for (const auto& s : c.ssvs)
          inside = std::min(inside, geometry::distance(geometry::Ssv::point(p, 0), s).distance);
        ASSERT_LE(inside, -margin + 1e-9) << c.kind;
      }
    }
  }
}

// The point candidate, solved on a subset and the points it left outside, is CGAL's minimal
// sphere of all the points (surfaces, blobs and rods of up to 20,000 points).
// fit_obstacle's choice among fit_ssvs' candidates: with box_weight 0 the least SSV volume (as
// fit_ssvs chooses); with the box weighed, the least SSV volume plus the volume of the SSVs'
// box aligned with W, a candidate with more SSVs winning only below 0.8 times (checked against
// every candidate of fit_ssvs on the same points). On blobs with a trail of unseen points behind
// them (what a frame's dropouts add) the weighed choice's boxes are smaller.
TEST(SsvFit, FitObstacleWeighsTheBoxesOfTheCandidates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> size(0.05, 0.4), trail(0.0, 0.5), h(0.07, 0.3);
  FloorPlane floor;
  floor.found = true;
  int differ = 0;
  double box0 = 0.0, box1 = 0.0;
  const auto box_volume = [](const std::vector<geometry::Ssv>& ssvs) {
    const geometry::AxisAlignedBox b = geometry::axis_aligned_box(ssvs);
    return (b.max - b.min).prod();
  };
  for (int k = 0; k < 40; ++k) {
    const Vector3d extent(size(rng), size(rng), size(rng));
    std::vector<Vector3d> measured = sample_box(rng, extent, 300), unseen;
    for (Vector3d& p : measured) p.z() += 0.5 * extent.z() + 0.06;  // above the foot band
    const double reach = trail(rng);
    for (int i = 0; i < 60; ++i) {
      unseen.emplace_back(0.5 * extent.x() + reach * i / 59.0, 0.0, h(rng));
    }
    const ObstaclePoints in{measured, {}, unseen, 2.0};
    FitOptions weighed, plain;
    plain.box_weight = 0.0;
    const ObstacleFit f1 = fit_obstacle(in, floor, weighed), f0 = fit_obstacle(in, floor, plain);
    std::vector<Vector3d> pts = measured;
    pts.insert(pts.end(), unseen.begin(), unseen.end());
    const SsvFit all = fit_ssvs(pts, f1.margin, weighed.max_ssvs, f1.overlap, floor.normal);
    EXPECT_EQ(std::string(f0.kind), all.best().kind) << k;
    EXPECT_DOUBLE_EQ(f0.volume, all.best().volume) << k;
    const SsvCandidate* best = nullptr;
    double best_score = 0.0;
    for (const SsvCandidate& c : all.candidates) {
      const double score = c.volume + box_volume(c.ssvs);
      if (!best || score < (c.ssvs.size() > best->ssvs.size() ? 0.8 : 1.0) * best_score) {
        best = &c;
        best_score = score;
      }
    }
    ASSERT_NE(best, nullptr);
    EXPECT_EQ(std::string(f1.kind), best->kind) << k;
    EXPECT_DOUBLE_EQ(f1.volume, best->volume) << k;
    differ += std::string(f0.kind) != f1.kind;
    box0 += box_volume(f0.ssvs);
    box1 += box_volume(f1.ssvs);
  }
  std::printf("the box term changed %d of 40 choices; boxes %.4f m^3 weighed, %.4f m^3 plain\n",
              differ, box1, box0);
  EXPECT_GT(differ, 0) << "the box term never changed the choice";
  EXPECT_LT(box1, box0);
}

TEST(SsvFit, ThePointCandidateIsTheMinimalSphereOfAllThePoints) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Traits = CGAL::Min_sphere_of_spheres_d_traits_3<K, double>;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    const int n = 3 + static_cast<int>((0.5 + 0.5 * u(rng)) * 20000);
    std::vector<Vector3d> pts;
    for (int i = 0; i < n; ++i) {
      Vector3d p(u(rng), u(rng), u(rng));
      if (k % 3 == 0) p = p.normalized();                            // a sphere's surface
      if (k % 3 == 1) p = p.cwiseProduct(Vector3d(0.6, 0.2, 0.01));  // a plate
      pts.push_back(p + Vector3d(2.0, 0.5, 0.3));
    }
    std::vector<Traits::Sphere> all;
    for (const auto& p : pts) all.emplace_back(K::Point_3(p.x(), p.y(), p.z()), 0.0);
    CGAL::Min_sphere_of_spheres_d<Traits> ms(all.begin(), all.end());
    Vector3d c;
    auto it = ms.center_cartesian_begin();
    for (int i = 0; i < 3; ++i, ++it) c[i] = *it;
    const SsvFit fit = fit_ssvs(pts, 0.01, 1);
    const geometry::Ssv& s = fit.candidates.at(0).ssvs.at(0);
    ASSERT_STREQ(fit.candidates[0].kind, "point");
    EXPECT_NEAR(s.radius() - 0.01, ms.radius(), 1e-9) << "case " << k << ", " << n << " points";
    EXPECT_LE((s.vertex(0) - c).norm(), 1e-6) << "case " << k;
  }
}

// Large clusters, where the sets' cuts are searched on every 8th to 80th point: pruning by the
// search's estimate makes the same choice as fitting every set (boxes, plates, L shapes).
TEST(SsvFit, PruningSetsOnLargeClustersKeepsTheChoice) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 24; ++k) {
    const int n = 2000 + static_cast<int>(u(rng) * 18000);
    std::vector<Vector3d> pts =
        sample_box(rng, Vector3d(0.05 + u(rng), 0.05 + u(rng), 0.02 + 0.5 * u(rng)), n);
    if (k % 3 == 2) {  // an L: a second box beside the first
      const auto arm = sample_box(rng, Vector3d(0.1, 0.6, 0.3), n / 2);
      for (const auto& p : arm) pts.push_back(p + Vector3d(0.5, 0.3, 0.0));
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(u(rng) * 6, Vector3d::UnitZ()).toRotationMatrix();
    for (auto& p : pts) p = R * p + Vector3d(2, 0, 0.3);
    for (const Vector3d& up : {Vector3d::Zero().eval(), Vector3d::UnitZ().eval()}) {
      const SsvFit all = fit_ssvs(pts, 0.01, 3, 0.03, up, false);
      const SsvFit pruned = fit_ssvs(pts, 0.01, 3, 0.03, up);
      EXPECT_STREQ(pruned.best().kind, all.best().kind) << "case " << k << ", " << pts.size();
      EXPECT_DOUBLE_EQ(pruned.best().volume, all.best().volume) << "case " << k;
    }
  }
}

TEST(SsvFit, ShapesPickTheirSsvType) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector3d> rod, plate, ball;
  for (int i = 0; i < 400; ++i) {
    rod.emplace_back(u(rng) * 0.5, u(rng) * 0.01, u(rng) * 0.01);
    plate.emplace_back(u(rng) * 0.3, u(rng) * 0.3, u(rng) * 0.003);
    Vector3d b(u(rng), u(rng), u(rng));
    ball.push_back(b.normalized() * 0.2);
  }
  EXPECT_STREQ(fit_ssvs(rod, 0.001).best().kind, "line");
  EXPECT_STREQ(fit_ssvs(ball, 0.001).best().kind, "point");
  EXPECT_STREQ(fit_ssvs(plate, 0.001, 1).best().kind, "triangle");
  // A square plate: a triangle enclosing it has twice its area, two triangles cut along a
  // diagonal as little as the square; whichever wins, its SSVs are triangles.
  const SsvFit fit = fit_ssvs(plate, 0.001);
  for (const auto& s : fit.best().ssvs) EXPECT_EQ(s.type(), geometry::SsvType::kTriangle);
  EXPECT_LE(fit.best().volume, fit_ssvs(plate, 0.001, 1).best().volume);
}

// An L of two bars and a long obstacle of two parts far apart: a set of SSVs is tighter than any
// single SSV and still encloses every point with the margin; with a third bar (a U), three.
TEST(SsvFit, LShapedAndTwoPartObstaclesGetSets) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto bar = [&](const Vector3d& lo, const Vector3d& hi, int n, std::vector<Vector3d>& out) {
    for (int i = 0; i < n; ++i)
      out.push_back(lo + Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo));
  };
  std::vector<Vector3d> ell, pair, yoke;
  bar({0, 0, 0}, {0.6, 0.08, 0.3}, 600, ell);  // an L seen from above, 30 cm high
  bar({0, 0.08, 0}, {0.08, 0.6, 0.3}, 600, ell);
  bar({0, 0, 0}, {0.25, 0.1, 0.1}, 400, pair);  // two low blocks 1 m apart, one cluster
  bar({1.0, 0, 0}, {1.25, 0.1, 0.1}, 400, pair);
  yoke = ell;  // a U: the L and a third bar
  bar({0.52, 0.08, 0}, {0.6, 0.6, 0.3}, 600, yoke);
  const double margin = 0.01;
  for (const auto* set : {&ell, &pair, &yoke}) {
    const SsvFit fit = fit_ssvs(*set, margin);
    const SsvCandidate& best = fit.best();
    ASSERT_GE(best.ssvs.size(), 2u) << best.kind;
    for (const auto& c : fit.candidates) {
      if (c.ssvs.size() == 1) {
        EXPECT_LT(best.volume, 0.8 * c.volume) << c.kind;
      }
    }
    for (const auto& p : *set) {
      double inside = 1e9;
      for (const auto& s : best.ssvs)
        inside = std::min(inside, geometry::distance(geometry::Ssv::point(p, 0), s).distance);
      ASSERT_LE(inside, -margin + 1e-9);
    }
    // Single SSVs only when asked.
    EXPECT_EQ(fit_ssvs(*set, margin, 1).best().ssvs.size(), 1u);
  }
  EXPECT_STREQ(fit_ssvs(yoke, margin).best().kind, "3 SSVs");
  EXPECT_STREQ(fit_ssvs(yoke, margin, 2).best().kind, "2 SSVs");
  EXPECT_THROW(fit_ssvs(ell, margin, 4), std::invalid_argument);
  EXPECT_THROW(fit_ssvs(ell, margin, 3, -1.0), std::invalid_argument);
}

TEST(SsvFit, DegenerateClustersAndBadInput) {
  // One, two and three points; collinear and coincident points.
  const std::vector<std::vector<Vector3d>> sets = {{{1, 2, 3}},
                                                   {{0, 0, 0}, {1, 0, 0}},
                                                   {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                                   {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}},
                                                   {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}}};
  // Also with `up`: the slabs (vertical and collinear points, a single point) too.
  for (const Vector3d& up : {Vector3d(0, 0, 0), Vector3d(0, 0, 1), Vector3d(1, 0, 0)}) {
    for (const auto& pts : sets) {
      const SsvFit fit = fit_ssvs(pts, 0.01, 3, 0.0, up);
      ASSERT_GE(fit.chosen, 0);
      for (const auto& c : fit.candidates) {
        for (const auto& s : c.ssvs) {
          for (int i = 0; i < s.vertex_count(); ++i) ASSERT_TRUE(s.vertex(i).allFinite());
          ASSERT_TRUE(std::isfinite(s.radius()));
        }
        EXPECT_TRUE(std::isfinite(c.volume)) << c.kind;
        for (const auto& p : pts)
          ASSERT_TRUE(encloses(c, p)) << c.kind << " with " << pts.size() << " points";
      }
    }
  }
  EXPECT_EQ(fit_ssvs(std::vector<Vector3d>{}, 0.01).chosen, -1);
  EXPECT_THROW(fit_ssvs(std::vector<Vector3d>{{0, 0, NAN}}, 0.01), std::invalid_argument);
  EXPECT_THROW(fit_ssvs(std::vector<Vector3d>{{0, 0, 0}}, -1), std::invalid_argument);
}

TEST(SsvFit, VolumeMatchesSteiner) {
  EXPECT_NEAR(ssv_volume(geometry::Ssv::point({0, 0, 0}, 1)), 4.0 / 3 * M_PI, 1e-12);
  EXPECT_NEAR(ssv_volume(geometry::Ssv::line({0, 0, 0}, {2, 0, 0}, 1)), 2 * M_PI + 4.0 / 3 * M_PI,
              1e-12);
  // A triangle-SSV against its tessellation.
  const geometry::Ssv t = geometry::Ssv::triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.2);
  const auto m = geometry::tessellate(t, 2e-4);
  EXPECT_LE(m.mesh.volume(), ssv_volume(t));
  EXPECT_GE(m.mesh.volume(), ssv_volume(t) * (1 - 5e-3));
}

}  // namespace
}  // namespace hurdle::perception

namespace hurdle::perception {
namespace {

// A flat box on a (slightly tilted) floor: the slab, a rectangle of two triangle-SSVs of about
// half the box's height, encloses every point with the margin, wins against every single SSV,
// and its volume (Steiner's formula of the rectangle) matches a Monte Carlo estimate of the
// union of its two SSVs.
// The slab's search set against all points: on random clouds (inside boxes, on their
// surfaces as a depth sensor sees them, in blobs) and random rectangles through the box's
// centre with each edge pulled in by at most half its side, the farthest point's distance from
// the rectangle is the same over the octant maxima as over every point; and no maximum is
// dominated by another point.
TEST(SsvFit, OctantMaximaKeepTheFarthestPointFromAnyCentredRectangle) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::size_t kept = 0, total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d size(0.05 + u(rng), 0.05 + u(rng), 0.05 + u(rng));
    std::vector<Vector3d> q = sample_box(rng, size, 50 + trial * 10);
    if (trial % 3 == 1) {  // on the faces a camera sees: top and front, with noise
      for (Vector3d& p : q) {
        (u(rng) < 0.5 ? p.z() : p.x()) = 0.5 * size[u(rng) < 0.5 ? 2 : 0];
        p += 0.003 * Vector3d(g(rng), g(rng), g(rng));
      }
    } else if (trial % 3 == 2) {
      for (Vector3d& p : q) p = 0.3 * Vector3d(g(rng), g(rng), g(rng)).cwiseProduct(size);
    }
    Vector3d lo = q.front(), hi = q.front();
    for (const Vector3d& p : q) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vector3d c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const std::size_t step = 1 + trial % 4;
    const std::vector<Vector3d> m = octant_maxima(q, c, step);
    kept += m.size();
    total += (q.size() + step - 1) / step;
    for (int r = 0; r < 20; ++r) {
      const int k = r % 3, i = (k + 1) % 3, j = (k + 2) % 3;
      const double e[4] = {half[i] * u(rng), half[i] * u(rng), half[j] * u(rng), half[j] * u(rng)};
      auto dist2 = [&](const Vector3d& p) {
        const double di = std::max({0.0, lo[i] + e[0] - p[i], p[i] - (hi[i] - e[1])});
        const double dj = std::max({0.0, lo[j] + e[2] - p[j], p[j] - (hi[j] - e[3])});
        return di * di + dj * dj + (p[k] - c[k]) * (p[k] - c[k]);
      };
      double all = 0.0, front = 0.0;
      for (std::size_t n = 0; n < q.size(); n += step) all = std::max(all, dist2(q[n]));
      for (const Vector3d& p : m) front = std::max(front, dist2(p));
      ASSERT_EQ(front, all) << "trial " << trial << " rectangle " << r;
    }
    for (const Vector3d& a : m) {
      const Vector3d da = a - c;
      for (std::size_t n = 0; n < q.size(); n += step) {
        const Vector3d db = q[n] - c;
        const bool same_octant = (da.array() < 0.0).matrix() == (db.array() < 0.0).matrix();
        const bool dominates = (db.cwiseAbs().array() >= da.cwiseAbs().array()).all() &&
                               (db.cwiseAbs().array() > da.cwiseAbs().array()).any();
        ASSERT_FALSE(same_octant && dominates) << "trial " << trial;
      }
    }
  }
  std::printf("octant maxima: %zu of %zu points kept\n", kept, total);
  EXPECT_LT(kept, total / 2);
}

TEST(SsvFit, SlabEnclosesAFlatBoxWithAboutHalfItsHeight) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    const Vector3d size(0.1 + 0.5 * u(rng), 0.1 + 0.5 * u(rng), 0.0);
    const double height = (0.1 + 0.23 * u(rng)) * std::min(size.x(), size.y());
    auto pts = sample_box(rng, Vector3d(size.x(), size.y(), height), 400);
    const Vector3d up = Vector3d(0.05 * (u(rng) - 0.5), 0.05 * (u(rng) - 0.5), 1.0).normalized();
    const Eigen::Matrix3d R =
        Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), up) *
        Eigen::AngleAxisd(u(rng) * 6.28, Vector3d::UnitZ()).toRotationMatrix();
    for (auto& p : pts) p = R * p + Vector3d(2.0, -0.3, 0.5 * height);
    const double margin = 0.005;
    const SsvFit fit = fit_ssvs(pts, margin, 3, 0.0, up);
    // Two slabs (the footprint's least-area rectangle, and one along W's x), each enclosing
    // every point; the smaller is judged.
    const SsvCandidate* slab = nullptr;
    int slabs = 0;
    for (const auto& c : fit.candidates) {
      if (std::string(c.kind) != "slab") continue;
      ++slabs;
      ASSERT_EQ(c.ssvs.size(), 2u);
      for (const auto& p : pts) ASSERT_TRUE(encloses(c, p, -margin + 1e-9)) << "case " << k;
      if (!slab || c.volume < slab->volume) slab = &c;
    }
    ASSERT_NE(slab, nullptr) << "case " << k;
    EXPECT_EQ(slabs, 2) << "case " << k;
    // Tight: a radius of at most sqrt(5) half heights plus the margin,
    // at most 2.5 times the box's volume, and better than the best single SSV by the set rule.
    EXPECT_LE(slab->ssvs[0].radius(), std::sqrt(5.0) * 0.5 * height + margin + 1e-9);
    EXPECT_LE(slab->volume, 2.5 * size.x() * size.y() * height) << "case " << k;
    EXPECT_STREQ(fit.best().kind, "slab") << "case " << k;
    const SsvFit single = fit_ssvs(pts, margin, 1, 0.0, up);
    EXPECT_LT(slab->volume, 0.8 * single.best().volume) << "case " << k;
    if (k < 5) {  // the volume against Monte Carlo, seeded, in the union's bounding box
      const geometry::AxisAlignedBox bb = geometry::axis_aligned_box(slab->ssvs);
      std::uniform_real_distribution<double> ux(bb.min.x(), bb.max.x()), uy(bb.min.y(), bb.max.y()),
          uz(bb.min.z(), bb.max.z());
      constexpr int kSamples = 40000;
      int in = 0;
      for (int i = 0; i < kSamples; ++i) {
        const geometry::Ssv q = geometry::Ssv::point(Vector3d(ux(rng), uy(rng), uz(rng)), 0.0);
        in += geometry::distance(q, slab->ssvs[0]).distance <= 0.0 ||
              geometry::distance(q, slab->ssvs[1]).distance <= 0.0;
      }
      const double estimate = bb.size().prod() * in / kSamples;
      EXPECT_NEAR(slab->volume, estimate, 0.02 * estimate) << "case " << k;
    }
  }
  // Without `up`, or with one SSV, there is no slab.
  auto pts = sample_box(rng, Vector3d(0.4, 0.3, 0.05), 200);
  for (const auto& c : fit_ssvs(pts, 0.005).candidates) EXPECT_STRNE(c.kind, "slab");
  for (const auto& c : fit_ssvs(pts, 0.005, 1, 0.0, Vector3d::UnitZ()).candidates)
    EXPECT_STRNE(c.kind, "slab");
  EXPECT_THROW(fit_ssvs(pts, 0.005, 3, 0.0, Vector3d(NAN, 0, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::perception
