#pragma once

/// @file
/// Scenes: the floor (z = 0) and obstacles with true shapes, described in JSON files or built in.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/tessellation.hpp"

namespace hurdle::datasets {

enum class ShapeKind { kBox, kPrism, kCylinder, kSphere, kMesh };

/// "box", "prism", "cylinder", "sphere", "mesh".
const char* to_string(ShapeKind kind);

/// A true obstacle shape in its own frame O: built-in shapes stand on O's xy plane, centred on
/// its z axis; x is the depth direction (along the walk), y the width, z the height.
struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  /// box: depth x, width y, height z [m]; prism: depth (extrusion along x), base width (y),
  /// height (apex above the base's centre line); cylinder: radius stored in x, height in z;
  /// sphere: radius in x. Unused for meshes.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::filesystem::path mesh_file;  ///< mesh only: the OBJ or PLY it came from
  geometry::TriangleMesh mesh_O;    ///< the closed surface in O (meshes: as loaded)
};

/// An obstacle of the scene. It is at X_WO until `move_from` [s], then moves with constant
/// velocity v_W [m/s].
struct SceneObstacle {
  int id = 0;
  Shape shape;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  double move_from = 0.0;

  Eigen::Isometry3d pose_at(double t) const;
  /// The shape's surface in W at time t.
  geometry::TriangleMesh mesh_W(double t) const;
};

struct Scene {
  std::string name;
  std::vector<SceneObstacle> obstacles;
  /// Half the side of the square floor rendered around the origin [m].
  double floor_half_extent = 20.0;
};

/// The built-in scene names: flat, exp1, exp2, course, random:SEED.
std::vector<std::string> builtin_scene_names();

/// A built-in scene (see docs/datasets.md). Throws std::invalid_argument listing the names.
Scene builtin_scene(const std::string& name);

/// A built-in scene by name, or else a scene file (JSON). Throws with a clear message.
Scene load_scene(const std::string& name_or_file);

/// Parses scene JSON. `source` names the file in error messages; mesh files are resolved
/// relative to `base_dir`. Throws std::invalid_argument naming the source, the field and what
/// was expected.
Scene parse_scene(const std::string& json_text, const std::string& source,
                  const std::filesystem::path& base_dir);

/// The scene as JSON (mesh obstacles refer to their files).
std::string scene_to_json(const Scene& scene);

/// Reads a triangle mesh from an OBJ or ASCII PLY file (polygons are fan-triangulated).
/// Throws std::runtime_error naming the file and line on malformed input or an empty mesh.
geometry::TriangleMesh read_mesh(const std::filesystem::path& path);

/// The closed surface of a built-in shape (box, prism, cylinder with 64 sides, sphere as a
/// geodesic sphere within 0.5 mm).
geometry::TriangleMesh shape_mesh(ShapeKind kind, const Eigen::Vector3d& size);

}  // namespace hurdle::datasets
