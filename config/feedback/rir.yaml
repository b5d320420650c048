# RIR (Residual Initialization Recovery, subsec:execution_feedback_placement): the Online prior
# is finetuned on conditions whose nominal trajectory passes tau_J but fails when flown, with the
# first successful alternative (`talon evolve --gate execution --recovery-only`). Alternatives
# are Gaussian samples around the prediction, wider than the schedule's end so that they differ
# from the failing nominal (sigma 0.5, the label pool's wider scale); fresh conditions (seed 3).
conditions_per_round: 100     # new conditions per round (the prior is fixed within a round)
selected_target: 30           # small scale: recovered conditions (on the issue-21 regime the nominal Online plan fails in ~1 % of conditions, so one in ~100-300 yields one)
candidates: [8]         # K_t schedule: nominal + K_t - 1 Gaussian samples, start -> end
sigma: [0.5]        # sampling std in normalized units (Sigma_t = sigma_t^2 I), start -> end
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
seed: 3
