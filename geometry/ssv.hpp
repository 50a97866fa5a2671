#pragma once

/// @file
/// Swept-sphere volumes (SSVs): a core (point, segment or triangle) swept by a sphere.

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace hurdle::geometry {

/// The kind of an SSV's core.
enum class SsvType : std::uint8_t {
  kPoint = 0,     ///< point-SSV: a sphere.
  kLine = 1,      ///< line-SSV: a capsule around a segment.
  kTriangle = 2,  ///< triangle-SSV: a triangle swept by a sphere.
};

/// "point", "line" or "triangle".
const char* to_string(SsvType type);

/// A swept-sphere volume: every point within `radius` of the core.
///
/// The core is a point (1 vertex), a segment (2 vertices) or a triangle (3 vertices), expressed
/// in whatever frame the owner says (a segment's frame S for robot bodies, the world W for
/// obstacles). Degenerate cores (a zero-length segment, a collinear or collapsed triangle) are
/// valid and handled exactly by every distance routine. Unused vertex slots repeat vertex 0.
class Ssv {
 public:
  /// A point-SSV of radius 0 at the origin.
  Ssv()
      : Ssv(SsvType::kPoint, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
            Eigen::Vector3d::Zero(), 0.0) {}

  /// A sphere of `radius` [m] around `p`. Throws std::invalid_argument on a non-finite point or
  /// a negative or non-finite radius.
  static Ssv point(const Eigen::Vector3d& p, double radius);
  /// A capsule of `radius` [m] around the segment ab. Throws like point().
  static Ssv line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius);
  /// The triangle abc swept by a sphere of `radius` [m]. Throws like point().
  static Ssv triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      double radius);

  SsvType type() const { return type_; }
  /// 1, 2 or 3.
  int vertex_count() const { return static_cast<int>(type_) + 1; }
  const Eigen::Vector3d& vertex(int i) const { return v_[static_cast<std::size_t>(i)]; }
  const std::array<Eigen::Vector3d, 3>& vertices() const { return v_; }
  double radius() const { return r_; }

  /// Mean of the core's vertices.
  Eigen::Vector3d centroid() const;

  /// True for a triangle with a usable plane (not collinear or collapsed, see has_plane());
  /// computed once at construction, kept by transformed().
  bool planar() const { return planar_; }

  /// This SSV with its core mapped by X_AB (this SSV's frame is B, the result's A). No checks:
  /// an isometry of finite vertices stays finite. Allocation-free.
  Ssv transformed(const Eigen::Isometry3d& X_AB) const {
    Ssv out = *this;
    for (auto& v : out.v_) v = X_AB * v;
    return out;
  }

  /// Same type, a copy of this with another radius (validated like the factories).
  Ssv with_radius(double radius) const;

 private:
  Ssv(SsvType type, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
      double radius);

  std::array<Eigen::Vector3d, 3> v_;
  double r_ = 0.0;
  SsvType type_ = SsvType::kPoint;
  bool planar_ = false;
};

/// sin^2 of a triangle's angle at a below which it counts as degenerate (collinear or collapsed):
/// its plane is then not used, only its edges.
inline constexpr double kDegenerateSin2 = 1e-20;

/// True if the triangle abc has a usable plane: |ab x ac|^2 > kDegenerateSin2 |ab|^2 |ac|^2.
inline bool has_plane(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  return ab.cross(ac).squaredNorm() > kDegenerateSin2 * ab.squaredNorm() * ac.squaredNorm();
}

/// A human-readable one-line description, e.g. "line-SSV [0 0 0]-[1 0 0] r=0.1".
std::string describe(const Ssv& ssv);

}  // namespace hurdle::geometry
