"""The SCR championship's UDP messages: parse what a client sends, write what it reads.

Written from the SCR manual (arXiv:1304.1672, section 6 and tables 1-3) and its client
kits. Every message is ASCII text of parenthesised fields, ``(name v1 v2 ...)``:

- identification, client to server: ``SCR(init a1 ... a19)``, the client id followed
  by its 19 rangefinder angles in degrees (clockwise: negative looks left); a bare
  ``SCR`` or ``SCR(init)`` asks for the default angles. As TORCS's server, any id whose
  first three characters are ``SCR`` identifies (``SCR-3001``, ``SCRbot``: TORCS
  compares three characters). Answer: ``***identified***``.
- state, server to client, every step: the fields of :data:`STATE_FIELDS`, in this
  order, as the SCR server writes them.
- action, client to server: ``(accel v)(brake v)(gear v)(steer v)(clutch v)(focus v)
  (meta v)``, any order, missing fields 0 (as the SCR server's parser leaves them).
- control strings, server to client: ``***restart***`` (the race restarts: the client
  identifies again) and ``***shutdown***`` (the race is over).

Values lkbench does not simulate are fixed and documented in :func:`format_state`.
Every parse error is a :class:`ProtocolError` whose message fits on one log line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from lkbench.task.sensors import SCRState
from lkbench.world.spec import DEFAULT_BEAMS_DEG, beams_problem

IDENTIFIED = b"***identified***"
RESTART = b"***restart***"
SHUTDOWN = b"***shutdown***"
CLIENT_ID = "SCR"
#: The longest message accepted. SCR's messages are under 1 KB (a state is about 800
#: bytes); anything much longer is not a client speaking the protocol.
MAX_MESSAGE_BYTES = 4096

#: The state string's fields, in the order the SCR server sends them.
STATE_FIELDS = (
    "angle",
    "curLapTime",
    "damage",
    "distFromStart",
    "distRaced",
    "fuel",
    "gear",
    "lastLapTime",
    "opponents",
    "racePos",
    "rpm",
    "speedX",
    "speedY",
    "speedZ",
    "track",
    "trackPos",
    "wheelSpinVel",
    "z",
    "focus",
)
#: What lkbench does not simulate, sent as fixed values: a full tank that never drains
#: (TORCS's default 94 l), first place (one car per server), the car's body height at
#: rest (about TORCS's 0.34 m: the roads are flat), and focus sensors unavailable (-1:
#: what SCR sends when focus is not requested or out of range).
FIXED_FIELDS: dict[str, float] = {"fuel": 94.0, "z": 0.34}
#: The five focus sensors: SCR answers -1 when focus is not asked for.
FIXED_FOCUS = (-1.0,) * 5
#: The action fields lkbench uses, one value each, and their ranges.
ACTION_RANGES = {
    "accel": (0.0, 1.0),
    "brake": (0.0, 1.0),
    "steer": (-1.0, 1.0),
    "meta": (0.0, 1.0),
}
#: Action fields read and ignored, with any number of values: lkbench's gearbox is
#: automatic, its car has no clutch and no focus sensors (snakeoil sends five focus
#: angles where the manual has one).
IGNORED_ACTION_FIELDS = frozenset({"gear", "clutch", "focus"})

#: An identification: an id that starts with SCR (up to the first parenthesis), then
#: its fields.
_INIT = re.compile(r"^(SCR[^(\s]*)(.*)$", re.DOTALL)


class ProtocolError(ValueError):
    """A message that does not follow the protocol (one line, for the server's log)."""


@dataclass(frozen=True, slots=True)
class Action:
    """A client's action; ``clipped`` names the fields that were outside their range."""

    steer: float = 0.0
    accel: float = 0.0
    brake: float = 0.0
    meta: bool = False
    clipped: tuple[str, ...] = ()


def decode(datagram: bytes) -> str:
    """The datagram as text, or ProtocolError if it is too long or not ASCII."""
    if len(datagram) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"oversized message ({len(datagram)} bytes > {MAX_MESSAGE_BYTES})")
    try:
        # Clients written in C terminate their strings: a trailing NUL is not an error.
        return datagram.rstrip(b"\0").decode("ascii")
    except UnicodeDecodeError as err:
        raise ProtocolError(f"not ASCII text (byte {err.start})") from None


def parse_fields(text: str) -> dict[str, tuple[float, ...]]:
    """``(name v ...)(name v ...)`` -> {name: values}; ProtocolError on anything else.

    Split by hand rather than by a regular expression: the client parses a state every
    step, and this is three times faster."""
    chunks = text.split(")")
    if chunks[-1].strip():
        raise ProtocolError(f"unexpected text {chunks[-1].strip()[:40]!r}")
    fields: dict[str, tuple[float, ...]] = {}
    for chunk in chunks[:-1]:
        chunk = chunk.strip()
        words = chunk[1:].split()
        if not chunk.startswith("(") or "(" in chunk[1:] or not words or not words[0].isalpha():
            raise ProtocolError(f"not a (name values) field: {chunk[:40]!r}")
        name, raw = words[0], words[1:]
        try:
            values = tuple(map(float, raw))
        except ValueError:
            raise ProtocolError(f"field {name!r}: values {raw[:5]} are not numbers") from None
        if not all(map(math.isfinite, values)):
            raise ProtocolError(f"field {name!r}: values must be finite, got {raw[:5]}")
        fields[name] = values
    return fields


@dataclass(frozen=True, slots=True)
class Identification:
    """Who identified (the id the client sent) and the beam angles it asked for."""

    client_id: str
    beams: tuple[float, ...]


def parse_init(text: str, client_id: str | None = None) -> Identification | None:
    """The identification ``text`` is (the default beams when it names none), or None
    when it is none (or, with ``client_id``, another client's); ProtocolError when it
    is a bad one."""
    match = _INIT.match(text.strip())
    if match is None or client_id not in (None, match.group(1)):
        return None
    return Identification(match.group(1), _init_beams(match))


def _init_beams(match: re.Match[str]) -> tuple[float, ...]:
    rest = match.group(2).strip()
    if not rest:
        return DEFAULT_BEAMS_DEG
    fields = parse_fields(rest)
    if set(fields) != {"init"}:
        raise ProtocolError(f"identification: expected only (init ...), got {sorted(fields)}")
    beams = fields["init"]
    if not beams:
        return DEFAULT_BEAMS_DEG
    problem = beams_problem(beams)
    if problem:
        raise ProtocolError(f"identification: {problem}")
    return beams


def parse_action(text: str) -> Action:
    """An action message -> Action, out-of-range values clipped (and named)."""
    fields = parse_fields(text)
    if not fields:
        raise ProtocolError("empty message")
    unknown = sorted(set(fields) - set(ACTION_RANGES) - IGNORED_ACTION_FIELDS)
    if unknown:
        raise ProtocolError(f"unknown action fields {unknown}")
    values, clipped = {}, []
    for name, (low, high) in ACTION_RANGES.items():
        given = fields.get(name, (0.0,))
        if len(given) != 1:
            raise ProtocolError(f"field {name!r}: expected one value, got {len(given)}")
        values[name] = min(max(given[0], low), high)
        if values[name] != given[0]:
            clipped.append(name)
    return Action(
        steer=values["steer"],
        accel=values["accel"],
        brake=values["brake"],
        meta=values["meta"] >= 0.5,
        clipped=tuple(clipped),
    )


def format_action(
    steer: float, accel: float, brake: float, gear: int = 1, meta: bool = False
) -> bytes:
    """An action message as the SCR client kits write it."""
    return (
        f"(accel {accel:.6g})(brake {brake:.6g})(gear {gear})(steer {steer:.6g})"
        f"(clutch 0)(focus 0)(meta {int(meta)})"
    ).encode("ascii")


def state_values(state: SCRState) -> dict[str, tuple[float, ...]]:
    """The state string's values, SCR units: what lkbench simulates, plus
    :data:`FIXED_FIELDS`. ``speedZ`` is 0 (flat roads); the four ``wheelSpinVel`` are
    the vehicle model's (rad/s; rolling without slip in the kinematic model)."""
    return {
        "angle": (state.angle,),
        "curLapTime": (state.curLapTime,),
        "damage": (state.damage,),
        "distFromStart": (state.distFromStart,),
        "distRaced": (state.distRaced,),
        "fuel": (FIXED_FIELDS["fuel"],),
        "gear": (float(state.gear),),
        "lastLapTime": (state.lastLapTime,),
        "opponents": tuple(state.opponents.tolist()),
        "racePos": (float(state.racePos),),
        "rpm": (state.rpm,),
        "speedX": (state.speedX,),
        "speedY": (state.speedY,),
        "speedZ": (0.0,),
        "track": tuple(state.track.tolist()),
        "trackPos": (state.trackPos,),
        "wheelSpinVel": tuple(float(w) for w in state.wheelSpinVel),
        "z": (FIXED_FIELDS["z"],),
        "focus": FIXED_FOCUS,
    }


def _state_template() -> str:
    """One %-format string for the whole state: a single formatting call a step."""
    sizes = {"opponents": 36, "track": 19, "wheelSpinVel": 4, "focus": 5}
    return "".join(f"({name} {' '.join(['%.6g'] * sizes.get(name, 1))})" for name in STATE_FIELDS)


_STATE_TEMPLATE = _state_template()


def format_state(state: SCRState) -> bytes:
    """The state string the SCR server sends every step."""
    values = state_values(state)
    flat = [v for name in STATE_FIELDS for v in values[name]]
    return (_STATE_TEMPLATE % tuple(flat)).encode("ascii")
