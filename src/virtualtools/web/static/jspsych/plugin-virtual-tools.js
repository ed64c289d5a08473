// jsPsych plugin (jsPsych 7 and 8): one trial = one level of the Tools game, played with the
// same game component and physics core as the experiment server's own page (game.js, vtcore.js;
// load both before this file). Every placement, illegal click and reset is reported the moment
// it happens -- to `on_placement`/`on_event` and, with `post_url`, POSTed -- so a crash or a
// closed tab loses nothing; the trial's data holds every attempt.
//
// In a page: <script src="vtcore.js">, <script src="game.js">, then this file; it defines
// the global `jsPsychVirtualTools`. Under Node (tests): require() it; it requires 'jspsych'.
(function (root, factory) {
  if (typeof module === 'object' && module.exports) module.exports = factory(require('jspsych'));
  else root.jsPsychVirtualTools = factory(root.jsPsychModule);
})(typeof self !== 'undefined' ? self : this, function (jspsych) {
  'use strict';
  const T = jspsych.ParameterType;

  const info = {
    name: 'virtual-tools',
    version: '1.0.0',
    parameters: {
      /** The level, in the level format (what the server's /api/levels/NAME returns). */
      level: { type: T.OBJECT, default: undefined },
      /** The level's name, recorded in the data (default: the level's own name field). */
      level_name: { type: T.STRING, default: null },
      /** Above the scene; default: the level's success text. */
      prompt: { type: T.HTML_STRING, default: null },
      /** Seconds after which the participant may move on unsolved (the paper: 120); null: no limit. */
      time_limit_s: { type: T.FLOAT, default: 120 },
      /** Seconds after which the trial ends by itself; null: never. */
      end_after_s: { type: T.FLOAT, default: null },
      /** End the trial when the goal is reached (after `success_delay_ms`); otherwise success
       *  enables the button at once (the paper: move on right after success). */
      end_on_success: { type: T.BOOL, default: false },
      success_delay_ms: { type: T.INT, default: 1500 },
      /** Before moving on is allowed (the paper's playground: 30 s and 2 placements). */
      min_time_s: { type: T.FLOAT, default: 0 },
      min_placements: { type: T.INT, default: 0 },
      allow_reset: { type: T.BOOL, default: true },
      show_timer: { type: T.BOOL, default: true },
      button_label: { type: T.STRING, default: 'Next level' },
      /** Called with each placement (and illegal click) record as it happens. */
      on_placement: { type: T.FUNCTION, default: null },
      /** Called with every record: placement, illegal, reset, success_seen, end. */
      on_event: { type: T.FUNCTION, default: null },
      /** POST every record as JSON to this URL as it happens (retried; keepalive). */
      post_url: { type: T.STRING, default: null },
      post_headers: { type: T.OBJECT, default: {} },
      /** Pointer types that place tools ('touch' is opt-in). */
      pointer_types: { type: T.STRING, array: true, default: ['mouse', 'pen'] },
      /** Piloting aid: physics this many times faster than the world clock (1-20). */
      speed: { type: T.FLOAT, default: 1 },
    },
    data: {
      level: { type: T.STRING },
      solved: { type: T.BOOL },
      n_attempts: { type: T.INT },
      /** Each legal placement: attempt, tool, x, y (world units, y up), time_ms, success. */
      attempts: { type: T.COMPLEX, array: true },
      illegal_clicks: { type: T.COMPLEX, array: true },
      resets_ms: { type: T.INT, array: true },
      time_to_solve_ms: { type: T.INT },
      ended_by: { type: T.STRING },
      engine: { type: T.STRING },
      unsent_posts: { type: T.INT },
    },
  };

  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'onclick') e.addEventListener('click', v);
      else e.setAttribute(k, v);
    }
    for (const c of children) e.append(c);
    return e;
  }

  function fmt(s) {
    const m = Math.floor(s / 60);
    return `${m}:${String(Math.floor(s % 60)).padStart(2, '0')}`;
  }

  class VirtualToolsPlugin {
    constructor(jsPsych) {
      this.jsPsych = jsPsych;
    }

    trial(display_element, trial) {
      const Game = globalThis.Game;
      const core = globalThis.VTCore;
      if (!Game || !core) throw new Error('jsPsychVirtualTools: load vtcore.js and game.js before the plugin');
      if (!trial.level || typeof trial.level !== 'object') throw new Error('jsPsychVirtualTools: the `level` parameter (the level JSON) is required');
      const name = trial.level_name || trial.level.name || 'level';
      const t0 = performance.now();
      const ms = () => Math.round(performance.now() - t0);
      const attempts = [];
      const illegal = [];
      const resets = [];
      let solvedAt = null;
      let ended = false;
      let posts = 0; // POSTs not (yet) acknowledged

      const post = (rec, tries = 0) => {
        posts++;
        fetch(trial.post_url, {
          method: 'POST',
          headers: { 'Content-Type': 'application/json', ...trial.post_headers },
          body: JSON.stringify(rec),
          keepalive: true,
        })
          .then((r) => {
            if (!r.ok) throw new Error(`HTTP ${r.status}`);
            posts--;
          })
          .catch(() => {
            posts--;
            if (tries < 4) setTimeout(() => post(rec, tries + 1), 500 * 2 ** tries);
          });
      };
      const report = (rec) => {
        rec = { level: name, trial_index: this.jsPsych.getProgress().current_trial_global, ...rec };
        if (trial.on_event) trial.on_event(rec);
        if (trial.on_placement && (rec.type === 'placement' || rec.type === 'illegal')) trial.on_placement(rec);
        if (trial.post_url) post(rec);
      };

      const prompt = trial.prompt ?? (trial.level.sucText || 'Get the red object into the green area.');
      const timer = el('span', { class: 'vt-timer', id: 'vt-timer' });
      const note = el('div', { class: 'vt-note', id: 'vt-note' });
      const next = el('button', { class: 'jspsych-btn', id: 'vt-next', disabled: '' }, trial.button_label);
      const reset = el('button', { class: 'jspsych-btn', id: 'vt-reset' }, 'Reset');
      const holder = el('div', { class: 'vt-scene' });
      const bar = el('div', { class: 'vt-bar' }, trial.allow_reset ? reset : '', next);
      display_element.replaceChildren(el('div', { class: 'vt-trial' }, el('div', { class: 'vt-bar' }, el('span', { class: 'vt-prompt' }, ''), timer), holder, bar, note));
      display_element.querySelector('.vt-prompt').innerHTML = prompt;
      if (!trial.show_timer) timer.hidden = true;

      const canMoveOn = (s) =>
        s >= trial.min_time_s && attempts.length >= trial.min_placements && (solvedAt !== null || trial.time_limit_s === null || s >= trial.time_limit_s);
      const update = () => {
        const s = ms() / 1000;
        timer.textContent = trial.time_limit_s ? `${fmt(s)} / ${fmt(trial.time_limit_s)}` : fmt(s);
        if (canMoveOn(s)) next.removeAttribute('disabled');
        if (trial.end_after_s !== null && s >= trial.end_after_s) end('time_out');
      };

      let game = null;
      let interval = null;
      const end = (why) => {
        if (ended) return;
        ended = true;
        clearInterval(interval);
        if (game) game.destroy();
        VirtualToolsPlugin.current = null;
        const data = {
          level: name,
          solved: solvedAt !== null,
          n_attempts: attempts.length,
          attempts: attempts.map(({ type, legal, ...a }) => a),
          illegal_clicks: illegal.map(({ type, legal, ...a }) => a),
          resets_ms: resets,
          time_to_solve_ms: solvedAt,
          ended_by: why,
          engine: String(core.ENGINE || ''),
          unsent_posts: posts,
        };
        report({ type: 'end', time_ms: ms(), solved: data.solved, n_attempts: data.n_attempts, ended_by: why });
        display_element.replaceChildren();
        this.jsPsych.finishTrial(data);
      };

      game = new Game(holder, {
        level: trial.level,
        speed: trial.speed,
        pointerTypes: trial.pointer_types,
        onPlace: (tool, x, y, success) => {
          const rec = { type: 'placement', attempt: attempts.length, tool, x, y, time_ms: ms(), success, legal: true };
          attempts.push(rec);
          if (success && solvedAt === null) solvedAt = rec.time_ms;
          note.textContent = '';
          report(rec);
          update();
        },
        onIllegal: (tool, x, y, reason) => {
          const rec = { type: 'illegal', tool, x, y, time_ms: ms(), reason, legal: false };
          illegal.push(rec);
          note.textContent = "You can't place the tool there.";
          report(rec);
        },
        onReset: () => {
          resets.push(ms());
          note.textContent = '';
          report({ type: 'reset', time_ms: ms() });
        },
        onSuccess: () => {
          note.textContent = 'Success!';
          report({ type: 'success_seen', time_ms: ms() });
          if (trial.end_on_success) this.jsPsych.pluginAPI.setTimeout(() => end('success'), trial.success_delay_ms);
        },
      });
      // For tests and pilots: the running game (world positions <-> screen points).
      VirtualToolsPlugin.current = game;
      reset.addEventListener('click', () => game.reset());
      next.addEventListener('click', () => end('button'));
      interval = setInterval(update, 250);
      update();

    }

    // jsPsych's simulation mode: data-only gives a trial with no attempts (merged with the
    // simulation options' data); visual runs the trial as is, for a person or a script.
    simulate(trial, simulation_mode, simulation_options, load_callback) {
      if (simulation_mode === 'visual') {
        this.trial(this.jsPsych.getDisplayElement(), trial);
        load_callback && load_callback();
        return;
      }
      const data = {
        level: trial.level_name || (trial.level && trial.level.name) || 'level',
        solved: false,
        n_attempts: 0,
        attempts: [],
        illegal_clicks: [],
        resets_ms: [],
        time_to_solve_ms: null,
        ended_by: 'time_out',
        engine: '',
        unsent_posts: 0,
        ...((simulation_options && simulation_options.data) || {}),
      };
      load_callback && load_callback();
      this.jsPsych.finishTrial(data);
    }
  }
  VirtualToolsPlugin.info = info;
  VirtualToolsPlugin.current = null;
  return VirtualToolsPlugin;
});
