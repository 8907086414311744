"""One buoy's YAML (bob_bringup/config/buoy.yaml is an example): checked whole, then split into the
parameters of each of its nodes (agent, gps_bridge, sensor_bridge, drive_bridge, gate).

    buoy:      fleet_size, datum [lat, lon], geofence [[lat, lon], ...], home [lat, lon], use_sim_time
    agent:     bob-agent-lifecycle's parameters (checked by the agent when it configures)
    gps:       bob_buoy.gps.GpsRules
    sensor:    bob_buoy.sensing.SensingRules, body_frame
    drive:     bob_buoy.drive.DriveRules, stamped
    gate:      bob_buoy.gate.GateRules, rate

A malformed file, an unknown key, a value outside what is allowed, a datum out of range or a geofence
that is not a simple polygon is a ParameterError naming the field (`gate.pose_timeout_s`,
`buoy.geofence`) and the allowed values; `bob-buoy-config FILE` exits 2 with it, or prints the nodes'
parameters as a ROS params file.
"""

import sys
from collections.abc import Mapping
from pathlib import Path

import yaml

from bob_buoy.drive import STAMPED, DriveRules
from bob_buoy.gate import RATE, GateRules
from bob_buoy.geodesy import Datum
from bob_buoy.geofence import Geofence
from bob_buoy.gps import GpsRules
from bob_buoy.sensing import FRAME_PARAM, SensingRules
from bob_interfaces.params import Param, params_of
from bob_interfaces.validation import ParameterError

YAML_FAILURES = (yaml.YAMLError, ValueError, RecursionError)
SECTIONS: dict[str, tuple[str, dict[str, Param] | None]] = {  # section -> (node, its parameters; None: the agent's)
    "agent": ("agent", None),
    "gps": ("gps_bridge", params_of(GpsRules)),
    "sensor": ("sensor_bridge", {**params_of(SensingRules), "body_frame": FRAME_PARAM}),
    "drive": ("drive_bridge", {**params_of(DriveRules), "stamped": STAMPED}),
    "gate": ("gate", {**params_of(GateRules), "rate": RATE}),
}
BUOY_KEYS = {
    "fleet_size": "an integer >= 0 (the agent's fleet_size)",
    "datum": "[lat, lon] in degrees: the origin of the map frame",
    "geofence": "a list of at least 3 [lat, lon] vertices in degrees, a simple polygon",
    "home": "[lat, lon] in degrees: where `return` goes",
    "use_sim_time": "true or false (every node of the buoy)",
}
NODES = [node for node, _ in SECTIONS.values()]


def _pair(field: str, value: object) -> list[float]:
    if not (isinstance(value, list) and len(value) == 2 and all(_number(v) for v in value)):
        raise ParameterError(field, value, "[lat, lon] in degrees")
    return [float(v) for v in value]


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _mapping(field: str, value: object, allowed: str) -> Mapping:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ParameterError(field, value, allowed)
    return value


def node_parameters(config: Mapping) -> dict[str, dict[str, object]]:
    """Each node's parameters from a buoy configuration (a parsed YAML document); ParameterError naming the
    first bad field."""
    top = _mapping("buoy file", config, "a mapping of sections " + ", ".join(["buoy", *SECTIONS]))
    for key in top:
        if key not in ("buoy", *SECTIONS):
            raise ParameterError(str(key), top[key], "a section among " + ", ".join(["buoy", *SECTIONS]))
    buoy = _mapping("buoy", top.get("buoy"), "a mapping with keys " + ", ".join(BUOY_KEYS))
    for key in buoy:
        if key not in BUOY_KEYS:
            raise ParameterError(f"buoy.{key}", buoy[key], "a key among " + ", ".join(BUOY_KEYS))
    if "datum" not in buoy:
        raise ParameterError("buoy.datum", None, BUOY_KEYS["datum"])
    lat, lon = _pair("buoy.datum", buoy["datum"])
    try:
        datum = Datum(lat, lon)
    except ParameterError as error:
        raise ParameterError("buoy.datum", buoy["datum"], f"{error.name} {error.allowed}") from None
    nodes: dict[str, dict[str, object]] = {node: {} for node in NODES}
    for section, (node, specs) in SECTIONS.items():
        values = _mapping(section, top.get(section), f"a mapping of {node}'s parameters")
        for key, value in values.items():
            if specs is None:
                nodes[node][str(key)] = value
            elif key not in specs:
                raise ParameterError(f"{section}.{key}", value, "a key among " + ", ".join(specs))
            else:
                nodes[node][key] = specs[key].check(f"{section}.{key}", value)
        for cls in (GpsRules, SensingRules, DriveRules, GateRules):  # cross-field rules, named by section
            if set(params_of(cls)) <= set(specs or {}):
                _check(section, cls, nodes[node])
    for node in ("gps_bridge", "gate"):
        nodes[node] |= {"datum_lat": datum.datum_lat, "datum_lon": datum.datum_lon}
    if "fleet_size" in buoy:
        nodes["agent"]["fleet_size"] = Param(0, "", low=0).check("buoy.fleet_size", buoy["fleet_size"])
    if "geofence" in buoy:
        fence = buoy["geofence"]
        if not isinstance(fence, list):
            raise ParameterError("buoy.geofence", fence, BUOY_KEYS["geofence"])
        flat = [v for i, vertex in enumerate(fence) for v in _pair(f"buoy.geofence[{i}]", vertex)]
        Geofence.from_geodetic("buoy.geofence", flat, datum)
        nodes["gate"]["geofence"] = flat
    if "home" in buoy:
        nodes["gate"]["home"] = _pair("buoy.home", buoy["home"])
    if "use_sim_time" in buoy:
        if not isinstance(buoy["use_sim_time"], bool):
            raise ParameterError("buoy.use_sim_time", buoy["use_sim_time"], BUOY_KEYS["use_sim_time"])
        for parameters in nodes.values():
            parameters["use_sim_time"] = buoy["use_sim_time"]
    return nodes


def _check(section: str, cls: type, values: dict[str, object]) -> None:
    try:
        cls(**{k: v for k, v in values.items() if k in params_of(cls)})
    except ParameterError as error:
        raise ParameterError(f"{section}.{error.name}", error.value, error.allowed) from None


def load(path: str | Path) -> dict[str, dict[str, object]]:
    """Each node's parameters from the buoy YAML at `path`; ParameterError naming what is wrong."""
    try:
        text = Path(path).read_bytes()
    except OSError as error:
        raise ParameterError("buoy file", str(path), f"a readable YAML file ({error.strerror})") from None
    try:
        config = yaml.safe_load(text)
    except YAML_FAILURES as error:
        problem = " ".join(str(error).split())[:200]
        raise ParameterError("buoy file", str(path), f"valid YAML ({problem})") from None
    return node_parameters(config)


def params_file(nodes: Mapping[str, Mapping[str, object]], namespace: str) -> dict:
    """The nodes' parameters as a ROS params file's document, keyed by fully qualified node name."""
    prefix = namespace.rstrip("/")
    return {f"{prefix}/{node}": {"ros__parameters": dict(values)} for node, values in nodes.items()}


def main(argv: list[str] | None = None) -> int:
    """bob-buoy-config FILE [NAMESPACE]: check a buoy's YAML; print its nodes' ROS params file, or exit 2."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (1, 2):
        print("usage: bob-buoy-config FILE [NAMESPACE]", file=sys.stderr)
        return 2
    try:
        nodes = load(argv[0])
    except ParameterError as error:
        print(f"bob-buoy-config: {error}", file=sys.stderr)
        return 2
    print(yaml.safe_dump(params_file(nodes, argv[1] if len(argv) > 1 else "/**"), sort_keys=False), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
