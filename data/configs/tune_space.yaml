# Search space of `strnav tune` (--space): bounds of each parameter group that
# --params may name (Q -> q, R -> r, Rdelta -> r_delta, dt -> dt_s, horizon -> horizon,
# alat -> max_lateral_accel_mps2, the controllers' friction-circle bound, 0 = off
# outside the search). Weights are searched log-uniformly (scale: log, the default for
# q, r, r_delta), dt_s, max_lateral_accel_mps2 and the integer horizon linearly. The
# shipped controller configs (the built-in defaults, tracking_realistic.yaml and
# data/configs/tuned/) lie inside these bounds.
q:       {lower: [0.1, 2, 0.02], upper: [50, 3000, 500]}    # (longitudinal, lateral, heading)
r:       {lower: [0.01, 0.01], upper: [100, 10]}            # (v, omega) / (v, delta)
r_delta: {lower: [0.01, 0.005], upper: [5000, 5000]}        # increments of the inputs
dt_s:    {lower: 0.05, upper: 0.3}                          # prediction step (s)
horizon: {lower: 8, upper: 80}                              # steps
max_lateral_accel_mps2: {lower: 1, upper: 4}                # |v omega| bound (m/s^2)
