# Issue 26's equivalence of the two paths, on tuning seeds: learn-none's agents,
# budgets and settings on sumo-oval under protocol 2, on the reference path. Its twin
# (tune-path-fast-sumo) is the same suite on the other path; their
# distributions of episodes to converge and of evaluation laps are compared with the
# leaderboard's statistics (docs/fast-path.md).
description: the reference path, learn-none's settings on sumo-oval, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: reference
