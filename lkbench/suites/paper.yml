# The paper's criterion: 10 laps in one training episode (episodes as long as the
# scenario allows), two tracks per simulator, 5 held-out seeds, the learn suites'
# budgets (chosen from the tuning runs' steps to converge), so that its racetrack cells
# are standard's (and learn-schemes'): the harness copies those.
# Many hours on 2 cores: run it in the background and rerun the same command until it
# has finished; every finished cell is kept.
# Cells stop with their first 10-lap episode (stop_when_learned): the convergence
# columns are those the whole budget gives (nothing changes before the stop), the
# evaluation drives the policy that had just learned, and a cell costs the time it
# takes to learn (DQN without replay's 400,000 steps would otherwise make its cells
# alone many hours). As in standard and learn-schemes, whose cells these share.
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
stop_when_learned: true
