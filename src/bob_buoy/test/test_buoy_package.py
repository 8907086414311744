"""bob_buoy as installed (`colcon test`): a fix becomes a map position about the datum, and the gate holds
a buoy whose pose is stale."""

from bob_buoy.gate import Gate, GateRules
from bob_buoy.geodesy import Datum
from bob_buoy.gps import Fix, GpsRules, read_fix


def test_a_fix_north_of_the_datum_is_north_in_map_and_a_stale_pose_holds() -> None:
    datum = Datum(59.9, 10.7)
    lat, lon = datum.to_geodetic(0.0, 100.0)
    fix = read_fix(datum, GpsRules(), 10**9, 0, lat, lon, [1.0] + [0.0] * 3 + [1.0] + [0.0] * 4, 1)
    assert isinstance(fix, Fix) and abs(fix.x) < 1e-6 and abs(fix.y - 100.0) < 1e-6
    gate = Gate(GateRules(pose_timeout_s=1.0))
    gate.on_pose(fix.stamp_ns, fix.x, fix.y)
    assert gate.command(fix.stamp_ns, fix.stamp_ns, (1.0, 0.0))[0].rule == "agent"
    assert gate.command(3 * 10**9, 3 * 10**9, (1.0, 0.0))[0].rule == "pose_stale"
