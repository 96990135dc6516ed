# Issue 26's equivalence of the two paths for SAC, on ten more seeds (5-14; neither
# the tuning seeds 0-4 nor the held-out 100 and up): on seeds 0-4 the fast path's SAC
# converged in fewer training episodes than the reference path's (intervals apart,
# P 0.04 at d7829de and 0.08 at 9bc7044c) while steps to converge and evaluation laps
# agreed. This pair is the replication: the same settings as tune-path-*-td3-sac on
# new seeds, compared by the leaderboard's statistics (leaderboards/equivalence.md).
# Its twin is tune-path-reference-sac-seeds.
description: the fast path, SAC on racetrack, seeds 5-14 (fast vs reference, the replication)
algorithms: [sac]
terminations: [none]
scenarios: [racetrack]
seeds: [5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
