# Issue 26's equivalence of the two paths, on tuning seeds: learn-none's agents,
# budgets and settings on racetrack under protocol 2, on the reference path. Its twin
# (tune-path-fast) is the same suite on the other path; their
# distributions of episodes to converge and of evaluation laps are compared with the
# leaderboard's statistics (docs/fast-path.md).
description: the reference path, learn-none's settings on racetrack, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
path: reference
