"""The contestants: tile-coded Q-learning (own), and Stable-Baselines3 agents.

Every agent is reached through :data:`lkbench.agents.registry.ALGORITHMS`; torch and
Stable-Baselines3 are imported only when an SB3 agent is built. One torch thread per
process: on 2 cores, torch's default threads make two parallel trainings 6.5x slower,
so OMP_NUM_THREADS defaults to 1 before anything here can load torch.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
