# The paper's criterion: 10 laps in one training episode (episodes as long as the
# scenario allows), two tracks per simulator, 5 held-out seeds, the learn suites'
# budgets (chosen from the tuning runs' steps to converge).
# Many hours on 2 cores on the reference path: run it in the background and rerun the same command until it
# has finished; every finished cell is kept.
# Protocol 2: every cell trains its whole budget and is evaluated at its end (and at
# ten points of it); its first run under protocol 1 stopped cells at their first
# 10-lap episode (stop_when_learned) and reached 89 of 320 cells on the reference
# path (results/paper-protocol1). Whole budgets are affordable on the fast path
# (lkbench bench --suite paper --path fast; docs/fast-path.md says where its
# equivalence with the reference path is shown).
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: the paper's criterion (10 laps), 2 tracks per simulator, 5 held-out seeds
reported: true
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none, out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack, paper-track, sumo-oval, paper-track-sumo]
seeds: [100, 101, 102, 103, 104]
reward: penalised
learned_laps: 10
eval_episodes: 3
