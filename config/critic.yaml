# The Execution-Aware Critic (paper: subsec:execution_aware_critic; the deployment rule's calls
# and perturbations are in config/deploy.yaml).
# `talon config show critic` lists every field with its unit, range and meaning.
features:
  # phi(t) = [p_b (local frame), v_b, a_b, ^D p_e, ^D v_e] at t_pre, t_g, t_post (DESIGN.md 8).
  pre_offset_s: 0.15    # t_pre = t_g - 0.15 s: the contact window opens (sim.yaml
                        # contact_window_before_s) and the gripper is closing (0.06 s lead)
  post_offset_s: 0.3    # t_post = t_g + 0.3 s: the fingers hold and the lift begins, inside the
                        # 0.4 s contact window after t_g
score:
  beta: 1.0             # l~ = mu - beta sigma: one ensemble standard deviation of caution
  margins: [0.0, 0.0, 0.0]   # m_h (contact, lift, complete): a check counts as met at p = 0.5
  weights: [0.25, 0.25, 1.0] # w_h: completion is the task; contact and lift shape the energy
  temperature: 1.0      # T: softplus in logit units
  calibrated_tau: true  # accept with the model's tau_EAC (calibrated by `talon train critic`)
  tau: -1.0             # used only when calibrated_tau is false
cost:
  # EAC as the optimizer's grasping cost (eq:eac_grasping_cost, `talon plan --grasp-cost eac`,
  # `talon eval grasp-cost`): lambda_eac E_EAC + lambda_support J_support replace the prescribed
  # position / velocity / orientation terms; the other terms are unchanged.
  lambda_eac: 10000.0     # chosen on validation scenes (seed 500, 400 scenes) from 10 ... 1e5:
                          # complete 47.3 / 50.0 / 46.3 / 36.5 % at 1e3 / 1e4 / 3e4 / 1e5
                          # (PVO 48.8 %); smaller weights leave the grasp to the generic terms
                          # (8.5 % at 10), docs/RESULTS.md Q5
  lambda_support: 100.0   # keeps the standardized features inside the training data's support
  support_sigmas: 6.0     # the paper's six standard deviations
labels:
  gaussian_scales: [0.2, 0.5]   # random perturbations of the Online prediction, per scene
  per_scale: 1
  scenes_per_chunk: 25          # checkpoint granularity of `talon dataset critic`
train:
  models: 3
  hidden: [64, 32]          # 90-64-32-3, LayerNorm + SiLU, dropout after each hidden layer
  dropout: 0.1
  learning_rate: 3.0e-4     # AdamW
  weight_decay: 1.0e-5
  batch_size: 2048
  max_epochs: 50
  patience: 8
  clip_norm: 5.0
  pair_weight: 1.0          # Bradley-Terry over complete / failed pairs of one scene
  monotonic_weight: 0.1     # softplus(l_lift - l_contact) + softplus(l_complete - l_lift)
  validation_fraction: 0.1  # splits by scene: train / validation / calibration / test
  calibration_fraction: 0.1
  test_fraction: 0.1
  seed: 1
