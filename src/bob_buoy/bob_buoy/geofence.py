"""A geofence: a simple polygon in the map frame (metres), from latitude/longitude vertices.

Simple means: at least 3 vertices, no two consecutive ones equal, a non-zero area, and no two edges
meeting anywhere but at the vertex they share (no self-intersection, no touching). Inside or outside
and the distance to the border are what the safety gate needs.
"""

import math
from collections.abc import Sequence

from bob_buoy.geodesy import Datum, check_latitude, check_longitude
from bob_interfaces.validation import ParameterError

Point = tuple[float, float]
SIMPLE = "a simple polygon of at least 3 [lat, lon] vertices (degrees): no repeated vertex, edges that do not cross or touch, a non-zero area"  # noqa: E501


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _on_segment(p: Point, a: Point, b: Point) -> bool:
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def segments_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether the closed segments ab and cd have a point in common."""
    d1, d2, d3, d4 = _cross(c, d, a), _cross(c, d, b), _cross(a, b, c), _cross(a, b, d)
    if ((d1 > 0) != (d2 > 0)) and d1 and d2 and ((d3 > 0) != (d4 > 0)) and d3 and d4:
        return True
    return any(
        side == 0 and _on_segment(p, s, t)
        for side, p, s, t in ((d1, a, c, d), (d2, b, c, d), (d3, c, a, b), (d4, d, a, b))
    )


def simple_polygon_problem(vertices: Sequence[Point]) -> str | None:
    """Why `vertices` (in order, the last joined to the first) are not a simple polygon, or None."""
    n = len(vertices)
    if n < 3:
        return f"{n} vertices"
    if any(vertices[i] == vertices[(i + 1) % n] for i in range(n)):
        return "a vertex repeated"
    if abs(signed_area(vertices)) == 0.0:
        return "no area"
    for i in range(n):  # edges i-1 and i share vertex i: they may not run back along each other
        a, v, b = vertices[i - 1], vertices[i], vertices[(i + 1) % n]
        if _cross(v, a, b) == 0 and (a[0] - v[0]) * (b[0] - v[0]) + (a[1] - v[1]) * (b[1] - v[1]) > 0:
            return f"edges {(i - 1) % n} and {i} overlap"
    for i in range(n):  # edge i runs from vertex i to vertex i+1
        for j in range(i + 2, n - (i == 0)):
            if segments_meet(vertices[i], vertices[(i + 1) % n], vertices[j], vertices[(j + 1) % n]):
                return f"edges {i} and {j} cross"
    return None


def signed_area(vertices: Sequence[Point]) -> float:
    n = len(vertices)
    return 0.5 * sum(vertices[i][0] * vertices[(i + 1) % n][1] - vertices[(i + 1) % n][0] * vertices[i][1]
                     for i in range(n))  # fmt: skip


def nearest_on_segment(p: Point, a: Point, b: Point) -> Point:
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)
    t = min(1.0, max(0.0, t))
    return a[0] + t * dx, a[1] + t * dy


class Geofence:
    """A simple polygon in map metres."""

    def __init__(self, vertices: Sequence[Point]) -> None:
        if problem := simple_polygon_problem(vertices):
            raise ValueError(problem)
        self.vertices = [(float(x), float(y)) for x, y in vertices]

    @classmethod
    def from_geodetic(cls, name: str, flat: Sequence[float], datum: Datum) -> "Geofence":
        """A geofence from [lat0, lon0, lat1, lon1, ...] in degrees; ParameterError naming `name` otherwise."""
        if len(flat) % 2:
            raise ParameterError(name, list(flat), SIMPLE + " given as a flat list lat0, lon0, lat1, lon1, ...")
        pairs = [(flat[i], flat[i + 1]) for i in range(0, len(flat), 2)]
        for lat, lon in pairs:
            check_latitude(name, lat)
            check_longitude(name, lon)
        try:
            return cls([datum.to_map(lat, lon) for lat, lon in pairs])
        except ValueError as error:
            raise ParameterError(name, [list(p) for p in pairs], f"{SIMPLE} (this one: {error})") from error

    def contains(self, p: Point) -> bool:
        """Whether `p` is inside or on the border (even-odd rule)."""
        inside, n = False, len(self.vertices)
        for i in range(n):
            a, b = self.vertices[i], self.vertices[(i + 1) % n]
            if (a[1] > p[1]) != (b[1] > p[1]):
                x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                if p[0] < x:
                    inside = not inside
        return inside or self.distance_to_border(p) == 0.0

    def nearest_border_point(self, p: Point) -> Point:
        n = len(self.vertices)
        points = (nearest_on_segment(p, self.vertices[i], self.vertices[(i + 1) % n]) for i in range(n))
        return min(points, key=lambda q: math.hypot(q[0] - p[0], q[1] - p[1]))

    def distance_to_border(self, p: Point) -> float:
        q = self.nearest_border_point(p)
        return math.hypot(q[0] - p[0], q[1] - p[1])

    def depth(self, p: Point) -> float:
        """Distance inside the fence (negative outside): how far `p` is within the border."""
        distance = self.distance_to_border(p)
        return distance if self.contains(p) else -distance
