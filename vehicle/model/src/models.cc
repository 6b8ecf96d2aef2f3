#include "strnav/vehicle/models.h"

#include <algorithm>
#include <cmath>

namespace strnav::vehicle {

Pose2 KinematicStep(const AckermannParams& p, const Pose2& q, double v, double delta, double dt) {
  delta = std::clamp(delta, -p.max_steer_rad, p.max_steer_rad);
  const double kappa = std::tan(delta) / p.wheelbase_m;
  const double ds = v * dt, dyaw = kappa * ds;
  Pose2 out = q;
  if (std::abs(dyaw) < 1e-9) {  // straight (second-order accurate in dyaw)
    out.x_m += ds * std::cos(q.yaw_rad + 0.5 * dyaw);
    out.y_m += ds * std::sin(q.yaw_rad + 0.5 * dyaw);
  } else {  // exact arc of radius 1 / kappa
    out.x_m += (std::sin(q.yaw_rad + dyaw) - std::sin(q.yaw_rad)) / kappa;
    out.y_m += (std::cos(q.yaw_rad) - std::cos(q.yaw_rad + dyaw)) / kappa;
  }
  out.yaw_rad += dyaw;
  return out;
}

Actuators::Actuators(const ActuatorParams& params) : p_(params) { Reset(); }

void Actuators::Reset(double v, double delta) {
  v_ = v;
  delta_ = delta;
  queue_.assign(static_cast<size_t>(std::max(0, p_.delay_steps)), {v, delta});
}

namespace {
// One step of a first-order lag (exact for a held target) with an optional rate bound.
double Lag(double x, double target, double tau, double rate, double dt) {
  double next = tau > 0.0 ? target + (x - target) * std::exp(-dt / tau) : target;
  if (rate > 0.0) next = std::clamp(next, x - rate * dt, x + rate * dt);
  return next;
}
}  // namespace

void Actuators::Step(double cmd_v, double cmd_delta, double dt) {
  if (!std::isfinite(cmd_v)) cmd_v = 0.0;  // a broken command stops the car
  if (!std::isfinite(cmd_delta)) cmd_delta = delta_;
  std::pair<double, double> cmd{
      std::clamp(p_.speed_gain * cmd_v, -p_.max_speed_mps, p_.max_speed_mps),
      std::clamp(p_.steer_gain * cmd_delta, -p_.max_steer_rad, p_.max_steer_rad)};
  if (p_.delay_steps > 0) {
    queue_.push_back(cmd);
    cmd = queue_.front();
    queue_.pop_front();
  }
  v_ = Lag(v_, cmd.first, p_.speed_tau_s, p_.max_accel_mps2, dt);
  delta_ = std::clamp(Lag(delta_, cmd.second, p_.steer_tau_s, p_.steer_rate_limit_radps, dt),
                      -p_.max_steer_rad, p_.max_steer_rad);
}

double Actuators::steer_rad() const {
  return std::clamp(delta_ + p_.steer_offset_rad, -p_.max_steer_rad, p_.max_steer_rad);
}

DynamicBicycle::DynamicBicycle(const DynamicBicycleParams& params) : p_(params) { Reset({}); }

void DynamicBicycle::Reset(const Pose2& q) {
  s_[0] = q.x_m + p_.cog_from_rear_m * std::cos(q.yaw_rad);
  s_[1] = q.y_m + p_.cog_from_rear_m * std::sin(q.yaw_rad);
  s_[2] = q.yaw_rad;
  s_[3] = s_[4] = 0.0;
  vx_ = 0.0;
}

Pose2 DynamicBicycle::pose() const {
  return {s_[0] - p_.cog_from_rear_m * std::cos(s_[2]),
          s_[1] - p_.cog_from_rear_m * std::sin(s_[2]), s_[2]};
}

double DynamicBicycle::side_slip_rad() const {
  return std::abs(vx_) > 1e-6 ? std::atan(s_[3] / vx_) : 0.0;
}

void DynamicBicycle::Derivatives(const double s[5], double vx, double delta, double out[5]) const {
  const double lr = p_.cog_from_rear_m, lf = p_.wheelbase_m - lr;
  const double vy = s[3], r = s[4], c = std::cos(s[2]), sn = std::sin(s[2]);
  // Kinematic motion of the centre of mass: v_y = lr r, r = v tan(delta) / L.
  const double r_kin = vx * std::tan(delta) / p_.wheelbase_m, vy_kin = lr * r_kin;
  double dvy, dr;
  const double w = std::clamp((std::abs(vx) - p_.kinematic_below_mps) / p_.kinematic_below_mps, 0.0,
                              1.0);  // 0: kinematic, 1: dynamic
  if (w > 0.0) {
    // Slip angles: the tyre's lateral velocity over its rolling speed |vx|. In reverse
    // the wheel's heading relative to its direction of travel is -delta, and the lateral
    // velocities keep their sign (a tyre resists sliding whichever way it rolls).
    const double af = (vx >= 0 ? delta : -delta) - std::atan2(vy + lf * r, std::abs(vx));
    const double ar = -std::atan2(vy - lr * r, std::abs(vx));
    const double ff = p_.cornering_stiffness_front_npr * af;
    const double fr = p_.cornering_stiffness_rear_npr * ar;
    dvy = (ff * std::cos(delta) + fr) / p_.mass_kg - vx * r;
    dr = (lf * ff * std::cos(delta) - lr * fr) / p_.yaw_inertia_kgm2;
  } else {
    dvy = dr = 0.0;
  }
  const double relax = 200.0 * (1.0 - w);  // towards the kinematic values, tau 5 ms
  dvy += relax * (vy_kin - vy);
  dr += relax * (r_kin - r);
  out[0] = vx * c - vy * sn;
  out[1] = vx * sn + vy * c;
  out[2] = r;
  out[3] = dvy;
  out[4] = dr;
}

void DynamicBicycle::Step(double v, double delta, double dt) {
  vx_ = v;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / p_.max_substep_s)));
  const double h = dt / n;
  double k1[5], k2[5], k3[5], k4[5], t[5];
  for (int step = 0; step < n; ++step) {  // classic RK4
    Derivatives(s_, v, delta, k1);
    for (int i = 0; i < 5; ++i) t[i] = s_[i] + 0.5 * h * k1[i];
    Derivatives(t, v, delta, k2);
    for (int i = 0; i < 5; ++i) t[i] = s_[i] + 0.5 * h * k2[i];
    Derivatives(t, v, delta, k3);
    for (int i = 0; i < 5; ++i) t[i] = s_[i] + h * k3[i];
    Derivatives(t, v, delta, k4);
    for (int i = 0; i < 5; ++i) s_[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

}  // namespace strnav::vehicle
