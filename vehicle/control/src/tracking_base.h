// Shared machinery of the MPC tracking controllers (internal): reference sampling
// (time or spatial indexing), delay compensation, the fallback chain and the
// (v, omega) -> delta conversion. A derived class formulates and solves one problem.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/vehicle/tracking.h"

namespace strnav::vehicle {

class MpcTrackerBase : public TrackingController {
 public:
  explicit MpcTrackerBase(const ControllerConfig& config);
  void Reset() override;
  void SetCurrentCommand(double v_mps, double steer_rad) override;
  TrackingCommand Compute(const ReferenceTrajectory& reference, const TrackingInput& input) final;
  std::vector<Pose2> PredictedPoses() const override { return predicted_; }
  std::vector<std::array<double, 2>> PlannedInputs() const override;
  SteerCalibration steer_calibration() const override;

 protected:
  struct Solution {
    opt::SolveStatus status = opt::SolveStatus::kNotSolved;
    std::vector<Eigen::Vector2d> plan;  ///< (v, omega) for steps 0..N-1
    std::vector<Pose2> predicted;       ///< poses 1..N
    double solve_time_s = 0.0;
    int iterations = 0;
    std::string message;  ///< set when status != kSolved

    /// Takes a solver's outcome (summary: an opt::QpSummary or opt::NlpSummary): its
    /// status, setup + solve time and iterations; for a status other than kSolved the
    /// message "<solver> status <status>", followed by " (<detail>)" when detail is
    /// not empty. Returns whether the solver solved.
    template <typename Summary>
    bool Take(const Summary& summary, const char* solver, const std::string& detail = {}) {
      return Take(summary.status, summary.solve_time_s + summary.setup_time_s, summary.iterations,
                  solver, detail);
    }
    bool Take(opt::SolveStatus solver_status, double time_s, int solver_iterations,
              const char* solver, const std::string& detail);
    /// A step that returned an error instead of a solution: kEvaluationError with the
    /// message "<step>: <error>".
    void Fail(const char* step, const std::string& error);
  };
  /// Solves from `start` against ref[0..N] (N+1 samples, dt apart). `previous` is
  /// the last command (v, omega) and `previous_steer` its steering angle.
  virtual Solution Solve(const std::vector<ReferenceState>& ref, const Pose2& start,
                         const Eigen::Vector2d& previous, double previous_steer) = 0;
  virtual void ResetSolver() = 0;
  const ControllerConfig& config() const { return c_; }
  /// |omega| bound used by every formulation.
  double MaxOmega() const;
  /// The turn-rate increment per prediction step that the steering rate limit
  /// (config steer_rate_limit_radps) allows: rate dt v / L at the larger of the
  /// reference's first speed and the previous command's (at least 0.1 m/s, so that
  /// a vehicle coming to a stop is not frozen at its last turn rate); +inf without
  /// a limit.
  double SteerRateTurnIncrement(const std::vector<ReferenceState>& ref,
                                const Eigen::Vector2d& previous) const;
  /// ControllerConfig::curvature_input (agmpc, agmpc_nlp): the slowest speed used as V0
  /// and to linearize omega = v kappa.
  static constexpr double kMinCurvatureSpeed = 0.1;
  /// curvature_input: V0 of a solve (the first reference speed, at least kMinCurvatureSpeed).
  static double CurvatureScaleSpeed(const std::vector<ReferenceState>& ref) {
    return std::max(ref[0].v_mps, kMinCurvatureSpeed);
  }
  /// |kappa| bound of the steering, tan(delta_max) / L (the Ackermann coupling |omega| <=
  /// v kappa_max).
  double MaxCurvature() const;
  /// curvature_input: s = V0 tan(delta) / L, the turn input of a steering angle.
  double TurnInputOfSteering(double v0_mps, double steer_rad) const {
    return v0_mps * std::tan(steer_rad) / c_.vehicle.wheelbase_m;
  }
  /// curvature_input: the reference curvature omega_r / v_r (v_r at least
  /// kMinCurvatureSpeed), bounded by tan(delta_max) / L.
  double ReferenceCurvature(const ReferenceState& r) const;
  /// curvature_input: the steering rate limit as a bound on the increments of s = V0 kappa
  /// per step, V0 rate dt / L (d kappa / d delta = 1 / (L cos^2 delta) >= 1 / L); +inf
  /// without a limit.
  double SteerRateCurvatureIncrement(double v0_mps) const;
  /// The time since the previous command over dt, in (0, 1] (1 before the first):
  /// the increment bounds, rates per prediction step, scale the first step's (from
  /// the previous command) by it, so that a rate also holds between control ticks.
  double FirstStepFraction() const { return first_step_fraction_; }
  /// Whether the prediction models the actuators' lags (config steer_tau_s,
  /// speed_tau_s).
  bool ModelsLag() const { return c_.steer_tau_s > 0.0 || c_.speed_tau_s > 0.0; }
  /// The estimated achieved (v, delta) of the actuators at the start of the
  /// prediction (after the compensated delay): the config's lags run on the commands
  /// sent. Without lags, the command acting then.
  const Eigen::Vector2d& AchievedAtStart() const { return achieved_; }
  /// The speed at which a turn rate and a steering angle are converted into each
  /// other (omega = v tan(delta) / L): the commanded speed, or with a speed lag in the
  /// model (speed_tau_s > 0) the estimated achieved speed, the one the vehicle turns at.
  double SteerSpeed(double commanded_v_mps) const {
    return c_.speed_tau_s > 0.0 ? achieved_[0] : commanded_v_mps;
  }

 private:
  /// The command acting on the actuators at time s (sent at or before s - delay);
  /// nullptr when none was sent by then (the take-over command acts).
  const Eigen::Vector2d* SentCommandActing(double s) const;
  const Eigen::Vector2d& ActingCommand(double s) const {
    const Eigen::Vector2d* u = SentCommandActing(s);
    return u != nullptr ? *u : initial_;
  }
  /// Advances est_ to time t_s with the commands that act meanwhile.
  void AdvanceActuatorEstimate(double t_s);
  /// The pose at t_s + delay (the commands sent in [t_s - delay, t_s) replayed on the
  /// kinematic model through the estimated actuators); sets achieved_.
  Pose2 PredictOverDelay(const Pose2& pose, double t_s);
  /// The delay the controller compensates (0 without delay compensation).
  double CompensatedDelay() const { return c_.delay_compensation ? c_.delay_s : 0.0; }
  bool Calibrates() const { return c_.steer_calibration_s > 0.0; }
  /// Whether the commands sent are kept (delay compensation, a lag model, calibration).
  bool KeepsHistory() const {
    return (c_.delay_compensation && c_.delay_s > 0.0) || ModelsLag() || Calibrates();
  }
  /// steer_calibration_s: one regression step when a window has ended at t_s (the
  /// measured heading yaw against the integrals AdvanceActuatorEstimate collected).
  void UpdateCalibration(double t_s, double yaw_rad);
  /// The command that makes the calibrated steering delta: atan(tan(delta) / g) - o
  /// within the steering bound (delta itself when the calibration is off).
  double SentSteer(double delta_rad) const;
  ControllerConfig c_;
  std::vector<ReferenceState> ref_;
  std::vector<Eigen::Vector2d> plan_;
  double plan_time_s_ = 0.0;        ///< when plan_ was solved (its step 0)
  Eigen::Vector2d last_{0.0, 0.0};  ///< last command (v, omega)
  double last_steer_ = 0.0;
  double last_time_s_ = std::numeric_limits<double>::quiet_NaN();  ///< of the last command
  double first_step_fraction_ = 1.0;
  struct Sent {
    double t_s;
    Eigen::Vector2d command;  ///< (v, delta), delta the calibrated steering
    double sent_steer_rad;    ///< what was sent for delta (SentSteer)
  };
  /// The record acting at time s (nullptr: the take-over command).
  const Sent* SentActing(double s) const;
  std::deque<Sent> history_;
  Eigen::Vector2d initial_{0.0, 0.0};  ///< (v, delta) executed at take-over
  Actuators est_;                      ///< the actuators' estimated state at est_time_s_
  double est_time_s_ = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d achieved_{0.0, 0.0};
  int segment_ = -1;  ///< spatial indexing: the last projection's segment
  /// steer_calibration_s: the actuators estimated on the steering sent (for the
  /// regressors), theta = (g, g o) with its covariance, the current window's regressors
  /// (integrals of v tan(delta) / L and v / (L cos^2 delta)) and headings.
  struct Calibration {
    Eigen::Vector2d theta{1.0, 0.0};
    Eigen::Matrix2d P;
    Eigen::Vector2d phi = Eigen::Vector2d::Zero();
    bool started = false;
    double window_t_s = 0.0, window_yaw = 0.0, yaw = 0.0, last_yaw = 0.0;
    int windows = 0;
  };
  static Calibration FreshCalibration();
  Actuators sent_est_;
  Calibration cal_ = FreshCalibration();
  std::vector<Pose2> predicted_;
};

std::unique_ptr<TrackingController> CreateAgmpc(const ControllerConfig& config);
std::unique_ptr<TrackingController> CreateLinearMpc(const ControllerConfig& config);
std::unique_ptr<TrackingController> CreateAgmpcNlp(const ControllerConfig& config);

}  // namespace strnav::vehicle
