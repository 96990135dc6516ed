"""Submitted policies: trained elsewhere, evaluated by the benchmark's protocol.

``lkbench eval --policy SPEC --scenario S`` evaluates a policy (:mod:`lkbench.run.
policies`) as every cell is evaluated (scheme none, the fixed evaluation seeds, the
scenario's episode cap) and records it in ``<results>/submitted/<id>/record.json``,
beside the suites. ``submitted/suite.json`` lists the submissions (``lkbench results
verify`` checks them as it checks cells); the leaderboard shows them in their own
section, "submitted", with what was evaluated (its kind, spec and file hash) and who
trained it, as the submitter says.

A submission's id hashes what was evaluated and how (the policy's hash, the
scenario's, the protocol, lkbench's source digest): evaluating the same file again
under the same code rewrites the same record; another file or code is another record.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path
from typing import Any

from lkbench.bench.cells import PROTOCOL, RECORD, code_identity, identity_digest
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json
from lkbench.core.source import uncommitted_changes
from lkbench.run.evaluation import EVAL_TERMINATION, StepHook, evaluate
from lkbench.run.policies import load_policy
from lkbench.run.provenance import run_info
from lkbench.scenario import load as load_scenario
from lkbench.scr.policy import PREFIX as SCR_PREFIX
from lkbench.scr.policy import SCRClientPolicy

SUBMITTED = "submitted"
SUITE_FILE = "suite.json"
#: What ``submitted/suite.json`` says of itself (the leaderboard's section header).
DESCRIPTION = "policies trained elsewhere, evaluated by lkbench's protocol (lkbench eval --policy)"


def submit(
    spec: str,
    scenario: str,
    results: Path,
    name: str | None = None,
    trained_by: str | None = None,
    episodes: int = 3,
    features: str | None = None,
    allow_dirty: bool = False,
    on_step: StepHook | None = None,
) -> tuple[Path, dict[str, Any]]:
    """Evaluate a policy and record it; the record's directory and the record.
    ``allow_dirty``: lkbench/ may have uncommitted changes, and the record says so
    (``lkbench results verify`` fails unmarked records of uncommitted code);
    ``on_step(step, state)`` after every evaluation step (a progress bar)."""
    from lkbench.task.env import LaneKeepingEnv

    label = name or _default_name(spec)
    if not label.replace("-", "").replace("_", "").isalnum():
        raise InputError(f"--name {label!r}: letters, digits, - and _ only")
    sc = load_scenario(scenario)
    policy = _policy(spec)
    try:
        env = LaneKeepingEnv(
            sc, termination=EVAL_TERMINATION, features=features,
            beams_deg=getattr(policy, "beams_deg", None),
        )  # fmt: skip
        cell: dict[str, Any] = {
            "kind": SUBMITTED,
            "name": label,
            "scenario": scenario,
            "termination": EVAL_TERMINATION,
            "eval_episodes": episodes,
            "max_episode_steps": env.max_steps,
            "features": env.features.name,
            "protocol": PROTOCOL,
            "trained_by": trained_by,
            **policy.identity(),
        }
        if allow_dirty and uncommitted_changes():
            cell["allow_dirty"] = True
        return _evaluated(policy, env, sc, cell, results, on_step)
    finally:
        getattr(policy, "close", lambda: None)()


def _policy(spec: str) -> Any:
    """The policy a spec names: an SCR client process (``scr:COMMAND``), or what
    :func:`lkbench.run.policies.load_policy` loads."""
    if spec.startswith(SCR_PREFIX):
        return SCRClientPolicy(spec[len(SCR_PREFIX) :])
    return load_policy(spec)


def _evaluated(
    policy: Any,
    env: Any,
    sc: Any,
    cell: dict[str, Any],
    results: Path,
    on_step: StepHook | None,
) -> tuple[Path, dict[str, Any]]:
    """Evaluate ``policy`` on ``env`` by the protocol; write the record of ``cell``."""
    identity = (
        cell
        | code_identity()
        | {
            "scenario": sc.name,
            "scenario_sha256": hashlib.sha256(Path(sc.source).read_bytes()).hexdigest(),
        }
    )
    identity.pop("trained_by")  # a claim of the submitter, not what was evaluated
    cell_id = f"{cell['name']}-{sc.name}-{identity_digest(identity)}"
    directory = results / SUBMITTED / cell_id
    start = time.perf_counter()
    try:
        result = evaluate(
            env, policy, episodes=cell["eval_episodes"], out=directory / "eval", on_step=on_step
        )
    finally:
        env.close()
    record = {
        "cell_id": cell_id,
        "cell": cell | {"cell_id": cell_id, "identity": identity},
        "eval": {"mean": result["mean"], "per_episode": result["per_episode"]},
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }
    write_json(directory / RECORD, record)
    _list(results / SUBMITTED, cell_id)
    return directory, record


def _default_name(spec: str) -> str:
    """A submission's name from its spec: the file's stem, or the callable's name (an
    SCR client's: its script's stem)."""
    if spec.startswith(SCR_PREFIX):
        scripts = [Path(a).stem for a in spec[len(SCR_PREFIX) :].split() if a.endswith(".py")]
        return scripts[0].replace(".", "-") if scripts else "scr-client"
    target, sep, attribute = spec.rpartition(":")
    if not sep:
        return Path(spec).stem  # model.zip, policy.pt
    return Path(target).stem if target.endswith(".py") else attribute


def _list(directory: Path, cell_id: str) -> None:
    """Add a submission to ``submitted/suite.json`` (written atomically)."""
    path = directory / SUITE_FILE
    meta = read_json(path) if path.is_file() else None
    if meta is None:
        meta = {"suite": {"description": DESCRIPTION, "kind": SUBMITTED}, "cells": []}
    listed = meta.setdefault("submissions", [])
    if cell_id not in listed:
        listed.append(cell_id)
    write_json(path, meta)


def submitted_records(results: Path) -> list[dict[str, Any]]:
    """The submissions' records that ``submitted/suite.json`` lists, in its order."""
    path = results / SUBMITTED / SUITE_FILE
    if not path.is_file():
        return []
    directory = path.parent
    return [
        read_json(directory / cell_id / RECORD)
        for cell_id in read_json(path).get("submissions", [])
        if (directory / cell_id / RECORD).is_file()
    ]
