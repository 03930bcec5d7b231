#pragma once
/// A physics-free plant for controller tests and the demo: the TCP follows the commanded speedl
/// twist through a first-order lag, the payload is a rigid body hanging from the TCP once the
/// fingers close, and the wrist wrench is its exact rigid-body wrench (f = -m (a - g),
/// tau = r x f, in this project's convention) plus the tool's, plus seeded bias and white noise.
/// It is not the simulator: no contacts, no slip, no table. The Bullet world replaces it.

#include <cmath>
#include <cstdint>
#include <random>

#include "controller/controller.hpp"

namespace wabench::harness {

using controller::Mat3;
using controller::Vec3;
using controller::Vec6;

struct RigidPlantParams {
  double payload_mass_kg = 1.0;
  Vec3 payload_com_from_tcp_base_m{-0.085, 0.0, 0.0};  ///< true r, base axes [m]
  double tool_mass_kg = 1.167;                         ///< gripper beyond the sensor [kg]
  Vec3 tool_com_sensor_m{0.0, 0.0, 0.06};              ///< its CoM in the sensor frame [m]
  Vec3 tcp_offset_m{0.0, 0.0, 0.2};                    ///< TCP in the flange frame [m]
  Vec3 start_tcp_base_m{-0.10, 0.35, 0.30};
  Vec3 tcp_rotvec_rad{M_PI, 0.0, 0.0};  ///< tool pointing down
  double object_width_m = 0.04;
  double open_width_m = 0.14;
  double finger_speed_m_per_s = 0.1;
  double servo_time_constant_s = 0.008;                  ///< speedl tracking lag [s]
  Vec6 wrench_bias{0.5, -0.3, 1.0, 0.02, -0.01, 0.005};  ///< constant sensor bias [N, N m]
  Vec6 wrench_drift_per_s = Vec6::Zero();                ///< bias growth [N/s, N m/s]
  double force_noise_std_N = 0.0;
  double torque_noise_std_Nm = 0.0;
  double accel_noise_std_m_per_s2 = 0.0;
  Vec3 gravity_base_m_per_s2{0.0, 0.0, -9.81};
  /// A support under the held payload: a spring pushing it up at its CoM while the TCP is below
  /// support.tcp_z_m within support.half_size_m of support.xy_m. None by default.
  struct Support {
    double tcp_z_m = -HUGE_VAL;
    Eigen::Vector2d xy_m{-0.215, 0.300};
    double half_size_m = 0.05;
    double stiffness_N_per_m = 2e4;
  } support;
  /// What happens to the payload in the grasp, timed from the fingers closing on it; nothing by
  /// default.
  struct GraspEvents {
    double drop_after_s = HUGE_VAL;  ///< it falls out this long after [s]
    /// It turns (creep) at turn_rate_deg_per_s from turn_start_s for turn_duration_s, about
    /// up x r_h so that its CoM sinks [deg/s, s].
    double turn_rate_deg_per_s = 0.0;
    double turn_start_s = 0.0;
    double turn_duration_s = 0.0;
  } grasp;
  std::uint64_t seed = 1;
};

/// A plant for whole-task runs of `params`' controller: a wrist sensor's typical noise (0.1 N,
/// 0.005 N m), starting at the task's start; sets params' tool mass to the plant's.
RigidPlantParams noisy_plant_for(controller::ControllerParams& params);

class RigidPlant {
 public:
  explicit RigidPlant(const RigidPlantParams& params);

  /// The controller input as the robot would report it now.
  const controller::ControllerInput& sense();
  /// Applies a command for dt seconds.
  void apply(const controller::ControllerOutput& cmd, double dt);

  bool payload_attached() const { return attached_; }
  const RigidPlantParams& params() const { return params_; }
  Vec3 tcp_position() const { return p_; }
  Vec3 tcp_velocity() const { return v_; }
  /// Where the payload CoM is now (base) [m].
  Vec3 payload_com_base() const { return p_ + params_.payload_com_from_tcp_base_m; }

 private:
  RigidPlantParams params_;
  Vec3 p_;
  Vec3 v_ = Vec3::Zero();
  Vec3 a_ = Vec3::Zero();
  Mat3 R_;
  Vec3 w_ = Vec3::Zero();
  double width_m_;
  bool closing_ = false;
  bool attached_ = false;
  bool dropped_ = false;
  double grasped_s_ = 0.0;     // time since the fingers closed on the payload
  Vec3 com_m_ = Vec3::Zero();  // the payload's CoM from the TCP now (it turns in a creep)
  double time_s_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  controller::ControllerInput input_;
};

}  // namespace wabench::harness
