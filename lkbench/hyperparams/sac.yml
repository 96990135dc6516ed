# SAC. Keys: the fields of lkbench.agents.params.SACParams.
default:
  total_steps: 80000  # the benchmark's budget (every reported suite trains this; learn-none's comment says how it was chosen)
  net_arch: [64, 64]
  learning_rate: 0.001
  learning_starts: 1000
  gamma: 0.98
