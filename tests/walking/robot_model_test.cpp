// The Lola URDF and collision model load with the published joint set and limits; broken files
// are rejected with messages naming what is wrong; the SSVs enclose the true geometry.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "geometry/distance.hpp"
#include "tests/walking/walk_util.hpp"

namespace hurdle::walking {
namespace {

using ::testing::HasSubstr;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string lola_urdf() { return read(default_model_dir() + "/lola.urdf"); }

double deg(double d) { return d * M_PI / 180.0; }

TEST(RobotModel, LolaHas24JointsWithThePublishedLimits) {
  const RobotModel& m = test::lola();
  EXPECT_EQ(m.joint_count(), 24);
  EXPECT_EQ(m.dof(), 30);
  EXPECT_GT(m.total_mass(), 55.0);
  EXPECT_LT(m.total_mass(), 60.0);
  const Joint& knee = m.joint(m.joint_index("right_knee"));
  EXPECT_NEAR(knee.lower, deg(-4.5), 1e-6);
  EXPECT_NEAR(knee.upper, deg(120), 1e-6);
  EXPECT_NEAR(knee.soft_lower, deg(0.5), 1e-6);
  // Roll and yaw joints are mirrored on the left side.
  const Joint& r_add = m.joint(m.joint_index("right_hip_adduction"));
  const Joint& l_add = m.joint(m.joint_index("left_hip_adduction"));
  EXPECT_NEAR(r_add.lower, deg(-34.5), 1e-6);
  EXPECT_NEAR(l_add.lower, -r_add.upper, 1e-9);
  EXPECT_NEAR(l_add.upper, -r_add.lower, 1e-9);
  EXPECT_NEAR(m.joint(m.joint_index("head_pan")).upper, deg(113), 1e-6);
}

TEST(RobotModel, UnknownNamesThrowOutOfRange) {
  EXPECT_THROW(test::lola().joint_index("tail"), std::out_of_range);
  EXPECT_THROW(test::lola().body_index("tail"), std::out_of_range);
}

void expect_urdf_error(const std::string& xml, const std::string& fragment) {
  try {
    RobotModel::from_urdf_string(xml, "broken.urdf");
    ADD_FAILURE() << "no error, expected one containing: " << fragment;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.urdf"));
    EXPECT_THAT(e.what(), HasSubstr(fragment));
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(RobotModel, BrokenUrdfsAreRejectedWithTheReason) {
  const std::string xml = lola_urdf();
  expect_urdf_error("<robot", "not a valid URDF");
  expect_urdf_error("", "not a valid URDF");
  // A missing joint: rename it.
  expect_urdf_error(replace(xml, "joint name=\"left_knee\"", "joint name=\"left_knee_x\""),
                    "left_knee_x");
  // Limits too narrow for the software inset.
  expect_urdf_error(
      replace(xml, "lower=\"-0.078539816\" upper=\"2.094395102\"", "lower=\"0.1\" upper=\"0.2\""),
      "_knee");
  // A fixed joint where a revolute one is expected.
  std::string fixed = xml;
  const auto at = fixed.find("<joint name=\"head_tilt\" type=\"revolute\">");
  ASSERT_NE(at, std::string::npos);
  fixed.replace(at, 40, "<joint name=\"head_tilt\" type=\"fixed\">   ");
  expect_urdf_error(fixed, "head_tilt");
  EXPECT_THROW(RobotModel::from_urdf_file("/nonexistent/lola.urdf"), std::runtime_error);
}

// Joint graphs that are not trees: refused with the reason (urdfdom alone leaks them).
TEST(RobotModel, JointGraphsThatAreNotTreesAreRejected) {
  const std::string xml = lola_urdf();
  const std::string knee_child = "<child link=\"left_shank\"/>";
  expect_urdf_error(replace(xml, "<parent link=\"left_thigh\"/>" + knee_child,
                            "<parent link=\"left_shank\"/>" + knee_child),
                    "'left_shank' as both parent and child");
  expect_urdf_error(replace(xml, "<child link=\"left_foot\"/>", knee_child),
                    "link 'left_shank' is the child of two joints");
  // The knee hangs the thigh below the shank: thigh -> shank -> thigh.
  expect_urdf_error(replace(xml, "<parent link=\"left_hip_adduction_link\"/>",
                            "<parent link=\"left_shank\"/>"),
                    "the joints form a loop through link");
}

TEST(CollisionModel, SsvsEncloseTheTrueGeometry) {
  const CollisionModel& c = test::lola_collision();
  EXPECT_EQ(c.segments.size(), 15u);
  EXPECT_GE(c.self_pairs.size(), 20u);
  for (const CollisionSegment& s : c.segments) {
    ASSERT_FALSE(s.solids_B.empty()) << s.body_name;
    for (const TrueSolid& solid : s.solids_B) {
      for (const Eigen::Vector3d& p : solid.surface_points()) {
        double d = 1e9;
        for (const geometry::Ssv& ssv : s.ssvs_B) {
          d = std::min(d, geometry::distance(ssv, geometry::Ssv::point(p, 0.0)).distance);
        }
        EXPECT_LE(d, 1e-9) << s.body_name << " point " << p.transpose();
      }
    }
  }
}

void expect_collision_error(const std::string& text, const std::string& fragment) {
  try {
    CollisionModel::from_json_string(text, "broken.json", test::lola());
    ADD_FAILURE() << "no error, expected one containing: " << fragment;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.json"));
    EXPECT_THAT(e.what(), HasSubstr(fragment));
  }
}

TEST(CollisionModel, BrokenFilesAreRejectedWithTheReason) {
  const std::string line = R"({"type": "line", "vertices": [[0,0,0],[0,0,-0.3]], "radius": 0.05})";
  expect_collision_error("{", "not valid JSON");
  expect_collision_error("[]", "segments");
  expect_collision_error(R"({"segments": [{"body": "tail", "ssvs": [)" + line + "]}]}", "tail");
  expect_collision_error(R"({"segments": [{"body": "left_shank", "ssvs": []}]})", "non-empty");
  expect_collision_error(
      R"({"segments": [{"body": "left_shank", "ssvs": [{"type": "line", "vertices": [[0,0,0]], "radius": 0.1}]}]})",
      "needs 2 vertices");
  expect_collision_error(
      R"({"segments": [{"body": "left_shank", "ssvs": [{"type": "point", "vertices": [[0,0,0]], "radius": -1}]}]})",
      "radius");
  expect_collision_error(R"({"segments": [{"body": "left_shank", "ssvs": [)" + line +
                             R"(]}, {"body": "left_thigh", "ssvs": [)" + line +
                             R"(]}], "self_pairs": [["left_shank", "left_thigh"]]})",
                         "adjacent");
}

}  // namespace
}  // namespace hurdle::walking
