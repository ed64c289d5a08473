"""Polygon checks the level validator needs, in the engine's conventions (y up, clockwise
polygons have positive signed area), and the container wall quads exactly as the JS core
builds them (``js/level.js``, ORIGINAL-SEMANTICS §3.3), so that they can be checked before
chipmunk-js asserts on them."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..portable import atan2
from .limits import MIN_AREA

Vec = tuple[float, float]


def signed_area(poly: Sequence[Vec]) -> float:
    """Area with the engine's convention: clockwise polygons (y up) are positive."""
    s = 0.0
    for i, (x0, y0) in enumerate(poly):
        x1, y1 = poly[(i + 1) % len(poly)]
        s += x0 * y1 - y0 * x1
    return -s / 2


def simple_convex_problem(poly: Sequence[Vec]) -> str | None:
    """Why ``poly`` is not a simple convex clockwise polygon (None when it is).

    Every turn must be clockwise or straight (chipmunk-js's own test), no edge may have zero
    length or double back, and the edges must wind around exactly once: a pentagram turns
    clockwise at every vertex but winds twice, and chipmunk-js would accept it."""
    n = len(poly)
    turning = 0.0
    crosses = []
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        ux, uy, vx, vy = bx - ax, by - ay, cx - bx, cy - by
        if ux == 0 and uy == 0:
            return f"vertices {i} and {(i + 1) % n} coincide"
        crosses.append(ux * vy - uy * vx)
        if crosses[-1] == 0 and ux * vx + uy * vy < 0:
            return f"doubles back at vertex {(i + 1) % n}"
    left = [(i + 1) % n for i, c in enumerate(crosses) if c > 0]
    if left and len(left) == sum(c != 0 for c in crosses):
        return "is counter-clockwise: list its vertices in the opposite order"
    if left:
        return (
            f"is not convex: it turns the other way at vertex {left[0]}; split it into convex polygons "
            "(a Compound object takes a list of them)"
        )
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        ux, uy, vx, vy = bx - ax, by - ay, cx - bx, cy - by
        turning += atan2(ux * vy - uy * vx, ux * vx + uy * vy)
    if signed_area(poly) < MIN_AREA:
        return f"has no area (less than {MIN_AREA:g} px², limits.MIN_AREA)"
    if abs(turning + 2 * math.pi) > 1e-6:
        return f"winds around {abs(turning) / (2 * math.pi):.0f} times (self-intersecting)"
    return None


def container_walls(points: Sequence[Vec], r: float) -> list[list[Vec]]:
    """The wall quads of a Container (a port of ``containerWalls`` in js/level.js)."""
    n = len(points)

    def sign(v: float) -> float:
        return 1.0 if v > 0 else -1.0 if v < 0 else 0.0

    off: list[Vec] = []
    for i in range(n):
        if i in (0, n - 1):
            a, b = (points[0], points[1]) if i == 0 else (points[n - 2], points[n - 1])
            dx, dy = b[0] - a[0], b[1] - a[1]
            off.append((sign(-dy) * r, 0.0) if abs(dy) >= abs(dx) else (0.0, sign(dx) * r))
        else:
            p, q, s = points[i - 1], points[i], points[i + 1]
            # as js/level.js computes them (not hypot), so that the signs below agree with it
            l1 = math.sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1])) or 1.0
            l2 = math.sqrt((s[0] - q[0]) * (s[0] - q[0]) + (s[1] - q[1]) * (s[1] - q[1])) or 1.0
            nx = -(q[1] - p[1]) / l1 - (s[1] - q[1]) / l2
            ny = (q[0] - p[0]) / l1 + (s[0] - q[0]) / l2
            off.append((sign(nx) * r, sign(ny) * r))
    quads = []
    for i in range(n - 1):
        (ax, ay), (bx, by) = points[i], points[i + 1]
        (oax, oay), (obx, oby) = off[i], off[i + 1]
        quad = [(ax - oax, ay - oay), (ax + oax, ay + oay), (bx + obx, by + oby), (bx - obx, by - oby)]
        if signed_area(quad) < 0:
            quad.reverse()
        quads.append(quad)
    return quads
