"""lkbench's version and the version suffix of its gymnasium ids."""

__version__ = "0.2.0"

#: Version suffix of every registered id; bump on any change of dynamics,
#: reward or observation.
ENV_VERSION = 3
# v1: SCR's clockwise sensors; v2: default reward penalised; v3: turning horizontal
# ends an episode only on the track, sumo-oval's episodes last 4,000 steps
