"""A buoy's YAML (bob_buoy.config): the example is whole, and a bad file is refused naming the field."""

import math
from pathlib import Path

import pytest
import yaml

from bob_buoy import config
from bob_interfaces.validation import ParameterError

EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "bob_bringup" / "config" / "buoy.yaml"


def example() -> dict:
    return yaml.safe_load(EXAMPLE.read_text())


def test_the_example_gives_every_node_its_parameters() -> None:
    nodes = config.load(EXAMPLE)
    assert set(nodes) == {"agent", "gps_bridge", "sensor_bridge", "drive_bridge", "gate"}
    assert nodes["gps_bridge"]["datum_lat"] == nodes["gate"]["datum_lat"] == 59.9
    assert nodes["agent"]["fleet_size"] == 20 and nodes["agent"]["rate"] == 1.0
    assert len(nodes["gate"]["geofence"]) == 8 and nodes["gate"]["home"] == [59.9, 10.7]
    assert nodes["drive_bridge"]["max_course_error"] == pytest.approx(math.pi / 2, abs=1e-4)


@pytest.mark.parametrize(
    "change,field,allowed",
    [
        (lambda c: c.update(radio={}), "radio", "a section among buoy, agent, gps"),
        (lambda c: c["gate"].update(pose_timeout_s=-1.0), "gate.pose_timeout_s", "a finite number > 0.0"),
        (lambda c: c["gate"].update(speed=3), "gate.speed", "a key among pose_timeout_s"),
        (lambda c: c["drive"].update(stamped="yes"), "drive.stamped", "true or false"),
        (lambda c: c["buoy"].update(datum=[95.0, 10.0]), "buoy.datum", "datum_lat a finite number in [-89.0, 89.0]"),
        (lambda c: c["buoy"].update(datum="oslo"), "buoy.datum", "[lat, lon] in degrees"),
        (lambda c: c["buoy"].pop("datum"), "buoy.datum", "[lat, lon] in degrees"),
        (lambda c: c["buoy"].update(geofence=[[59.895, 10.69], [59.905, 10.71], [59.905, 10.69], [59.895, 10.71]]),
         "buoy.geofence", "a simple polygon"),
        (lambda c: c["buoy"].update(geofence=[[59.895, 10.69], [59.905]]), "buoy.geofence[1]", "[lat, lon]"),
        (lambda c: c["buoy"].update(fleet_size=-2), "buoy.fleet_size", "an integer"),
        (lambda c: c["buoy"].update(use_sim_time=1), "buoy.use_sim_time", "true or false"),
        (lambda c: c["buoy"].update(name="x"), "buoy.name", "a key among fleet_size"),
        (lambda c: c.update(gps=[1, 2]), "gps", "a mapping of gps_bridge's parameters"),
    ],
)
def test_a_bad_field_is_named_with_its_allowed_values(change, field, allowed) -> None:
    document = example()
    change(document)
    with pytest.raises(ParameterError) as error:
        config.node_parameters(document)
    assert error.value.name == field and allowed in error.value.allowed, str(error.value)


@pytest.mark.parametrize("text,named", [("buoy: [1, 2\n", "valid YAML"), ("- 1\n- 2\n", "a mapping of sections"),
                                        ("{}", "buoy.datum")])  # fmt: skip
def test_bob_buoy_config_exits_2_on_a_malformed_file(tmp_path, capsys, text, named) -> None:
    path = tmp_path / "buoy.yaml"
    path.write_text(text)
    assert config.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bob-buoy-config: ") and named in err and len(err.strip().splitlines()) == 1


def test_bob_buoy_config_prints_a_ros_params_file(capsys) -> None:
    assert config.main([str(EXAMPLE), "/fleet_a/bob_3"]) == 0
    document = yaml.safe_load(capsys.readouterr().out)
    assert document["/fleet_a/bob_3/gate"]["ros__parameters"]["geofence_margin_m"] == 20.0
