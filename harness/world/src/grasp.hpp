#pragma once
// The step pipeline's grasp stage, after the solve: which payload the pads hold, the loads they
// put on it, and its load ratio on the pads' limit surface (grasp_friction.hpp's elliptic limit
// surface of the real pad, from the summed loads, so how the solver shares them between the pads
// does not matter):
//   lambda = sqrt((f / (mu N))^2 + (tau / (mu N rho_bar))^2), N = N_1 + N_2.
// From lambda the contact mode rigid_grasp.hpp switches a sticking grasp to rigid carriage and
// back, and creep_law.hpp moves a held payload that is loaded past the creep onset.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "world_state.hpp"

namespace wabench::harness::detail {

// The pads' closing axis (left to right, unit) and their midpoint, world frame.
struct GraspFrame {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

// What one pad puts on a payload: normal force [N], tangential force [N], torque about the
// closing axis through the pads' midpoint [N m].
struct PadLoad {
  double N = 0.0;
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  double tau = 0.0;
};

// The load ratio lambda for friction mu and mean pad radius rho_m [m] of summed normal force
// n_sum [N], tangential force f [N] and torque tau [N m]; -1 without a capacity.
inline double grasp_load_ratio(double mu, double rho_m, double n_sum, const Eigen::Vector3d& f,
                               double tau) {
  const double cap = mu * n_sum;
  if (cap <= 0.0 || rho_m <= 0.0) return -1.0;
  const double g_tau = tau / (cap * rho_m);
  return std::sqrt(g_tau * g_tau + (f / cap).squaredNorm());
}

// The grasp stage of one physics step: sets WorldState::contact.held_payload, runs the rigid
// grasp's switching and the creep law.
void grasp_step(WorldState& m, const WorldParams& params, double dt_s);

}  // namespace wabench::harness::detail
