# Tiled DQN with replay. Keys: the fields of lkbench.agents.params.DQNParams.
default:
  total_steps: 80000  # the benchmark's budget (every reported suite trains this; learn-none's comment says how it was chosen)
  net_arch: [64, 64]
  learning_rate: 0.001
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.98
  target_update_interval: 500
  exploration_fraction: 0.3
  exploration_final_eps: 0.02
