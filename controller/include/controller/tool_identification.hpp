#pragma once
/// The tool identified by the CoM window's motion, gripper empty: the mass beyond the sensor and
/// its centre of mass in the sensor frame, the values controller.tool takes (mass_kg,
/// com_sensor_m).
///
/// The arm holds still (the filters settle), lifts straight up by lift_m, runs the CoM window's
/// excitation (controller.com: its acceleration, frequency and direction, as a circle) over
/// window_s, and returns down. Under a pure translation the wrench of the tool on the sensor is
/// f = -m s + f0 and tau = s x c + tau0 (s = a - g, the accelerometer's specific force; c = m r;
/// f0, tau0 the sensor's bias and the tool's weight and its torque): eqs. 8 and 14-16 with the
/// constant parts removed by centring, so no tare and no known zero are needed.
///   m = -sum(df . ds) / sum |ds|^2,  c = (sum [ds]x^T [ds]x)^-1 sum [ds]x^T dtau,  r = c / m,
/// d. the deviation from the window's mean. A horizontal circle excites s_x and s_y: tau_z gives
/// r_x and r_y, tau_x and tau_y give r_z. The std comes from the delete-one-block jackknife over
/// `blocks` equal parts of the window: it holds for noise of any colour, the sensor's drift
/// within the window and what the model leaves out (pads that move in their joints), as long as
/// each block outlasts their correlation.
///
/// step() has WrenchAwareController's contract: never allocates, never throws; faults
/// (non-finite input, a bad period) stop the arm.

#include <array>

#include "controller/butterworth.hpp"
#include "controller/controller.hpp"

namespace wabench::controller {

struct ToolIdentificationParams {
  double settle_s = 1.0;  ///< still before the lift and before the return [s]
  double lift_m = 0.05;   ///< straight up before the excitation, back down after it [m]
  double lift_s = 2.0;    ///< each of the two vertical moves' duration [s]
  double window_s = 8.0;  ///< the excitation window [s]
  int blocks = 16;        ///< jackknife blocks over the window (>= 4)

  /// Throws std::invalid_argument naming the field ("tool_identification.window_s") and what
  /// was expected; also for a controller.com without an excitation.
  void validate(const ControllerParams& controller) const;
};

/// The tool's mass and CoM with their stds (sensor frame).
struct ToolEstimate {
  /// The window ran, the arm moved (the specific force's rms change at least a quarter of the
  /// designed circle's) and both fits were well posed.
  bool valid = false;
  double mass_kg = 0.0;
  double mass_std_kg = 0.0;
  Vec3 com_sensor_m = Vec3::Zero();
  Vec3 com_std_sensor_m = Vec3::Zero();
  Mat3 com_cov_sensor_m2 = Mat3::Zero();  ///< the jackknife's covariance of com_sensor_m
  long samples = 0;                       ///< control cycles in the window
  double excitation_rms_m_per_s2 = 0.0;   ///< rms |s - mean(s)| over the window
  double force_residual_rms_N = 0.0;      ///< per component, after the fit
  double torque_residual_rms_Nm = 0.0;    ///< per component, after the fit
};

/// The identification's stages, in order.
enum class ToolIdStage { kSettle, kLift, kExcite, kHold, kReturn, kDone, kFault };
/// "settle", "lift", ...
const char* tool_id_stage_name(ToolIdStage stage);

class ToolIdentifier final : public CycleController {
 public:
  /// Validates both parameter sets (std::invalid_argument naming the field).
  ToolIdentifier(const ControllerParams& controller, const ToolIdentificationParams& params);

  /// Back to the settle stage; the next step() takes its pose as the start.
  void reset() override;
  /// One control cycle. The trace's phase column reads startup_tare (settle), lift_clear (the
  /// moves up and down), com_window (the excitation and the hold after it), done and fault;
  /// mass_* and com_batch / com_std carry the estimate (the CoM from the sensor origin, base
  /// axes) once the window has ended; f and tau_tcp the filtered raw wrench in base axes (no
  /// tare; the torque about the sensor origin).
  StepStatus step(const ControllerInput& in, double dt, ControllerOutput& out) override;

  ToolIdStage stage() const { return stage_; }
  /// The estimate, valid once the window has ended.
  const ToolEstimate& estimate() const { return estimate_; }
  /// The excitation window's start and end [s, controller time] (-1 until reached).
  double window_start_s() const { return window_start_s_; }

 private:
  // Sums of one block of the window, base axes: enough for the centred fits of the whole
  // window and of the window less any one block.
  struct Sums {
    double n = 0.0;
    Vec3 s = Vec3::Zero(), f = Vec3::Zero(), tau = Vec3::Zero();
    Mat3 ss = Mat3::Zero(), fs = Mat3::Zero(), taus = Mat3::Zero();
    double ff = 0.0, tautau = 0.0;
    void add(const Vec3& s_i, const Vec3& f_i, const Vec3& tau_i);
    Sums& operator+=(const Sums& o);
    Sums& operator-=(const Sums& o);
  };
  struct Fit {
    bool ok = false;
    double mass_kg = 0.0;
    Vec3 com_base_m = Vec3::Zero();
    double force_rss = 0.0, torque_rss = 0.0;
  };
  static Fit fit(const Sums& sums);
  void finish_window();
  Vec3 feedforward_velocity(double t_stage) const;
  void next_stage(ToolIdStage stage);
  void fill(ControllerOutput& out) const;

  ControllerParams controller_;
  ToolIdentificationParams params_;
  Butterworth2<6> wrench_filter_;
  Butterworth2<3> accel_filter_;
  static constexpr int kMaxBlocks = 64;
  std::array<Sums, kMaxBlocks> blocks_{};

  bool initialized_ = false;
  ToolIdStage stage_ = ToolIdStage::kSettle;
  double time_s_ = 0.0;
  double stage_time_s_ = 0.0;
  double window_start_s_ = -1.0;
  Vec3 p_ref_ = Vec3::Zero();  // where the feedforward has brought the TCP
  Vec3 p_tcp_ = Vec3::Zero();
  Vec3 up_ = Vec3::UnitZ();
  Vec3 along_ = Vec3::UnitX(), across_ = Vec3::UnitY();
  Mat3 R_base_sensor_ = Mat3::Identity();  // at the window's start
  Vec6 twist_ = Vec6::Zero();
  std::uint32_t faults_ = 0;
  long missed_periods_ = 0;
  ToolEstimate estimate_;
};

}  // namespace wabench::controller
