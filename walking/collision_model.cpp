#include "walking/collision_model.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace hurdle::walking {
namespace {

using nlohmann::json;

struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::runtime_error("collision model " + source + ": " + where + ": " + what);
  }
  Eigen::Vector3d vec3(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z], got " + j.dump());
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      if (!j[i].is_number()) fail(where, "expected numbers, got " + j.dump());
      v[i] = j[i].get<double>();
    }
    if (!v.allFinite()) fail(where, "non-finite coordinates");
    return v;
  }
  double number(const json& j, const char* key, const std::string& where) const {
    if (!j.contains(key) || !j[key].is_number()) {
      fail(where, std::string("expected a number '") + key + "'");
    }
    return j[key].get<double>();
  }
  geometry::Ssv ssv(const json& j, const std::string& where) const {
    if (!j.is_object() || !j.contains("type") || !j["type"].is_string() ||
        !j.contains("vertices") || !j["vertices"].is_array()) {
      fail(where, "expected {\"type\": point|line|triangle, \"vertices\": [...], \"radius\": r}");
    }
    const std::string type = j["type"].get<std::string>();
    const json& v = j["vertices"];
    const double r = number(j, "radius", where);
    const std::size_t expected = type == "point"      ? 1
                                 : type == "line"     ? 2
                                 : type == "triangle" ? 3
                                                      : 0;
    if (expected == 0) fail(where, "type must be point, line or triangle, got '" + type + "'");
    if (v.size() != expected) {
      fail(where, type + " needs " + std::to_string(expected) + " vertices, got " +
                      std::to_string(v.size()));
    }
    try {
      if (expected == 1) return geometry::Ssv::point(vec3(v[0], where), r);
      if (expected == 2) return geometry::Ssv::line(vec3(v[0], where), vec3(v[1], where), r);
      return geometry::Ssv::triangle(vec3(v[0], where), vec3(v[1], where), vec3(v[2], where), r);
    } catch (const std::invalid_argument& e) {
      fail(where, e.what());
    }
  }
  TrueSolid solid(const json& j, const std::string& where) const {
    TrueSolid s;
    if (j.contains("box")) {
      s.kind = TrueSolid::Kind::kBox;
      s.X_BS.translation() = vec3(j["box"].value("center", json::array({0, 0, 0})), where);
      s.size = vec3(j["box"].value("size", json()), where);
    } else if (j.contains("cylinder")) {
      const json& c = j["cylinder"];
      s.kind = TrueSolid::Kind::kCylinder;
      const Eigen::Vector3d a = vec3(c.value("from", json()), where);
      const Eigen::Vector3d b = vec3(c.value("to", json()), where);
      const double r = number(c, "radius", where);
      if ((b - a).norm() <= 0.0) fail(where, "cylinder from and to coincide");
      s.X_BS.translation() = 0.5 * (a + b);
      s.X_BS.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
              .toRotationMatrix();
      s.size = Eigen::Vector3d(r, r, (b - a).norm());
    } else {
      fail(where, "expected {\"box\": {center, size}} or {\"cylinder\": {from, to, radius}}");
    }
    if (!(s.size.minCoeff() > 0.0)) fail(where, "sizes must be positive");
    return s;
  }
};

}  // namespace

std::vector<Eigen::Vector3d> TrueSolid::surface_points(int per_edge) const {
  std::vector<Eigen::Vector3d> out;
  const int n = std::max(per_edge, 1);
  if (kind == Kind::kBox) {
    // A grid over each of the six faces (includes the corners and edges).
    const Eigen::Vector3d h = 0.5 * size;
    for (int axis = 0; axis < 3; ++axis) {
      for (const double sign : {-1.0, 1.0}) {
        for (int i = 0; i <= n; ++i) {
          for (int k = 0; k <= n; ++k) {
            Eigen::Vector3d p;
            p[axis] = sign * h[axis];
            p[(axis + 1) % 3] = h[(axis + 1) % 3] * (2.0 * i / n - 1.0);
            p[(axis + 2) % 3] = h[(axis + 2) % 3] * (2.0 * k / n - 1.0);
            out.push_back(X_BS * p);
          }
        }
      }
    }
  } else {
    const double r = size.x(), half = 0.5 * size.z();
    const int around = 4 * n;
    for (int i = 0; i <= n; ++i) {
      const double z = half * (2.0 * i / n - 1.0);
      for (int k = 0; k < around; ++k) {
        const double phi = 2.0 * M_PI * k / around;
        out.push_back(X_BS * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z));
      }
    }
    for (const double z : {-half, half}) {  // the end discs
      for (int i = 1; i < n; ++i) {
        for (int k = 0; k < around; ++k) {
          const double rho = r * i / n, phi = 2.0 * M_PI * k / around;
          out.push_back(X_BS * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z));
        }
      }
    }
  }
  return out;
}

CollisionModel CollisionModel::from_json_file(const std::string& path, const RobotModel& robot) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("collision model " + path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return from_json_string(text.str(), path, robot);
}

CollisionModel CollisionModel::from_json_string(const std::string& text, const std::string& source,
                                                const RobotModel& robot) {
  const Reader r{source};
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    r.fail("document", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("segments") || !doc["segments"].is_array()) {
    r.fail("document", "expected an object with a \"segments\" array");
  }
  CollisionModel model;
  for (std::size_t i = 0; i < doc["segments"].size(); ++i) {
    const json& s = doc["segments"][i];
    const std::string where = "segments[" + std::to_string(i) + "]";
    if (!s.is_object() || !s.contains("body") || !s["body"].is_string()) {
      r.fail(where, "expected {\"body\": name, \"ssvs\": [...]}");
    }
    CollisionSegment seg;
    seg.body_name = s["body"].get<std::string>();
    try {
      seg.body = robot.body_index(seg.body_name);
    } catch (const std::out_of_range&) {
      r.fail(where, "the robot has no body '" + seg.body_name + "'");
    }
    for (const CollisionSegment& other : model.segments) {
      if (other.body == seg.body) r.fail(where, "body '" + seg.body_name + "' listed twice");
    }
    if (!s.contains("ssvs") || !s["ssvs"].is_array() || s["ssvs"].empty()) {
      r.fail(where, "expected a non-empty \"ssvs\" array");
    }
    for (std::size_t k = 0; k < s["ssvs"].size(); ++k) {
      seg.ssvs_B.push_back(r.ssv(s["ssvs"][k], where + ".ssvs[" + std::to_string(k) + "]"));
    }
    if (s.contains("true_geometry")) {
      for (std::size_t k = 0; k < s["true_geometry"].size(); ++k) {
        seg.solids_B.push_back(
            r.solid(s["true_geometry"][k], where + ".true_geometry[" + std::to_string(k) + "]"));
      }
    }
    model.segments.push_back(std::move(seg));
  }
  if (doc.contains("self_pairs")) {
    for (std::size_t i = 0; i < doc["self_pairs"].size(); ++i) {
      const json& p = doc["self_pairs"][i];
      const std::string where = "self_pairs[" + std::to_string(i) + "]";
      if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string()) {
        r.fail(where, "expected [body, body], got " + p.dump());
      }
      int a = -1, b = -1;
      try {
        a = model.segment_index(p[0].get<std::string>());
        b = model.segment_index(p[1].get<std::string>());
      } catch (const std::out_of_range& e) {
        r.fail(where, e.what());
      }
      if (a == b) r.fail(where, "a segment cannot collide with itself");
      // Bodies linked by one joint (possibly through massless joint links) always touch.
      const auto connected = [&](int x, int y) {
        const int bx = model.segments[x].body, by = model.segments[y].body;
        for (int c = robot.body(by).parent; c >= 0; c = robot.body(c).parent) {
          if (c == bx) return true;
          bool is_segment = false;
          for (const CollisionSegment& seg : model.segments) is_segment |= seg.body == c;
          if (is_segment) return false;
        }
        return false;
      };
      if (connected(a, b) || connected(b, a)) {
        r.fail(where, "segments '" + p[0].get<std::string>() + "' and '" + p[1].get<std::string>() +
                          "' are adjacent (always in contact)");
      }
      for (const auto& [x, y] : model.self_pairs) {
        if ((x == a && y == b) || (x == b && y == a)) r.fail(where, "pair listed twice");
      }
      model.self_pairs.emplace_back(a, b);
    }
  }
  return model;
}

int CollisionModel::segment_index(const std::string& body_name) const {
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (segments[i].body_name == body_name) return static_cast<int>(i);
  }
  throw std::out_of_range("no collision segment on body '" + body_name + "'");
}

geometry::CollisionEnvironment CollisionModel::make_environment(
    const geometry::CollisionEnvironment::Options& options) const {
  geometry::CollisionEnvironment env(options);
  for (const CollisionSegment& s : segments) env.add_segment(s.body_name, s.ssvs_B);
  for (const auto& [a, b] : self_pairs) env.add_self_pair(a, b);
  return env;
}

}  // namespace hurdle::walking
