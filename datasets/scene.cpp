#include "datasets/scene.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "geometry/ssv.hpp"

namespace hurdle::datasets {
namespace {

using Eigen::Vector3d;
using geometry::TriangleMesh;
using json = nlohmann::json;

// Box triangles over 8 corners indexed by bits (x: 1, y: 2, z: 4), wound outward.
TriangleMesh box_mesh(const Vector3d& size) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                            i & 4 ? size.z() : 0.0);
  }
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Triangle (y, z) = (-w/2, 0), (w/2, 0), (0, h) extruded along x over [-d/2, d/2].
TriangleMesh prism_mesh(const Vector3d& size) {
  const double d = size.x() / 2, w = size.y() / 2, h = size.z();
  TriangleMesh m;
  m.vertices = {{-d, -w, 0}, {-d, w, 0}, {-d, 0, h}, {d, -w, 0}, {d, w, 0}, {d, 0, h}};
  m.triangles = {{0, 2, 1}, {3, 4, 5},   // the two triangular faces
                 {0, 1, 4}, {0, 4, 3},   // bottom
                 {1, 2, 5}, {1, 5, 4},   // +y slope
                 {0, 3, 5}, {0, 5, 2}};  // -y slope
  return m;
}

TriangleMesh cylinder_mesh(double r, double h, int sides = 64) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, 0);
  m.vertices.emplace_back(0, 0, h);
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), 0);
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), h);
  }
  for (int i = 0; i < sides; ++i) {
    const int b0 = 2 + 2 * i, t0 = b0 + 1;
    const int b1 = 2 + 2 * ((i + 1) % sides), t1 = b1 + 1;
    m.triangles.push_back({0, b1, b0});
    m.triangles.push_back({1, t0, t1});
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
  }
  return m;
}

[[noreturn]] void schema_error(const std::string& source, const std::string& field,
                               const std::string& expected, const json& got) {
  std::string shown = got.dump();
  if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
  throw std::invalid_argument("scene '" + source + "': " + field + ": expected " + expected +
                              ", got " + shown);
}

double number(const json& j, const std::string& source, const std::string& field, double lo,
              double hi) {
  if (!j.is_number() || !std::isfinite(j.get<double>()) || j.get<double>() < lo ||
      j.get<double>() > hi) {
    std::ostringstream e;
    e << "a number in [" << lo << ", " << hi << "]";
    schema_error(source, field, e.str(), j);
  }
  return j.get<double>();
}

Vector3d vec3(const json& j, const std::string& source, const std::string& field, double lo,
              double hi) {
  if (!j.is_array() || j.size() != 3) {
    std::ostringstream e;
    e << "an array of 3 numbers in [" << lo << ", " << hi << "]";
    schema_error(source, field, e.str(), j);
  }
  Vector3d v;
  for (int i = 0; i < 3; ++i) {
    v[i] = number(j[static_cast<std::size_t>(i)], source, field + "[" + std::to_string(i) + "]", lo,
                  hi);
  }
  return v;
}

constexpr double kMaxCoordinate = 1e4;  // [m]
constexpr double kMaxSize = 100.0;      // [m]
constexpr std::size_t kMaxInlineVertices = 1'000'000;

// A mesh written into the scene file ("vertices": [[x, y, z], ...], "triangles": [[i, j, k],
// ...], indices from 0): what scene_to_json writes for a mesh that has no file.
TriangleMesh inline_mesh(const json& o, const std::string& source, const std::string& at) {
  const json& v = o["vertices"];
  if (!v.is_array() || v.size() < 3 || v.size() > kMaxInlineVertices) {
    schema_error(source, at + ".vertices",
                 "an array of 3 to " + std::to_string(kMaxInlineVertices) + " points [x, y, z]", v);
  }
  if (!o.contains("triangles"))
    schema_error(source, at + ".triangles", "a value for a mesh", json());
  const json& t = o["triangles"];
  if (!t.is_array() || t.empty() || t.size() > 2 * kMaxInlineVertices) {
    schema_error(source, at + ".triangles", "a non-empty array of index triples [i, j, k]", t);
  }
  TriangleMesh m;
  m.vertices.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    m.vertices.push_back(vec3(v[i], source, at + ".vertices[" + std::to_string(i) + "]",
                              -kMaxCoordinate, kMaxCoordinate));
  }
  m.triangles.reserve(t.size());
  const auto last = static_cast<std::int64_t>(v.size()) - 1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const json& tri = t[i];
    std::array<int, 3> idx{};
    bool ok = tri.is_array() && tri.size() == 3;
    for (std::size_t k = 0; ok && k < 3; ++k) {
      ok = tri[k].is_number_integer() && tri[k].get<std::int64_t>() >= 0 &&
           tri[k].get<std::int64_t>() <= last;
      if (ok) idx[k] = static_cast<int>(tri[k].get<std::int64_t>());
    }
    if (!ok) {
      schema_error(source, at + ".triangles[" + std::to_string(i) + "]",
                   "three vertex indices in [0, " + std::to_string(last) + "]", tri);
    }
    m.triangles.push_back(idx);
  }
  return m;
}

SceneObstacle parse_obstacle(const json& o, const std::string& source, const std::string& at,
                             const std::filesystem::path& base_dir) {
  if (!o.is_object()) schema_error(source, at, "an object", o);
  static const std::set<std::string> known = {
      "id",        "shape", "size",     "radius", "height", "file",     "vertices",
      "triangles", "scale", "position", "yaw",    "rpy",    "velocity", "move_from"};
  for (const auto& [key, value] : o.items()) {
    if (!known.count(key)) {
      schema_error(source, at + "." + key,
                   "one of the fields id, shape, size, radius, height, file, vertices, triangles, "
                   "scale, position, yaw, rpy, velocity, move_from",
                   value);
    }
  }
  SceneObstacle ob;
  if (!o.contains("id") || !o["id"].is_number_integer()) {
    schema_error(source, at + ".id", "an integer", o.value("id", json()));
  }
  ob.id = o["id"].get<int>();
  if (!o.contains("shape") || !o["shape"].is_string()) {
    schema_error(source, at + ".shape", "one of box, prism, cylinder, sphere, mesh",
                 o.value("shape", json()));
  }
  const std::string shape = o["shape"].get<std::string>();
  auto require = [&](const char* key) -> const json& {
    if (!o.contains(key)) schema_error(source, at + "." + key, "a value for a " + shape, json());
    return o[key];
  };
  if (shape == "box" || shape == "prism") {
    ob.shape.kind = shape == "box" ? ShapeKind::kBox : ShapeKind::kPrism;
    ob.shape.size = vec3(require("size"), source, at + ".size", 1e-4, kMaxSize);
  } else if (shape == "cylinder") {
    ob.shape.kind = ShapeKind::kCylinder;
    const double r = number(require("radius"), source, at + ".radius", 1e-4, kMaxSize);
    ob.shape.size = {r, r, number(require("height"), source, at + ".height", 1e-4, kMaxSize)};
  } else if (shape == "sphere") {
    ob.shape.kind = ShapeKind::kSphere;
    const double r = number(require("radius"), source, at + ".radius", 1e-4, kMaxSize);
    ob.shape.size = {r, r, r};
  } else if (shape == "mesh") {
    ob.shape.kind = ShapeKind::kMesh;
    const double scale =
        o.contains("scale") ? number(o["scale"], source, at + ".scale", 1e-6, 1e6) : 1.0;
    if (o.contains("file") || !o.contains("vertices")) {
      const json& f = require("file");
      if (!f.is_string()) schema_error(source, at + ".file", "a path to an OBJ or PLY file", f);
      ob.shape.mesh_file = base_dir / f.get<std::string>();
      try {
        ob.shape.mesh_O = read_mesh(ob.shape.mesh_file);
      } catch (const std::exception& e) {
        throw std::invalid_argument("scene '" + source + "': " + at + ".file: " + e.what());
      }
    } else {
      ob.shape.mesh_O = inline_mesh(o, source, at);
    }
    for (auto& v : ob.shape.mesh_O.vertices) v *= scale;
  } else {
    schema_error(source, at + ".shape", "one of box, prism, cylinder, sphere, mesh", o["shape"]);
  }
  if (ob.shape.kind != ShapeKind::kMesh) ob.shape.mesh_O = shape_mesh(ob.shape.kind, ob.shape.size);

  const Vector3d p = o.contains("position") ? vec3(o["position"], source, at + ".position",
                                                   -kMaxCoordinate, kMaxCoordinate)
                                            : Vector3d::Zero();
  Vector3d rpy = Vector3d::Zero();
  if (o.contains("yaw") && o.contains("rpy")) {
    schema_error(source, at + ".rpy", "either yaw or rpy, not both", o["rpy"]);
  }
  if (o.contains("yaw")) rpy.z() = number(o["yaw"], source, at + ".yaw", -100.0, 100.0);
  if (o.contains("rpy")) rpy = vec3(o["rpy"], source, at + ".rpy", -100.0, 100.0);
  ob.X_WO.linear() = (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
                         .toRotationMatrix();
  ob.X_WO.translation() = p;
  if (o.contains("velocity")) ob.v_W = vec3(o["velocity"], source, at + ".velocity", -10.0, 10.0);
  if (o.contains("move_from"))
    ob.move_from = number(o["move_from"], source, at + ".move_from", 0.0, 1e6);
  return ob;
}

SceneObstacle make(int id, ShapeKind kind, const Vector3d& size, const Vector3d& p, double yaw) {
  SceneObstacle o;
  o.id = id;
  o.shape.kind = kind;
  o.shape.size = size;
  o.shape.mesh_O = shape_mesh(kind, size);
  o.X_WO.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  o.X_WO.translation() = p;
  return o;
}

// Seeded obstacles of every shape in a corridor 0.8-5 m ahead, 1.6 m wide: from low bumps that
// can be stepped over to walls that cannot be passed.
Scene random_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  s.name = "random:" + std::to_string(seed);
  const int n = 3 + static_cast<int>(u(rng) * 6);
  for (int i = 0; i < n; ++i) {
    const ShapeKind kind = static_cast<ShapeKind>(static_cast<int>(u(rng) * 4) % 4);
    const double scale = std::exp(std::log(0.03) + u(rng) * (std::log(1.2) - std::log(0.03)));
    Vector3d size;
    if (kind == ShapeKind::kBox || kind == ShapeKind::kPrism) {
      size = {scale * (0.3 + u(rng)), scale * (0.3 + 1.5 * u(rng)), scale * (0.3 + u(rng))};
    } else {
      const double r = scale * (0.15 + 0.5 * u(rng));
      size = {r, r, kind == ShapeKind::kSphere ? r : scale * (0.3 + u(rng))};
    }
    const Vector3d p(0.8 + 4.2 * u(rng), -0.8 + 1.6 * u(rng), 0.0);
    s.obstacles.push_back(make(i + 1, kind, size, p, -M_PI + 2 * M_PI * u(rng)));
  }
  return s;
}

json vec_json(const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kPrism:
      return "prism";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kMesh:
      return "mesh";
  }
  return "unknown";
}

TriangleMesh shape_mesh(ShapeKind kind, const Vector3d& size) {
  switch (kind) {
    case ShapeKind::kBox:
      return box_mesh(size);
    case ShapeKind::kPrism:
      return prism_mesh(size);
    case ShapeKind::kCylinder:
      return cylinder_mesh(size.x(), size.z());
    case ShapeKind::kSphere:
      return geometry::tessellate(geometry::Ssv::point({0, 0, size.x()}, size.x()), 5e-4).mesh;
    case ShapeKind::kMesh:
      break;
  }
  throw std::invalid_argument("shape_mesh: a mesh shape has no built-in surface");
}

Eigen::Isometry3d SceneObstacle::pose_at(double t) const {
  Eigen::Isometry3d X = X_WO;
  if (t > move_from) X.translation() += v_W * (t - move_from);
  return X;
}

TriangleMesh SceneObstacle::mesh_W(double t) const {
  const Eigen::Isometry3d X = pose_at(t);
  TriangleMesh m = shape.mesh_O;
  for (auto& v : m.vertices) v = X * v;
  return m;
}

std::vector<std::string> builtin_scene_names() {
  return {"flat", "exp1", "exp2", "course", "random:SEED"};
}

Scene builtin_scene(const std::string& name) {
  Scene s;
  s.name = name;
  // The paper's obstacles (IROS 2014, section IV), across the path 1.2 m ahead. Placed as in the
  // paper's experiments for feet 0.18 m apart (soles 0.14 m wide): exp1's box covers the right
  // foot's path and its SSV model (a line-SSV of radius 0.1 m along the box) overlaps the left
  // foot's by 3.8 cm; exp2's prism stands between the feet's paths, off centre to the right
  // (its triangle-SSV overlaps the left foot's path by 7 cm and the right one's by 11 cm).
  const Vector3d exp1_size(0.08, 0.35, 0.161);  // depth, width, height
  const Vector3d exp2_size(0.09, 0.13, 0.30);
  const Vector3d exp1_at(1.2, -0.217, 0.0), exp2_at(1.2, -0.02, 0.0);
  if (name == "flat") return s;
  if (name == "exp1") {
    s.obstacles.push_back(make(1, ShapeKind::kBox, exp1_size, exp1_at, 0));
    return s;
  }
  if (name == "exp2") {
    s.obstacles.push_back(make(1, ShapeKind::kPrism, exp2_size, exp2_at, 0));
    return s;
  }
  if (name == "course") {
    s.obstacles.push_back(make(1, ShapeKind::kBox, exp1_size, exp1_at, 0));
    s.obstacles.push_back(make(2, ShapeKind::kPrism, exp2_size, exp2_at + Vector3d(1.6, 0, 0), 0));
    return s;
  }
  if (name.rfind("random:", 0) == 0) {
    const std::string seed = name.substr(7);
    char* end = nullptr;
    const unsigned long v = std::strtoul(seed.c_str(), &end, 10);
    if (seed.empty() || *end != '\0' || seed[0] == '-') {
      throw std::invalid_argument("scene '" + name +
                                  "': expected random:SEED with a non-negative integer seed");
    }
    return random_scene(static_cast<unsigned>(v));
  }
  throw std::invalid_argument(
      "unknown scene '" + name +
      "': expected a built-in scene (flat, exp1, exp2, course, random:SEED) "
      "or a scene file");
}

Scene load_scene(const std::string& name_or_file) {
  const bool builtin = name_or_file == "flat" || name_or_file == "exp1" || name_or_file == "exp2" ||
                       name_or_file == "course" || name_or_file.rfind("random:", 0) == 0;
  if (builtin) return builtin_scene(name_or_file);
  const std::filesystem::path path(name_or_file);
  std::ifstream f(path);
  if (!f) {
    throw std::invalid_argument("scene '" + name_or_file +
                                "': not a built-in scene (flat, exp1, exp2, course, random:SEED) "
                                "and no such readable file");
  }
  std::stringstream text;
  text << f.rdbuf();
  return parse_scene(text.str(), name_or_file, path.parent_path());
}

Scene parse_scene(const std::string& json_text, const std::string& source,
                  const std::filesystem::path& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument("scene '" + source + "': malformed JSON at byte " +
                                std::to_string(e.byte) + ": " + e.what());
  }
  if (!j.is_object()) schema_error(source, "(top level)", "an object with \"obstacles\"", j);
  for (const auto& [key, value] : j.items()) {
    if (key != "name" && key != "obstacles" && key != "floor_half_extent") {
      schema_error(source, key, "one of the fields name, obstacles, floor_half_extent", value);
    }
  }
  Scene s;
  s.name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : source;
  if (j.contains("floor_half_extent")) {
    s.floor_half_extent =
        number(j["floor_half_extent"], source, "floor_half_extent", 0.1, kMaxCoordinate);
  }
  if (!j.contains("obstacles")) return s;
  if (!j["obstacles"].is_array()) schema_error(source, "obstacles", "an array", j["obstacles"]);
  std::set<int> ids;
  for (std::size_t i = 0; i < j["obstacles"].size(); ++i) {
    const std::string at = "obstacles[" + std::to_string(i) + "]";
    SceneObstacle o = parse_obstacle(j["obstacles"][i], source, at, base_dir);
    if (!ids.insert(o.id).second) schema_error(source, at + ".id", "an id not used before", o.id);
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

std::string scene_to_json(const Scene& scene) {
  json j;
  j["name"] = scene.name;
  j["floor_half_extent"] = scene.floor_half_extent;
  j["obstacles"] = json::array();
  for (const auto& o : scene.obstacles) {
    json jo;
    jo["id"] = o.id;
    jo["shape"] = to_string(o.shape.kind);
    switch (o.shape.kind) {
      case ShapeKind::kBox:
      case ShapeKind::kPrism:
        jo["size"] = vec_json(o.shape.size);
        break;
      case ShapeKind::kCylinder:
        jo["radius"] = o.shape.size.x();
        jo["height"] = o.shape.size.z();
        break;
      case ShapeKind::kSphere:
        jo["radius"] = o.shape.size.x();
        break;
      case ShapeKind::kMesh:
        if (!o.shape.mesh_file.empty()) {
          jo["file"] = std::filesystem::absolute(o.shape.mesh_file).string();
        } else {  // a mesh made in memory (a random scene's rock): written out
          json vertices = json::array(), triangles = json::array();
          for (const Vector3d& v : o.shape.mesh_O.vertices) vertices.push_back(vec_json(v));
          for (const auto& t : o.shape.mesh_O.triangles) triangles.push_back({t[0], t[1], t[2]});
          jo["vertices"] = std::move(vertices);
          jo["triangles"] = std::move(triangles);
        }
        break;
    }
    jo["position"] = vec_json(o.X_WO.translation());
    const Eigen::Matrix3d R = o.X_WO.linear();
    // z-y-x Euler angles, the inverse of the composition in parse_obstacle().
    const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
    jo["rpy"] = vec_json({std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))});
    if (!o.v_W.isZero()) {
      jo["velocity"] = vec_json(o.v_W);
      jo["move_from"] = o.move_from;
    }
    j["obstacles"].push_back(jo);
  }
  return j.dump(2);
}

TriangleMesh read_mesh(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open mesh file '" + path.string() + "'");
  const std::string ext = path.extension().string();
  TriangleMesh m;
  auto fail = [&](int line, const std::string& what) {
    throw std::runtime_error("mesh '" + path.string() + "' line " + std::to_string(line) + ": " +
                             what);
  };
  auto add_polygon = [&](const std::vector<long>& idx, int line) {
    if (idx.size() < 3)
      fail(line, "a face needs at least 3 vertices, got " + std::to_string(idx.size()));
    for (long i : idx) {
      if (i < 0 || i >= static_cast<long>(m.vertices.size())) {
        fail(line, "vertex index " + std::to_string(i) + " out of range [0, " +
                       std::to_string(m.vertices.size()) + ")");
      }
    }
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
      m.triangles.push_back(
          {static_cast<int>(idx[0]), static_cast<int>(idx[k]), static_cast<int>(idx[k + 1])});
    }
  };
  std::string line;
  int n = 0;
  if (ext == ".obj" || ext == ".OBJ") {
    while (std::getline(f, line)) {
      ++n;
      std::istringstream s(line);
      std::string tag;
      s >> tag;
      if (tag == "v") {
        Vector3d v;
        if (!(s >> v.x() >> v.y() >> v.z()) || !v.allFinite())
          fail(n, "expected 'v x y z' with finite numbers");
        m.vertices.push_back(v);
      } else if (tag == "f") {
        std::vector<long> idx;
        std::string tok;
        while (s >> tok) {
          long i = 0;
          try {
            i = std::stol(tok.substr(0, tok.find('/')));
          } catch (const std::exception&) {
            fail(n, "bad face index '" + tok + "'");
          }
          idx.push_back(i > 0 ? i - 1 : static_cast<long>(m.vertices.size()) + i);
        }
        add_polygon(idx, n);
      }
    }
  } else if (ext == ".ply" || ext == ".PLY") {
    long vertices = -1, faces = -1;
    std::getline(f, line);
    ++n;
    if (line.rfind("ply", 0) != 0) fail(n, "expected the 'ply' magic line");
    while (std::getline(f, line)) {
      ++n;
      if (line.rfind("format", 0) == 0 && line.find("ascii") == std::string::npos) {
        fail(n, "only ASCII PLY is read, got '" + line + "'");
      }
      if (line.rfind("element vertex ", 0) == 0) vertices = std::atol(line.c_str() + 15);
      if (line.rfind("element face ", 0) == 0) faces = std::atol(line.c_str() + 13);
      if (line == "end_header") break;
    }
    if (vertices < 0 || faces < 0) fail(n, "header without 'element vertex' and 'element face'");
    for (long i = 0; i < vertices; ++i) {
      if (!std::getline(f, line))
        fail(n, "file ends after " + std::to_string(i) + " of " + std::to_string(vertices) +
                    " vertices");
      ++n;
      std::istringstream s(line);
      Vector3d v;
      if (!(s >> v.x() >> v.y() >> v.z()) || !v.allFinite()) fail(n, "expected 'x y z ...'");
      m.vertices.push_back(v);
    }
    for (long i = 0; i < faces; ++i) {
      if (!std::getline(f, line))
        fail(n, "file ends after " + std::to_string(i) + " of " + std::to_string(faces) + " faces");
      ++n;
      std::istringstream s(line);
      long count = 0;
      if (!(s >> count) || count < 0 || count > 1000) fail(n, "expected a face 'N i0 i1 ...'");
      std::vector<long> idx(static_cast<std::size_t>(count));
      for (auto& k : idx) {
        if (!(s >> k)) fail(n, "face has fewer than " + std::to_string(count) + " indices");
      }
      add_polygon(idx, n);
    }
  } else {
    throw std::runtime_error("mesh '" + path.string() + "': expected an .obj or .ply file");
  }
  if (m.triangles.empty())
    throw std::runtime_error("mesh '" + path.string() + "' has no triangles");
  return m;
}

}  // namespace hurdle::datasets
