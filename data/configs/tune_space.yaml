# Search space of `strnav tune` (--space): bounds of each parameter group that
# --params may name (Q -> q, R -> r, Rdelta -> r_delta, dt -> dt_s, horizon).
# Weights are searched log-uniformly (scale: log, the default for q, r, r_delta),
# dt_s and the integer horizon linearly. Both shipped controller configs (the
# built-in defaults and tracking_realistic.yaml) lie inside these bounds. Session 6
# widened q, r_delta and horizon: global searches of both QP controllers ended on the
# old upper bounds (q 50 heading, r_delta [50, 500], horizon 40). Session 7 widened r
# (speed 10 -> 100), r_delta (speed 500 -> 5000) and horizon (60 -> 80): both tuned
# configs had ended on those bounds. Session 8 added max_lateral_accel_mps2 (--params
# alat; the friction-circle bound of the controllers, 0 = off outside the search).
q:       {lower: [0.1, 2, 0.02], upper: [50, 3000, 500]}    # (longitudinal, lateral, heading)
r:       {lower: [0.01, 0.01], upper: [100, 10]}            # (v, omega) / (v, delta)
r_delta: {lower: [0.01, 0.005], upper: [5000, 5000]}        # increments of the inputs
dt_s:    {lower: 0.05, upper: 0.3}                          # prediction step (s)
horizon: {lower: 8, upper: 80}                              # steps
max_lateral_accel_mps2: {lower: 1, upper: 4}                # |v omega| bound (m/s^2)
