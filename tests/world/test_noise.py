"""The noise model: seeded, exact when off, and with the configured spread (emcee-style
statistical checks with fixed seeds and stated tolerances)."""

from __future__ import annotations

import numpy as np
import pytest

from handmade import cup, make_level
from virtualtools import NoiseModel, PlacementError, simulate
from virtualtools import simulate_many as simulate_many_
from virtualtools.world import simulate_no_action


def simulate_many(*args, **kw):
    """The batch API with every body's final pose returned (these tests compare them)."""
    return simulate_many_(*args, final_state=True, **kw)


G = 200.0


def drop_level(ball_e: float, floor_e: float, friction: float = 0.5):
    floor = {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "elasticity": floor_e,
        "friction": friction,
        "vertices": [[0, 0], [0, 100], [600, 100], [600, 0]],
    }
    ball = {
        "type": "Ball",
        "color": "red",
        "density": 1,
        "elasticity": ball_e,
        "friction": friction,
        "position": [300, 410],
        "radius": 10,
    }
    return make_level({"Floor": floor, "Ball": ball}, None)


def first_bounce(level, noise, seeds):
    """Apex height and horizontal speed after the first bounce, from the sampled paths."""
    outs = simulate_many(
        level, [("obj1", (50, 550))] * len(seeds), noise, seeds, path=True, max_time=3.0, stop_early=False
    )
    apex, vx = [], []
    for o in outs:
        p = o.path.positions("Ball")
        y = p[:, 1]
        hit = int(np.argmax(np.diff(y) > 0))  # first sample after which the ball rises
        rise = y[hit:]
        top = hit + int(np.argmax(rise[: max(2, int(np.argmin(np.diff(rise) > 0)) + 2)]))
        apex.append(y[top] - 110)
        vx.append((p[hit + 3, 0] - p[hit + 1, 0]) / (2 * 0.11))  # 11 sub-steps of 10 ms per sample
    return np.array(apex), np.array(vx)


def test_noise_off_is_exactly_the_deterministic_engine():
    level = make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )
    plain = simulate(level, "obj1", (290, 330), path=False)
    noisy = simulate_many(level, [("obj1", (290, 330))], NoiseModel(), seeds=[5])[0]
    assert (noisy.success, noisy.time, noisy.min_distance, noisy.final_state) == (
        plain.success,
        plain.time,
        plain.min_distance,
        plain.final_state,
    )


def test_same_seed_same_result_different_seed_different_result():
    level = drop_level(1.0, 0.5)
    noise = NoiseModel.paper()
    a = simulate_many(level, [("obj1", (50, 550))] * 6, noise, seeds=[1, 2, 3, 4, 5, 6], max_time=3, stop_early=False)
    b = simulate_many(level, [("obj1", (50, 550))] * 6, noise, seeds=[1, 2, 3, 4, 5, 6], max_time=3, stop_early=False)
    assert [o.final_state for o in a] == [o.final_state for o in b]
    assert len({o.final_state["Ball"] for o in a}) == 6
    # An int seed expands to per-simulation seeds reproducibly.
    c = simulate_many(level, [("obj1", (50, 550))] * 3, noise, seeds=11, max_time=3)
    d = simulate_many(level, [("obj1", (50, 550))] * 3, noise, seeds=11, max_time=3)
    assert [o.final_state for o in c] == [o.final_state for o in d]


def test_elasticity_noise_spreads_bounce_heights_as_configured():
    # Restitution of the pair is 1 * 0.5 = 0.5; after the bounce e' ~ N(0.5, 0.2) truncated at
    # 0, and the apex height is e'^2 times the drop height.
    level = drop_level(1.0, 0.5)
    base, _ = first_bounce(level, None, [0])
    apex, _ = first_bounce(level, NoiseModel(collision_elasticity=0.2), list(range(400)))
    drop = 410 - 110
    e_base = np.sqrt(base[0] / drop)
    e = np.sqrt(np.clip(apex, 0, None) / drop)
    assert e_base == pytest.approx(0.5, abs=0.03)
    assert e.mean() == pytest.approx(e_base, abs=0.03)
    assert e.std() == pytest.approx(0.2, rel=0.15)


def test_direction_noise_rotates_the_contact_normal_as_configured():
    # Frictionless, perfectly elastic drop of a disc (I = m R^2 / 2) whose contact normal is
    # turned by phi: the impulse along the turned normal also spins the ball, and rigid-body
    # algebra gives vx / V = sin(2 phi) / (1 + 2 sin(phi)^2) for impact speed V. So the
    # measured vx / V must follow that map of phi ~ N(0, 0.2).
    level = drop_level(1.0, 1.0, friction=0.0)
    _, vx = first_bounce(level, NoiseModel(collision_direction=0.2), list(range(400)))
    ratio = vx / np.sqrt(2 * G * 300)
    phi = np.random.default_rng(0).normal(0, 0.2, 200_000)
    expected = np.sin(2 * phi) / (1 + 2 * np.sin(phi) ** 2)
    assert abs(ratio.mean()) < 0.03
    assert ratio.std() == pytest.approx(expected.std(), rel=0.1)
    assert np.quantile(np.abs(ratio), 0.9) == pytest.approx(np.quantile(np.abs(expected), 0.9), rel=0.1)
    _, vx0 = first_bounce(level, None, [0])
    assert abs(vx0[0]) < 1e-9


def test_other_noise_sources_change_outcomes_and_stay_seeded():
    level = make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
            "Shelf": {
                "type": "Poly",
                "color": "black",
                "density": 0,
                "vertices": [[250, 250], [250, 270], [350, 270], [350, 250]],
            },
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )
    full = NoiseModel(
        position_static=5,
        position_moving=5,
        gravity=0.2,
        object_density=0.1,
        object_friction=0.1,
        object_elasticity=0.1,
    )
    runs = simulate_many(level, [("obj1", (200, 400))] * 8, full, seeds=3, stop_early=False)
    again = simulate_many(level, [("obj1", (200, 400))] * 8, full, seeds=3, stop_early=False)
    assert [o.final_state for o in runs] == [o.final_state for o in again]
    assert len({o.final_state["Ball"] for o in runs}) == 8
    # Gravity noise alone: a free fall is scaled by the drawn factor, N(1, 0.2) truncated at 0.
    free = make_level(
        {"Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 500], "radius": 10}}, None
    )
    outs = simulate_many(
        free, [("obj1", (50, 550))] * 300, NoiseModel(gravity=0.2), seeds=9, path=True, max_time=0.5, stop_early=False
    )
    drop = np.array([500 - o.path.positions("Ball")[3, 1] for o in outs])
    k = drop / (500 - simulate_no_action(free, max_time=0.5, path=True, stop_early=False).path.positions("Ball")[3, 1])
    assert k.mean() == pytest.approx(1.0, abs=0.04) and k.std() == pytest.approx(0.2, rel=0.15)


def test_noise_parameters_are_validated():
    with pytest.raises(PlacementError, match="collision_direction"):
        NoiseModel(collision_direction=-1)
    with pytest.raises(PlacementError, match="seeds"):
        simulate_many(drop_level(1, 1), [("obj1", (50, 550))] * 2, NoiseModel.paper(), seeds=[1])


def test_position_noise_moves_objects_but_keeps_their_contacts():
    # A box resting on a table and a ball in free air: moving noise shifts both by N(0, 5^2)
    # px, but the box must still touch the table (within 0.5 px) and the ball touch nothing.
    table = {"type": "Poly", "color": "black", "density": 0, "vertices": [[100, 0], [100, 200], [500, 200], [500, 0]]}
    box = {"type": "Poly", "color": "blue", "density": 1, "vertices": [[280, 200], [280, 240], [320, 240], [320, 200]]}
    ball = {"type": "Ball", "color": "red", "density": 1, "position": [300, 450], "radius": 10}
    level = make_level({"Table": table, "Box": box, "Ball": ball}, None)
    outs = simulate_many(
        level, [("obj1", (50, 550))] * 200, NoiseModel(position_moving=5), seeds=1, path=True, max_time=0.1
    )
    start = np.array([[o.path.states[n][0] for n in ("Box", "Ball")] for o in outs])  # initial poses after noise
    box_x, box_y = start[:, 0, 0], start[:, 0, 1]
    assert box_x.std() == pytest.approx(5, rel=0.2)
    assert np.all(np.abs(box_y - 220) <= 0.5)  # still resting on the table
    assert start[:, 1, 0].std() == pytest.approx(5, rel=0.2) and start[:, 1, 1].std() == pytest.approx(5, rel=0.2)
