#include "pipeline/obstacle_models.hpp"

#include <algorithm>
#include <cmath>

#include "perception/ssv_fit.hpp"

namespace hurdle::pipeline {

namespace {

using Eigen::Vector3d;
using geometry::Ssv;

bool is_exp1_box(const datasets::Shape& s) {
  return s.kind == datasets::ShapeKind::kBox &&
         (s.size - Vector3d(0.08, 0.35, 0.161)).cwiseAbs().maxCoeff() < 1e-9;
}

// Two triangle-SSVs over the rectangle through the box's centre normal to its thinnest axis:
// every point of the box is within half that extent of the rectangle.
std::vector<Ssv> box_ssvs(const Vector3d& size, const Eigen::Isometry3d& X_WO) {
  int thin = 0;
  size.minCoeff(&thin);
  const int a = (thin + 1) % 3, b = (thin + 2) % 3;
  const Vector3d centre(0.0, 0.0, 0.5 * size.z());
  Vector3d ea = Vector3d::Zero(), eb = Vector3d::Zero();
  ea[a] = 0.5 * size[a];
  eb[b] = 0.5 * size[b];
  const Vector3d c00 = X_WO * (centre - ea - eb), c10 = X_WO * (centre + ea - eb),
                 c11 = X_WO * (centre + ea + eb), c01 = X_WO * (centre - ea + eb);
  const double r = 0.5 * size[thin];
  return {Ssv::triangle(c00, c10, c11, r), Ssv::triangle(c00, c11, c01, r)};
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
        // The seed's model of its rectangular obstacle: a line-SSV of radius 10 cm whose axis
        // lies 7 cm above the floor, here along the box's width (its length is not published).
        const double half = 0.5 * s.size.y();
        out.ssvs_W = {Ssv::line(X * Vector3d(0, -half, 0.07), X * Vector3d(0, half, 0.07), 0.10)};
      } else {
        out.ssvs_W = box_ssvs(s.size, X);
      }
      break;
    case datasets::ShapeKind::kPrism: {
      // The seed models its triangular obstacle by a triangle-SSV: the cross-section through the
      // middle of the depth, swept by half the depth, encloses the prism exactly.
      const double w = 0.5 * s.size.y(), h = s.size.z();
      out.ssvs_W = {Ssv::triangle(X * Vector3d(0, -w, 0), X * Vector3d(0, w, 0),
                                  X * Vector3d(0, 0, h), 0.5 * s.size.x())};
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
      const geometry::TriangleMesh m = o.mesh_W(t);
      out.ssvs_W = perception::fit_ssvs(m.vertices, 0.0).best().ssvs;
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
