# The realistic simulation profile, fixed by docs/benchmarks.md (B3): it may gain
# effects, never lose them.
name: realistic
plant:
  model: dynamic                      # dynamic bicycle, linear tyres
  wheelbase_scale: 1.05               # plant wheelbase 5 % longer than the model's
  steer_tau_s: 0.15                   # steering first-order lag
  steer_rate_limit_radps: 1.0
  steer_offset_rad: 0.01              # miscalibrated steering
  speed_tau_s: 0.4                    # speed first-order lag
  max_accel_mps2: 1.5
  delay_s: 0.1                        # pure command delay
  mass_kg: 50.0
  yaw_inertia_kgm2: 2.8
  cornering_stiffness_front_npr: 800.0   # N/rad per axle; axles at the wheelbase ends
  cornering_stiffness_rear_npr: 800.0
feedback:
  source: noisy_truth                 # where no estimator runs in the loop
  position_sigma_m: 0.02
  yaw_sigma_rad: 0.008726646259971648 # 0.5 deg
