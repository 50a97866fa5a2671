#pragma once

/// @file
/// The SSV choice of TUM's later vision system (lepp3), as a baseline to measure ours against:
/// PCA eigenvalue ratios pick a sphere or a capsule, at most two SSVs per obstacle, never a
/// triangle-SSV.

#include <span>

#include <Eigen/Core>

#include "perception/ssv_fit.hpp"

namespace hurdle::perception {

/// Eigenvalues l1 >= l2 >= l3 of the points' covariance: a capsule along the principal axis if
/// l2 / l1 < 0.25; one sphere if l2 / l1 > 0.6 and l3 / l1 > 0.1; otherwise two spheres, the
/// points split at the centroid along the principal axis. Each SSV is centred as lepp3 does
/// (centroid, axis through it) and grown to enclose its points plus `margin`.
SsvCandidate fit_tum_heuristic(std::span<const Eigen::Vector3d> points, double margin);

}  // namespace hurdle::perception
