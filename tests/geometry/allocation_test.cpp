// The collision environment's evaluate() allocates nothing once its result has the
// environment's size (it runs inside the 2 ms control cycle). Counts global operator new.

#include <atomic>
#include <cstdlib>
#include <new>

#include "geometry/collision_environment.hpp"
#include "tests/geometry/test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC flags free() on memory from a replaced operator new as mismatched; here both sides are
// malloc/free by construction.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace hurdle::geometry {
namespace {

TEST(Allocation, EvaluateAllocatesNothingOnceSized) {
  test::Random rnd(9);
  CollisionEnvironment env;
  for (int s = 0; s < 10; ++s) {
    env.add_segment("s", {Ssv::line({0, 0, 0}, {0, 0, 0.3}, 0.05), Ssv::point({0, 0, 0.4}, 0.06)});
  }
  for (int i = 0; i < 10; ++i) {
    for (int j = i + 2; j < 10; ++j) env.add_self_pair(i, j);
  }
  for (int k = 0; k < 5; ++k) {
    env.add_obstacle(static_cast<ObstacleId>(k),
                     {Ssv::triangle(rnd.in_ball(1), rnd.in_ball(1), rnd.in_ball(1), 0.05)});
  }
  std::vector<std::vector<Eigen::Isometry3d>> poses(8);
  for (auto& X : poses) {
    for (int s = 0; s < 10; ++s) X.push_back(rnd.pose(0.5));
  }
  CollisionResult result;
  env.evaluate(poses[0], result);  // sizes the workspace
  const long before = g_allocations.load();
  for (int cycle = 0; cycle < 100; ++cycle)
    env.evaluate(poses[static_cast<std::size_t>(cycle % 8)], result);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(result.pairs_evaluated, 0);
  // The counter works: a fresh result allocates.
  CollisionResult fresh;
  env.evaluate(poses[0], fresh);
  EXPECT_GT(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace hurdle::geometry
