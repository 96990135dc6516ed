"""The lane-keeping task: SCR sensors and feature sets over a backend's world, rewards,
termination schemes, per-episode metrics, the gymnasium env and its rendering."""
