# Tuning (issue: agents that learn the paper's criterion) on the SUMO scenario: the
# held-out check learn-none found Q-learning on sumo-oval converging only near its
# 150,000-step budget (2 of 4 seeds, at 137k-150k steps), where on racetrack it needs
# about 35k. Does a budget of 300,000 steps let it get there? Scheme none, the default
# reward, 10 laps, tuning seeds 0-4 only. Its committed records ran sumo-oval's episodes
# of 3,000 steps (before lkbench/SumoOval-v3); run again, it runs 4,000-step cells.
description: Q-learning's budget on sumo-oval, 150k vs 300k steps, tuning seeds 0-4, learned = 10 laps
algorithms: [qlearn]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
hyperparameters:
  qlearn: [{total_steps: 150000}, {total_steps: 300000}]
learned_laps: 10
eval_episodes: 3
