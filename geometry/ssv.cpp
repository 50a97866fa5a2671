#include "geometry/ssv.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hurdle::geometry {
namespace {

std::string format_vector(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return s.str();
}

void check_vertex(const char* factory, int index, const Eigen::Vector3d& v) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string("Ssv::") + factory + ": vertex " +
                                std::to_string(index) + " must be finite, got " + format_vector(v));
  }
}

void check_radius(const char* factory, double radius) {
  if (!std::isfinite(radius) || radius < 0.0) {
    std::ostringstream s;
    s << "Ssv::" << factory << ": radius must be finite and >= 0 m, got " << radius;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

Ssv::Ssv(SsvType type, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
         double radius)
    : v_{a, b, c}, r_(radius), type_(type), planar_(type == SsvType::kTriangle && has_plane(a, b, c)) {}

const char* to_string(SsvType type) {
  switch (type) {
    case SsvType::kPoint:
      return "point";
    case SsvType::kLine:
      return "line";
    case SsvType::kTriangle:
      return "triangle";
  }
  return "unknown";
}

Ssv Ssv::point(const Eigen::Vector3d& p, double radius) {
  check_vertex("point", 0, p);
  check_radius("point", radius);
  return Ssv(SsvType::kPoint, p, p, p, radius);
}

Ssv Ssv::line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  check_vertex("line", 0, a);
  check_vertex("line", 1, b);
  check_radius("line", radius);
  return Ssv(SsvType::kLine, a, b, a, radius);
}

Ssv Ssv::triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  double radius) {
  check_vertex("triangle", 0, a);
  check_vertex("triangle", 1, b);
  check_vertex("triangle", 2, c);
  check_radius("triangle", radius);
  return Ssv(SsvType::kTriangle, a, b, c, radius);
}

Eigen::Vector3d Ssv::centroid() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < vertex_count(); ++i) sum += vertex(i);
  return sum / vertex_count();
}

Ssv Ssv::with_radius(double radius) const {
  check_radius("with_radius", radius);
  Ssv out = *this;
  out.r_ = radius;
  return out;
}

std::string describe(const Ssv& ssv) {
  std::ostringstream s;
  s << to_string(ssv.type()) << "-SSV ";
  for (int i = 0; i < ssv.vertex_count(); ++i) {
    if (i > 0) s << '-';
    s << format_vector(ssv.vertex(i));
  }
  s << " r=" << ssv.radius();
  return s.str();
}

}  // namespace hurdle::geometry
