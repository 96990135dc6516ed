# Tuning, DQN without replay: the learning rate tune-noreplay sweeps (3e-3) under the
# reward penalised, the other candidate, so that the choice of one default reward for
# every agent compares both rewards for this agent too (tune-agents does it for the
# other three). Tuning seeds 0-4 only.
description: DQN without replay at learning rate 3e-3 under penalised, tuning seeds 0-4, learned = 10 laps
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {dqn-noreplay: 60000}
hyperparameters:
  dqn-noreplay: {learning_rate: 0.003}
max_episode_steps: 2500
learned_laps: 10
eval_episodes: 2
