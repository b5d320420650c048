# The deployed planner (paper: subsec:deployment_generation): the Online prior's prediction, the
# optimizer, the critic's accept-or-retry rule. `talon config show deploy` lists every field.
max_calls: 4              # the paper's four optimization attempts, nominal included
perturbation_sigma: 0.8   # the fixed perturbations (normalized prior units): chosen on validation
                          # scenes (seed 500) from 0.3 / 0.8 / 1.5, docs/RESULTS.md ...
perturbation_seed: 11     # ... drawn once from this seed, the same for every condition
replan_rate_hz: 50.0      # the moving task's receding horizon (deploy/replanner.h): replans per second
replan_deadline_s: 0.02   # a replan switches in this long after its observation; a later solve is dropped
replan_stop_before_s: 0.3 # no replan switches in later than this before the grasp time
replan_max_iterations: 30 # L-BFGS iterations of a warm-started replan
