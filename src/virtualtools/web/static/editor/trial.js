// Trying the level where it is drawn: pick a tool, see the placement rule as you hover (legal,
// or which object blocks it), click to run the physics live on the game's core (the same
// bundle as the game and every Python simulation, stepped at the world clock); a "no action"
// run; and the guessing grid of `vtools check`, from the server, as a heat map per tool.
'use strict';

const Trial = (() => {
  const S = Editor.S;
  const $ = (id) => document.getElementById(id);
  const T = { on: false, tool: null, level: null, run: null, hover: null, last: null, heat: null, check: null, frame: null };

  function prepared() {
    return VTCore.prepareLevel(S.doc);
  }

  function start() {
    try {
      T.level = prepared();
    } catch (e) {
      Editor.status(`cannot try this level: ${e.message}`, true);
      return;
    }
    T.on = true;
    T.run = null;
    document.body.classList.add('trying');
    $('try').textContent = 'Back to editing';
    tools();
    say('Pick a tool, then click in the scene to place it');
    Editor.draw();
  }

  function stop() {
    T.on = false;
    T.run = null;
    T.tool = null;
    T.hover = null;
    cancelAnimationFrame(T.frame);
    document.body.classList.remove('trying');
    $('try').textContent = 'Try it';
    $('try-tools').replaceChildren();
    $('hover').textContent = '';
    Editor.draw();
  }

  function say(text, cls) {
    const el = $('try-result');
    el.textContent = text;
    el.className = cls || '';
  }

  function tools() {
    const names = Panels.toolOrder();
    $('try-tools').replaceChildren(
      ...names.map((n) => {
        const b = document.createElement('button');
        b.textContent = n;
        b.id = `try-${n}`;
        b.className = T.tool === n ? 'on' : '';
        b.addEventListener('click', () => ((T.tool = n), (T.run = null), tools(), Editor.draw()));
        return b;
      }),
    );
  }

  function hover(p) {
    const [x, y] = [Math.round(p[0]), Math.round(p[1])];
    T.hover = [x, y];
    if (!T.tool || (T.run && !T.run.done)) return;
    const r = VTCore.checkPlacement(T.level, T.tool, x, y);
    $('hover').textContent = r.legal ? `${T.tool} at (${x}, ${y}): legal` : `${T.tool} at (${x}, ${y}): illegal, ${r.object ? `blocked by ${r.object}` : 'outside the world'} (${r.reason})`;
    $('hover').className = r.legal ? 'legal' : 'illegal';
    T.legal = r.legal;
    Editor.draw();
  }

  function click(p) {
    if (!T.tool) return say('Pick a tool first', 'bad');
    place(T.tool, Math.round(p[0]), Math.round(p[1]));
  }

  // Run a placement (tool null: no action) live; true if it was legal.
  function place(tool, x, y) {
    if (tool !== null) {
      const r = VTCore.checkPlacement(T.level, tool, x, y);
      if (!r.legal) {
        say(`illegal placement: ${r.object ? `blocked by ${r.object}` : 'outside the world'} (${r.reason})`, 'bad');
        return false;
      }
    }
    // The outcome of the full run first, as the game computes it; the animation reaches it.
    const outcome = VTCore.simulate(T.level, tool, tool === null ? null : [x, y], { finalState: false });
    T.last = { tool, x, y, success: !!outcome.success, time: outcome.time };
    T.run = VTCore.startRun(T.level, tool, tool === null ? null : [x, y]);
    const what = tool === null ? 'no action' : `${tool} at (${x}, ${y})`;
    say(`${what}: running…`);
    $('keep').hidden = true;
    let acc = 0;
    let last = null;
    const tick = (t) => {
      if (!T.on || !T.run) return;
      if (last !== null) acc += Math.min((t - last) / 1000, 0.5) * Number($('speed').value);
      last = t;
      while (acc >= 0.1 && !T.run.done) (acc -= 0.1), T.run.step();
      Editor.draw();
      if (T.run.done) {
        const ok = T.last.success;
        say(`${what}: ${ok ? `success at t = ${T.last.time.toFixed(1)} s` : 'no success in 20 s'}`, ok ? 'good' : 'bad');
        $('keep').hidden = !(ok && tool !== null);
        return;
      }
      T.frame = requestAnimationFrame(tick);
    };
    T.frame = requestAnimationFrame(tick);
    return true;
  }

  // Keep the last successful placement in meta.solutions, where certified levels keep theirs.
  function keep() {
    const d = S.doc;
    if (!T.last || !T.last.success || T.last.tool === null) return;
    d.meta = d.meta && typeof d.meta === 'object' ? d.meta : {};
    const list = Array.isArray(d.meta.solutions) ? d.meta.solutions : [];
    list.push({ tool: T.last.tool, position: [T.last.x, T.last.y] });
    d.meta.solutions = list;
    T.level = prepared();
    Editor.commit();
    $('keep').hidden = true;
    say(`kept ${T.last.tool} at (${T.last.x}, ${T.last.y}) in meta.solutions`, 'good');
  }

  function ghost() {
    if (!T.on || !T.tool || !T.hover || (T.run && !T.run.done && T.run.steps)) return null;
    if (T.run) return null;
    return { polys: S.doc.tools[T.tool], x: T.hover[0], y: T.hover[1], legal: T.legal };
  }

  function heatMap() {
    const tool = $('heat-tool').value;
    if (!T.check || !tool || !T.check.heat[tool]) return null;
    return { points: T.check.points, cells: T.check.heat[tool], step: T.check.grid.step };
  }

  // The long checks, run by the server: start a job, show its progress, then its result.
  async function job(path, body, bar, done) {
    const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
    const j = await r.json();
    if (!r.ok) return done(null, j.detail || `HTTP ${r.status}`);
    bar.value = 0;
    bar.hidden = false;
    for (;;) {
      await new Promise((ok) => setTimeout(ok, 300));
      const s = await (await fetch(`/api/jobs/${j.job}`)).json();
      bar.max = Math.max(1, s.total);
      bar.value = s.done;
      bar.title = `${s.stage}: ${s.done} of ${s.total}`;
      if (s.state !== 'running') return done(s.result, s.error);
    }
  }

  function runCheck() {
    const out = $('check-result');
    out.textContent = 'checking…';
    $('run-check').disabled = true;
    job('/api/review', { text: S.text, step: Number($('check-step').value) }, $('check-progress'), (res, err) => {
      $('run-check').disabled = false;
      if (err) return (out.textContent = err), (out.className = 'bad');
      T.check = res;
      out.className = '';
      const lines = [];
      for (const f of res.findings) lines.push(`${f.severity}: ${f.message}`);
      if (!res.findings.length) lines.push('no findings');
      lines.push(res.no_action.success ? 'no action: SOLVES the level' : `no action: fails (min distance ${res.no_action.min_distance.toFixed(1)} px)`);
      for (const [t, g] of Object.entries(res.guessing)) lines.push(`${t}: guessing rate ${g.rate.toFixed(3)} (${g.successes}/${g.legal} legal points on a ${res.grid.step}-px grid)`);
      out.textContent = lines.join('\n');
      const sel = $('heat-tool');
      sel.replaceChildren(new Option('no heat map', ''), ...Object.keys(res.heat).map((t) => new Option(`heat map: ${t}`, t)));
      sel.value = Object.keys(res.heat)[0] || '';
      Editor.draw();
    });
  }

  function runSolvability() {
    const out = $('ssup-result');
    out.textContent = 'SSUP is playing…';
    $('run-ssup').disabled = true;
    job('/api/solvability', { text: S.text, runs: Number($('ssup-runs').value) }, $('ssup-progress'), (res, err) => {
      $('run-ssup').disabled = false;
      if (err || res.refused) return (out.textContent = err || res.refused), (out.className = 'bad');
      out.className = res.solved ? 'good' : 'bad';
      const att = res.runs.filter((r) => r.solved).map((r) => r.attempts);
      out.textContent = `SSUP solved ${res.solved} of ${res.runs.length} runs` + (att.length ? ` (attempts: ${att.join(', ')})` : '');
    });
  }

  function init() {
    $('try').addEventListener('click', () => (T.on ? stop() : start()));
    $('no-action').addEventListener('click', () => (T.on || start(), T.on && place(null, 0, 0)));
    $('keep').addEventListener('click', keep);
    $('run-check').addEventListener('click', runCheck);
    $('run-ssup').addEventListener('click', runSolvability);
    $('heat-tool').addEventListener('change', () => Editor.draw());
    Editor.onChange((source) => {
      if (source === 'open') (T.check = null), $('heat-tool').replaceChildren(new Option('no heat map', ''));
      if (T.on && source !== 'select') stop();
    });
  }

  return {
    init, place, start, stop,
    active: () => T.on,
    run: () => (T.on ? T.run : null),
    ghost,
    heat: heatMap,
    hover,
    click,
    last: () => T.last,
  };
})();
