# The benchmark's headline: every algorithm under the paper's four termination schemes
# on racetrack, 5 held-out seeds, the paper's criterion (10 laps in one training episode
# of at most the scenario's 3,000 steps), reward penalised, the benchmark's budgets.
# Protocol 2: every cell trains its whole budget and is evaluated at its end under
# scheme none on the fixed seeds (and at ten points of it). On the fast path: its cells
# for the paper's four agents are the same experiments (same ids) as paper's racetrack
# cells, so the harness copies the ones paper finished instead of running them again
# (run it with the code that made them: commit fa1967e's lkbench/). TD3 and SAC run on
# the fast path only once their tuning-seed comparison with the reference path
# (tune-path-fast-td3-sac against tune-path-reference-td3-sac) is in
# leaderboards/equivalence.md.
# Its protocol-1 run (stopped at the first learned episode, the reference path) is the
# archive results/standard-protocol1.
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: every algorithm x 4 schemes on racetrack, held-out seeds 100-104, learned = 10 laps
reported: true
algorithms: [qlearn, dqn, dqn-noreplay, ddac, td3, sac]
terminations: [none, out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101, 102, 103, 104]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
