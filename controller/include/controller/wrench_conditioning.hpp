#pragma once

#include <vector>

#include "controller/butterworth.hpp"
#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

/// Wrench convention (used everywhere in this project): a wrench is what the bodies beyond the
/// sensor (tool, payload, whatever touches them) exert ON the robot. A payload of mass m hanging
/// at rest reads f = m g (downward); pushing the tool towards +x reads +x. In this convention a
/// rigid payload accelerating at a gives f = -m (a - g) = -m s, with s the specific force.

/// One conditioned sample, all in base axes.
struct ConditionedWrench {
  Vec3 f_base = Vec3::Zero();  ///< force beyond the tool on the robot [N] (tared, tool removed)
  Vec3 tau_tcp_base = Vec3::Zero();         ///< its torque about the TCP [N m]
  Vec3 specific_force_base = Vec3::Zero();  ///< s = a - g of the tool [m/s^2] (filtered)
  Vec3 accel_base = Vec3::Zero();           ///< tool acceleration a [m/s^2] (filtered)
  Vec3 lever_base = Vec3::Zero();  ///< p_tcp - p_sensor: the torque was moved by lever x f [m]
};

/// What one finished tare window measured of the sensor, per wrench component (force x y z [N],
/// torque x y z [N m], sensor frame), over its samples taken once the filter had settled from
/// its start (1.5 / filter_cutoff_Hz after reset(): the start-up tare's first samples carry the
/// filter's step response, and a sensor's first reading may be anything).
struct TareMeasurement {
  /// Mean of the filtered wrench less the tool model.
  Vec6 mean = Vec6::Zero();
  /// White noise per raw sample, from the raw wrench's successive differences d: sqrt(sum d^2 /
  /// (2 n_d)) over the differences within 5 sigma of a first, median-based estimate (a lone
  /// spike, e.g. a knock, would otherwise read as noise). A random-walk drift adds only its
  /// rate^2 x period / 2 to it (a still window's variance about its mean would carry rate^2 x
  /// window / 6: 8 % of the white variance at a UR5e's drift).
  Vec6 white_std = Vec6::Zero();
  int samples = 0;      ///< filtered samples in the mean (0: none measured)
  int differences = 0;  ///< successive raw differences in white_std (the fewest kept of the six)
};

/// Frames of the tool at one instant, from actual_TCP_pose and the tool parameters.
struct ToolFrames {
  Mat3 R_base_sensor = Mat3::Identity();
  Vec3 p_sensor_base = Vec3::Zero();
  Vec3 p_tcp_base = Vec3::Zero();
};

/// Builds the sensor frame from the TCP pose [x y z rx ry rz] and the tool geometry.
ToolFrames tool_frames(const Vec6& tcp_pose_base, const ToolParams& tool);

/// Wrench conditioning: one 2nd-order Butterworth for force, torque and acceleration (equal
/// delay), sensor-frame tare (mean of wrench minus tool model over a still window), removal of
/// the tool's weight and inertial force f_tool = -m_tool s at its CoM, and the torque moved from
/// the sensor origin to the TCP: tau_tcp = tau_sensor - (p_tcp - p_sensor) x f.
/// Real-time safe: update() neither allocates nor throws.
class WrenchConditioner {
 public:
  WrenchConditioner(const ConditioningParams& conditioning, const ToolParams& tool,
                    double period_s);

  /// Clears filters and tare (bias kept at zero until the first tare).
  void reset();

  /// Filters one raw sample and returns it conditioned. raw_wrench is ft_raw_wrench (frame per
  /// ToolParams::raw_wrench_frame, torque about the sensor origin); accelerometer is the tool
  /// accelerometer (specific force, sensor frame); tcp_speed_base is actual_TCP_speed. The sample
  /// spans `periods` (>= 1) control periods: after missed cycles the filters take it once per
  /// period, so their time base stays the one they were designed for.
  const ConditionedWrench& update(const Vec6& raw_wrench, const Vec3& accelerometer,
                                  const Vec6& tcp_speed_base, const ToolFrames& frames,
                                  int periods = 1);

  /// Starts a tare window; add_tare_sample() takes the current filtered sample.
  void begin_tare();
  void add_tare_sample();
  /// Ends the window: the mean becomes the bias. Returns false if it held no sample.
  bool finish_tare();
  int tare_samples() const { return tare_count_; }
  /// Norm over the three axes of the filtered force's std in the last finished tare window: the
  /// sensor's noise as the controller sees it [N].
  double tare_force_noise_N() const { return tare_force_noise_N_; }
  /// Adds a force bias found while holding a payload (base axes, in the sensor frame of the
  /// last update) to the tare, so later samples have it removed.
  void add_force_bias(const Vec3& bias_base);
  const Vec6& bias_sensor() const { return bias_sensor_; }
  /// The last finished tare window's measurement.
  const TareMeasurement& last_tare() const { return last_tare_; }

  const ConditionedWrench& last() const { return out_; }

 private:
  Vec6 tool_model_sensor(const Vec3& specific_force_sensor) const;
  /// The tare window's white noise of one component into std_out; returns the differences kept.
  int white_noise_std(int component, double& std_out);

  ConditioningParams conditioning_;
  ToolParams tool_;
  double period_s_;
  Butterworth2<6> wrench_filter_;
  Butterworth2<3> accel_filter_;
  Vec6 bias_sensor_ = Vec6::Zero();
  Vec6 tare_sum_ = Vec6::Zero();
  Vec3 tare_force_sq_sum_ = Vec3::Zero();
  int tare_count_ = 0;
  double tare_force_noise_N_ = 0.0;
  Vec6 last_raw_sensor_ = Vec6::Zero();  // the raw wrench of the last update, sensor frame
  Vec6 tare_prev_raw_ = Vec6::Zero();    // the raw wrench of the tare's previous sample
  std::vector<Vec6> tare_diffs_;         // capacity fixed at construction: a tare window's samples
  std::vector<double> scratch_;          // the same capacity, for the median
  Vec6 tare_measured_sum_ = Vec6::Zero();  // the settled samples of the window
  int tare_measured_count_ = 0;
  long cycles_since_reset_ = 0;
  long settle_cycles_ = 0;  // the filter's settling from reset(), in control periods
  TareMeasurement last_tare_;
  Vec6 last_filtered_minus_tool_ = Vec6::Zero();
  Mat3 last_R_base_sensor_ = Mat3::Identity();
  Vec3 prev_tcp_velocity_ = Vec3::Zero();
  bool have_prev_velocity_ = false;
  ConditionedWrench out_;
};

}  // namespace wabench::controller
