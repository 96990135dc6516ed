# Issue 28: how far each agent transfers to tracks and grips it never saw. Each agent
# trains on 1, 10 and 100 generated medium tracks (MetaDrive's training seeds, 1000 on),
# a track per episode in a fixed rotation, each episode's tyre grip drawn from 0.8-1.0,
# and is scored on 50 held-out tracks (seeds 0-49) at the scenario's grip (1.0) and at
# a held-out grip band (0.6-0.7), and on the first 50 of its own tracks (all of them for
# the smaller sets) by the fixed protocol
# (scheme none, the fixed seeds, the suite's 800-step cap: about one lap of a medium
# track at the planning speed). Scheme none makes every training episode 800 steps, so
# that an 80,000-step budget drives 100 episodes: each track of the 100-track set once.
# A track's score is the distance on the road over the centerline driver's
# (docs/generalization.md); the leaderboard gives each agent's score on its training
# tracks, on the held-out ones and the gap, with a figure of the held-out score
# against the number of training tracks. Learned: a lap in one training episode.
# On the fast path (its rotation is the reference path's TrackRotation to the bit for
# Q-learning, tests/fast/test_batch.py; every batched learner updates as the reference
# path's step for step, tests/fast/test_updates.py; docs/generalization.md).
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml).
description: 6 agents trained on 1, 10 and 100 generated tracks (grip 0.8-1.0), scored on 50 held-out tracks (and at grip 0.6-0.7)
reported: true
algorithms: [qlearn, dqn, dqn-noreplay, ddac, td3, sac]
terminations: [none]
scenarios: ["gen-medium[1000:1001]", "gen-medium[1000:1010]", "gen-medium[1000:1100]"]
test_tracks: "gen-medium[0:50]"
seeds: [100, 101, 102, 103, 104]
reward: penalised
grip_band: [0.8, 1.0]
test_grip_band: [0.6, 0.7]
max_episode_steps: 800
learned_laps: 1
eval_episodes: 3
path: fast
