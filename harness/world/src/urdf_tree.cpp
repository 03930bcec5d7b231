#include "urdf_tree.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <stdexcept>

namespace wabench::harness::detail {
namespace {

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

// Adds a link's inertial and boxes to body, the link sitting at T_body_link.
void merge_link(const urdf::Link& link, const Eigen::Isometry3d& T_body_link, Body& body) {
  body.frames[link.name] = T_body_link;
  if (link.inertial && link.inertial->mass > 0.0) {
    const urdf::Inertial& in = *link.inertial;
    const Eigen::Isometry3d T_body_inertial = T_body_link * to_eigen(in.origin);
    Eigen::Matrix3d I_inertial;
    I_inertial << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Matrix3d R = T_body_inertial.linear();
    const Eigen::Vector3d c_link = T_body_inertial.translation();
    const double m_total = body.mass_kg + in.mass;
    const Eigen::Vector3d c_new = (body.com_body_m * body.mass_kg + c_link * in.mass) / m_total;
    // parallel-axis theorem for both parts about the new CoM
    auto shift = [](double m, const Eigen::Vector3d& d) {
      return Eigen::Matrix3d(m *
                             (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
    };
    body.inertia_com_body = body.inertia_com_body + shift(body.mass_kg, body.com_body_m - c_new) +
                            R * I_inertial * R.transpose() + shift(in.mass, c_link - c_new);
    body.mass_kg = m_total;
    body.com_body_m = c_new;
  }
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    if (collision->geometry->type != urdf::Geometry::BOX) {
      throw std::invalid_argument("URDF link '" + link.name +
                                  "': only box collision geometry is supported");
    }
    const auto& box = dynamic_cast<const urdf::Box&>(*collision->geometry);
    BoxGeom geom;
    geom.T_body_box = T_body_link * to_eigen(collision->origin);
    geom.half_extents_m = 0.5 * Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
    body.boxes.push_back(geom);
  }
}

void add_subtree(const urdf::Link& link, int body_index, const Eigen::Isometry3d& T_body_link,
                 const TreeOptions& options, UrdfTree& tree) {
  merge_link(link, T_body_link, tree.bodies[static_cast<std::size_t>(body_index)]);
  for (const auto& joint : link.child_joints) {
    const auto child_it =
        std::find_if(link.child_links.begin(), link.child_links.end(),
                     [&](const auto& l) { return l->name == joint->child_link_name; });
    if (child_it == link.child_links.end()) {
      throw std::invalid_argument("URDF joint '" + joint->name + "': child link not found");
    }
    const urdf::Link& child_link = **child_it;
    const Eigen::Isometry3d T_link_child = to_eigen(joint->parent_to_joint_origin_transform);
    if (joint->name == options.drop_joint) continue;
    if (joint->type == urdf::Joint::FIXED && joint->name != options.keep_fixed_joint) {
      add_subtree(child_link, body_index, T_body_link * T_link_child, options, tree);
      continue;
    }
    Body body;
    body.name = child_link.name;
    body.parent = body_index;
    body.joint_name = joint->name;
    body.T_parent_body0 = T_body_link * T_link_child;
    body.axis_body = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z).normalized();
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        body.joint = BodyJoint::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        body.joint = BodyJoint::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        body.joint = BodyJoint::kFixed;
        break;
      default:
        throw std::invalid_argument("URDF joint '" + joint->name + "': unsupported joint type");
    }
    if (joint->limits) {
      body.lower = joint->limits->lower;
      body.upper = joint->limits->upper;
      body.effort = joint->limits->effort;
      body.velocity = joint->limits->velocity;
    }
    tree.bodies.push_back(body);
    const int index = static_cast<int>(tree.bodies.size()) - 1;
    add_subtree(child_link, index, Eigen::Isometry3d::Identity(), options, tree);
  }
}

}  // namespace

int UrdfTree::body_of(const std::string& link_name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].frames.count(link_name) != 0) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Isometry3d UrdfTree::body_link_pose(const std::string& link_name) const {
  const int body = body_of(link_name);
  if (body < 0) throw std::invalid_argument("URDF has no link '" + link_name + "'");
  return bodies[static_cast<std::size_t>(body)].frames.at(link_name);
}

UrdfTree load_urdf_tree(const std::string& path, const TreeOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model || !model->getRoot()) {
    throw std::invalid_argument("urdf_path: cannot parse URDF file '" + path + "'");
  }
  UrdfTree tree;
  Body root;
  root.name = model->getRoot()->name;
  tree.bodies.push_back(root);
  add_subtree(*model->getRoot(), 0, Eigen::Isometry3d::Identity(), options, tree);
  return tree;
}

}  // namespace wabench::harness::detail
