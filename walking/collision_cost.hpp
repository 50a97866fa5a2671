#pragma once

/// @file
/// The collision cost of the reactive collision avoidance (the paper, equation 13, after
/// Schwienbacher et al. 2011): zero beyond the activation distance d_a, cubic between d_a and
/// t_c d_a, quadratic below t_c d_a (and through penetration), continuously differentiable twice.
/// Derivation and the reading of the printed equation: walking/RCA.md.

#include <string>

namespace hurdle::walking {

/// Parameters of one family of collision pairs (obstacle pairs and self pairs have their own).
struct CollisionCost {
  double activation_distance = 0.05;  ///< d_a [m]: no cost at or beyond it
  double slope_at_contact = 5.0;      ///< s_0 = -dH/dd at d = 0 [1/m]
  double transition = 0.0;            ///< t_c in [0, 1): cubic on [t_c d_a, d_a], quadratic below
  /// Throws std::invalid_argument naming the field, the range and the value.
  void validate(const std::string& owner) const;

  /// H(d) and dH/dd. Both finite for every finite d (negative d = penetration).
  double value(double d) const;
  double slope(double d) const;
  /// d2H/dd2 (for the stability bound of an explicit gradient step).
  double curvature(double d) const;
};

}  // namespace hurdle::walking
