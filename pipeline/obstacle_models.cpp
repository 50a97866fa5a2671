#include "pipeline/obstacle_models.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/bounding_box.hpp"
#include "perception/ssv_fit.hpp"

namespace hurdle::pipeline {

namespace {

using Eigen::Vector3d;
using geometry::Ssv;

bool is_exp1_box(const datasets::Shape& s) {
  return s.kind == datasets::ShapeKind::kBox &&
         (s.size - Vector3d(0.08, 0.35, 0.161)).cwiseAbs().maxCoeff() < 1e-9;
}

bool is_exp2_prism(const datasets::Shape& s) {
  return s.kind == datasets::ShapeKind::kPrism &&
         (s.size - Vector3d(0.09, 0.13, 0.30)).cwiseAbs().maxCoeff() < 1e-9;
}

// Layers across a thickness t: as many as make each at most kLayer thick (at most kMaxLayers),
// so that the SSVs' radius, which inflates the other two extents, is at most kLayer / 2.
constexpr double kLayer = 0.03;
constexpr int kMaxLayers = 6;
int layers(double t) { return std::clamp(static_cast<int>(std::ceil(t / kLayer - 1e-9)), 1, kMaxLayers); }

// The box cut across its thinnest axis into n slabs, each enclosed by two triangle-SSVs over the
// rectangle through its middle: every point of a slab is within half its thickness of that
// rectangle.
std::vector<Ssv> box_ssvs(const Vector3d& size, const Eigen::Isometry3d& X_WO) {
  int thin = 0;
  size.minCoeff(&thin);
  const int a = (thin + 1) % 3, b = (thin + 2) % 3;
  const int n = layers(size[thin]);
  const double r = 0.5 * size[thin] / n;
  Vector3d ea = Vector3d::Zero(), eb = Vector3d::Zero();
  ea[a] = 0.5 * size[a];
  eb[b] = 0.5 * size[b];
  std::vector<Ssv> out;
  for (int k = 0; k < n; ++k) {
    Vector3d centre(0.0, 0.0, 0.5 * size.z());
    centre[thin] += -0.5 * size[thin] + (2 * k + 1) * r;
    const Vector3d c00 = X_WO * (centre - ea - eb), c10 = X_WO * (centre + ea - eb),
                   c11 = X_WO * (centre + ea + eb), c01 = X_WO * (centre - ea + eb);
    out.push_back(Ssv::triangle(c00, c10, c11, r));
    out.push_back(Ssv::triangle(c00, c11, c01, r));
  }
  return out;
}

}  // namespace

walking::Obstacle obstacle_model(const datasets::SceneObstacle& o, double t,
                                 ObstacleModelKind kind) {
  walking::Obstacle out;
  out.id = static_cast<geometry::ObstacleId>(o.id);
  const Eigen::Isometry3d X = o.pose_at(t);
  const datasets::Shape& s = o.shape;
  switch (s.kind) {
    case datasets::ShapeKind::kBox:
      if (kind == ObstacleModelKind::kPaper && is_exp1_box(s)) {
        // The paper's model of its rectangular obstacle: a line-SSV of radius 10 cm whose axis
        // lies 7 cm above the floor, here along the box's width (its length is not published).
        const double half = 0.5 * s.size.y();
        out.ssvs_W = {Ssv::line(X * Vector3d(0, -half, 0.07), X * Vector3d(0, half, 0.07), 0.10)};
      } else {
        out.ssvs_W = box_ssvs(s.size, X);
      }
      break;
    case datasets::ShapeKind::kPrism: {
      // The paper models its triangular obstacle by a triangle-SSV: the cross-section through the
      // middle of the depth, swept by half the depth, encloses the prism exactly. A deep prism
      // is cut along its depth into layers, each its own cross-section's triangle-SSV.
      const double w = 0.5 * s.size.y(), h = s.size.z(), d = s.size.x();
      const int n = kind == ObstacleModelKind::kPaper && is_exp2_prism(s) ? 1 : layers(d);
      const double r = 0.5 * d / n;
      for (int k = 0; k < n; ++k) {
        const double x = -0.5 * d + (2 * k + 1) * r;
        out.ssvs_W.push_back(Ssv::triangle(X * Vector3d(x, -w, 0), X * Vector3d(x, w, 0),
                                           X * Vector3d(x, 0, h), r));
      }
      break;
    }
    case datasets::ShapeKind::kCylinder: {
      const double r = s.size.x(), h = s.size.z();
      out.ssvs_W = {Ssv::line(X * Vector3d(0, 0, 0), X * Vector3d(0, 0, h), r)};
      break;
    }
    case datasets::ShapeKind::kSphere: {
      // Built-in spheres stand on O's xy plane: the centre one radius up.
      const double r = s.size.x();
      out.ssvs_W = {Ssv::point(X * Vector3d(0, 0, r), r)};
      break;
    }
    case datasets::ShapeKind::kMesh: {
      // Perception's least-volume fit of the vertices, or the layered SSVs of their
      // gravity-aligned box or of their box aligned with W (both enclose the mesh), whichever
      // reaches less far over the floor: the extents SSTA judges.
      const geometry::TriangleMesh m = o.mesh_W(t);
      std::vector<Ssv> fit = perception::fit_ssvs(m.vertices, 0.0).best().ssvs;
      std::vector<Ssv> points;
      for (const Vector3d& v : m.vertices) points.push_back(Ssv::point(v, 0.0));
      const geometry::GravityAlignedBox b = geometry::gravity_aligned_box(points);
      Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
      X_WB.linear() = Eigen::AngleAxisd(b.yaw, Vector3d::UnitZ()).toRotationMatrix();
      X_WB.translation() = b.center - Vector3d(0, 0, 0.5 * b.size.z());
      const geometry::AxisAlignedBox a = geometry::axis_aligned_box(points);
      Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();
      X_WA.translation() = Vector3d(0.5 * (a.min.x() + a.max.x()), 0.5 * (a.min.y() + a.max.y()),
                                    a.min.z());
      const auto extent = [](const std::vector<Ssv>& v) {
        const geometry::AxisAlignedBox e = geometry::axis_aligned_box(v);
        return (e.max - e.min).x() + (e.max - e.min).y();
      };
      out.ssvs_W = std::move(fit);
      for (std::vector<Ssv> c : {box_ssvs(b.size, X_WB), box_ssvs(a.max - a.min, X_WA)}) {
        if (extent(c) < extent(out.ssvs_W)) out.ssvs_W = std::move(c);
      }
      break;
    }
  }
  return out;
}

std::vector<walking::Obstacle> obstacle_models(const datasets::Scene& scene, double t,
                                               ObstacleModelKind kind) {
  std::vector<walking::Obstacle> out;
  out.reserve(scene.obstacles.size());
  for (const datasets::SceneObstacle& o : scene.obstacles) out.push_back(obstacle_model(o, t, kind));
  return out;
}

}  // namespace hurdle::pipeline
