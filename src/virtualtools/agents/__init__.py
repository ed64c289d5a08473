"""Agents that play levels: SSUP and its ablations (ssup.py), guessing (guessing.py), on the
interface of base.py."""

from .base import MAX_ATTEMPTS, Agent, AgentError, Attempt, Environment, play, run_seed
from .policy import MixturePolicy
from .prior import ObjectPrior, UniformPrior
from .ssup import SSUP, VARIANTS, SSUPConfig, run_ssup, variant

__all__ = [
    "MAX_ATTEMPTS",
    "SSUP",
    "VARIANTS",
    "Agent",
    "AgentError",
    "Attempt",
    "Environment",
    "MixturePolicy",
    "ObjectPrior",
    "SSUPConfig",
    "UniformPrior",
    "play",
    "run_seed",
    "run_ssup",
    "variant",
]
