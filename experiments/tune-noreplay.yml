# Tuning (issue: agents that learn the paper's criterion), DQN without replay: its
# learning rate under penalised-end (the reward that closes the spin-out trap this
# agent fell into under penalised), 10 laps in one training episode of at most 2,500
# steps, on racetrack. Exploratory single runs on tuning seed 1 (lr 3e-4: best 4 laps
# in 60,000 steps; 1e-3: 7; 3e-3: 8; a target network or the feature vector as input
# did worse) chose the two rates swept here. Tuning seeds 0-4 only.
description: DQN without replay, learning rate 1e-3 vs 3e-3, penalised-end, tuning seeds 0-4, learned = 10 laps
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised-end
steps: {dqn-noreplay: 60000}
hyperparameters:
  dqn-noreplay: [{learning_rate: 0.001}, {learning_rate: 0.003}]
max_episode_steps: 2500
learned_laps: 10
eval_episodes: 2
