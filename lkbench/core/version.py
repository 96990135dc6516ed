"""lkbench's version and the version suffix of its gymnasium ids."""

__version__ = "0.3.0"

#: Version suffix of the registered ids' defaults; bump on any change of dynamics,
#: reward or observation.
ENV_VERSION = 4
# v1: SCR's clockwise sensors; v2: default reward penalised; v3: turning horizontal
# ends an episode only on the track, sumo-oval's episodes last 4,000 steps; v4: the
# dynamic single-track vehicle model (tyre slip, spins, wheel spin). The -v3 ids stay
# registered, with the kinematic model: every record made with them replays.
#: Earlier env versions still registered, with the keyword arguments that make them.
LEGACY_ENV_VERSIONS: dict[int, dict[str, str]] = {3: {"vehicle_model": "kinematic"}}
