# A small Online Evolution for tests and quick looks (the `small` scale): two rounds of 12
# conditions. The paper scale is config/evolution.yaml.
conditions_per_round: 12
selected_target: 24
candidates: [4, 3, 2]
sigma: [0.4, 0.3, 0.2]
schedule_rounds: 3
max_calls: 3
tau_iter: 10
update_steps: 20
batch_size: 64
learning_rate: 3.0e-5
weight_decay: 1.0e-6
dropout: 0.05
buffer_capacity: 12000
seed: 2
