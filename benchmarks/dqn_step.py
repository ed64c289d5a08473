"""One DQN training step (S3.1), before and after the training loop's cuts, side by side.

    .venv/bin/python benchmarks/dqn_step.py [--steps 300] [--levels 4]

A step is: act (one forward pass on the drawn level, no gradient), one placement in the real
game, then one RMSProp step on a batch of 32 from the replay buffer. *Before*: each batch's 32
images stacked from the levels' arrays and converted to floats at every step, as the loop did;
*after*: the levels' images stacked once into uint8 tensors (``dqn_train.LevelImages``) and a
batch indexed from them. Both give the same floats, so the same losses (checked here, bit for
bit). The two are timed in alternation, step by step, on one thread with torch's deterministic
algorithms (as the training runs), and the medians are printed with the load average: the
machine is shared and its speed moves (docs/agents.md, "Speed"). The physics (one simulation)
is timed apart: it is the same in both.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
import torch

from virtualtools.agents.dqn import QNet, deterministic_torch, greedy, level_input, to_tensors
from virtualtools.agents.dqn_train import PAPER_TEMPLATES, LevelImages, batch_loss, generated_levels
from virtualtools.world import reward, simulate


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--levels", type=int, default=4, help="generated levels per template")
    args = ap.parse_args()
    print(f"load average at the start: {os.getloadavg()}", flush=True)
    tr = [level_input(lv) for lv in generated_levels(PAPER_TEMPLATES, range(args.levels))]
    images = LevelImages(tr)
    rng = np.random.default_rng(0)
    buf = np.column_stack(
        [rng.integers(len(tr), size=1000), rng.integers(3, size=1000), rng.integers(400, size=1000), rng.random(1000)]
    )
    times: dict[str, list[float]] = {"before": [], "after": [], "physics": []}
    with deterministic_torch():
        torch.manual_seed(0)
        nets = {"before": QNet(), "after": QNet()}
        nets["after"].load_state_dict(nets["before"].state_dict())
        opts = {k: torch.optim.RMSprop(n.parameters(), lr=2.5e-4) for k, n in nets.items()}
        for step in range(args.steps):
            k = int(rng.integers(len(tr)))
            rows = buf[rng.integers(len(buf), size=32)]
            losses = {}
            for mode in ("before", "after") if step % 2 else ("after", "before"):
                net, opt = nets[mode], opts[mode]
                t0 = time.perf_counter()
                with torch.no_grad():
                    qt, qp = net(*(to_tensors([tr[k]]) if mode == "before" else images.batch([k])))
                greedy(qt[0].numpy(), qp[0].numpy(), tr[k].legal)
                loss = batch_loss(net, tr if mode == "before" else images, rows)
                opt.zero_grad()
                loss.backward()
                opt.step()
                times[mode].append(time.perf_counter() - t0)
                losses[mode] = loss.item()
            assert losses["before"] == losses["after"], losses  # the same floats, the same step
            t0 = time.perf_counter()
            o = simulate(tr[k].level, *tr[k].action(int(rows[0, 1]), int(rows[0, 2])))
            reward(tr[k].level, o)
            times["physics"].append(time.perf_counter() - t0)
    for mode, t in times.items():
        print(f"{mode}: median {1000 * statistics.median(t):.1f} ms over {len(t)} steps", flush=True)
    gain = statistics.median(times["before"]) - statistics.median(times["after"])
    print(f"network part: {gain * 1000:+.1f} ms per step saved; every loss equal bit for bit", flush=True)
    print(f"load average at the end: {os.getloadavg()}", flush=True)


if __name__ == "__main__":
    main()
