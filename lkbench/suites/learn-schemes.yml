# Issue "agents that learn the paper's criterion", confirmed on held-out seeds: the
# paper's four agents under the three other termination schemes on racetrack, with the
# default reward and the tuned defaults (as learn-none), learned = 10 laps.
# Cells stop with their first 10-lap episode (stop_when_learned): the convergence
# columns are those the whole budget gives (nothing changes before the stop), the
# evaluation drives the policy that had just learned, and a cell costs the time it
# takes to learn (DQN without replay's 400,000 steps would otherwise make its cells
# alone many hours). The key and DQN without replay's new budget made every cell new:
# the cells finished before (seeds 100-102 of out-of-track and out-of-track+stuck)
# stay in results/ under ids suite.json no longer lists.
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: the paper's agents under out-of-track, stuck, out-of-track+stuck on racetrack, held-out seeds 100-104
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101, 102, 103, 104]
reward: penalised
learned_laps: 10
eval_episodes: 3
stop_when_learned: true
