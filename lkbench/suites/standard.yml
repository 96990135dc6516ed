# The benchmark's headline: every algorithm under the paper's four termination schemes
# on racetrack, 5 held-out seeds, the paper's criterion (10 laps in one training episode
# of at most the scenario's 3,000 steps), reward penalised and the learn suites' budgets.
# Its cells for the paper's four agents are the same experiments (same ids) as the
# racetrack cells of learn-none and learn-schemes: the harness copies the ones those
# suites finished instead of running them again.
# Cells stop with their first 10-lap episode (stop_when_learned): the convergence
# columns are those the whole budget gives (nothing changes before the stop), the
# evaluation drives the policy that had just learned, and a cell costs the time it
# takes to learn (DQN without replay's 400,000 steps would otherwise make its cells
# alone many hours). The key and DQN without replay's new budget made every cell new:
# the cells finished before (learn-schemes', seeds 100-102 of out-of-track and
# out-of-track+stuck)
# stay in results/ under ids suite.json no longer lists.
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
stop_when_learned: true
