/**
 * The jsPsych plugin with jsPsych's own test utilities (Jest, jsdom): one trial = one level,
 * each placement reported as it happens, the attempts in the trial's data, the time limit,
 * reset, the timer, end on success, simulation mode. The physics is the real core (vtcore.js);
 * jsdom has no canvas, so drawing goes to a context that draws nothing.
 *
 * @jest-environment jsdom
 */
const fs = require('fs');
const path = require('path');
const { startTimeline, simulateTimeline, clickTarget } = require('@jspsych/test-utils');

const ROOT = path.resolve(__dirname, '../..');
const SUITE = path.join(ROOT, 'src/virtualtools/levels/suite');

HTMLCanvasElement.prototype.getContext = function () {
  const ctx = {};
  return new Proxy(ctx, { get: (t, k) => (k in t ? t[k] : () => {}), set: (t, k, v) => ((t[k] = v), true) });
};
// The two scripts a page loads before the plugin, run in this window's global scope.
(0, eval)(fs.readFileSync(path.join(ROOT, 'src/virtualtools/world/js/dist/vtcore.js'), 'utf8') + '\nwindow.VTCore = VTCore;');
(0, eval)(fs.readFileSync(path.join(ROOT, 'src/virtualtools/web/static/game.js'), 'utf8'));
const VirtualTools = require('../../src/virtualtools/web/static/jspsych/plugin-virtual-tools.js');

const level = (name) => JSON.parse(fs.readFileSync(path.join(SUITE, `${name}.json`), 'utf8'));
const CUP = level('CupCart');
const SOLUTION = CUP.meta.solutions[0];
const FAILURE = CUP.meta.failures[0];
const game = () => VirtualTools.current;
const wait = (ms) => new Promise((r) => setTimeout(r, ms));

function illegalSpot(lv) {
  const core = window.VTCore.prepareLevel(lv);
  for (let x = 20; x < 600; x += 20) for (let y = 20; y < 600; y += 20) if (!window.VTCore.checkPlacement(core, 'obj1', x, y).legal) return [x, y];
  throw new Error('no illegal spot');
}

afterEach(() => jest.useRealTimers());

test('a trial shows the level, reports each placement as it happens and keeps the attempts', async () => {
  const reported = [];
  const events = [];
  const { displayElement, getData, expectFinished, expectRunning } = await startTimeline([
    {
      type: VirtualTools,
      level: CUP,
      level_name: 'CupCart',
      time_limit_s: 120,
      on_placement: (r) => reported.push(r),
      on_event: (r) => events.push(r.type),
      data: { stage: 'main' },
    },
  ]);
  expect(displayElement.querySelector('canvas')).not.toBeNull();
  expect(displayElement.querySelector('.vt-prompt').textContent).toBe(CUP.sucText);
  const next = displayElement.querySelector('#vt-next');
  expect(next.disabled).toBe(true);

  const [ix, iy] = illegalSpot(CUP);
  expect(game().place('obj1', ix, iy)).toBe(false);
  expect(reported).toHaveLength(1);
  expect(reported[0]).toMatchObject({ type: 'illegal', tool: 'obj1', x: ix, y: iy, legal: false, level: 'CupCart' });

  expect(game().place(FAILURE.tool, ...FAILURE.position)).toBe(true);
  // Reported at once, with the core's outcome, before the trial ends.
  expect(reported[1]).toMatchObject({ type: 'placement', attempt: 0, tool: FAILURE.tool, success: false });
  expect(next.disabled).toBe(true);
  await clickTarget(displayElement.querySelector('#vt-reset'));
  expect(game().place(SOLUTION.tool, ...SOLUTION.position)).toBe(true);
  expect(reported[2]).toMatchObject({ type: 'placement', attempt: 1, success: true });
  expect(next.disabled).toBe(false); // the paper: move on right after success
  await expectRunning();
  await clickTarget(next);
  await expectFinished();

  const d = getData().values()[0];
  expect(d).toMatchObject({ level: 'CupCart', solved: true, n_attempts: 2, ended_by: 'button', stage: 'main' });
  expect(d.attempts.map((a) => [a.attempt, a.tool, a.x, a.y, a.success])).toEqual([
    [0, FAILURE.tool, ...FAILURE.position, false],
    [1, SOLUTION.tool, ...SOLUTION.position, true],
  ]);
  expect(d.illegal_clicks).toHaveLength(1);
  expect(d.resets_ms).toHaveLength(1);
  expect(d.time_to_solve_ms).toBe(d.attempts[1].time_ms);
  expect(d.engine).toContain('chipmunk');
  expect(events).toEqual(['illegal', 'placement', 'reset', 'placement', 'end']);
});

test('the outcome the plugin records is the core simulation of the placement', async () => {
  const { getData } = await startTimeline([{ type: VirtualTools, level: CUP, time_limit_s: null }]);
  const core = window.VTCore.prepareLevel(CUP);
  const spots = [[150, 450], [300, 500], SOLUTION.position];
  for (const [x, y] of spots) game().place('obj3', x, y);
  await clickTarget(document.querySelector('#vt-next'));
  const got = getData().values()[0].attempts;
  for (const a of got) expect(a.success).toBe(window.VTCore.simulate(core, a.tool, [a.x, a.y], { finalState: false }).success);
});

test('the time limit enables moving on unsolved, and end_after_s ends the trial', async () => {
  jest.useFakeTimers({ doNotFake: ['nextTick', 'setImmediate'] });
  const t0 = performance.now();
  let now = t0;
  jest.spyOn(performance, 'now').mockImplementation(() => now);
  const { displayElement, getData, expectFinished, expectRunning } = await startTimeline([
    { type: VirtualTools, level: CUP, time_limit_s: 2, end_after_s: 5, allow_reset: false, show_timer: true },
  ]);
  expect(displayElement.querySelector('#vt-reset')).toBeNull();
  const next = displayElement.querySelector('#vt-next');
  expect(displayElement.querySelector('#vt-timer').textContent).toBe('0:00 / 0:02');
  now = t0 + 2100;
  jest.advanceTimersByTime(300);
  expect(next.disabled).toBe(false);
  expect(displayElement.querySelector('#vt-timer').textContent).toBe('0:02 / 0:02');
  await expectRunning();
  now = t0 + 5100;
  jest.advanceTimersByTime(300);
  await expectFinished();
  expect(getData().values()[0]).toMatchObject({ solved: false, n_attempts: 0, ended_by: 'time_out' });
  performance.now.mockRestore();
});

test('the playground: no limit, moving on after a minimum of time and placements', async () => {
  const { displayElement, expectFinished } = await startTimeline([
    { type: VirtualTools, level: CUP, time_limit_s: null, min_time_s: 0, min_placements: 2, show_timer: false },
  ]);
  const next = displayElement.querySelector('#vt-next');
  expect(displayElement.querySelector('#vt-timer').hidden).toBe(true);
  game().place('obj3', 150, 450);
  expect(next.disabled).toBe(true);
  game().place('obj3', 300, 500);
  expect(next.disabled).toBe(false);
  await clickTarget(next);
  await expectFinished();
});

test('end_on_success ends the trial once the goal holds on screen', async () => {
  const { getData, expectFinished } = await startTimeline([
    { type: VirtualTools, level: CUP, end_on_success: true, success_delay_ms: 10, speed: 20 },
  ]);
  game().place(SOLUTION.tool, ...SOLUTION.position);
  for (let i = 0; i < 200 && getData().count() === 0; i++) await wait(50);
  await expectFinished();
  expect(getData().values()[0]).toMatchObject({ solved: true, ended_by: 'success' });
});

test('each record is POSTed as it happens when post_url is given', async () => {
  const bodies = [];
  global.fetch = jest.fn((url, opts) => {
    bodies.push([url, JSON.parse(opts.body), opts.keepalive]);
    return Promise.resolve({ ok: true });
  });
  const { getData } = await startTimeline([{ type: VirtualTools, level: CUP, post_url: '/save', time_limit_s: null }]);
  game().place(SOLUTION.tool, ...SOLUTION.position);
  expect(bodies[0]).toEqual(['/save', expect.objectContaining({ type: 'placement', success: true }), true]);
  await clickTarget(document.querySelector('#vt-next'));
  expect(bodies.map((b) => b[1].type)).toEqual(['placement', 'end']);
  expect(getData().values()[0].unsent_posts).toBeGreaterThanOrEqual(0);
  delete global.fetch;
});

test('a missing level is refused with a message, and data-only simulation works', async () => {
  const { expectFinished, getData } = await simulateTimeline([{ type: VirtualTools, level: CUP, level_name: 'CupCart' }]);
  await expectFinished();
  expect(getData().values()[0]).toMatchObject({ level: 'CupCart', solved: false, n_attempts: 0 });
  const plugin = new VirtualTools({ getProgress: () => ({}) });
  expect(() => plugin.trial(document.createElement('div'), { level: null })).toThrow(/level/);
});
