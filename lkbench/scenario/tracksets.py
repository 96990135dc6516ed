"""Generated tracks by name, and named sets of them (train/test splits as data).

A generated track needs no file: ``gen-<difficulty>-<seed>`` (``gen-medium-1234``) is
the track ``lkbench scenario generate --seed 1234 --difficulty medium`` writes, and
``gen-<difficulty>-<seed>-sumo`` the same track on SUMO; every command that takes a
scenario takes these names. The first use writes the scenario file into the cache
(``$LKBENCH_CACHE`` or ``~/.cache/lkbench``, ``tracks/``), deterministically and
atomically, so that a track is one file with one hash wherever it is used (a bench
cell hashes its scenario's bytes). The cached file carries no scripted lap times
(``scenario generate`` adds them by driving; the harness computes the reference
drivers' laps where it needs them).

A track set is a slice of one difficulty's seeds: ``gen-medium[1000:1100]`` is the
100 tracks ``gen-medium-1000`` ... ``gen-medium-1099`` (``gen-medium-sumo[...]``: on
SUMO). The splits follow MetaDrive's convention: tracks to train on are drawn from
seeds 1000-1999 (:data:`TRAIN_SEEDS`), held-out tracks from seeds 0-199
(:data:`TEST_SEEDS`), so a slice of each never overlaps; :func:`check_split` refuses a
training set and a test set that share a track.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from pathlib import Path

from lkbench.core.errors import InputError
from lkbench.core.paths import cache_root
from lkbench.scenario.generate import DIFFICULTIES, generate
from lkbench.scenario.xml import to_xml

_LEVELS = "|".join(DIFFICULTIES)
#: A generated track's name: difficulty, seed, and ``-sumo`` for SUMO's.
TRACK_NAME = re.compile(rf"gen-({_LEVELS})-(\d+)(-sumo)?")
#: A set of generated tracks: difficulty, ``-sumo`` or not, and a slice of seeds.
TRACK_SET = re.compile(rf"gen-({_LEVELS})(-sumo)?\[(\d+):(\d+)\]")
#: MetaDrive's convention: seeds to train on, and the held-out seeds to test on.
TRAIN_SEEDS = range(1000, 2000)
TEST_SEEDS = range(0, 200)
#: A set larger than this is refused (each track is an env to build).
MAX_SET = 1000


def is_generated(name: str | Path) -> bool:
    return TRACK_NAME.fullmatch(str(name)) is not None


def is_track_set(spec: str | Path) -> bool:
    return TRACK_SET.fullmatch(str(spec)) is not None


def generated_file(name: str) -> Path:
    """The scenario file of a generated track, written into the cache on first use."""
    match = TRACK_NAME.fullmatch(name)
    if match is None:
        raise InputError(f"{name}: not a generated track's name (gen-DIFFICULTY-SEED[-sumo])")
    difficulty, seed, sumo = match.group(1), int(match.group(2)), match.group(3)
    directory = cache_root() / "tracks"
    path = directory / f"{name}.xml"
    if not path.is_file():
        scenario = generate(seed, difficulty, "sumo" if sumo else "highway")
        directory.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=directory, suffix=".tmp")
        with os.fdopen(handle, "wb") as out:
            out.write(to_xml(scenario))
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)  # two processes writing at once write the same bytes
    return path


def track_set(spec: str) -> list[str]:
    """The track names of a set (``gen-medium[1000:1100]``); InputError when it is not
    one, is empty, or is larger than MAX_SET."""
    match = TRACK_SET.fullmatch(spec)
    if match is None:
        raise InputError(
            f"{spec}: not a track set (gen-DIFFICULTY[FIRST:END], e.g. gen-medium[1000:1100])"
        )
    difficulty, sumo = match.group(1), match.group(2) or ""
    first, end = int(match.group(3)), int(match.group(4))
    if not first < end or end - first > MAX_SET:
        raise InputError(f"{spec}: a set is 1 to {MAX_SET} seeds, FIRST < END")
    return [f"gen-{difficulty}-{seed}{sumo}" for seed in range(first, end)]


def set_slug(spec: str) -> str:
    """A set's name without brackets, for ids and paths: ``gen-medium-0-50``."""
    return spec.replace("[", "-").replace(":", "-").rstrip("]")


def head(spec: str, count: int) -> str:
    """The set of a set's first ``count`` tracks (all of them when it has fewer)."""
    match = TRACK_SET.fullmatch(spec)
    if match is None:
        raise InputError(f"{spec}: not a track set")
    first, end = int(match.group(3)), int(match.group(4))
    return f"{spec[: spec.index('[')]}[{first}:{min(end, first + count)}]"


def set_sha256(spec: str) -> str:
    """The SHA-256 over the SHA-256 of every track file of a set, in the set's order:
    what a cell that trains or is scored on the set hashes."""
    digest = hashlib.sha256()
    for name in track_set(spec):
        digest.update(hashlib.sha256(generated_file(name).read_bytes()).digest())
    return digest.hexdigest()


def check_split(train: str, test: str) -> None:
    """Refuse a training set and a test set that share a track (InputError)."""
    shared = sorted(set(track_set(train)) & set(track_set(test)))
    if shared:
        raise InputError(
            f"{train} and {test} share {len(shared)} tracks (first {shared[0]}): train on "
            f"seeds {TRAIN_SEEDS.start}-{TRAIN_SEEDS.stop - 1}, test on "
            f"{TEST_SEEDS.start}-{TEST_SEEDS.stop - 1}"
        )
