"""The placement rule against its oracle: pymunk 7 (Chipmunk 7) shape queries, exactly as
ENGINE-FIDELITY §3.5 gives the recipe, on every shared human placement and on a dense sample of
near-contact placements (flush, collinear and within 2 px of every object of every level)."""

from __future__ import annotations

import csv
import json
import random
from functools import cache
from pathlib import Path

import pytest

from handmade import make_level
from virtualtools import load_level
from virtualtools.world.simulate import check_many, describe

pymunk = pytest.importorskip("pymunk")
if int(pymunk.version.split(".")[0]) < 7:
    pytest.skip(f"the oracle is pymunk 7 (Chipmunk 7); found pymunk {pymunk.version}", allow_module_level=True)

pytestmark = [pytest.mark.fidelity, pytest.mark.slow]

RADIUS = 1e-6  # the query polygon's radius: touching within 1e-6 px is contact
PER_LEVEL = 15000  # near-contact placements sampled on each level


class Oracle:
    """A level's pymunk space, built from the engine's own bodies and shapes (body positions and
    shapes in body coordinates, so pymunk computes the same world vertices), plus its blocks."""

    def __init__(self, level):
        self.level = level
        self.space = pymunk.Space()
        self.shapes: list[list[tuple[float, float]]] = []  # world vertices, to sample placements near
        for b in describe(self.level):
            body = self.space.static_body
            if b["dynamic"]:
                body = pymunk.Body(1.0, 1.0)
                body.position = tuple(b["position"])
                self.space.add(body)
            px, py = b["position"] if b["dynamic"] else (0.0, 0.0)
            for s in b["shapes"]:
                if s["type"] == "poly":
                    v = s["verts"]
                    pts = [(v[i], v[i + 1]) for i in range(0, len(v), 2)]
                    self.space.add(pymunk.Poly(body, pts))
                    self.shapes.append([(x + px, y + py) for x, y in pts])
                elif s["type"] == "segment":
                    (ax, ay), (bx, by) = s["ends"]
                    self.space.add(pymunk.Segment(body, (ax, ay), (bx, by), s["radius"]))
                    self.shapes.append([(ax + px, ay + py), (bx + px, by + py)])
                else:
                    assert s["type"] == "circle", s["type"]
                    (cx, cy), r = s["center"], s["radius"]
                    self.space.add(pymunk.Circle(body, r, (cx, cy)))
                    cx, cy = cx + px, cy + py
                    self.shapes.append([(cx - r, cy), (cx + r, cy), (cx, cy - r), (cx, cy + r)])
        raw = json.loads(level.to_json())
        for block in (raw["world"].get("blocks") or {}).values():
            pts = [(float(x), float(y)) for x, y in block["vertices"]]
            self.space.add(pymunk.Poly(self.space.static_body, pts))
            self.shapes.append(pts)

    def legal(self, tool: str, x: float, y: float) -> bool:
        if not (0 < x < 600 and 0 < y < 600):
            return False
        for piece in self.level.tools[tool]:
            q = pymunk.Poly(None, [(px + x, py + y) for px, py in piece], radius=RADIUS)
            q.update(pymunk.Transform.identity())
            if self.space.shape_query(q):
                return False
        return True


@cache
def oracle(path: Path) -> Oracle:
    return Oracle(load_level(path))


def verdicts(level, actions, rule: str = "chipmunk7") -> list[bool]:
    """The engine's legality verdicts, through the public bulk check."""
    return [c.legal for c in check_many(level, actions, rule=rule)]


def mismatches(o: Oracle, actions, ours: list[bool]) -> list:
    return [(t, p, mine) for (t, p), mine in zip(actions, ours, strict=True) if mine != o.legal(t, *p)]


def near_contact(o: Oracle, n: int, seed: int) -> list[tuple[str, tuple[float, float]]]:
    """Placements within 2 px of an object: a tool's side flush against (or 1-2 px off) an
    object vertex's line with a tool vertex on the same line across (collinear edges), or a
    tool vertex on or near an object vertex; integer offsets, offsets at the 1e-6 px contact
    distance and uniform ones."""
    rng = random.Random(seed)
    tools = []
    for t, pieces in o.level.tools.items():
        vs = [tuple(v) for piece in pieces for v in piece]
        xs, ys = [v[0] for v in vs], [v[1] for v in vs]
        tools.append((t, vs, (min(xs), min(ys), max(xs), max(ys))))
    tiny = (0.0, 1e-6, -1e-6, 2e-6, -2e-6, 5e-7, -5e-7, 1e-9, -1e-9)

    def offset() -> float:
        k = rng.random()
        if k < 0.45:
            return float(rng.randint(-2, 2))
        if k < 0.8:
            return rng.choice(tiny) + rng.choice((0, 0, 1, -1, 2, -2))
        return rng.uniform(-2, 2)

    out: list[tuple[str, tuple[float, float]]] = []
    while len(out) < n:
        tool, tverts, (left, bottom, right, top) = rng.choice(tools)
        pts = rng.choice(o.shapes)
        ox, oy = rng.choice(pts)
        tx, ty = rng.choice(tverts)
        side = rng.randrange(5)
        if side == 0:  # the tool on top of the shape, a tool vertex above a shape vertex
            x, y = ox - tx, max(p[1] for p in pts) - bottom
        elif side == 1:  # below it
            x, y = ox - tx, min(p[1] for p in pts) - top
        elif side == 2:  # to its right, a tool vertex level with a shape vertex
            x, y = max(p[0] for p in pts) - left, oy - ty
        elif side == 3:  # to its left
            x, y = min(p[0] for p in pts) - right, oy - ty
        else:  # vertex on vertex
            x, y = ox - tx, oy - ty
        x, y = x + offset(), y + offset()
        if 0 < x < 600 and 0 < y < 600:  # the engine decides the others without geometry
            out.append((tool, (x, y)))
    return out


def test_every_human_placement_gets_pymunks_verdict(tool_games):
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = list(csv.DictReader(f))
    by_level: dict[str, list] = {}
    for r in rows:
        by_level.setdefault(r["level_json"], []).append(r)
    checked = 0
    for name, rs in sorted(by_level.items()):
        path = next((tool_games / "levels").glob(f"*/{name}.json"))
        o = oracle(path)
        actions = [(r["tool"], (float(r["x"]), float(r["y"]))) for r in rs]
        ours = verdicts(o.level, actions)
        assert mismatches(o, actions, ours) == [], name
        # The reference's own column: the authors' rule as the fidelity study ran it.
        assert ours == [r["eps_legal"] == "True" for r in rs], name
        checked += len(rs)
    assert checked == len(rows) == 6547


def test_near_contact_placements_get_pymunks_verdict(shared_levels):
    total = legal = artefacts = 0
    for i, path in enumerate(shared_levels):
        o = oracle(path)
        actions = near_contact(o, PER_LEVEL, seed=i)
        ours = verdicts(o.level, actions)
        assert mismatches(o, actions, ours) == [], path.name
        total += len(actions)
        legal += sum(ours)
        artefacts += sum(a != b for a, b in zip(ours, verdicts(o.level, actions, rule="exact"), strict=True))
    assert total == PER_LEVEL * len(shared_levels) == 315000
    assert legal > 0.1 * total  # the sample straddles contact rather than sitting inside objects
    # Placements where Chipmunk 7 and exact geometry disagree (collinear edges across a gap,
    # contacts at the 1e-6 px threshold) are in the sample, hundreds of them.
    assert artefacts > 200


def test_segments_slopes_and_dynamic_bodies_get_pymunks_verdict():
    # Shapes no shared level has: static and dynamic segments (capsules), a tilted static
    # polygon, a dynamic compound-free poly and ball, a block; near-contact placements on all.
    level = make_level(
        {
            "Rail": {"type": "Segment", "color": "black", "density": 0, "p1": [100, 200], "p2": [300, 260], "width": 6},
            "Bar": {"type": "Segment", "color": "red", "density": 1, "p1": [350, 400], "p2": [500, 400], "width": 4},
            "Ramp": {"type": "Poly", "color": "black", "density": 0, "vertices": [[380, 100], [520, 180], [540, 150]]},
            "Box": {
                "type": "Poly",
                "color": "blue",
                "density": 2,
                "vertices": [[150, 400], [150, 440], [190, 440], [190, 400]],
            },
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [250, 500], "radius": 12.5},
        },
        None,
        blocks={"NoGo": {"color": "gray", "vertices": [[40, 40], [40, 80], [80, 80], [80, 40]]}},
    )
    o = Oracle(level)
    actions = near_contact(o, 20000, seed=99)
    assert mismatches(o, actions, verdicts(level, actions)) == []
