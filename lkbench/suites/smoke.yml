# CI's suite: every code path of the harness (numpy and SB3 agents, both simulators,
# two schemes) in well under 2 minutes on 2 cores. Tiny budgets: nothing learns here.
description: harness check for CI, both simulators, tiny budgets (nothing learns)
algorithms: [qlearn, ddac]
terminations: [none, out-of-track+stuck]
scenarios: [racetrack, sumo-oval]
seeds: [100]
reward: progress
steps: {qlearn: 300, ddac: 300}
hyperparameters:
  ddac: {learning_starts: 100}
max_episode_steps: 100
learned_laps: 1
eval_episodes: 1
