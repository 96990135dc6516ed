# Tiled DQN without replay memory, on the tile-coded state (the paper's DQN ran on
# tiled states). Keys: the fields of lkbench.agents.params.DQNNoReplayParams.
# target_update_interval 1: the target network is the online one (none kept).
default:
  total_steps: 400000  # the benchmark's budget (every reported suite trains this; learn-none's comment says how it was chosen)
  observation: tiles
  table_size: 2048
  net_arch: [64]
  learning_rate: 0.003  # tune-noreplay: 3e-3 over 1e-3 (and 3e-4 in probes); tune-noreplay-v3 (-v3 rules, 200k steps): 3e-3 over 1e-3, 8 vs 6 of 10 cells at 10 laps
  gamma: 0.98
  target_update_interval: 1
  exploration_fraction: 0.15  # 0.3 of 200,000 steps (tune-noreplay-budget), kept when the budget became 400,000
  exploration_final_eps: 0.02
