# Issue 26's equivalence of the two paths, on tuning seeds, for the modern references:
# TD3 and SAC with the benchmark's budgets and settings on racetrack under protocol 2,
# on the fast path. Its twin (tune-path-reference-td3-sac) is the same suite on the
# other path; their distributions of episodes to converge and of evaluation laps are
# compared with the leaderboard's statistics (leaderboards/equivalence.md,
# docs/fast-path.md) before any fast-path TD3 or SAC number is reported.
description: the fast path, TD3 and SAC on racetrack, tuning seeds 0-4 (fast vs reference)
algorithms: [td3, sac]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
