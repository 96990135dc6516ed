# Issue 26's equivalence of the two paths, on tuning seeds, for DQN without replay:
# its benchmark budget (400,000 steps) and settings on racetrack under protocol 2, on
# the reference path. Its twin (tune-path-fast-noreplay) is the same suite on the other
# path; their distributions of episodes and steps to converge and of evaluation laps
# are compared with the leaderboard's statistics (leaderboards/equivalence.md,
# docs/fast-path.md). The fast path trains it with the sparse learner
# (lkbench/fast/online_dqn.py). The reference half is about 35 minutes of a core per
# cell on this machine.
description: the reference path, DQN without replay on racetrack, tuning seeds 0-4 (fast vs reference)
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: reference
