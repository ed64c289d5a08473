"""Training the DQN of S3 on generated levels: epsilon-greedy with a linear schedule, a replay
buffer, RMSProp at lr 2.5e-4, batches of 32 (S3.1); validation accuracy per template.

One step is one instance: a training level drawn uniformly, one placement (epsilon-greedy)
played in the real game, its normalised reward stored, then one gradient step on a batch drawn
from the buffer (dqn.py, note 4). The paper trained for 150,000 instances on 900 levels per
template of its five templates and validated on the other 100 (seeds 0-899 and 900-999 here).

Outputs beside ``out``: checkpoints ``<stem>.step<N>.pt`` every ``checkpoint_every`` steps, the
final ``out``, a log ``<stem>.log.csv`` (one row per epoch: mean reward per template, loss,
epsilon) and ``<stem>.val.csv`` (validation accuracy per template at each checkpoint).
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..world import Level, reward, simulate
from .base import AgentError
from .dqn import (
    QNet,
    deterministic_torch,
    greedy,
    level_input,
    load_checkpoint,
    load_training_state,
    random_action,
    save_checkpoint,
    to_tensors,
)

PAPER_TEMPLATES = ("Basic", "Catapult", "Shafts", "Table", "Towers")  # S3.2


@dataclass(frozen=True)
class TrainConfig:
    """Training settings; the paper's where S3 gives them."""

    steps: int = 150_000  # §5.2: instances observed
    batch_size: int = 32  # S3.1
    lr: float = 2.5e-4  # S3.1, RMSProp
    eps_start: float = 1.0  # linear schedule (S3.1); the end points are not given
    eps_end: float = 0.05
    eps_steps: int = 100_000  # steps over which epsilon falls from eps_start to eps_end
    buffer: int = 50_000  # replay capacity, in instances
    epoch: int = 1000  # §5.2 Fig. 9A: instances per point of the training curve
    checkpoint_every: int = 10_000
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("steps", "batch_size", "eps_steps", "buffer", "epoch", "checkpoint_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise AgentError(f"TrainConfig.{name} must be a positive integer, got {v!r}")
        if not (0 <= self.eps_end <= self.eps_start <= 1):
            raise AgentError(f"epsilon must fall within [0, 1]: got {self.eps_start} -> {self.eps_end}")
        if not (self.lr > 0 and math.isfinite(self.lr)):
            raise AgentError(f"TrainConfig.lr must be a positive number, got {self.lr!r}")

    def epsilon(self, step: int) -> float:
        f = min(1.0, step / self.eps_steps)
        return self.eps_start + f * (self.eps_end - self.eps_start)


def generated_levels(templates: Sequence[str], seeds: Sequence[int], progress: Callable | None = None) -> list[Level]:
    """Instances of each template for ``seeds`` (generated once, then read from the cache)."""
    from ..envs.levels import generated

    out = []
    for t in templates:
        for s in seeds:
            out.append(generated(t, int(s)))
            if progress:
                progress()
    return out


def template_of(level: Level) -> str:
    return str(level.meta.get("generator") or (level.name or "?").split("_")[0])


def _on(net: QNet, tensors: tuple[torch.Tensor, ...]) -> tuple[torch.Tensor, ...]:
    """``tensors`` on the device of ``net``'s weights."""
    dev = next(net.parameters()).device
    return tuple(x.to(dev) for x in tensors)


class LevelImages:
    """The training levels' images stacked once (uint8): a batch is one index into them rather
    than 32 arrays gathered and stacked at every step. The floats a batch gets are
    :func:`to_tensors`'s, so training is unchanged (benchmarks/dqn_step.py checks the losses
    bit for bit); the step's time is the network's (ibid.)."""

    def __init__(self, inputs: Sequence, device: str | torch.device = "cpu"):
        self.screens = np.stack([i.screen for i in inputs])
        self.tools = np.stack([i.tools for i in inputs])
        self.device = device

    def batch(self, idx: Sequence[int] | np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        """The levels ``idx`` as float tensors in [0, 1], on the images' device."""
        i = np.asarray(idx, dtype=np.int64)
        s = torch.from_numpy(self.screens[i]).float() / 255.0
        t = torch.from_numpy(self.tools[i]).float() / 255.0
        return s.to(self.device), t.to(self.device)


def batch_loss(net: QNet, inputs: list | LevelImages, rows: np.ndarray) -> torch.Tensor:
    """Mean squared error of both heads against the observed rewards of replay ``rows``
    ((level index, tool, cell, reward) each): the tool head's value of the tool used and the
    position head's value of the cell used both regress to the reward (dqn.py, note 4).
    ``inputs``: the training levels' inputs, or their :class:`LevelImages`."""
    idx = rows[:, 0].astype(int)
    tools, cells, target = _on(
        net,
        (
            torch.from_numpy(rows[:, 1].astype(np.int64)),
            torch.from_numpy(rows[:, 2].astype(np.int64)),
            torch.from_numpy(rows[:, 3]).float(),
        ),
    )
    images = inputs.batch(idx) if isinstance(inputs, LevelImages) else to_tensors([inputs[i] for i in idx])
    qt, qp = net(*_on(net, images))
    ar = torch.arange(len(rows), device=qt.device)
    return 0.5 * (((qt[ar, tools] - target) ** 2).mean() + ((qp[ar, cells] - target) ** 2).mean())


def validate(net: QNet, inputs: list, batch: int = 64) -> dict[str, float]:
    """Greedy accuracy on each template's validation levels (and ``all``)."""
    wins: dict[str, list[bool]] = {}
    net.eval()
    with torch.no_grad():
        for i in range(0, len(inputs), batch):
            chunk = inputs[i : i + batch]
            qt, qp = net(*_on(net, to_tensors(chunk)))
            for inp, a, b in zip(chunk, qt.cpu().numpy(), qp.cpu().numpy()):
                out = simulate(inp.level, *inp.action(*greedy(a, b, inp.legal)))
                wins.setdefault(template_of(inp.level), []).append(bool(out.success))
    net.train()
    acc = {t: float(np.mean(w)) for t, w in wins.items()}
    acc["all"] = float(np.mean([x for w in wins.values() for x in w])) if wins else float("nan")
    return acc


def train(
    train_levels: Sequence[Level],
    val_levels: Sequence[Level],
    cfg: TrainConfig,
    out: str | Path,
    *,
    info: dict[str, Any] | None = None,
    progress: Callable[[int, dict[str, float]], None] | None = None,
    device: str = "cpu",
    init: str | Path | None = None,
) -> dict[str, Any]:
    """Train a :class:`QNet` from scratch (seeded). Returns the network, the training inputs,
    the replay rows, the last epoch's record, the per-step losses and the log files.
    ``device`` ("cpu", "cuda") holds the network; the physics always runs on the CPU.
    ``init``: continue from a checkpoint of this training. A step checkpoint of the same
    configuration carries the optimiser, the replay buffer and the random streams, so the
    training goes on exactly as if it had not stopped (the same network, bit for bit); from a
    finished model or another configuration only the weights and the step count carry on (the
    epsilon schedule goes on from there, the optimiser and the buffer start afresh). The logs
    keep their rows up to the checkpoint's step and continue from it. It runs on one thread
    with torch's deterministic algorithms (``dqn.deterministic_torch``), so the same seed gives
    the same network on this machine."""
    if not train_levels:
        raise AgentError("no training levels")
    with deterministic_torch():
        return _train(train_levels, val_levels, cfg, Path(out), info, progress, device, init)


def _train(train_levels, val_levels, cfg, out, info, progress, device, init) -> dict[str, Any]:
    torch.manual_seed(cfg.seed)
    net, start, state = QNet(), 1, None
    if init is not None:
        net, done = load_checkpoint(init)
        start = int(done.get("steps_done", 0)) + 1
        if start > cfg.steps:
            raise AgentError(f"{init}: already trained for {start - 1} steps; ask for more than {cfg.steps}")
        state = load_training_state(init)
        if state is not None and state.get("train") != asdict(cfg):
            state = None  # another configuration: the weights carry on, the rest starts afresh
    net = net.to(device)
    # Without a saved state a resumed run draws a stream of its own; a fresh one the seed's.
    rng = np.random.default_rng(cfg.seed if start == 1 else [cfg.seed, start])
    opt = torch.optim.RMSprop(net.parameters(), lr=cfg.lr)
    tr = [level_input(lv) for lv in train_levels]
    va = [level_input(lv) for lv in val_levels]
    images = LevelImages(tr, device)  # drawn once (level_input), stacked once
    names = sorted({template_of(i.level) for i in tr})
    # Replay: (level index, tool, cell, reward), a ring of cfg.buffer rows.
    buf = np.zeros((cfg.buffer, 4))
    n_buf = 0
    ep_rewards: dict[str, list[float]] = {t: [] for t in names}
    ep_losses: list[float] = []
    if state is not None:
        opt.load_state_dict(state["optimizer"])
        n_buf = int(state["n_buf"])
        rows = state["buffer"].numpy()
        buf[: len(rows)] = rows
        rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        ep_rewards = {t: list(state["ep_rewards"].get(t, [])) for t in names}
        ep_losses = list(state["ep_losses"])
    stem = out.with_suffix("")
    out.parent.mkdir(parents=True, exist_ok=True)
    log_path, val_path = Path(f"{stem}.log.csv"), Path(f"{stem}.val.csv")
    log_cols = ["epoch", "step", "epsilon", "loss", "reward_all", *[f"reward_{t}" for t in names], "seconds"]
    val_cols = ["step", "all", *sorted({template_of(i.level) for i in va})]
    mode = "a" if init is not None and log_path.exists() and val_path.exists() else "w"
    elapsed = 0.0  # the seconds of the training before this start
    if mode == "a":  # rows a stopped run wrote after its checkpoint are played again: drop them
        elapsed = _keep_rows(log_path, start - 1)
        _keep_rows(val_path, start - 1)
    log_f, val_f = open(log_path, mode, newline=""), open(val_path, mode, newline="")
    log_w, val_w = csv.writer(log_f), csv.writer(val_f)
    if mode == "w":
        log_w.writerow(log_cols)
        val_w.writerow(val_cols)
    losses: list[float] = []
    record: dict[str, Any] = {}
    t0 = time.time()
    base = {"train": asdict(cfg), "templates": names, "train_levels": len(tr), "val_levels": len(va), **(info or {})}

    def checkpoint(step: int, path: Path, resumable: bool) -> None:
        acc = validate(net, va) if va else {}
        if va:
            val_w.writerow([step] + [acc.get(c, "") for c in val_cols[1:]])
            val_f.flush()
        training = None
        if resumable:
            training = {
                "train": asdict(cfg),
                "optimizer": _on_cpu(opt.state_dict()),
                "n_buf": n_buf,
                "buffer": torch.from_numpy(buf[: min(n_buf, cfg.buffer)].copy()),
                "rng": rng.bit_generator.state,
                "torch_rng": torch.get_rng_state(),
                "ep_rewards": ep_rewards,
                "ep_losses": ep_losses,
            }
        save_checkpoint(path, net, {**base, "steps_done": step, "validation": acc}, training)

    try:
        for step in range(start, cfg.steps + 1):
            k = int(rng.integers(len(tr)))
            inp = tr[k]
            if rng.random() < cfg.epsilon(step - 1):
                t, c = random_action(inp.legal, rng)
            else:
                with torch.no_grad():
                    qt, qp = net(*images.batch([k]))
                t, c = greedy(qt[0].cpu().numpy(), qp[0].cpu().numpy(), inp.legal)
            o = simulate(inp.level, *inp.action(t, c))
            r = float(reward(inp.level, o))
            buf[n_buf % cfg.buffer] = (k, t, c, r)
            n_buf += 1
            ep_rewards[template_of(inp.level)].append(r)
            # One gradient step on a batch from the buffer (note 4 of dqn.py: the target is r).
            rows = buf[rng.integers(min(n_buf, cfg.buffer), size=cfg.batch_size)]
            loss = batch_loss(net, images, rows)
            opt.zero_grad()
            loss.backward()
            opt.step()
            ep_losses.append(loss.item())
            losses.append(loss.item())
            if step % cfg.epoch == 0 or step == cfg.steps:
                allr = [x for v in ep_rewards.values() for x in v]
                record = {
                    "epoch": (step - 1) // cfg.epoch,
                    "step": step,
                    "epsilon": cfg.epsilon(step - 1),
                    "loss": float(np.mean(ep_losses)),
                    "reward_all": float(np.mean(allr)),
                    **{f"reward_{t}": float(np.mean(v)) if v else "" for t, v in ep_rewards.items()},
                    "seconds": round(elapsed + time.time() - t0, 1),
                }
                log_w.writerow([record[c] for c in log_cols])
                log_f.flush()
                ep_rewards = {t: [] for t in names}
                ep_losses = []
            if step % cfg.checkpoint_every == 0 and step < cfg.steps:
                checkpoint(step, Path(f"{stem}.step{step}.pt"), resumable=True)
            if progress:
                progress(step, record)
        checkpoint(cfg.steps, out, resumable=False)
    finally:
        log_f.close()
        val_f.close()
    return {
        "net": net,
        "inputs": tr,
        "replay": buf[: min(n_buf, cfg.buffer)].copy(),
        "record": record,
        "losses": losses,
        "log": log_path,
        "val": val_path,
    }


def _on_cpu(x: Any) -> Any:
    """An optimiser's state with its tensors on the CPU (a checkpoint loads without a GPU)."""
    if isinstance(x, torch.Tensor):
        return x.detach().cpu()
    if isinstance(x, dict):
        return {k: _on_cpu(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_on_cpu(v) for v in x]
    return x


def _keep_rows(path: Path, last_step: int) -> float:
    """Keep a training log's header and its rows up to ``last_step``; returns the last kept
    row's ``seconds`` (0 when it has none)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = (rows[0], rows[1:]) if rows else ([], [])
    col = head.index("step") if "step" in head else None
    kept = [r for r in body if col is None or (r and r[col].isdigit() and int(r[col]) <= last_step)]
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows([head, *kept] if head else [])
    if kept and "seconds" in head:
        try:
            return float(kept[-1][head.index("seconds")])
        except ValueError:
            return 0.0
    return 0.0
