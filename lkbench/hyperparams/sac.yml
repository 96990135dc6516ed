# SAC. Keys: the fields of lkbench.agents.params.SACParams.
default:
  total_steps: 20000
  net_arch: [64, 64]
  learning_rate: 0.001
  learning_starts: 1000
  gamma: 0.98
