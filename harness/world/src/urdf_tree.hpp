#pragma once
// The URDF as a tree of rigid bodies ready for a btMultiBody: fixed joints merged into their
// parent body (so frame-only links add no mass), except the sensor mount, kept as a fixed link so
// that the bodies beyond the sensor stay separate. Pure Eigen + urdfdom; no Bullet here.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace wabench::harness::detail {

enum class BodyJoint { kRoot, kRevolute, kPrismatic, kFixed };

struct BoxGeom {
  Eigen::Isometry3d T_body_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
};

// One rigid body: a URDF link (its frame is the body frame) plus every link fixed to it.
struct Body {
  std::string name;  // the URDF link whose frame is the body frame
  int parent = -1;   // index into UrdfTree::bodies, -1 for the root
  BodyJoint joint = BodyJoint::kRoot;
  std::string joint_name;
  Eigen::Isometry3d T_parent_body0 = Eigen::Isometry3d::Identity();  // body frame at q = 0
  Eigen::Vector3d axis_body = Eigen::Vector3d::UnitZ();              // joint axis, body frame
  double lower = 0.0, upper = 0.0, effort = 0.0, velocity = 0.0;     // URDF limits
  double mass_kg = 0.0;
  Eigen::Vector3d com_body_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com_body = Eigen::Matrix3d::Zero();  // about the CoM, body axes
  std::vector<BoxGeom> boxes;
  std::map<std::string, Eigen::Isometry3d> frames;  // T_body_link of every merged link
};

struct UrdfTree {
  std::vector<Body> bodies;  // parents before children; bodies[0] is the root
  int body_of(const std::string& link_name) const;                       // -1 if absent
  Eigen::Isometry3d body_link_pose(const std::string& link_name) const;  // throws if absent
};

struct TreeOptions {
  std::string keep_fixed_joint;  // this fixed joint stays a joint between two bodies
  std::string drop_joint;        // this joint and everything beyond it are left out
};

// Parses the file with urdfdom. Throws std::invalid_argument on a missing file, a parse error or
// an unsupported joint or geometry.
UrdfTree load_urdf_tree(const std::string& path, const TreeOptions& options);

}  // namespace wabench::harness::detail
