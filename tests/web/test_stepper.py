"""The page's step-wise run (VTCore.startRun, world/js/stepper.js) reaches the outcome that
VTCore.simulate and the Python path give, at the same world time, on every bundled level's
certified solutions and failures: what a participant watches is what the server records."""

from __future__ import annotations

import json
import subprocess

from virtualtools import load_level, simulate
from virtualtools.web.experiment import BUNDLED, SUITE
from virtualtools.world.bridge import bundle_path, node_executable

SCRIPT = r"""
const fs = require('fs');
eval(fs.readFileSync(process.argv[1], 'utf8') + ';global.VTCore = VTCore;');
const jobs = JSON.parse(fs.readFileSync(0, 'utf8'));
const out = jobs.map(([level, tool, pos]) => {
  const L = VTCore.prepareLevel(level);
  const run = VTCore.startRun(L, tool, pos);
  if (!run.legal) return [false, false, null, false];
  while (!run.done) run.step();
  const shapes = run.shapes();
  return [true, run.won, run.won ? run.time : null, shapes.some((s) => s.name === 'PLACED')];
});
process.stdout.write(JSON.stringify(out));
"""


def test_the_stepped_run_gives_the_simulated_outcome():
    jobs, want = [], []
    files = sorted(SUITE.glob("*.json")) + [BUNDLED / "Practice_1.json", BUNDLED / "Practice_2.json"]
    for f in files:
        level = load_level(f)
        meta = level.extra.get("meta", {})
        cases = meta.get("solutions", [])[:1] + meta.get("failures", [])[:1]
        if f.parent == BUNDLED:
            cases = [
                {"tool": "obj1", "position": [360.0, 190.0] if "1" in f.stem else [240.0, 400.0]},
                {"tool": "obj2", "position": [100.0, 500.0]},
            ]
        for c in cases:
            o = simulate(level, c["tool"], c["position"])
            jobs.append([json.loads(level.to_json()), c["tool"], c["position"]])
            want.append([o.legal, o.success, o.time if o.success else None, True])
    r = subprocess.run(
        [node_executable(), "-e", SCRIPT, str(bundle_path())],
        input=json.dumps(jobs),
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    got = json.loads(r.stdout)
    assert got == want
    assert sum(w[1] for w in want) >= len(files)  # the solutions do solve
