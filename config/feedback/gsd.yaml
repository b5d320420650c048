# GSD (Global Solution Distillation, paper subsec:execution_feedback_placement): the frozen
# Online prior continues the sample-optimize-replay procedure with the execution gate
# (`talon evolve --gate execution`): the elite is the lowest-J retained candidate that completes
# when flown. It continues where Online Evolution ended (the end of its K / sigma schedule) on
# fresh conditions (seed 2).
conditions_per_round: 100     # new conditions per round (the prior is fixed within a round)
selected_target: 3000         # small scale: a quarter of Online Evolution's 12,000 (paper: not stated)
candidates: [4]         # K_t schedule: nominal + K_t - 1 Gaussian samples, start -> end
sigma: [0.2]        # sampling std in normalized units (Sigma_t = sigma_t^2 I), start -> end
schedule_rounds: 1           # rounds over which the schedules go from start to end
max_calls: 4                  # optimizer calls per elite: 1 + re-optimizations while iterations > tau_iter
tau_iter: 10                  # tau_iter^target of the selected inputs. The per-call budget (lbfgs.max_iterations,
                              # 60) is far above what the Offline prior already needs (median ~11 then),
                              # so it would let noisy sampled inputs through as targets: measured, the nominal
                              # iterations rose from 12 to 48 in ten rounds with it. See docs/RESULTS.md.
update_steps: 50              # regression steps on the replay buffer per round
batch_size: 512
learning_rate: 3.0e-5
weight_decay: 1.0e-6
dropout: 0.05
buffer_capacity: 12000
seed: 2
