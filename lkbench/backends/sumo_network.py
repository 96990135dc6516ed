"""SUMO networks for lkbench: plain XML in, a cached ``.net.xml`` and a Track out.

Authors edit SUMO's plain XML (``.nod.xml``, ``.edg.xml``, optional ``.con.xml``);
segment tracks are compiled to the same plain XML. ``netconvert`` (from the
eclipse-sumo package, found without SUMO_HOME) builds the ``.net.xml`` into a cache
keyed by the hash of its inputs and options; the cache is never edited by hand. Every
generated file declares its SUMO schema, so netconvert validates it.

No libsumo here: this module only writes files and runs netconvert.
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from lkbench.core.errors import InputError, Problem, ScenarioError
from lkbench.core.paths import cache_root
from lkbench.core.safexml import safe_parser
from lkbench.world.segments import (
    Arc,
    Clothoid,
    Straight,
    arc_centre,
    arc_point,
    clothoid_points,
    trace,
    turn_sign,
)
from lkbench.world.spec import Scenario, SegmentTrack, SumoTrack
from lkbench.world.track import Track, offset_polyline, track_from_edges

#: netconvert options: keep the author's coordinates, no U-turns, lanes spread around
#: the edge shape (see docs/scenarios.md, Backends).
NETCONVERT_OPTIONS = (
    "--offset.disable-normalization",
    "true",
    "--no-turnarounds",
    "true",
    "--junctions.corner-detail",
    "0",
    "--default.spreadtype",
    "center",
    "--no-warnings",
    "true",
)
#: Shape sampling of compiled segment tracks (m).
SHAPE_STEP = 1.0
#: Lane speed limit of compiled tracks (m/s): high, the ego has its own model.
LANE_SPEED = 60.0
XSI = "http://www.w3.org/2001/XMLSchema-instance"


def sumo_home() -> Path:
    """SUMO's installation: the eclipse-sumo package's, else $SUMO_HOME.

    The package comes first: other SUMO packages (sumo-data) set SUMO_HOME to folders
    without binaries.
    """
    try:
        import sumo

        home = Path(sumo.SUMO_HOME)
        if (home / "bin").is_dir():
            return home
    except ImportError:
        pass
    if os.environ.get("SUMO_HOME"):
        return Path(os.environ["SUMO_HOME"])
    raise RuntimeError("SUMO is not installed: pip install eclipse-sumo libsumo")


def sumo_binary(name: str) -> str:
    return str(sumo_home() / "bin" / name)


def cache_dir() -> Path:
    """Where built networks are kept: $LKBENCH_CACHE or ~/.cache/lkbench, ``sumo/``."""
    path = cache_root() / "sumo"
    path.mkdir(parents=True, exist_ok=True)
    return path


@dataclass(frozen=True)
class SumoNetwork:
    """A built network and the loop of edges that makes a lap."""

    net_file: Path
    loop: tuple[str, ...]


def _root(tag: str, schema: str) -> etree._Element:
    root = etree.Element(tag, nsmap={"xsi": XSI})
    root.set(f"{{{XSI}}}noNamespaceSchemaLocation", f"http://sumo.dlr.de/xsd/{schema}")
    return root


def _write(root: etree._Element, path: Path) -> None:
    etree.indent(root, space="  ")
    path.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8"))


def segments_to_plain_xml(
    track: SegmentTrack, directory: Path
) -> tuple[Path, Path, tuple[str, ...]]:
    """Nodes and edges files of a segment track: one edge per segment, with its shape."""
    poses = trace(track.segments)
    n = len(track.segments)
    nodes = _root("nodes", "nodes_file.xsd")
    for i in range(n):
        etree.SubElement(
            nodes,
            "node",
            id=f"n{i}",
            x=repr(float(poses[i].x)),
            y=repr(float(poses[i].y)),
            type="priority",
        )
    edges = _root("edges", "edges_file.xsd")
    loop = []
    for i, seg in enumerate(track.segments):
        shape = _segment_shape(seg, poses[i])
        shape[-1] = (poses[0].x, poses[0].y) if i == n - 1 else (poses[i + 1].x, poses[i + 1].y)
        edge_id = f"e{i}"
        loop.append(edge_id)
        etree.SubElement(
            edges,
            "edge",
            id=edge_id,
            **{"from": f"n{i}", "to": f"n{(i + 1) % n}"},
            numLanes=str(track.lanes),
            width=repr(track.lane_width),
            speed=repr(LANE_SPEED),
            spreadType="center",
            shape=" ".join(f"{x:.4f},{y:.4f}" for x, y in shape),
        )
    nod, edg = directory / "track.nod.xml", directory / "track.edg.xml"
    _write(nodes, nod)
    _write(edges, edg)
    return nod, edg, tuple(loop)


def _segment_shape(seg, pose) -> list[tuple[float, float]]:
    """The axis of one segment as points (start and end included)."""
    if isinstance(seg, Straight):
        return [
            (pose.x, pose.y),
            (
                pose.x + seg.length * np.cos(pose.heading),
                pose.y + seg.length * np.sin(pose.heading),
            ),
        ]
    if isinstance(seg, Clothoid):
        pts, _ = clothoid_points(seg, pose)
        return [tuple(p) for p in pts]
    assert isinstance(seg, Arc)
    centre = arc_centre(seg, pose)
    sweep = np.radians(seg.angle)
    k = max(2, int(np.ceil(seg.radius * sweep / SHAPE_STEP)) + 1)
    headings = pose.heading + turn_sign(seg.turn) * np.linspace(0.0, sweep, k)
    return [arc_point(seg, centre, float(h)) for h in headings]


def build_network(scenario: Scenario) -> SumoNetwork:
    """The scenario's network, built by netconvert into the cache when not there yet."""
    track = scenario.track
    if isinstance(track, SegmentTrack):
        work = cache_dir() / ("plain-" + _digest([repr(track).encode()]))
        work.mkdir(exist_ok=True)
        nod, edg, loop = segments_to_plain_xml(track, work)
        inputs = {"node-files": nod, "edge-files": edg}
    elif isinstance(track, SumoTrack):
        base = scenario.directory
        inputs = {"node-files": base / track.nodes, "edge-files": base / track.edges}
        if track.connections:
            inputs["connection-files"] = base / track.connections
        loop = track.loop
    else:
        raise InputError("the SUMO backend drives <sumo> and <segments> tracks only")
    digest = _digest(
        [p.read_bytes() for p in inputs.values()] + [" ".join(NETCONVERT_OPTIONS).encode()]
    )
    net = cache_dir() / f"{digest}.net.xml"
    if not net.is_file():
        _netconvert(inputs, net, scenario.source)
    return SumoNetwork(net, tuple(loop))


def _digest(parts: list[bytes]) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(hashlib.sha256(part).digest())
    return h.hexdigest()[:20]


def _netconvert(inputs: dict[str, Path], net: Path, scenario_file: str) -> None:
    tmp = net.with_suffix(".tmp.xml")
    cmd = [sumo_binary("netconvert")]
    for option, path in inputs.items():
        cmd += [f"--{option}", str(path)]
    cmd += [*NETCONVERT_OPTIONS, "-o", str(tmp)]
    env = dict(os.environ, SUMO_HOME=str(sumo_home()))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
    if proc.returncode != 0 or not tmp.is_file():
        tmp.unlink(missing_ok=True)
        raise ScenarioError(_netconvert_problems(proc.stderr + proc.stdout, inputs, scenario_file))
    tmp.replace(net)


def _netconvert_problems(output: str, inputs: dict[str, Path], scenario_file: str) -> list[Problem]:
    """netconvert's errors as FILE:LINE problems.

    netconvert names the file and line of XML errors on the lines after "Error:"; for
    errors of meaning ("Edge's 'c' to-node 'x' is not known") the line is found by
    looking for the quoted ids in the input files.
    """
    problems: list[Problem] = []
    lines = output.splitlines()
    for k, line in enumerate(lines):
        if not line.startswith("Error:"):
            continue
        message = line.removeprefix("Error:").strip()
        context = " ".join(lines[k + 1 : k + 3])
        file_match = re.search(r"In file '([^']+)'", context)
        line_match = re.search(r"At line/column (\d+)", context)
        if file_match:
            named = next(
                (p for p in inputs.values() if p.name == Path(file_match.group(1)).name),
                Path(file_match.group(1)),
            )
            problems.append(
                Problem(str(named), int(line_match.group(1)) if line_match else 0, message)
            )
        else:
            problems.append(_locate_ids(message, inputs, scenario_file))
    if not problems:
        problems.append(Problem(scenario_file, 0, f"netconvert failed: {output.strip()[:500]}"))
    return problems


def _locate_ids(message: str, inputs: dict[str, Path], scenario_file: str) -> Problem:
    """The first input line that defines an id quoted in the message."""
    for ident in re.findall(r"(?<!\w)'([^'\s]+)'", message):
        for path in inputs.values():
            for number, text in enumerate(path.read_text(errors="replace").splitlines(), 1):
                if f'id="{ident}"' in text:
                    return Problem(str(path), number, message)
    return Problem(scenario_file, 0, f"netconvert: {message}")


@dataclass(frozen=True)
class NetworkTrack:
    """The Track of a SUMO loop, the loop index of the edge of each centerline point,
    and the lane count of the road (that of the loop's first edge)."""

    track: Track
    edge_of_point: np.ndarray
    lane_count: int


def track_from_network(network: SumoNetwork, file: str = "") -> NetworkTrack:
    """The Track of a SUMO loop, from its lanes' shapes (lane 0 is the rightmost)."""
    import sumolib

    net = sumolib.net.readNet(str(network.net_file))
    pieces = []
    for edge_id in network.loop:
        if not net.hasEdge(edge_id):
            raise ScenarioError([Problem(file, 0, f"loop edge {edge_id!r} is not in the network")])
        lanes = net.getEdge(edge_id).getLanes()
        right = offset_polyline(np.array(lanes[0].getShape()), -lanes[0].getWidth() / 2.0)
        left = offset_polyline(np.array(lanes[-1].getShape()), lanes[-1].getWidth() / 2.0)
        pieces.append((right, left))
    track, edge_of_point = track_from_edges(pieces)
    return NetworkTrack(track, edge_of_point, len(net.getEdge(network.loop[0]).getLanes()))


def track_facts(scenario: Scenario) -> tuple[int | None, float | None]:
    """(lanes, lap length) for the scenario checks, without netconvert: the fewest
    lanes of the loop's edges read from the plain-XML edges file (SUMO's default is
    1 lane), and no length (it needs the built network). A segment track on SUMO
    compiles to its segments' lanes; lanes are None when an edge takes them from a
    type file or the file cannot be read (the network's build reports that)."""
    track = scenario.track
    if isinstance(track, SegmentTrack):
        return track.lanes, None
    assert isinstance(track, SumoTrack)
    try:
        root = etree.parse(str(scenario.directory / track.edges), safe_parser()).getroot()
    except (OSError, etree.XMLSyntaxError):
        return None, None
    edges = {e.get("id"): e for e in root.iter("edge")}
    lanes = []
    for edge_id in track.loop:
        edge = edges.get(edge_id)
        if edge is None or (edge.get("type") and edge.get("numLanes") is None):
            return None, None
        lanes.append(int(edge.get("numLanes", "1")))
    return (min(lanes) if lanes else None), None
