# Tile-coded Q-learning. Keys: the fields of lkbench.agents.params.QLearningParams.
# "default" applies everywhere; an entry named after a scenario overrides it there.
default:
  total_steps: 150000  # the benchmark's budget (every reported suite trains this; learn-none's comment says how it was chosen)
  tiles: 8
  tilings: 8
  table_size: 65536
  alpha: 0.5
  gamma: 0.98
  epsilon_start: 1.0
  epsilon_end: 0.02
  epsilon_fraction: 0.15
  steer_tiles: 7
  # Optimistic: above the returns of driving, so that greedy actions explore (zero
  # left the agent crawling: tune-agents, 1 of 5 tuning seeds at 10 laps vs 5 of 5).
  initial_q: 10.0
