"""Runs reproduce on any CPU: the portability workload (``portable_workload.py``) gives the same
bits under numpy's default SIMD dispatch, with its AVX-512 kernels disabled, and with AVX2/FMA
disabled too (plus OpenBLAS's oldest x86-64 kernel and glibc's SSE2 libm variants), and those
bits are the committed golden ones; the paper's committed sweeps are reproduced under the two
extreme settings (the default, AVX-512 where the CPU has it, and the baseline kernels).

The golden file changes only when a decision rule changes on purpose: regenerate it with
``python tests/portable_workload.py OUT.json --golden tests/portable_golden.json`` and say why in
the commit.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
WORKLOAD = HERE / "portable_workload.py"
GOLDEN = HERE / "portable_golden.json"
PAPER = HERE.parents[1] / "shared" / "tool-games" / "levels"
RESULTS = HERE.parent / "results" / "paper"
SCRUB = ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "GLIBC_TUNABLES", "OPENBLAS_CORETYPE")
# Parts compared with the golden file. The DQN's run is compared across settings only: torch
# chooses its kernels by the CPU itself (docs/agents.md, "Portable runs").
NOT_GOLDEN = ("run:dqn",)
# The settings that also play the paper sweeps: the widest gap in kernels. The middle one (AVX2)
# runs every other part, the agents' bundled-level runs among them.
PAPER_SETTINGS = ("default", "no-avx2-fma")

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="the settings are x86-64 dispatch levels"),
]


def _dispatch_targets() -> list[str]:
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__
    except ImportError:  # numpy 1.26
        from numpy.core._multiarray_umath import __cpu_dispatch__
    return list(__cpu_dispatch__)


def settings() -> dict[str, dict[str, str]]:
    """(a) the default; (b) numpy's AVX-512 kernels off; (c) AVX2/FMA off too, OpenBLAS's
    Prescott kernels, glibc's non-FMA, non-AVX libm variants."""
    targets = _dispatch_targets()
    avx512 = [t for t in targets if "AVX512" in t or t == "X86_V4"]
    avx2 = [t for t in targets if t in ("X86_V3", "AVX2", "FMA3", "FMA4", "AVX", "F16C")]
    return {
        "default": {},
        "no-avx512": {"NPY_DISABLE_CPU_FEATURES": " ".join(avx512)} if avx512 else {},
        "no-avx2-fma": {
            "NPY_DISABLE_CPU_FEATURES": " ".join(avx512 + avx2),
            "OPENBLAS_CORETYPE": "Prescott",
            "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F,-AVX512DQ,-AVX512BW,-AVX512VL,-AVX",
        },
    }


@cache
def _results(tmp: str) -> dict[str, dict]:
    """The workload's report under each setting (and the paper sweeps, when the levels are there)."""
    # The settings run side by side (each is its own process tree), so their serial parts overlap.
    procs = {}
    try:
        for name, extra in settings().items():
            env = {k: v for k, v in os.environ.items() if k not in SCRUB} | extra
            cmd = [sys.executable, str(WORKLOAD), str(Path(tmp) / f"{name}.json")]
            if PAPER.is_dir() and name in PAPER_SETTINGS:
                (Path(tmp) / name).mkdir()
                cmd += ["--paper", str(PAPER), "--paper-out", str(Path(tmp) / name)]
            err = open(Path(tmp) / f"{name}.stderr", "w+")
            procs[name] = (subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=err), err)
        out = {}
        for name, (proc, err) in procs.items():
            rc = proc.wait(timeout=1200)
            err.seek(0)
            assert rc == 0, f"{name}: {err.read()[-3000:]}"
            out[name] = json.loads((Path(tmp) / f"{name}.json").read_text()) | {"dir": str(Path(tmp) / name)}
        return out
    finally:
        for proc, err in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            err.close()


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return _results(str(tmp_path_factory.mktemp("portable")))


def test_the_settings_really_change_what_numpy_and_the_libraries_dispatch(results):
    d = {name: r["dispatch"] for name, r in results.items()}
    # (c) runs numpy's baseline kernels everywhere: it differs from the default on any AVX2 CPU.
    assert all(t.startswith("baseline") for t in d["no-avx2-fma"]["numpy"]["exp"]), d["no-avx2-fma"]
    assert d["default"]["numpy"] != d["no-avx2-fma"]["numpy"], "setting (c) changed nothing in numpy"
    # (b): no AVX-512 kernel is left; on an AVX-512 CPU that is a change from the default.
    b = d["no-avx512"]["numpy"]["exp"]
    assert not any("AVX512" in t or "X86_V4" in t for t in b), b
    if any("AVX512" in t or "X86_V4" in t for t in d["default"]["numpy"]["exp"]):
        assert d["default"]["numpy"] != d["no-avx512"]["numpy"]


def test_every_part_is_the_same_under_every_setting(results):
    base = results["default"]["parts"]
    for name, r in results.items():
        diff = sorted(k for k in base if r["parts"].get(k) != base[k])
        assert not diff, f"setting {name!r} changes {diff}"


def test_every_part_equals_the_committed_golden_bits(results):
    golden = json.loads(GOLDEN.read_text())["parts"]
    got = {k: v for k, v in results["default"]["parts"].items() if k not in NOT_GOLDEN}
    diff = sorted(k for k in set(golden) | set(got) if golden.get(k) != got.get(k))
    assert not diff, (
        f"{diff} differ from tests/portable_golden.json; a decision rule changed? "
        "(see this module's docstring for how to regenerate it on purpose)"
    )


def _runs(path: Path, n: int) -> dict[tuple[str, str], list[list[str]]]:
    """The first ``n`` runs per level of a run file, each row without its Engine column."""
    out: dict[tuple[str, str], list[list[str]]] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if int(row["Idx"]) < n:
                out.setdefault((row["Trial"], row["Idx"]), []).append([v for k, v in row.items() if k != "Engine"])
    return out


@pytest.mark.fidelity
@pytest.mark.parametrize("agent", ["ssup", "prior_sim", "prior_update", "sim_update"])
def test_the_committed_paper_sweeps_are_reproduced_on_the_extreme_settings(results, agent):
    if not PAPER.is_dir():
        pytest.skip(f"the paper's levels are not at {PAPER} (../shared/tool-games)")
    committed = _runs(RESULTS / f"{agent}.csv", 2)
    assert len(committed) == 40
    for name in PAPER_SETTINGS:
        played = _runs(Path(results[name]["dir"]) / f"{agent}.csv", 2)
        diff = sorted(k for k in committed if played.get(k) != committed[k])
        assert not diff, f"{agent} under {name!r}: runs {diff[:5]} differ from results/paper/{agent}.csv"
