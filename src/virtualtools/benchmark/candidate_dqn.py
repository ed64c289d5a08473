"""A PHYRE-style DQN row (``vtools baseline dqn``; needs the ``ml`` extra).

PHYRE's DQN baseline (Bakhtin et al., 2019) learns, from random actions on the training tasks
and their simulated outcomes, a network that scores (observation, action) pairs by the chance
that the action solves the task; on a test task it scores a fixed set of candidate actions and
tries them best first. This row does the same over the cache ranking's candidates
(:func:`baselines.candidates`, ``per_tool`` per tool slot, with their cached deterministic
outcomes), so every outcome it learns from is a real simulation and it is comparable with the
ranking and the SB3 row, which try the same candidates.

Input of one (level, candidate) pair: the level's object features and mask (the environments'
``objects``/``object_mask``, flattened, as the SB3 row sees them), the candidate's tool as a
``TOOL_PX`` x ``TOOL_PX`` silhouette in the game's tool box (so tools are matched by shape, not
only by slot), its slot one-hot, and its position / 600. Network: an MLP (``HIDDEN``, ReLU) to
one logit, trained with binary cross-entropy on success over the legal candidates of the fold's
training levels (positives weighted by negatives / positives, as PHYRE balances them), Adam,
``EPOCHS`` epochs of minibatches of ``BATCH``, seed ``seed + fold``, deterministic torch (one
thread). On each test level the candidates are tried by descending logit, illegal ones skipped
(not attempts), until one succeeds or ``max_attempts`` are made. No simulation is imagined.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .baselines import MAX_ATTEMPTS, PER_TOOL, candidates, chosen_folds, outcomes
from .sb3_agent import SB3Missing, level_observation
from .scoring import COLUMNS
from .setups import Setups

HIDDEN = (256, 256)
EPOCHS = 40
BATCH = 256
LEARNING_RATE = 1e-3
TOOL_PX = 12


def _torch() -> Any:
    try:
        import torch
    except ImportError as e:
        raise SB3Missing(f"the dqn baseline needs the ml extra (torch): {e}") from None
    return torch


def tool_silhouettes(level: Any, size: int = TOOL_PX) -> np.ndarray:
    """(3, size * size) float32: 1 where each tool (``tool_order``) covers its tool box."""
    from ..envs.raster import tool_images

    img = tool_images(level, size)
    return (img.min(axis=3) < 200).reshape(3, -1).astype(np.float32)


def pair_features(level: Any, slots: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """(K, D) float32: the input of each candidate (slot, position) on ``level``."""
    obs = level_observation(level)
    sil = tool_silhouettes(level)
    onehot = np.eye(3, dtype=np.float32)[slots]
    return np.concatenate(
        [np.repeat(obs[None], len(slots), axis=0), sil[slots], onehot, (pts / 600.0).astype(np.float32)], axis=1
    ).astype(np.float32)


def train(x: np.ndarray, y: np.ndarray, *, seed: int, epochs: int = EPOCHS) -> Any:
    """The scoring network trained on inputs ``x`` (N, D) and successes ``y`` (N,)."""
    torch = _torch()
    from ..agents.dqn import deterministic_torch

    with deterministic_torch():
        torch.manual_seed(seed)
        layers: list[Any] = []
        width = x.shape[1]
        for h in HIDDEN:
            layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
            width = h
        net = torch.nn.Sequential(*layers, torch.nn.Linear(width, 1))
        pos = max(float(y.sum()), 1.0)
        loss_fn = torch.nn.BCEWithLogitsLoss(pos_weight=torch.tensor([(len(y) - pos) / pos if pos < len(y) else 1.0]))
        opt = torch.optim.Adam(net.parameters(), lr=LEARNING_RATE)
        xt, yt = torch.from_numpy(x), torch.from_numpy(y.astype(np.float32))
        rng = np.random.default_rng(seed)
        for _ in range(epochs):
            order = rng.permutation(len(x))
            for i in range(0, len(x), BATCH):
                idx = torch.from_numpy(order[i : i + BATCH])
                opt.zero_grad()
                loss = loss_fn(net(xt[idx]).squeeze(1), yt[idx])
                loss.backward()
                opt.step()
        net.eval()
    return net


def scores(net: Any, x: np.ndarray) -> np.ndarray:
    """The network's logits for inputs ``x``."""
    torch = _torch()
    from ..agents.dqn import deterministic_torch

    with deterministic_torch(), torch.no_grad():
        return net(torch.from_numpy(x)).squeeze(1).numpy().astype(np.float64)


def dqn_log(
    setups: Setups,
    setup: str,
    *,
    per_tool: int = PER_TOOL,
    seed: int = 0,
    max_attempts: int = MAX_ATTEMPTS,
    people_levels: str | Path | None = None,
    executor: Any = None,
    progress: Callable[[str], None] | None = None,
    folds: Sequence[int] | None = None,
) -> pd.DataFrame:
    """The DQN row's attempt log on every fold of ``setup`` (``COLUMNS``): one network per
    fold, trained on the fold's training levels."""
    _torch()
    chosen = chosen_folds(setups, setup, folds)
    names: dict[str, None] = {}
    for f in chosen:
        names.update(dict.fromkeys(f.train + f.test))
    slots, pts = candidates(per_tool, seed)
    table = {}
    for name in names:
        level = setups.level(name, people_levels)
        table[name] = (level.tool_order, pair_features(level, slots, pts), outcomes(level, per_tool, seed, executor))
    rows = []
    for f in chosen:
        legal = [table[n][2]["legal"] for n in f.train]
        x = np.concatenate([table[n][1][ok] for n, ok in zip(f.train, legal, strict=True)])
        y = np.concatenate([table[n][2]["success"][ok] for n, ok in zip(f.train, legal, strict=True)])
        net = train(x, y, seed=seed + f.index)
        for name in f.test:
            tools, feats, o = table[name]
            attempt = 0
            for k in np.argsort(-scores(net, feats), kind="stable"):
                ok = bool(o["legal"][k])
                attempt += ok
                outcome = "illegal" if not ok else "success" if o["success"][k] else "failure"
                rows.append((setup, f.index, name, attempt if ok else 0, tools[int(slots[k])],
                             float(pts[k, 0]), float(pts[k, 1]), outcome, 0))  # fmt: skip
                if outcome == "success" or attempt >= max_attempts:
                    break
        if progress:
            progress(f"fold {f.index}: trained on {len(x)} legal candidates ({int(y.sum())} successes) and played")
    log = pd.DataFrame(rows, columns=list(COLUMNS))
    log.attrs["config"] = {"per_tool": per_tool, "max_attempts": max_attempts, "hidden": list(HIDDEN),
                           "epochs": EPOCHS, "batch": BATCH, "learning_rate": LEARNING_RATE, "tool_px": TOOL_PX,
                           "training_seed": "seed + fold"}  # fmt: skip
    log.attrs["notes"] = [f"note: dqn = a PHYRE-style success classifier over the {3 * per_tool} cache candidates"]
    return log
