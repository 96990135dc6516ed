# Issue 26's equivalence of the two paths, on tuning seeds, on the paper's own tracks:
# Q-learning, DQN and DDAC with the benchmark's budgets and settings on paper-track
# (highway-env) and paper-track-sumo (SUMO's network), scheme none, protocol 2, on the
# fast path. Its twin (tune-path-reference-paper) is the same suite on the
# other path; their distributions of episodes and steps to converge and of evaluation
# laps are compared with the leaderboard's statistics (leaderboards/equivalence.md,
# docs/fast-path.md): the paper suite runs on these tracks on the fast path, and a
# suite's equivalence has to be shown on its own tracks. DQN without replay is
# tune-path-fast-paper-noreplay (its 400,000-step cells cost the reference path about
# 25-35 minutes of a core each).
description: the fast path, Q-learning, DQN and DDAC on paper-track and paper-track-sumo, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [paper-track, paper-track-sumo]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
