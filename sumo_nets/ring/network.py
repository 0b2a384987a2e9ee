"""Build the single-lane ring: network, vehicle types, routes and a .sumocfg, cached on disk.

The ring is four nodes on a circle joined by four quarter-arc edges with an explicit shape
and length. Internal junction lanes are switched off, so the driven length of one lap is
exactly four edge lengths and a vehicle's position along the ring is its odometer modulo
the ring length. Each vehicle loops forever on a route with ``repeat``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sumo_nets.network_cache import build_once, netconvert, scenario_key

NUM_EDGES = 4
ARC_POINTS = 12  # shape points per quarter arc: enough for a smooth picture in sumo-gui


@dataclass(frozen=True)
class DriverType:
    """One SUMO vType driven by SUMO's IDM."""

    v0: float
    s0: float
    time_headway: float
    accel: float
    decel: float
    delta: float
    length: float


@dataclass(frozen=True)
class RingScenario:
    """Everything the generated files depend on; its hash names the cache folder."""

    length: float
    num_vehicles: int
    av_indices: tuple[int, ...]
    human: DriverType
    av: DriverType
    step_length: float
    laps: int  # route repeats: SUMO expands them up front, so ask for no more than needed


@dataclass(frozen=True)
class RingFiles:
    folder: Path
    net: Path
    routes: Path
    sumocfg: Path


def vehicle_id(index: int, av_indices: tuple[int, ...], prefix: str = "") -> str:
    """SUMO id of the vehicle at ring slot ``index``: ``av_<k>`` or ``human_<index>`` (after ``prefix``)."""
    if index in av_indices:
        return f"{prefix}av_{av_indices.index(index)}"
    return f"{prefix}human_{index}"


def ring_prefix(ring: int, rings: int) -> str:
    """What the ids of ring ``ring`` of ``rings`` in one network start with: nothing for a lone ring."""
    return f"r{ring}_" if rings > 1 else ""


def build_ring(scenario: RingScenario) -> RingFiles:
    """Return the files for ``scenario``, building them with netconvert on the first call."""
    name = f"ring_L{scenario.length:.1f}_n{scenario.num_vehicles}_av{len(scenario.av_indices)}_{scenario_key(scenario)}"

    def write(folder: Path) -> None:
        _write_network(scenario, folder)
        _write_routes(scenario, folder / "ring.rou.xml")
        _write_sumocfg(scenario, folder / "ring.sumocfg")

    folder = build_once("ring", name, "ring.sumocfg", write)
    return RingFiles(folder, folder / "ring.net.xml", folder / "ring.rou.xml", folder / "ring.sumocfg")


def _circle_point(radius: float, angle: float) -> tuple[float, float]:
    return radius * math.cos(angle) + radius, radius * math.sin(angle) + radius


def _write_network(scenario: RingScenario, folder: Path) -> None:
    radius = scenario.length / (2 * math.pi)
    edge_length = scenario.length / NUM_EDGES
    nodes, edges = [], []
    for k in range(NUM_EDGES):
        x, y = _circle_point(radius, 2 * math.pi * k / NUM_EDGES)
        nodes.append(f'  <node id="n{k}" x="{x:.4f}" y="{y:.4f}" type="priority"/>')
    for k in range(NUM_EDGES):
        start = 2 * math.pi * k / NUM_EDGES
        shape = " ".join(
            "{:.4f},{:.4f}".format(*_circle_point(radius, start + (math.pi / 2) * i / ARC_POINTS))
            for i in range(ARC_POINTS + 1)
        )
        speed = max(scenario.human.v0, scenario.av.v0)
        edges.append(
            f'  <edge id="e{k}" from="n{k}" to="n{(k + 1) % NUM_EDGES}" numLanes="1" '
            f'speed="{speed}" length="{edge_length:.6f}" shape="{shape}"/>'
        )
    (folder / "ring.nod.xml").write_text("<nodes>\n" + "\n".join(nodes) + "\n</nodes>\n")
    (folder / "ring.edg.xml").write_text("<edges>\n" + "\n".join(edges) + "\n</edges>\n")
    netconvert(
        folder / "ring.nod.xml", folder / "ring.edg.xml", folder / "ring.net.xml", "ring", "--no-internal-links", "true"
    )


def _vtype(type_id: str, driver: DriverType, color: str) -> str:
    return (
        f'  <vType id="{type_id}" carFollowModel="IDM" maxSpeed="{driver.v0}" speedFactor="1" '
        f'speedDev="0" sigma="0" minGap="{driver.s0}" tau="{driver.time_headway}" '
        f'accel="{driver.accel}" decel="{driver.decel}" delta="{driver.delta}" '
        f'length="{driver.length}" color="{color}"/>'
    )


def _write_routes(scenario: RingScenario, path: Path) -> None:
    lines = ["<routes>", _vtype("human", scenario.human, "white"), _vtype("av", scenario.av, "red")]
    lines += _route_lines(scenario, "")
    lines.append("</routes>")
    path.write_text("\n".join(lines) + "\n")


def _route_lines(scenario: RingScenario, prefix: str) -> list[str]:
    """The ring's looping routes and its vehicles, evenly spaced at rest, with ids after ``prefix``."""
    edge_length = scenario.length / NUM_EDGES
    lines = []
    for k in range(NUM_EDGES):
        loop = " ".join(f"{prefix}e{(k + j) % NUM_EDGES}" for j in range(NUM_EDGES))
        lines.append(f'  <route id="{prefix}from_e{k}" edges="{loop}" repeat="{scenario.laps}"/>')
    spacing = scenario.length / scenario.num_vehicles
    for index in range(scenario.num_vehicles):
        position = index * spacing
        edge = min(int(position // edge_length), NUM_EDGES - 1)
        kind = "av" if index in scenario.av_indices else "human"
        lines.append(
            f'  <vehicle id="{vehicle_id(index, scenario.av_indices, prefix)}" type="{kind}" '
            f'route="{prefix}from_e{edge}" depart="0" departLane="0" departSpeed="0" '
            f'departPos="{position - edge * edge_length:.6f}" insertionChecks="none"/>'
        )
    return lines


RING_SPACING_M = 20.0  # between neighbouring rings of one network, so that sumo-gui shows them apart


def build_ring_batch(scenarios: Sequence[RingScenario], folder: Path) -> RingFiles:
    """Several rings in one network, written into ``folder``: ring r's ids start with ``ring_prefix(r)``.

    Each ring is its own cached single-ring network (netconvert runs once per length), renamed
    and shifted along x; no netconvert runs here, so a batch of new lengths costs milliseconds.
    The rings share no edge, so their traffic never meets."""
    rings = len(scenarios)
    if rings < 2:
        raise ValueError(f"a ring batch needs >= 2 rings (got {rings}); build_ring builds one")
    merged = ET.Element("net", {"version": "1.20", "junctionCornerDetail": "5", "limitTurnSpeed": "5.50"})
    location = ET.SubElement(merged, "location", {"netOffset": "0.00,0.00", "projParameter": "!"})
    shift, parts = 0.0, {"edge": [], "junction": [], "connection": []}
    for r, scenario in enumerate(scenarios):
        net = ET.parse(build_ring(scenario).net).getroot()
        prefix = ring_prefix(r, rings)
        for tag, found in parts.items():
            for element in net.iter(tag):
                found.append(_renamed(element, prefix, shift))
        shift += scenario.length / math.pi + RING_SPACING_M
    for tag in ("edge", "junction", "connection"):  # SUMO reads edges before the junctions naming their lanes
        merged.extend(parts[tag])
    height = max(s.length for s in scenarios) / math.pi
    bounds = f"0.00,0.00,{shift - RING_SPACING_M:.2f},{height:.2f}"
    location.set("convBoundary", bounds)
    location.set("origBoundary", bounds)
    folder.mkdir(parents=True, exist_ok=True)
    net_path = folder / "ring.net.xml"
    ET.ElementTree(merged).write(net_path, encoding="UTF-8", xml_declaration=True)
    lines = ["<routes>", _vtype("human", scenarios[0].human, "white"), _vtype("av", scenarios[0].av, "red")]
    for r, scenario in enumerate(scenarios):
        lines += _route_lines(scenario, ring_prefix(r, rings))
    lines.append("</routes>")
    (folder / "ring.rou.xml").write_text("\n".join(lines) + "\n")
    _write_sumocfg(scenarios[0], folder / "ring.sumocfg")
    return RingFiles(folder, net_path, folder / "ring.rou.xml", folder / "ring.sumocfg")


_ID_ATTRIBUTES = {"edge": ("id", "from", "to"), "lane": ("id",), "junction": ("id",), "connection": ("from", "to")}


def _renamed(element: ET.Element, prefix: str, shift: float) -> ET.Element:
    """A copy of a network element with its ids after ``prefix`` and its geometry ``shift`` m along x."""
    copy = ET.fromstring(ET.tostring(element))
    for node in copy.iter():
        for attribute in _ID_ATTRIBUTES.get(node.tag, ()):
            if attribute in node.attrib:
                node.set(attribute, prefix + node.get(attribute))
        if node.tag == "junction":
            for attribute in ("incLanes", "intLanes"):
                node.set(attribute, " ".join(prefix + lane for lane in node.get(attribute, "").split()))
            node.set("x", f"{float(node.get('x')) + shift:.2f}")
        if "shape" in node.attrib:
            points = (point.split(",") for point in node.get("shape").split())
            node.set("shape", " ".join(f"{float(x) + shift:.2f},{y}" for x, y in points))
    copy.tail = None
    return copy


def _write_sumocfg(scenario: RingScenario, path: Path) -> None:
    path.write_text(
        "<configuration>\n"
        '  <input><net-file value="ring.net.xml"/><route-files value="ring.rou.xml"/></input>\n'
        f'  <time><step-length value="{scenario.step_length}"/></time>\n'
        "  <processing>\n"
        '    <collision.action value="warn"/>\n'
        '    <collision.check-junctions value="true"/>\n'
        '    <time-to-teleport value="-1"/>\n'
        "  </processing>\n"
        "</configuration>\n"
    )
