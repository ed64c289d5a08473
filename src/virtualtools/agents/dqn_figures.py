"""Fig. 9 of the paper for a DQN training (dqn_train.py): the training reward and the
validation accuracy per template (9A, and 9B's curves), and 9B's bars by training regime
(within a template, on all, across templates) from checkpoints' records."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .base import AgentError


def plot_training(log_csv: str | Path, val_csv: str | Path, png: str | Path) -> Path:
    """Fig. 9-style figure: training reward per epoch (per template and all), and validation
    accuracy per template at each checkpoint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    log = pd.read_csv(log_csv)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for c in [c for c in log.columns if c.startswith("reward_")]:
        name = c.removeprefix("reward_")
        a.plot(log["step"], log[c], label=name, color="red" if name == "all" else None, lw=2 if name == "all" else 1)
    a.axhline(0, color="grey", lw=0.5)
    a.set(xlabel="instances", ylabel="mean reward per epoch", title="A  training reward")
    a.legend(fontsize=8)
    val = pd.read_csv(val_csv) if Path(val_csv).stat().st_size else None
    if val is not None and len(val):
        for c in val.columns[1:]:
            b.plot(val["step"], val[c], marker="o", label=c, color="red" if c == "all" else None)
        b.set_ylim(0, 1)
        b.legend(fontsize=8)
    b.set(xlabel="instances", ylabel="greedy accuracy", title="B  validation accuracy per template")
    fig.tight_layout()
    png = Path(png)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def regime_accuracy(checkpoints: dict[str, dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Fig. 9B's grouping from checkpoints' training records (``info``): per validation
    template, the accuracy of the model trained on that template alone ("within"), of the
    models trained on several templates including it ("all"), and the mean of the models
    trained on one other template ("across")."""
    out: dict[str, dict[str, list[float]]] = {}
    for info in checkpoints.values():
        trained = set(info.get("templates") or [])
        for tpl, acc in (info.get("validation") or {}).items():
            if tpl == "all":
                continue
            if trained == {tpl}:
                regime = "within"
            elif tpl in trained:
                regime = "all"
            elif len(trained) == 1:
                regime = "across"
            else:
                continue
            out.setdefault(tpl, {}).setdefault(regime, []).append(float(acc))
    return {t: {r: float(np.mean(v)) for r, v in d.items()} for t, d in out.items()}


def plot_regimes(
    checkpoints: dict[str, dict[str, Any]], png: str | Path, title: str = "DQN validation accuracy by training regime"
) -> Path:
    """Fig. 9B-style bars: validation accuracy per template, within vs all vs across."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    acc = regime_accuracy(checkpoints)
    if not acc:
        raise AgentError("no checkpoint has validation accuracies to plot (train with validation levels)")
    tpls = sorted(acc)
    regimes = ["within", "all", "across"]
    fig, ax = plt.subplots(figsize=(1.6 * len(tpls) + 2, 3.5))
    w = 0.27
    for j, r in enumerate(regimes):
        vals = [acc[t].get(r, np.nan) for t in tpls]
        ax.bar(np.arange(len(tpls)) + (j - 1) * w, vals, w, label=r)
    ax.set_xticks(np.arange(len(tpls)), tpls)
    ax.set(ylim=(0, 1), ylabel="validation accuracy", title=title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = Path(png)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
