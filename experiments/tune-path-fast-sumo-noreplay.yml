# Issue 26's equivalence of the two paths, on tuning seeds: DQN without replay with
# the benchmark's budget and settings on sumo-oval (SUMO's network), scheme none,
# protocol 2, on the fast path. Its twin (tune-path-reference-sumo-noreplay) is the same
# suite on the other path; their distributions of episodes and steps to converge and
# of evaluation laps are compared with the leaderboard's statistics
# (leaderboards/equivalence.md, docs/fast-path.md): paper and learn-none run DQN
# without replay on sumo-oval on the fast path, and tune-path-*-sumo compared only
# Q-learning, DQN and DDAC there.
description: the fast path, DQN without replay on sumo-oval, tuning seeds 0-4 (fast vs reference)
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
