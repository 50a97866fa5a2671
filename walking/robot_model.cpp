#include "walking/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace hurdle::walking {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error("URDF " + source + ": " + what);
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

bool finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// urdfdom 3.0 links a joint's parent and child with shared pointers before it looks for the
// root, so a joint graph that is not a tree (a link its own child, a loop) is never freed when
// parsing then fails. The joints' parent and child names are read here first (with TinyXML, the
// parser urdfdom itself uses) and such a graph is refused before urdfdom sees it. Malformed XML
// and joints without names are left to urdfdom's own errors.
void require_tree(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) return;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  std::map<std::string, std::string, std::less<>> parent_of;  // child link -> parent link
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!parent_link || !child_link) continue;
    const char* name = joint->Attribute("name");
    const std::string joint_name = name ? name : "";
    if (std::string_view(parent_link) == child_link) {
      fail(source, "joint '" + joint_name + "' has link '" + child_link +
                       "' as both parent and child, expected a tree of links");
    }
    const auto [it, inserted] = parent_of.emplace(child_link, parent_link);
    if (!inserted) {
      fail(source, "link '" + std::string(child_link) + "' is the child of two joints (parents '" +
                       it->second + "' and '" + parent_link + "'), expected a tree of links");
    }
  }
  // Each link has at most one parent now; a loop is a walk up the parents that meets itself.
  // Every link is walked over once: a walk stops at a link an earlier walk has been through.
  std::map<std::string_view, int> walk_of;
  int walk = 0;
  for (const auto& entry : parent_of) {
    ++walk;
    std::string_view link = entry.first;
    while (true) {
      const auto [seen, first_visit] = walk_of.emplace(link, walk);
      if (!first_visit) {
        if (seen->second == walk) {
          fail(source, "the joints form a loop through link '" + std::string(link) +
                           "', expected a tree of links");
        }
        break;
      }
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second;
    }
  }
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::string& path,
                                      std::span<const std::string_view> joint_order) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), path, joint_order);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& source,
                                        std::span<const std::string_view> joint_order) {
  // TinyXML 2.6.2 (urdfdom 3.0's parser) steps over a UTF-8 lead byte's whole sequence, so a
  // text ending inside one makes it read past the terminating NUL into whatever follows (found
  // by fuzzing; shown with a guard page behind the text). Trailing NULs, at least as many as
  // the longest sequence, stop it inside the buffer.
  std::string padded = xml;
  padded.append(8, '\0');
  require_tree(padded, source);
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(padded);
  if (!urdf_model) fail(source, "not a valid URDF document (urdfdom could not parse it)");
  if (!urdf_model->getRoot()) fail(source, "the model has no root link");

  RobotModel model;
  model.name_ = urdf_model->getName();
  model.joints_.resize(joint_order.size());
  for (std::size_t j = 0; j < joint_order.size(); ++j) model.joints_[j].name = joint_order[j];

  // Depth-first over the tree: parents always precede their children.
  struct Pending {
    urdf::LinkConstSharedPtr link;
    int parent;
    urdf::JointConstSharedPtr joint;
  };
  std::vector<Pending> stack{{urdf_model->getRoot(), -1, nullptr}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    Body body;
    body.name = p.link->name;
    body.parent = p.parent;
    if (p.link->inertial) {
      body.mass = p.link->inertial->mass;
      if (!std::isfinite(body.mass) || body.mass < 0.0) {
        fail(source, "link '" + body.name + "' has mass " + std::to_string(body.mass) +
                         ", expected a finite value >= 0");
      }
      body.p_BCm = to_isometry(p.link->inertial->origin).translation();
    }
    if (p.joint) {
      body.X_PJ = to_isometry(p.joint->parent_to_joint_origin_transform);
      if (!finite(body.X_PJ)) fail(source, "joint '" + p.joint->name + "' has a non-finite origin");
      const auto it = std::find(joint_order.begin(), joint_order.end(), p.joint->name);
      if (p.joint->type == urdf::Joint::FIXED) {
        if (it != joint_order.end()) {
          fail(source, "joint '" + p.joint->name + "' is fixed, expected a revolute joint");
        }
      } else if (it == joint_order.end()) {
        fail(source, "movable joint '" + p.joint->name +
                         "' is not one of the model's joints (only the listed joints may move)");
      } else if (p.joint->type != urdf::Joint::REVOLUTE) {
        fail(source, "joint '" + p.joint->name + "' must be revolute (with limits)");
      } else {
        const int j = static_cast<int>(it - joint_order.begin());
        const Eigen::Vector3d axis(p.joint->axis.x, p.joint->axis.y, p.joint->axis.z);
        if (!axis.allFinite() || axis.norm() < 0.5) {
          fail(source, "joint '" + p.joint->name + "' has no usable axis");
        }
        const urdf::JointLimitsSharedPtr& limits = p.joint->limits;
        if (!limits || !std::isfinite(limits->lower) || !std::isfinite(limits->upper) ||
            limits->upper - limits->lower <= 2.0 * kSoftwareLimitInset) {
          fail(source, "joint '" + p.joint->name +
                           "' needs finite limits lower < upper, more than 10 degrees apart");
        }
        body.joint = j;
        body.axis_B = axis.normalized();
        Joint& joint = model.joints_[j];
        joint.body = static_cast<int>(model.bodies_.size());
        joint.lower = limits->lower;
        joint.upper = limits->upper;
        joint.soft_lower = limits->lower + kSoftwareLimitInset;
        joint.soft_upper = limits->upper - kSoftwareLimitInset;
      }
    }
    const int index = static_cast<int>(model.bodies_.size());
    model.bodies_.push_back(std::move(body));
    for (std::size_t c = p.link->child_joints.size(); c-- > 0;) {
      const urdf::JointSharedPtr& joint = p.link->child_joints[c];
      stack.push_back({urdf_model->getLink(joint->child_link_name), index, joint});
    }
  }
  for (const Joint& joint : model.joints_) {
    if (joint.body < 0) fail(source, "joint '" + joint.name + "' is missing");
  }

  model.path_joints_.resize(model.bodies_.size());
  for (std::size_t i = 0; i < model.bodies_.size(); ++i) {
    const Body& b = model.bodies_[i];
    if (b.parent >= 0) model.path_joints_[i] = model.path_joints_[b.parent];
    if (b.joint >= 0) model.path_joints_[i].push_back(b.joint);
    model.total_mass_ += b.mass;
  }
  if (!(model.total_mass_ > 0.0)) fail(source, "the model has no mass");
  return model;
}

int RobotModel::body_index(std::string_view name) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].name == name) return static_cast<int>(i);
  }
  throw std::out_of_range("robot model '" + name_ + "' has no body '" + std::string(name) + "'");
}

int RobotModel::joint_index(std::string_view name) const {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (joints_[j].name == name) return static_cast<int>(j);
  }
  throw std::out_of_range("robot model '" + name_ + "' has no joint '" + std::string(name) + "'");
}

std::span<const int> RobotModel::path_joints(int body) const { return path_joints_.at(body); }

bool RobotModel::is_ancestor(int ancestor, int body) const {
  for (int b = body; b >= 0; b = bodies_[b].parent) {
    if (b == ancestor) return true;
  }
  return false;
}

std::string default_model_dir() { return HURDLE_WALKING_MODEL_DIR; }

}  // namespace hurdle::walking
