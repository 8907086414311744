"""Latitude/longitude <-> the agent's `map` frame: east/north metres on the plane tangent to the WGS84
ellipsoid at a datum (a local ENU frame at zero height), by pymap3d.

pymap3d is used rather than pyproj: pure Python (no PROJ library to ship), maintained, and its
geodetic <-> ENU conversion goes through ECEF exactly (no flat-earth approximation), so a round trip is
exact to well below a millimetre at any distance a buoy travels.
"""

import math
from dataclasses import dataclass

import pymap3d

from bob_interfaces.params import check_fields, param
from bob_interfaces.validation import ParameterError

ELLIPSOID = pymap3d.Ellipsoid.from_name("wgs84")


@dataclass(frozen=True)
class Datum:
    """The map frame's origin: x east and y north of it, in metres, at zero height."""

    datum_lat: float = param(0.0, "latitude of the map frame's origin (WGS84; not within 1 degree of a pole, "
                             "which has no east)", unit="degrees", low=-89.0, high=89.0)  # fmt: skip
    datum_lon: float = param(0.0, "longitude of the map frame's origin (WGS84)", unit="degrees", low=-180.0,
                             high=180.0)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)

    def to_map(self, lat: float, lon: float) -> tuple[float, float]:
        """(east, north) in metres of a point at zero height."""
        east, north, _ = pymap3d.geodetic2enu(lat, lon, 0.0, self.datum_lat, self.datum_lon, 0.0, ELLIPSOID)
        return float(east), float(north)

    def to_geodetic(self, east: float, north: float) -> tuple[float, float]:
        """(lat, lon) in degrees of the point `east`, `north` metres from the datum on the ellipsoid's
        surface (the inverse of `to_map` for points at zero height; the tangent plane's up offset at that
        east/north is taken into account)."""
        up = self._surface_up(east, north)
        lat, lon, _ = pymap3d.enu2geodetic(east, north, up, self.datum_lat, self.datum_lon, 0.0, ELLIPSOID)
        return float(lat), float(lon)

    def _surface_up(self, east: float, north: float) -> float:
        """The up coordinate of the ellipsoid's surface below (east, north): a few Newton steps."""
        up = 0.0
        for _ in range(4):
            _, _, height = pymap3d.enu2geodetic(east, north, up, self.datum_lat, self.datum_lon, 0.0, ELLIPSOID)
            up -= float(height)
        return up


def check_latitude(name: str, value: float) -> float:
    if not (math.isfinite(value) and -90.0 <= value <= 90.0):
        raise ParameterError(name, value, "a latitude in degrees, -90 to 90")
    return value


def check_longitude(name: str, value: float) -> float:
    if not (math.isfinite(value) and -180.0 <= value <= 180.0):
        raise ParameterError(name, value, "a longitude in degrees, -180 to 180")
    return value
