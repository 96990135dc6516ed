"""Policies trained elsewhere, as the evaluation drives them (``lkbench eval --policy``).

A policy spec is one of:

- ``path/to/file.py:name`` or ``package.module:name``: a Python callable, observation
  (the feature vector, float32) -> action (steer, accel, brake);
- ``model.zip``: a Stable-Baselines3 model with continuous actions (PPO, A2C, SAC, TD3,
  DDPG; the algorithm is read from the file), acting deterministically;
- ``policy.pt``: a TorchScript module (``torch.jit.save``), or ``policy.pt2``: an
  exported program (``torch.export.save``, which torch now recommends over
  TorchScript), mapping a batch of observations to a batch of actions.

Actions are clipped to the SCR bounds, as the env clips them. The policy is hashed
(the file of a zip or TorchScript, the source file of a callable): the record says
exactly what was evaluated.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.agents.discovery import file_sha256, import_spec
from lkbench.core.errors import InputError
from lkbench.task.env import ACTION_HIGH, ACTION_LOW
from lkbench.task.sensors import SCRState

#: The policy class an SB3 zip names (module of its ``policy_class``) -> the algorithm
#: that loads it for prediction.
SB3_BY_POLICY_MODULE = {
    "stable_baselines3.common.policies": "PPO",
    "stable_baselines3.sac.policies": "SAC",
    "stable_baselines3.td3.policies": "TD3",
}


@dataclass
class ExternalPolicy:
    """A policy from outside lkbench behind the evaluation's ``act``."""

    kind: str
    """``callable``, ``sb3``, ``torchscript`` or ``torch.export``."""
    spec: str
    sha256: str | None
    act_fn: Callable[[np.ndarray], Any]

    def act(self, observation: np.ndarray, state: SCRState | None = None) -> np.ndarray:
        action = np.asarray(self.act_fn(observation), dtype=np.float32).reshape(-1)
        if action.shape != (3,) or not np.all(np.isfinite(action)):
            raise InputError(
                f"policy {self.spec}: an action is 3 finite numbers (steer, accel, brake), "
                f"got {action.tolist()}"
            )
        return np.clip(action, ACTION_LOW, ACTION_HIGH)

    def identity(self) -> dict[str, Any]:
        return {"policy": self.spec, "policy_kind": self.kind, "policy_sha256": self.sha256}


def load_policy(spec: str) -> ExternalPolicy:
    """The policy a spec names (see the module docstring); InputError when it cannot."""
    if spec.endswith(".zip"):
        return _sb3(_existing(spec))
    if spec.endswith((".pt", ".pth", ".ts", ".pt2")):
        return _torch_module(_existing(spec))
    if ":" in spec:
        target, _, attribute = spec.rpartition(":")
        fn, file = import_spec(spec)
        if not callable(fn):
            raise InputError(f"--policy {spec}: {attribute} is not callable")
        absolute = f"{file}:{attribute}" if target.endswith(".py") else spec
        return ExternalPolicy("callable", absolute, file_sha256(file), fn)
    raise InputError(
        f"--policy {spec}: give file.py:function, package.module:function, an SB3 "
        "model.zip or a TorchScript .pt"
    )


def _existing(spec: str) -> Path:
    path = Path(spec).expanduser().resolve()
    if not path.is_file():
        raise InputError(f"{spec}: no such file (--policy)")
    return path


def _sb3(path: Path) -> ExternalPolicy:
    import stable_baselines3
    from stable_baselines3.common.save_util import load_from_zip_file

    try:
        data, _, _ = load_from_zip_file(path, device="cpu")
    except Exception as err:  # a zip that is not an SB3 model
        raise InputError(f"{path}: not a Stable-Baselines3 model ({err})") from None
    policy_class = (data or {}).get("policy_class")
    module = getattr(policy_class, "__module__", "")
    name = SB3_BY_POLICY_MODULE.get(module)
    if name is None:
        raise InputError(
            f"{path}: an SB3 model of {module or 'an unknown policy'}; lkbench evaluates "
            "models with continuous actions (PPO, A2C, SAC, TD3, DDPG); submit a "
            "discrete one as a callable that maps its actions to (steer, accel, brake)"
        )
    model = getattr(stable_baselines3, name).load(path, device="cpu")

    def act(observation: np.ndarray) -> np.ndarray:
        action, _ = model.predict(observation, deterministic=True)
        return action

    return ExternalPolicy("sb3", str(path), file_sha256(path), act)


def _torch_module(path: Path) -> ExternalPolicy:
    import torch

    exported = path.suffix == ".pt2"
    try:
        if exported:
            module = torch.export.load(str(path)).module()
        else:
            module = torch.jit.load(str(path), map_location="cpu")
            module.eval()
    except Exception as err:
        what = "an exported program (torch.export)" if exported else "a TorchScript module"
        raise InputError(f"{path}: not {what} ({err})") from None

    def act(observation: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return module(torch.as_tensor(observation, dtype=torch.float32)[None])[0].numpy()

    kind = "torch.export" if exported else "torchscript"
    return ExternalPolicy(kind, str(path), file_sha256(path), act)
