"""DQN + Updating (paper §3.2, §5.2, S3): a Q network over pixels trained offline on generated
levels (dqn_train.py), used at test time as a prior that policy-gradient updates online.

Needs PyTorch (the ``ml`` extra); ``import virtualtools`` never imports this module.

The network is S3.1's: a screen network (4 convolutions, 32/64/32/16 channels, kernels
8/4/3/2, as the Atari DQN) on the 90 x 90 scene, a tool network (4 convolutions, 12/24/12/3
channels, kernels 3/4/3/2) run on each 30 x 30 tool image with shared weights, the features
fused by concatenation, then a tool head (3 values) and a position head (20 x 20 = 400 values),
each a 2-layer MLP with 100 hidden units. Images are the environments' rasters
(``envs.raster``). Where this implementation chooses what S3 leaves open:

1. Strides: the screen network's are the Atari DQN's (4, 2, 1, 1; 90 -> 21 -> 9 -> 7 -> 6); the
   tool network's are 1, 2, 1, 1 (30 -> 28 -> 13 -> 11 -> 10). ReLU after every layer but the last.
2. The grid's cells are 30 x 30 px; cell c = iy * 20 + ix is placed at its centre,
   ((ix + 0.5) * 30, (iy + 0.5) * 30), y up.
3. Illegal placements are never chosen: the greedy action takes the best tool that has a legal
   cell, then its best legal cell; the policy samples over legal cells only.
4. A level is one instance with one placement (a contextual bandit, the paper's footnote 3),
   so a Q value is the expected reward of its part of the action: the tool head and the
   position head each regress to the observed reward (no bootstrapped target, no target net).
5. "+ Updating": the policy is softmax(Q_tool / T) over tools and softmax(Q_pos / T) over the
   chosen tool's legal cells; after each placement, one REINFORCE step (-r log pi(a)) with plain
   SGD of step ``learning_rate`` on a copy of the network. The step is not given (0.01 here).
6. Read from the published runs (``altmod_dqn.csv``, 250 runs per level), since S3 does not say:
   a. The placement just tried is never drawn next: 0 of the 36,076 later placements repeat it,
      while 43 % repeat one tried earlier [``exclude_last``]. The tool and cell are drawn jointly
      from the policy with that one action removed. Without the rule, -r log pi with a near
      miss's positive reward makes the failure likelier and the run retries it: 53 % of our later
      placements did, and the row scored worse than guessing (results/paper/README.md).
   b. T = 0.3: the published first placements are spread thin (the commonest first placement of a
      level is 6 % of its runs, averaged over the levels); with our network T = 0.3 gives 7 %,
      T = 0.1 gives 37 %.
"""

from __future__ import annotations

import copy
import hashlib
import math
import numbers
from dataclasses import asdict, dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from .. import portable
from ..world import Level, check_many
from .base import AgentError, Environment

try:
    import torch
    from torch import nn
except ImportError as e:  # the ml extra is optional
    raise AgentError(
        "the DQN needs PyTorch, which is not installed: install the ml extra (pip install -e '.[ml]')"
    ) from e

GRID = 20  # S3.1: the 20 x 20 discretisation of positions
N_TOOLS = 3
SCREEN, TOOL_PX = 90, 30  # S3.1 image sizes
BUNDLED = Path(__file__).resolve().parent / "data" / "dqn-brief.pt"


class deterministic_torch:
    """One thread and ``torch.use_deterministic_algorithms(True)`` for the block, as before
    after it: a reduction's order, hence a run or a training, then depends only on the seed on
    a given machine (and torch build). Across machines it may not: torch picks its CPU kernels
    by the CPU's vector width (docs/agents.md, "Portable runs")."""

    def __enter__(self) -> None:
        self._threads = torch.get_num_threads()
        self._det = torch.are_deterministic_algorithms_enabled()
        torch.set_num_threads(1)
        torch.use_deterministic_algorithms(True)

    def __exit__(self, *exc: object) -> None:
        torch.use_deterministic_algorithms(self._det)
        torch.set_num_threads(self._threads)


class QNet(nn.Module):
    """S3.1's architecture: screen and tool networks, fused, then tool and position heads."""

    def __init__(self, grid: int = GRID, hidden: int = 100):
        super().__init__()
        self.grid = grid
        self.screen = nn.Sequential(
            nn.Conv2d(3, 32, 8, stride=4),
            nn.ReLU(),
            nn.Conv2d(32, 64, 4, stride=2),
            nn.ReLU(),
            nn.Conv2d(64, 32, 3, stride=1),
            nn.ReLU(),
            nn.Conv2d(32, 16, 2, stride=1),
            nn.ReLU(),
            nn.Flatten(),
        )
        self.tool = nn.Sequential(
            nn.Conv2d(3, 12, 3, stride=1),
            nn.ReLU(),
            nn.Conv2d(12, 24, 4, stride=2),
            nn.ReLU(),
            nn.Conv2d(24, 12, 3, stride=1),
            nn.ReLU(),
            nn.Conv2d(12, 3, 2, stride=1),
            nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            fused = self.screen(torch.zeros(1, 3, SCREEN, SCREEN)).shape[1]
            fused += N_TOOLS * self.tool(torch.zeros(1, 3, TOOL_PX, TOOL_PX)).shape[1]
        self.fused = fused
        self.tool_head = nn.Sequential(nn.Linear(fused, hidden), nn.ReLU(), nn.Linear(hidden, N_TOOLS))
        self.pos_head = nn.Sequential(nn.Linear(fused, hidden), nn.ReLU(), nn.Linear(hidden, grid * grid))

    def forward(self, screen: torch.Tensor, tools: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``screen`` (B, 3, 90, 90) and ``tools`` (B, 3, 3, 30, 30), floats in [0, 1] ->
        (Q of each tool (B, 3), Q of each cell (B, 400))."""
        b = screen.shape[0]
        s = self.screen(screen)
        t = self.tool(tools.reshape(b * N_TOOLS, *tools.shape[2:])).reshape(b, -1)
        h = torch.cat([s, t], dim=1)
        return self.tool_head(h), self.pos_head(h)


# ----- levels as the network sees them ------------------------------------------------------
def cell_positions(level: Level, grid: int = GRID) -> np.ndarray:
    """(grid * grid, 2): the world position of each cell's centre (note 2)."""
    w, h = level.world.dims
    iy, ix = np.divmod(np.arange(grid * grid), grid)
    return np.column_stack([(ix + 0.5) * w / grid, (iy + 0.5) * h / grid])


@dataclass(frozen=True)
class LevelInput:
    """What the network and the action rule need of a level, computed once."""

    level: Level
    screen: np.ndarray  # (3, 90, 90) uint8
    tools: np.ndarray  # (3, 3, 30, 30) uint8
    legal: np.ndarray  # (3, grid * grid) bool
    cells: np.ndarray  # (grid * grid, 2)

    def tensors(self) -> tuple[torch.Tensor, torch.Tensor]:
        return to_tensors([self])

    def action(self, tool: int, cell: int) -> tuple[str, tuple[float, float]]:
        x, y = self.cells[cell]
        return self.level.tool_order[tool], (float(x), float(y))


def level_input(level: Level, grid: int = GRID) -> LevelInput:
    """The level's images (envs.raster), its grid and which cells each tool may take."""
    from ..envs.raster import scene_image, tool_images

    if len(level.tool_order) != N_TOOLS:
        raise AgentError(f"level {level.name!r} has {len(level.tool_order)} tools; the DQN's tool head has 3")
    cells = cell_positions(level, grid)
    acts = [(t, (float(x), float(y))) for t in level.tool_order for x, y in cells]
    legal = np.array([c.legal for c in check_many(level, acts)]).reshape(N_TOOLS, len(cells))
    screen = scene_image(level, SCREEN).transpose(2, 0, 1)
    tools = tool_images(level, TOOL_PX).transpose(0, 3, 1, 2)
    return LevelInput(level, np.ascontiguousarray(screen), np.ascontiguousarray(tools), legal, cells)


@lru_cache(maxsize=64)
def _cached_input(level: Level) -> LevelInput:
    return level_input(level)


def to_tensors(items: list[LevelInput]) -> tuple[torch.Tensor, torch.Tensor]:
    """A batch of levels as float tensors in [0, 1]."""
    s = torch.from_numpy(np.stack([i.screen for i in items])).float() / 255.0
    t = torch.from_numpy(np.stack([i.tools for i in items])).float() / 255.0
    return s, t


def greedy(q_tool: np.ndarray, q_pos: np.ndarray, legal: np.ndarray) -> tuple[int, int]:
    """The best tool that has a legal cell, then its best legal cell (note 3)."""
    for t in np.argsort(-q_tool, kind="stable"):
        if legal[t].any():
            return int(t), int(np.argmax(np.where(legal[t], q_pos, -np.inf)))
    raise AgentError("no tool has a legal cell on the grid")


def random_action(legal: np.ndarray, rng: np.random.Generator) -> tuple[int, int]:
    """A uniform tool among those with a legal cell, then a uniform legal cell."""
    ok = np.flatnonzero(legal.any(axis=1))
    if not len(ok):
        raise AgentError("no tool has a legal cell on the grid")
    t = int(rng.choice(ok))
    return t, int(rng.choice(np.flatnonzero(legal[t])))


# ----- checkpoints --------------------------------------------------------------------------
def save_checkpoint(path: str | Path, net: QNet, info: dict[str, Any], training: dict[str, Any] | None = None) -> None:
    """The weights and a plain record of how they were trained (``info``: JSON-like values);
    ``training``: what a stopped training needs to go on exactly as if it had not stopped (the
    optimiser, the replay buffer, the random streams: dqn_train.py), kept in the step
    checkpoints and left out of a finished model."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_suffix(p.suffix + ".tmp")
    weights = {k: v.detach().cpu() for k, v in net.state_dict().items()}  # loadable without a GPU
    ck = {"format": 1, "grid": net.grid, "state_dict": weights, "info": info}
    if training is not None:
        ck["training"] = training
    torch.save(ck, tmp)
    tmp.replace(p)


def load_training_state(path: str | Path) -> dict[str, Any] | None:
    """The training state a step checkpoint holds (:func:`save_checkpoint`), or None for a
    finished model or a checkpoint written before step checkpoints carried it."""
    ck = torch.load(Path(path), map_location="cpu", weights_only=True)
    state = ck.get("training") if isinstance(ck, dict) else None
    return state if isinstance(state, dict) else None


def load_checkpoint(path: str | Path) -> tuple[QNet, dict[str, Any]]:
    """A network and its training record from a file written by :func:`save_checkpoint`."""
    p = Path(path)
    try:
        ck = torch.load(p, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise AgentError(f"{p}: no such DQN checkpoint (train one with vtools train-dqn)") from None
    except Exception as e:  # a file torch cannot read: say which, not torch's traceback
        raise AgentError(f"{p}: not a DQN checkpoint ({type(e).__name__}: {e})") from None
    if not isinstance(ck, dict) or ck.get("format") != 1 or "state_dict" not in ck:
        raise AgentError(f"{p}: not a DQN checkpoint of format 1 (keys {sorted(ck) if isinstance(ck, dict) else ck})")
    net = QNet(grid=int(ck.get("grid", GRID)))
    try:
        net.load_state_dict(ck["state_dict"])
    except RuntimeError as e:
        raise AgentError(f"{p}: the weights do not fit the S3.1 network: {e}") from None
    return net, dict(ck.get("info") or {})


@lru_cache(maxsize=4)
def _loaded(path: str, mtime_ns: int) -> tuple[QNet, dict[str, Any]]:
    return load_checkpoint(path)


# ----- the agent ----------------------------------------------------------------------------
@dataclass(frozen=True)
class DQNConfig:
    """The DQN + Updating agent's settings (note 5)."""

    model: str = ""
    """A checkpoint of vtools train-dqn; empty: the bundled, briefly trained one (data/)."""
    temperature: float = 0.3
    """Softmax temperature of the policy over the Q values (not given in the paper; note 6b)."""
    learning_rate: float = 0.01
    """SGD step of the online policy-gradient update (not given in the paper)."""
    update: bool = True
    """False: the trained prior alone, no online updating."""
    exclude_last: bool = True
    """Never draw the placement just tried next, as the published runs (note 6a); False allows it."""

    def __post_init__(self) -> None:
        if not isinstance(self.model, str):
            raise AgentError(f"DQNConfig.model is a checkpoint path, got {self.model!r}")
        for name in ("temperature", "learning_rate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v > 0):
                raise AgentError(f"DQNConfig.{name} must be a positive number, got {v!r}")
        for name in ("update", "exclude_last"):
            if not isinstance(getattr(self, name), bool):
                raise AgentError(f"DQNConfig.{name} must be true or false, got {getattr(self, name)!r}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class DQNAgent:
    """DQN + Updating: the trained network as a prior, updated by policy gradient as it plays."""

    def __init__(self, config: DQNConfig | None = None):
        self.config = config or DQNConfig()
        path = Path(self.config.model) if self.config.model else BUNDLED
        try:
            stamp = path.stat().st_mtime_ns
        except OSError:
            raise AgentError(f"{path}: no such DQN checkpoint (train one with vtools train-dqn)") from None
        self.path = path
        self.net, self.info = _loaded(str(path), stamp)

    def to_dict(self) -> dict[str, Any]:
        """The settings and which checkpoint (path and SHA-256), for a sweep's record."""
        digest = hashlib.sha256(self.path.read_bytes()).hexdigest()
        # The path as given (never this machine's absolute path of the bundled file).
        model = self.config.model or f"bundled:{BUNDLED.name}"
        return self.config.to_dict() | {"model": model, "model_sha256": digest}

    @classmethod
    def from_config(cls, d: dict[str, Any], source: str = "config") -> DQNAgent:
        """The agent from a flat table (``model``, ``temperature``, ``learning_rate``, ``update``,
        ``exclude_last``)."""
        known = {f.name for f in fields(DQNConfig)}
        extra = sorted(set(d) - known)
        if extra:
            raise AgentError(f"{source}: unknown DQN parameter(s) {extra}; known: {sorted(known)}")
        return cls(DQNConfig(**d))

    def play(self, env: Environment, rng: np.random.Generator) -> None:
        with deterministic_torch():
            self._play(env, rng)

    def _play(self, env: Environment, rng: np.random.Generator) -> None:
        cfg = self.config
        inp = _cached_input(env.level)
        net = copy.deepcopy(self.net)  # each run learns on its own copy
        opt = torch.optim.SGD(net.parameters(), lr=cfg.learning_rate)
        last: tuple[int, int] | None = None
        while not env.done:
            with torch.no_grad():
                p_tool, p_cells = policy(net, inp, cfg.temperature)
            t, c = draw(p_tool, p_cells, inp.legal, last if cfg.exclude_last else None, rng)
            out, r = env.act(*inp.action(t, c))
            last = (t, c)
            if out.success or env.done or not cfg.update:
                continue
            reinforce(net, opt, inp, t, c, r, cfg.temperature)


def draw(
    p_tool: np.ndarray,
    p_cells: np.ndarray,
    legal: np.ndarray,
    exclude: tuple[int, int] | None,
    rng: np.random.Generator,
) -> tuple[int, int]:
    """One (tool, cell) from the joint policy P(tool) P(cell | tool), without ``exclude`` (note 6a).

    Where the policy puts no mass outside ``exclude`` (it can round to zero), the draw is uniform
    over the other legal actions; a level with one legal action repeats it.
    """
    joint = p_tool[:, None] * p_cells
    if exclude is not None:
        joint[exclude] = 0.0
    total = portable.seq_sum(joint.ravel())  # a fixed order: SIMD must not move the draw
    if not total > 0:
        joint = legal.astype(float)
        if exclude is not None and joint.sum() > 1:
            joint[exclude] = 0.0
        total = portable.seq_sum(joint.ravel())
    k = int(rng.choice(joint.size, p=joint.ravel() / total))
    t, c = divmod(k, joint.shape[1])
    return t, c


def _log_policy(net: QNet, inp: LevelInput, temperature: float) -> tuple[torch.Tensor, torch.Tensor]:
    """log pi(tool) (3,) and log pi(cell | tool) (3, cells), over legal choices only (note 5)."""
    q_tool, q_pos = net(*inp.tensors())
    legal = torch.from_numpy(inp.legal)
    log_t = torch.log_softmax(q_tool[0].masked_fill(~legal.any(dim=1), -1e9) / temperature, 0)
    log_c = torch.log_softmax(q_pos[0].expand(N_TOOLS, -1).masked_fill(~legal, -1e9) / temperature, 1)
    return log_t, log_c


def policy(net: QNet, inp: LevelInput, temperature: float) -> tuple[np.ndarray, np.ndarray]:
    """The DQN's policy on a level: P(tool) (3,) and P(cell | tool) (3, cells), in float64."""
    log_t, log_c = _log_policy(net, inp, temperature)
    p_t = portable.exp(log_t.detach().double().numpy())
    p_c = portable.exp(log_c.detach().double().numpy())
    return p_t / p_t.sum(), p_c / p_c.sum(axis=1, keepdims=True)


def reinforce(
    net: QNet, opt: torch.optim.Optimizer, inp: LevelInput, tool: int, cell: int, r: float, temperature: float
) -> None:
    """One policy-gradient step, loss -r log pi(tool, cell) (note 5)."""
    log_t, log_c = _log_policy(net, inp, temperature)
    loss = -float(r) * (log_t[tool] + log_c[tool, cell])
    opt.zero_grad()
    loss.backward()
    opt.step()
