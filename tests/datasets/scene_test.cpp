#include <filesystem>
#include <fstream>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "datasets/scene.hpp"

namespace hurdle::datasets {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

void expect_closed(const geometry::TriangleMesh& m) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& [a, b, c] : m.triangles) {
    ++edges[{a, b}];
    ++edges[{b, c}];
    ++edges[{c, a}];
  }
  for (const auto& [e, n] : edges) {
    ASSERT_EQ(n, 1);
    ASSERT_EQ(edges.count({e.second, e.first}), 1u) << "open edge " << e.first << "-" << e.second;
  }
}

TEST(Scene, BuiltInShapesAreClosedWithTheRightVolume) {
  const Eigen::Vector3d s(0.3, 0.5, 0.7);
  struct Case {
    ShapeKind kind;
    double volume;
  } cases[] = {{ShapeKind::kBox, 0.3 * 0.5 * 0.7},
               {ShapeKind::kPrism, 0.3 * 0.5 * 0.7 / 2},
               {ShapeKind::kCylinder, 32 * 0.3 * 0.3 * std::sin(2 * M_PI / 64) * 0.7},  // 64-gon
               {ShapeKind::kSphere, 4.0 / 3 * M_PI * 0.027}};
  for (const auto& c : cases) {
    const auto m =
        shape_mesh(c.kind, c.kind == ShapeKind::kSphere ? Eigen::Vector3d(0.3, 0.3, 0.3) : s);
    SCOPED_TRACE(to_string(c.kind));
    expect_closed(m);
    EXPECT_NEAR(m.volume(), c.volume,
                c.kind == ShapeKind::kSphere ? 5e-4 * 4 * M_PI * 0.09 : 1e-12);
    double zmin = 1e9;
    for (const auto& v : m.vertices) zmin = std::min(zmin, v.z());
    EXPECT_NEAR(zmin, 0.0, 1e-12);  // stands on O's xy plane
  }
}

TEST(Scene, BuiltInScenes) {
  EXPECT_TRUE(builtin_scene("flat").obstacles.empty());
  const Scene e1 = builtin_scene("exp1");
  ASSERT_EQ(e1.obstacles.size(), 1u);
  EXPECT_EQ(e1.obstacles[0].shape.kind, ShapeKind::kBox);
  EXPECT_EQ(e1.obstacles[0].shape.size, Eigen::Vector3d(0.08, 0.35, 0.161));
  const Scene e2 = builtin_scene("exp2");
  EXPECT_EQ(e2.obstacles[0].shape.kind, ShapeKind::kPrism);
  EXPECT_EQ(e2.obstacles[0].shape.size, Eigen::Vector3d(0.09, 0.13, 0.30));
  EXPECT_EQ(builtin_scene("course").obstacles.size(), 2u);
  // random:SEED is deterministic, differs by seed, and covers every shape over many seeds.
  EXPECT_EQ(scene_to_json(builtin_scene("random:7")), scene_to_json(builtin_scene("random:7")));
  EXPECT_NE(scene_to_json(builtin_scene("random:7")), scene_to_json(builtin_scene("random:8")));
  std::map<ShapeKind, int> kinds;
  double smallest = 1e9, largest = 0;
  for (int seed = 0; seed < 50; ++seed) {
    for (const auto& o : builtin_scene("random:" + std::to_string(seed)).obstacles) {
      ++kinds[o.shape.kind];
      smallest = std::min(smallest, o.shape.size.z());
      largest = std::max(largest, o.shape.size.z());
      expect_closed(o.shape.mesh_O);
      EXPECT_GT(o.shape.mesh_O.volume(), 0.0);
    }
  }
  EXPECT_EQ(kinds.size(), 4u);
  EXPECT_LT(smallest, 0.05);  // easily passable
  EXPECT_GT(largest, 0.8);    // impassable
  EXPECT_THAT(
      [] {
        try {
          builtin_scene("nope");
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("flat, exp1, exp2, course, random:SEED"));
  EXPECT_THROW(builtin_scene("random:x"), std::invalid_argument);
  EXPECT_THROW(builtin_scene("random:-3"), std::invalid_argument);
}

TEST(Scene, JsonRoundTripAndMovingObstacles) {
  const std::string text = R"({"name": "t", "obstacles": [
    {"id": 3, "shape": "box", "size": [0.1, 0.2, 0.3], "position": [1, 0.5, 0], "yaw": 0.4},
    {"id": 4, "shape": "cylinder", "radius": 0.1, "height": 0.5, "position": [2, 0, 0],
     "velocity": [0, -0.4, 0], "move_from": 1.0},
    {"id": 5, "shape": "sphere", "radius": 0.2, "rpy": [0.1, 0.2, 0.3]},
    {"id": 6, "shape": "prism", "size": [0.09, 0.13, 0.3]}]})";
  const Scene s = parse_scene(text, "test.json", ".");
  ASSERT_EQ(s.obstacles.size(), 4u);
  EXPECT_EQ(s.obstacles[1].pose_at(0.5).translation(), Eigen::Vector3d(2, 0, 0));
  EXPECT_LE((s.obstacles[1].pose_at(2.0).translation() - Eigen::Vector3d(2, -0.4, 0)).norm(),
            1e-12);
  const Scene back = parse_scene(scene_to_json(s), "round trip", ".");
  ASSERT_EQ(back.obstacles.size(), s.obstacles.size());
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    EXPECT_LE((back.obstacles[i].X_WO.matrix() - s.obstacles[i].X_WO.matrix()).norm(), 1e-12);
    EXPECT_EQ(back.obstacles[i].shape.size, s.obstacles[i].shape.size);
    EXPECT_EQ(back.obstacles[i].v_W, s.obstacles[i].v_W);
  }
}

std::string parse_error(const std::string& text) {
  try {
    parse_scene(text, "bad.json", ".");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, SchemaErrorsNameFileFieldAndExpectation) {
  EXPECT_THAT(parse_error("{\"obstacles\": [}"),
              HasSubstr("scene 'bad.json': malformed JSON at byte"));
  EXPECT_THAT(
      parse_error(R"({"obstacles": [{"id": 1, "shape": "cone"}]})"),
      HasSubstr(
          "obstacles[0].shape: expected one of box, prism, cylinder, sphere, mesh, got \"cone\""));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "box"}]})"),
              HasSubstr("obstacles[0].size: expected a value for a box"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "box", "size": [1, -2, 1]}]})"),
              HasSubstr("obstacles[0].size[1]: expected a number in"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "box", "size": [1, 1]}]})"),
              HasSubstr("expected an array of 3 numbers"));
  EXPECT_THAT(
      parse_error(R"({"obstacles": [{"id": 1, "shape": "sphere", "radius": 1, "colour": 2}]})"),
      HasSubstr("obstacles[0].colour: expected one of the fields"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "sphere", "radius": 1},
                                            {"id": 1, "shape": "sphere", "radius": 1}]})"),
              HasSubstr("obstacles[1].id: expected an id not used before"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"shape": "sphere", "radius": 1}]})"),
              HasSubstr("obstacles[0].id: expected an integer"));
  EXPECT_THAT(parse_error(R"({"obstacles": {"id": 1}})"),
              HasSubstr("obstacles: expected an array"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "mesh", "file": "missing.obj"}]})"),
              HasSubstr("cannot open mesh file"));
  EXPECT_THAT(parse_error("[1, 2]"), HasSubstr("expected an object"));
  EXPECT_THROW(load_scene("/nonexistent/scene.json"), std::invalid_argument);
}

std::string mesh_error(const fs::path& path) {
  try {
    read_mesh(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, MeshFilesObjAndPly) {
  const fs::path dir = fs::temp_directory_path() / "hurdle_scene_test";
  fs::create_directories(dir);
  const auto box = shape_mesh(ShapeKind::kBox, {1, 2, 3});
  {
    std::ofstream obj(dir / "box.obj");
    obj << "# a box\n";
    for (const auto& v : box.vertices) obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (const auto& [a, b, c] : box.triangles)
      obj << "f " << a + 1 << "/1 " << b + 1 << ' ' << c + 1 << '\n';
  }
  geometry::write_ply(dir / "box.ply", box);
  for (const char* name : {"box.obj", "box.ply"}) {
    const std::string text = std::string(R"({"obstacles": [{"id": 1, "shape": "mesh", "file": ")") +
                             name + R"(", "scale": 2, "position": [3, 0, 0]}]})";
    const Scene s = parse_scene(text, "mesh.json", dir);
    ASSERT_EQ(s.obstacles.size(), 1u);
    EXPECT_NEAR(s.obstacles[0].shape.mesh_O.volume(), 6.0 * 8, 1e-9) << name;
  }
  std::ofstream(dir / "empty.obj") << "# nothing\nv 0 0 0\n";
  std::ofstream(dir / "bad.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  std::ofstream(dir / "short.ply")
      << "ply\nformat ascii 1.0\nelement vertex 3\nelement face 1\nend_header\n0 0 0\n";
  std::ofstream(dir / "binary.ply") << "ply\nformat binary_little_endian 1.0\nend_header\n";
  EXPECT_THAT(mesh_error(dir / "empty.obj"), HasSubstr("has no triangles"));
  // A mesh written into the scene file itself (what scene_to_json writes for one made in
  // memory) reads back exactly; bad indices and missing triangles are named.
  Scene inline_scene;
  SceneObstacle rock;
  rock.id = 2;
  rock.shape.kind = ShapeKind::kMesh;
  rock.shape.mesh_O = box;
  rock.shape.mesh_O.vertices[0] += Eigen::Vector3d(0.1234567890123, 1e-9, 0.0);
  inline_scene.obstacles.push_back(rock);
  const Scene inline_back = parse_scene(scene_to_json(inline_scene), "inline.json", dir);
  ASSERT_EQ(inline_back.obstacles.size(), 1u);
  EXPECT_EQ(inline_back.obstacles[0].shape.mesh_O.vertices, rock.shape.mesh_O.vertices);
  EXPECT_EQ(inline_back.obstacles[0].shape.mesh_O.triangles, rock.shape.mesh_O.triangles);
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "mesh",
      "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 3]]}]})"),
              HasSubstr("obstacles[0].triangles[0]: expected three vertex indices in [0, 2]"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "mesh",
      "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}]})"),
              HasSubstr("obstacles[0].triangles: expected a value for a mesh"));
  EXPECT_THAT(parse_error(R"({"obstacles": [{"id": 1, "shape": "mesh", "vertices": [[0, 0, 0]],
      "triangles": [[0, 0, 0]]}]})"),
              HasSubstr("obstacles[0].vertices: expected an array of 3 to"));
  EXPECT_THAT(mesh_error(dir / "bad.obj"), HasSubstr("line 4: vertex index 8 out of range [0, 3)"));
  EXPECT_THAT(mesh_error(dir / "short.ply"), HasSubstr("file ends after 1 of 3 vertices"));
  EXPECT_THAT(mesh_error(dir / "binary.ply"), HasSubstr("only ASCII PLY"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hurdle::datasets
