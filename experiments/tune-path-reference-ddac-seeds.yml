# Issue 26's equivalence of the two paths for DDAC on paper-track-sumo, on ten more
# seeds (5-14; neither the tuning seeds 0-4 nor the held-out 100 and up): on seeds 0-4
# the fast path's DDAC left the road in 15.0% [5.4, 30.5] of its evaluation steps and
# the reference path's in 0.0% [0.0, 1.7] (P 1.00), the one compared measure whose
# intervals are apart on the paper's tracks. On SUMO's tracks the two paths give these
# agents the same environment, traffic included (docs/fast-path.md, "Trained on one
# path, evaluated on the other"), so this pair compares the two paths' DDAC learners
# alone. The replication: tune-path-*-paper's settings for DDAC on new seeds, decided
# before its numbers are seen, compared by the leaderboard's statistics
# (leaderboards/equivalence.md). Its twin is tune-path-fast-ddac-seeds.
description: the reference path, DDAC on paper-track-sumo, seeds 5-14 (fast vs reference, the replication)
algorithms: [ddac]
terminations: [none]
scenarios: [paper-track-sumo]
seeds: [5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: reference
