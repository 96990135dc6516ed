# Issue "agents that learn the paper's criterion", confirmed on held-out seeds: the
# paper's four agents under the three other termination schemes on racetrack, with the
# default reward and the tuned defaults (as learn-none), learned = 10 laps.
description: the paper's agents under out-of-track, stuck, out-of-track+stuck on racetrack, held-out seeds 100-104
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101, 102, 103, 104]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, dqn-noreplay: 100000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
