# Tuning (issue: agents that learn the paper's criterion): the episode that holds 10
# laps. On sumo-oval's 600-s episodes Q-learning made 9 laps on every tuning seed
# (tune-sumo: lap times of 59-64 s, 29-32 km/h); sumo-oval's episodes now last 800 s
# (4,000 steps). Does Q-learning get to 10 laps within its 150,000-step budget? Scheme
# none, the default reward, the learn suites' budget, tuning seeds 0-4 only.
description: Q-learning on sumo-oval with 800-s episodes, tuning seeds 0-4, learned = 10 laps
algorithms: [qlearn]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {qlearn: 150000}
learned_laps: 10
eval_episodes: 3
