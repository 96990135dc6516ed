"""The contestants: tile-coded Q-learning (own), and Stable-Baselines3 agents.

Every agent is reached through :data:`lkbench.agents.registry.ALGORITHMS`; torch and
Stable-Baselines3 are imported only when an SB3 agent is built.
"""
