#pragma once
/// @file
/// Automatic safety inflation: the safety factor eta of Eq. (21), per
/// obstacle axis, and the reactivity rho of Eq. (22), from what we do not
/// know about a perceived obstacle. The formulas, term by term, are in
/// docs/world_model.md.

#include <optional>
#include <string>

#include "dsavoid/core/types.h"
#include "dsavoid/sensor/sensor_noise.h"

namespace dsavoid {

/// Options of ComputeInflation, with their defaults.
struct InflationOptions {
  /// Sensor noise at the obstacle's range (term 1).
  SensorNoiseOptions sensor;
  /// k: the random terms enter as k standard deviations.
  double confidence = 2.0;
  /// The time an obstacle may move before the controller reacts to it
  /// (term 4): latency + control period + one frame (s).
  double perception_latency = 0.05;
  double control_period = 0.002;
  double frame_period = 1.0 / 30.0;
  /// Bounds: margin per axis at most max_margin (m), eta at most
  /// max_safety_factor (>= 1).
  double max_margin = 0.3;
  double max_safety_factor = 3.0;
  /// rho = min(max_reactivity, base_reactivity (1 + s / reference_speed))
  /// for an obstacle moving at speed s: doubled at reference_speed (m/s),
  /// the paper's rho = 2 for the moving glass (Sec. 8.3.1).
  double base_reactivity = 1.0;
  double reference_speed = 0.5;
  double max_reactivity = 4.0;
  /// Manual values for every obstacle: override the computed ones (an
  /// obstacle's own manual values override these).
  std::optional<Vec<3>> safety_factor;
  std::optional<double> reactivity;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// What we know (and do not) about one obstacle.
struct InflationInput {
  /// Half-sizes a_i of the envelope along its own axes (m, > 0).
  Vec<3> half_sizes = Vec<3>::Ones();
  /// Pose of the envelope: reference point and R_WO.
  Vec<3> center_W = Vec<3>::Zero();
  Mat<3> R_WO = Mat<3>::Identity();
  /// Sensor origin (m, W).
  Vec<3> sensor_W = Vec<3>::Zero();
  /// Covariance of the tracked position (m^2, W).
  Mat<3> position_covariance_W = Mat<3>::Zero();
  /// Estimated velocity (m/s, W).
  Vec<3> velocity_W = Vec<3>::Zero();
  /// RMS residual of the fit and the largest uncovered distance (m, >= 0).
  double fit_residual = 0.0;
  double coverage_margin = 0.0;
  /// The obstacle's own manual values (e.g. from a library entry).
  std::optional<Vec<3>> safety_factor;
  std::optional<double> reactivity;
  /// The envelope already holds its safety margin (e.g. a plane's slab,
  /// which reaches its margin beyond the inliers): no margin is added,
  /// eta = 1 on every axis (the terms are still computed and reported; rho
  /// as usual). The obstacle's manual safety_factor still wins; the
  /// options' does not apply.
  bool margin_included = false;
};

/// The inflation of one obstacle, with every term (all per obstacle axis i,
/// in m, unless noted).
struct Inflation {
  Vec<3> sensor_sigma = Vec<3>::Zero();  ///< term 1: sqrt(r_i^T S r_i)
  Vec<3> track_sigma = Vec<3>::Zero();   ///< term 3: sqrt(r_i^T P r_i)
  double fit_residual = 0.0;             ///< term 2a
  double coverage_margin = 0.0;          ///< term 2b
  Vec<3> motion = Vec<3>::Zero();  ///< term 4: |v_i| (latency + T + frame)
  Vec<3> margin = Vec<3>::Zero();  ///< m_i, after the max_margin bound
  Vec<3> safety_factor = Vec<3>::Ones();  ///< eta_i (Eq. 21)
  double reactivity = 1.0;                ///< rho (Eq. 22)
  double speed = 0.0;                     ///< |v| (m/s)
  bool margin_bounded = false;            ///< some m_i was cut to max_margin
  bool eta_bounded = false;  ///< some eta_i was cut to max_safety_factor
  bool manual_safety_factor = false;  ///< eta is a manual value
  bool manual_reactivity = false;     ///< rho is a manual value
  /// eta = 1 because the envelope holds its margin
  /// (InflationInput::margin_included); margin is then 0.
  bool margin_included = false;
};

/// The margin per obstacle axis i (r_i the i-th column of R_WO):
///
///   m_i = min(max_margin, k sqrt(s_i^2 + p_i^2 + e^2) + c + |r_i . v| tau),
///
/// with s_i^2 = r_i^T S(center) r_i the sensor noise (PointCovariance),
/// p_i^2 = r_i^T P r_i the tracker's position variance, e the fit
/// residual, c the coverage margin, tau = latency + control period + one
/// frame; then eta_i = min(max_safety_factor, 1 + m_i / a_i), so that the
/// inflated surface Gamma(x ./ eta) = 1 lies m_i beyond the envelope's
/// surface along axis i. Monotone (non-decreasing) in every input, bounded,
/// >= 1. Manual values replace the computed eta and rho; an envelope whose
/// margin is included gets eta = 1 and m = 0 (InflationInput).
/// @throws std::invalid_argument if the options are invalid, a half-size
///   is not > 0, or a value is not finite.
Inflation ComputeInflation(const InflationInput& input,
                           const InflationOptions& options);

}  // namespace dsavoid
