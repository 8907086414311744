"""The GPS bridge's core: a fix (latitude, longitude, status, covariance) -> a position in `map`, or the
reason it is rejected. Plain values in, so the node only decodes sensor_msgs/NavSatFix."""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from bob_buoy.geodesy import Datum
from bob_interfaces.params import check_fields, param

STATUS_NO_FIX = -1  # sensor_msgs/NavSatStatus.STATUS_NO_FIX
COVARIANCE_TYPE_UNKNOWN = 0  # sensor_msgs/NavSatFix.COVARIANCE_TYPE_UNKNOWN
REASONS = ("no_fix", "non_finite", "out_of_range", "negative_stamp", "covariance_too_large", "covariance_unknown",
           "too_far")  # fmt: skip


@dataclass(frozen=True)
class GpsRules:
    """Which fixes the bridge accepts."""

    max_horizontal_std_m: float = param(10.0, "largest accepted horizontal standard deviation of a fix, the square "
                                        "root of the larger of its east and north variances", unit="m", low=0.0,
                                        low_open=True)  # fmt: skip
    accept_unknown_covariance: bool = param(True, "accept fixes whose covariance type is UNKNOWN (many receivers "
                                            "report none); false rejects them")  # fmt: skip
    max_distance_m: float = param(20000.0, "largest accepted distance of a fix from the datum (a fix farther "
                                  "away is a glitch or the wrong datum)", unit="m", low=0.0, low_open=True)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Fix:
    stamp_ns: int
    x: float  # east of the datum, m
    y: float  # north of the datum, m


def read_fix(
    datum: Datum, rules: GpsRules, stamp_ns: int, status: int, lat: float, lon: float,
    covariance: Sequence[float], covariance_type: int,
) -> Fix | str:  # fmt: skip
    """The fix as a map position, or the reason (one of REASONS) it is rejected."""
    if status <= STATUS_NO_FIX:  # NO_FIX, or STATUS_UNKNOWN (-2), a NavSatFix's default
        return "no_fix"
    if not (math.isfinite(lat) and math.isfinite(lon)):
        return "non_finite"
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
        return "out_of_range"
    if stamp_ns < 0:
        return "negative_stamp"
    if covariance_type == COVARIANCE_TYPE_UNKNOWN:
        if not rules.accept_unknown_covariance:
            return "covariance_unknown"
    else:
        east, north = covariance[0], covariance[4]
        if not (math.isfinite(east) and math.isfinite(north)):
            return "non_finite"
        if math.sqrt(max(east, north, 0.0)) > rules.max_horizontal_std_m:
            return "covariance_too_large"
    x, y = datum.to_map(lat, lon)
    if not math.hypot(x, y) <= rules.max_distance_m:
        return "too_far"
    return Fix(stamp_ns, x, y)
