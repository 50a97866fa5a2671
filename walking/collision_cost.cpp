#include "walking/collision_cost.hpp"

#include "geometry/check.hpp"

namespace hurdle::walking {

// With D = d_a (1 - t_c) the width of the cubic piece and d_c = t_c d_a its lower end:
//   H(d) = a (d_a - d)^3                                   d_c <= d < d_a
//   H(d) = a D^3 + 3 a D^2 (d_c - d) + 3 a D (d_c - d)^2   d < d_c
// value, slope and curvature join at d_c; a = s_0 / (3 D (D + 2 d_c)) makes -H'(0) = s_0.
void CollisionCost::validate(const std::string& owner) const {
  geometry::check_in_range(owner.c_str(), "activation_distance [m]", activation_distance, 1e-4,
                           2.0);
  geometry::check_in_range(owner.c_str(), "slope_at_contact", slope_at_contact, 0.0, 1e6);
  geometry::check_in_range(owner.c_str(), "transition", transition, 0.0, 0.95);
}

namespace {
struct Pieces {
  double D, dc, a;
};
Pieces pieces(const CollisionCost& c) {
  const double D = c.activation_distance * (1.0 - c.transition);
  const double dc = c.activation_distance * c.transition;
  return {D, dc, c.slope_at_contact / (3.0 * D * (D + 2.0 * dc))};
}
}  // namespace

double CollisionCost::value(double d) const {
  if (d >= activation_distance) return 0.0;
  const Pieces p = pieces(*this);
  if (d >= p.dc) {
    const double u = activation_distance - d;
    return p.a * u * u * u;
  }
  const double u = p.dc - d;
  return p.a * p.D * (p.D * p.D + 3.0 * p.D * u + 3.0 * u * u);
}

double CollisionCost::slope(double d) const {
  if (d >= activation_distance) return 0.0;
  const Pieces p = pieces(*this);
  if (d >= p.dc) {
    const double u = activation_distance - d;
    return -3.0 * p.a * u * u;
  }
  const double u = p.dc - d;
  return -3.0 * p.a * p.D * (p.D + 2.0 * u);
}

double CollisionCost::curvature(double d) const {
  if (d >= activation_distance) return 0.0;
  const Pieces p = pieces(*this);
  if (d >= p.dc) return 6.0 * p.a * (activation_distance - d);
  return 6.0 * p.a * p.D;
}

}  // namespace hurdle::walking
