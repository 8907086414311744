"""bob_buoy's plain cores of position: the datum's map frame, fixes, geofences, body frames."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bob_buoy import frames
from bob_buoy.geodesy import Datum
from bob_buoy.geofence import Geofence, simple_polygon_problem
from bob_buoy.gps import Fix, GpsRules, read_fix
from bob_interfaces.validation import ParameterError

OSLO = Datum(59.9, 10.7)
GOOD_COV = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 4.0]
APPROXIMATED = 1  # NavSatFix.COVARIANCE_TYPE_APPROXIMATED


@settings(max_examples=200, deadline=None)
@given(
    lat0=st.floats(-89, 89), lon0=st.floats(-180, 180),
    east=st.floats(-20000, 20000), north=st.floats(-20000, 20000),
)  # fmt: skip
def test_map_to_geodetic_and_back_is_exact_to_a_micrometre(lat0, lon0, east, north) -> None:
    datum = Datum(lat0, lon0)
    lat, lon = datum.to_geodetic(east, north)
    x, y = datum.to_map(lat, lon)
    assert math.hypot(x - east, y - north) < 1e-6


def test_the_map_frame_is_east_north_metres_about_the_datum() -> None:
    assert OSLO.to_map(59.9, 10.7) == pytest.approx((0.0, 0.0), abs=1e-9)
    x, y = OSLO.to_map(59.9 + 1 / 60, 10.7)  # a minute of latitude north: about 1855 m at 60 degrees
    assert abs(x) < 1e-6 and 1850 < y < 1860
    x, y = OSLO.to_map(59.9, 10.7 + 1 / 60)  # a minute of longitude east: about cos(60) of that
    assert 925 < x < 935  # and the parallel curves north away from the tangent plane, x^2 tan(lat) / 2N:
    assert y == pytest.approx(x**2 * math.tan(math.radians(59.9)) / (2 * 6.394e6), rel=0.01)


@pytest.mark.parametrize("field,value", [("datum_lat", 90.0), ("datum_lat", -95.0), ("datum_lon", 181.0),
                                         ("datum_lat", math.nan)])  # fmt: skip
def test_a_datum_out_of_range_is_refused_naming_the_field(field, value) -> None:
    with pytest.raises(ParameterError) as error:
        Datum(**{"datum_lat": 10.0, "datum_lon": 10.0, field: value})
    assert error.value.name == field and "a finite number in [-" in error.value.allowed


DEFAULT_RULES = GpsRules()


def fix(lat=59.9, lon=10.7, status=0, cov=GOOD_COV, kind=APPROXIMATED, stamp=5, rules=DEFAULT_RULES):
    return read_fix(OSLO, rules, stamp, status, lat, lon, cov, kind)


def test_a_good_fix_is_a_map_position_stamped_with_its_time() -> None:
    got = fix(lat=59.9001, stamp=123)
    assert isinstance(got, Fix) and got.stamp_ns == 123 and got.y == pytest.approx(11.14, abs=0.01)


@pytest.mark.parametrize(
    "kwargs,reason",
    [
        ({"status": -1}, "no_fix"),
        ({"lat": math.nan}, "non_finite"),
        ({"lon": math.inf}, "non_finite"),
        ({"lat": 91.0}, "out_of_range"),
        ({"lon": -180.5}, "out_of_range"),
        ({"stamp": -1}, "negative_stamp"),
        ({"cov": [101.0, 0, 0, 0, 1.0, 0, 0, 0, 1]}, "covariance_too_large"),
        ({"cov": [1.0, 0, 0, 0, math.nan, 0, 0, 0, 1]}, "non_finite"),
        ({"kind": 0, "rules": GpsRules(accept_unknown_covariance=False)}, "covariance_unknown"),
        ({"lat": 60.2}, "too_far"),  # 33 km north
        ({"lat": -59.9, "lon": -169.3}, "too_far"),  # the antipode
    ],
)
def test_a_bad_fix_is_rejected_with_its_reason(kwargs, reason) -> None:
    assert fix(**kwargs) == reason


def test_an_unknown_covariance_is_accepted_by_default() -> None:
    assert isinstance(fix(kind=0, cov=[0.0] * 9), Fix)


SQUARE = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]


@pytest.mark.parametrize(
    "vertices,problem",
    [
        (SQUARE, None),
        (SQUARE[::-1], None),  # clockwise is as good
        ([(0, 0), (10, 0), (5, 3), (10, 10), (0, 10)], None),  # not convex, still simple
        ([(0, 0), (10, 0)], "2 vertices"),
        ([(0, 0), (10, 0), (10, 0), (0, 10)], "a vertex repeated"),
        ([(0, 0), (5, 0), (10, 0)], "no area"),
        ([(0, 0), (10, 10), (10, 0), (0, 12)], "edges 0 and 2 cross"),  # a bow tie
        ([(0, 0), (10, 0), (10, 10), (5, 0), (0, 10)], "edges 0 and 2 cross"),  # a vertex on an edge
        ([(0, 0), (10, 0), (5, 0), (5, 5)], "edges 0 and 1 overlap"),  # runs back along itself
    ],
)  # fmt: skip
def test_only_a_simple_polygon_is_a_geofence(vertices, problem) -> None:
    found = simple_polygon_problem(vertices)
    assert found == problem


def test_a_geofence_in_degrees_that_is_not_simple_is_refused_naming_the_field() -> None:
    bow_tie = [59.9, 10.7, 59.91, 10.72, 59.91, 10.7, 59.9, 10.72]
    with pytest.raises(ParameterError) as error:
        Geofence.from_geodetic("geofence", bow_tie, OSLO)
    assert error.value.name == "geofence" and "simple polygon" in error.value.allowed and "cross" in str(error.value)
    for bad in ([59.9, 10.7, 59.91], [59.9, 10.7, 95.0, 10.7, 59.9, 10.8]):
        with pytest.raises(ParameterError, match=r"^geofence="):
            Geofence.from_geodetic("geofence", bad, OSLO)


def test_inside_outside_and_depth() -> None:
    fence = Geofence([(0, 0), (10, 0), (5, 3), (10, 10), (0, 10)])
    assert fence.contains((1, 1)) and not fence.contains((9, 3)) and fence.contains((10, 0))
    assert fence.depth((1, 5)) == pytest.approx(1.0)
    assert fence.depth((-2, 5)) == pytest.approx(-2.0)
    assert fence.depth((5, 0)) == 0.0


@settings(max_examples=100, deadline=None)
@given(yaw=st.floats(-10, 10), forward=st.floats(-500, 500), left=st.floats(-500, 500))
def test_body_and_map_frames_are_inverse(yaw, forward, left) -> None:
    px, py = frames.body_to_map(3.0, -4.0, yaw, forward, left)
    f, le = frames.map_to_body(3.0, -4.0, yaw, px, py)
    assert f == pytest.approx(forward, abs=1e-9) and le == pytest.approx(left, abs=1e-9)


def test_a_contact_dead_ahead_of_a_buoy_facing_north_is_north_of_it() -> None:
    yaw = frames.yaw_of(0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    assert yaw == pytest.approx(math.pi / 2)
    assert frames.body_to_map(1.0, 2.0, yaw, 10.0, 0.0) == pytest.approx((1.0, 12.0))
    assert frames.range_bearing(0.0, 5.0) == pytest.approx((5.0, math.pi / 2))  # on the port beam
    assert frames.wrap(3 * math.pi) == pytest.approx(math.pi) and frames.wrap(-math.pi) == math.pi
