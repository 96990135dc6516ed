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
description: the paper's agents under out-of-track, stuck, out-of-track+stuck on racetrack, held-out seeds 100-104
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101, 102, 103, 104]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, dqn-noreplay: 400000, ddac: 80000}
hyperparameters:
  dqn-noreplay: {exploration_fraction: 0.15}
learned_laps: 10
eval_episodes: 3
stop_when_learned: true
