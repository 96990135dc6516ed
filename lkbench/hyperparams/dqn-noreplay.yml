# Tiled DQN without replay memory or target network.
# Keys: the fields of lkbench.agents.params.DQNNoReplayParams.
default:
  total_steps: 30000
  net_arch: [64, 64]
  learning_rate: 0.0005
  gamma: 0.98
  exploration_fraction: 0.3
  exploration_final_eps: 0.02
