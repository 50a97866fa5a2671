#pragma once

/// @file
/// Fitting swept-sphere volumes to an obstacle's points (CGAL inside the .cpp).

#include <span>
#include <vector>

#include <Eigen/Core>

#include "geometry/ssv.hpp"

namespace hurdle::perception {

/// One candidate approximation: SSVs that together enclose every point, and their volume.
struct SsvCandidate {
  const char* kind = "";  ///< "point", "line", "triangle", "slab", "2 SSVs" or "3 SSVs"
  std::vector<geometry::Ssv> ssvs;
  /// [m^3]: exact for one SSV (Steiner's formula); for a set, the sum of its members' volumes,
  /// an upper bound of the volume of their union.
  double volume = 0.0;
};

/// The fit of a point set: every candidate fitted and the chosen one (least volume).
/// A candidate with more SSVs than the best so far wins only below this times its score (each
/// SSV adds pairs to every collision check, and a split that saves a few percent only follows
/// the noise): fit_ssvs on volume, fit_obstacle on volume plus box.
inline constexpr double kSsvSetGain = 0.8;

struct SsvFit {
  std::vector<SsvCandidate> candidates;
  int chosen = -1;  ///< index into candidates; -1 for an empty point set
  const SsvCandidate& best() const { return candidates.at(static_cast<std::size_t>(chosen)); }
};

/// Candidate SSVs enclosing every point (in any frame) grown by `margin` [m]:
/// - point-SSV: the minimal enclosing sphere (CGAL Min_sphere_of_spheres_d);
/// - line-SSV: the least-squares line (CGAL linear_least_squares_fitting_3) as axis, radius the
///   largest distance from it, ends pulled in as far as every point stays covered;
/// - triangle-SSV: the least-squares plane, radius the largest distance from it, and a triangle
///   enclosing the points' projection (the least-area triangle bounded by three supporting lines
///   of its convex hull, geometry::convex_hull_2d: its edges, or tangents in 48 directions for
///   larger hulls).
/// - sets of two or three SSVs (up to `max_ssvs`): the points split in two along their principal
///   axis (at a third, half or two thirds of them, the least-volume split), each part fitted with
///   its best single SSV; for three, the better of splitting either part again the same way.
///   The cuts are chosen on at most 256 of the points (every k-th); the parts of all of them
///   are fitted.
///   Each part has at least 4 points, and both parts take the points within `overlap` [m] of
///   the cut: with the spacing of neighbouring points, the surface between them stays inside.
/// The least volume wins, a set counted by the sum of its members' volumes (an upper bound of
/// its union's volume, so a chosen set is surely smaller than the single SSV it beats); a
/// candidate with more SSVs must be below 0.8 times the best with fewer.
/// - a slab, given the vertical `up` (non-zero, and max_ssvs >= 2): a rectangle cut in two
///   triangle-SSVs of one radius, perpendicular to one axis of the points' gravity-aligned box
///   (the footprint's least-area rectangle about `up`, and `up` itself), at the middle of the
///   points' extent along that axis; its edges are pulled in from the box's by the insets, each
///   among 0-2 times the slab's half thickness (all four alike, then on the best axis each edge
///   on its own), that give the least volume, the radius being the largest distance of a point
///   from the rectangle plus the margin; no edge is pulled in past the middle of its side. A
///   second slab is offered with the box's horizontal axes along the points' frame's x and y
///   (W's, for points in W; x projected across `up`, none where `up` is along x) instead of the
///   least-area rectangle's; both are of kind "slab". A flat box is enclosed with a radius of
///   about half its height. Counted as two SSVs, its volume is the exact volume of their union
///   (the rectangle's SSV).
/// Any point set works:
/// one point, collinear or coplanar points give degenerate but valid cores. Throws
/// std::invalid_argument on non-finite points, margin or overlap, or max_ssvs outside 1-3.
/// With `prune_sets` a set is fitted on all points only if its fit on the cut search's points
/// comes within 1.25 times of winning (against one SSV that cancels the sets' 0.8 gain). More
/// points make the spheres no smaller and the least-squares cores about so: measured, not
/// guaranteed, the choice is the same as fitting every set (false) on the fit test's random
/// sets.
SsvFit fit_ssvs(std::span<const Eigen::Vector3d> points, double margin, int max_ssvs = 3,
                double overlap = 0.0, const Eigen::Vector3d& up = Eigen::Vector3d::Zero(),
                bool prune_sets = true);

/// The points of q (every step-th) that no other of them dominates: in the same octant about c
/// and at least as far from c along each axis. Any function of a point that grows with each of
/// its three distances from c within an octant (the distance from a rectangle through c, its
/// edges at most half its sides in from the points' box) has its largest value over q on
/// these; the slab fit searches its insets on them alone.
std::vector<Eigen::Vector3d> octant_maxima(std::span<const Eigen::Vector3d> q,
                                           const Eigen::Vector3d& c, std::size_t step = 1);

/// Volume of one SSV [m^3] (Steiner: 2 A r + (pi/2) P r^2 + 4/3 pi r^3 for a flat core of area A
/// and perimeter P; a segment's perimeter counts twice its length).
double ssv_volume(const geometry::Ssv& ssv);

}  // namespace hurdle::perception
