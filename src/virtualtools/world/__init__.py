"""The game world: levels, the JS core and its bridge, simulation."""

from .executors import ProcessPool, RayExecutor, Serial, resolve_executor
from .level import PLACED, GoalCondition, Level, World, load_level, save_level
from .noise import NoiseModel
from .objects import Ball, Block, Compound, Container, Goal, Poly, Segment, WorldObject
from .outcome import IllegalReason, Legality, Outcome, Path
from .reward import baseline_distance, reward
from .simulate import (
    check_many,
    check_placement,
    check_positions,
    is_legal,
    simulate,
    simulate_many,
    simulate_no_action,
)

__all__ = [
    "Ball",
    "Block",
    "Compound",
    "Container",
    "Goal",
    "GoalCondition",
    "IllegalReason",
    "Legality",
    "Level",
    "NoiseModel",
    "Outcome",
    "PLACED",
    "Path",
    "Poly",
    "ProcessPool",
    "RayExecutor",
    "Serial",
    "Segment",
    "World",
    "WorldObject",
    "baseline_distance",
    "reward",
    "check_many",
    "check_placement",
    "check_positions",
    "resolve_executor",
    "is_legal",
    "load_level",
    "save_level",
    "simulate",
    "simulate_many",
    "simulate_no_action",
]
