"""Registered ids (done by ``import virtualtools.envs``).

* ``VirtualTools/<Level>-Place-v0`` and ``VirtualTools/<Level>-Attempts-v0`` for every bundled level;
* ``VirtualTools/Gen-<Template>-Attempts-v1`` for every generator template: ``reset(seed=k)``
  plays instance k (the setups' ``<Template>_k``), ``num_levels`` and ``start_level`` restrict
  the instances as Procgen's do;
* ``VirtualTools/Paper-<Level>-Attempts-v0`` and ``VirtualTools/Paper-<Level>-Place-v0`` for each
  of the paper's 20 levels with people's data, read from the published levels folder
  (``levels_dir="../shared/tool-games/levels"``) and checked against the setups manifest;
* ``VirtualTools/Fold-v0``: the levels of one split of one fold of a benchmark setup
  (``setup=``, ``fold=``, ``split="train" | "test"``, ``levels_dir=``), one per episode;
* ``VirtualTools/Level-v0``: a user's level file, ``gymnasium.make("VirtualTools/Level-v0",
  level_path="my.json", mode="attempts" | "place")``.

``gymnasium.make_vec`` of a bundled Place id gives the native batched :class:`ToolsPlacementVecEnv`
unless ``vectorization_mode`` says "sync" or "async".

Versioning rule: an id's ``-vN`` is bumped whenever what an agent sees or how it is scored
changes for that id -- its level file (or a template's version), a game or environment rule
(legality, success, reward, observation layout, attempt limits), which level a seeded reset
plays, or an evaluation split it belongs to. Results reported against ``-v0`` stay comparable
only with ``-v0``. ``VERSIONS`` holds the current version per id stem; bump it there.

The Paper and Fold ids are built by :mod:`virtualtools.benchmark.fold_env` (it needs the setups
manifest), named here by a string entry point so that importing this module does not import
the benchmark.
"""

from __future__ import annotations

import gymnasium as gym

from . import levels

NAMESPACE = "VirtualTools"
# Current version per id stem ("<Level>-Place", "Gen-<Template>-Attempts", "Level"); absent means 0.
VERSIONS: dict[str, int] = {
    # v1: reset(seed=k) plays instance k (the setups' <Template>_k) instead of a seed drawn from k;
    # num_levels and start_level.
    **{f"Gen-{t}-Attempts": 1 for t in levels.template_names()},
}
# The paper's 20 levels with people's data: the setups manifest's ``people_levels`` names (a test
# checks them against the manifest; reading it here would cost every ``import virtualtools.envs``).
PAPER_LEVELS = (
    "Basic",
    "Bridge",
    "Catapult",
    "Chaining",
    "Falling_A",
    "Falling_B",
    "Gap",
    "Launch_A",
    "Launch_B",
    "Prevention_A",
    "Prevention_B",
    "SeeSaw",
    "Shafts_A",
    "Shafts_B",
    "Table_A",
    "Table_B",
    "Towers_A",
    "Towers_B",
    "Unbox",
    "Unsupport",
)
ENTRY = "virtualtools.envs.core"
VECTOR = "virtualtools.envs.vector:ToolsPlacementVecEnv"
BENCHMARK = "virtualtools.benchmark.fold_env"


def env_id(stem: str) -> str:
    """The full id of an id stem, with its current version: ``env_id("Ledge-Place")`` is
    ``"VirtualTools/Ledge-Place-v0"``."""
    return f"{NAMESPACE}/{stem}-v{VERSIONS.get(stem, 0)}"


def level_ids(mode: str = "both") -> list[str]:
    """The ids of the bundled levels: ``mode`` "place", "attempts" or "both"."""
    kinds = {"place": ["Place"], "attempts": ["Attempts"], "both": ["Place", "Attempts"]}[mode]
    return [env_id(f"{name}-{k}") for name in levels.suite_names() for k in kinds]


def generator_ids() -> list[str]:
    """The ids of the generator templates."""
    return [env_id(f"Gen-{t}-Attempts") for t in levels.template_names()]


def paper_ids(mode: str = "both") -> list[str]:
    """The ids of the paper's levels with people's data (they need ``levels_dir=``): ``mode``
    "place", "attempts" or "both"."""
    kinds = {"place": ["Place"], "attempts": ["Attempts"], "both": ["Place", "Attempts"]}[mode]
    return [env_id(f"Paper-{name}-{k}") for name in PAPER_LEVELS for k in kinds]


def all_ids() -> list[str]:
    """Every id this package registers."""
    return level_ids() + generator_ids() + paper_ids() + [env_id("Fold"), env_id("Level")]


def register_envs() -> None:
    """Register every id (again harmlessly: an id already registered is left as it is)."""
    registry = gym.envs.registration.registry
    specs: list[tuple[str, str, dict, str | None]] = []
    for name in levels.suite_names():
        # make_vec(id, num_envs) of a Place id defaults to the native batched env.
        specs.append((env_id(f"{name}-Place"), f"{ENTRY}:ToolsPlacementEnv", {"level": name}, VECTOR))
        specs.append((env_id(f"{name}-Attempts"), f"{ENTRY}:ToolsAttemptsEnv", {"level": name}, None))
    for t in levels.template_names():
        specs.append((env_id(f"Gen-{t}-Attempts"), f"{ENTRY}:ToolsAttemptsEnv", {"template": t}, None))
    for name in PAPER_LEVELS:
        for mode in ("Place", "Attempts"):
            kwargs = {"level": name, "mode": mode.lower()}
            specs.append((env_id(f"Paper-{name}-{mode}"), f"{BENCHMARK}:make_paper_env", kwargs, None))
    specs.append((env_id("Fold"), f"{BENCHMARK}:FoldEnv", {}, None))
    specs.append((env_id("Level"), f"{ENTRY}:make_level_env", {}, None))
    for env_name, entry, kwargs, vector in specs:
        if env_name not in registry:
            gym.register(id=env_name, entry_point=entry, kwargs=kwargs, vector_entry_point=vector)
