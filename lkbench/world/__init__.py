"""The world without a simulator: segment geometry, the closed Track every backend is
reduced to, ray casting against its edges, the ego's vehicle model, and the frozen
description of a scenario. Nothing here imports a simulator or gymnasium."""
