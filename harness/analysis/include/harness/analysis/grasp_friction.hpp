#pragma once
/// Friction capacity of a two-pad parallel grasp, for validating the simulated grasp.
///
/// Each flat pad presses the object with normal force N under uniform pressure. Alone, a pad
/// resists a tangential force up to mu N and a torque about its normal up to mu N rho_bar,
/// rho_bar being the mean distance of the pad's area from its centre. Combined loads use the
/// elliptic limit-surface approximation (Howe & Cutkosky): (f / mu N)^2 + (tau / mu N rho_bar)^2
/// <= 1. A payload of mass m held with its CoM a lever d from the grasp axis (the closing axis)
/// loads each pad with f = m |a - g| / 2 and tau = m |a - g| d / 2 (the inertial load under a
/// translational acceleration a). The grasp holds while mu >= mu_slip.

namespace wabench::harness {

/// Mean distance from the centre of a uniform a x b rectangle [m].
double rectangle_mean_radius_m(double a_m, double b_m);

struct TwoPadGrasp {
  double normal_force_N = 100.0;  ///< each pad's squeeze (the grip force)
  double pad_length_m = 0.038;    ///< contact patch along the object
  double pad_width_m = 0.022;     ///< contact patch across the object
};

struct PayloadLoad {
  double mass_kg = 1.0;
  double lever_m = 0.08;                  ///< CoM distance from the closing axis [m]
  double specific_force_m_per_s2 = 9.81;  ///< |a - g| of the payload [m/s^2]
};

/// Smallest friction coefficient that holds the payload (elliptic limit surface).
double slip_threshold_mu(const TwoPadGrasp& grasp, const PayloadLoad& load);

/// Contact points at the corners of a pad (what Bullet's box-box manifold gives) resist a torque
/// mu N rho_corner: the ratio rho_corner / rho_bar by which such a pad overstates torsional grip.
double corner_contact_torsion_ratio(double a_m, double b_m);

}  // namespace wabench::harness
