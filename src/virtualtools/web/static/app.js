// The procedure (S1.1), driven by the server's state: consent, instructions, playground,
// practice, main levels, debrief, completion code. Every action goes through the outbox; moving
// on waits until everything is acknowledged ("saving…"). A reload resumes the same stage and
// level, the level's clock still running.
//
// One page plays a session at a time (docs/experiments.md): each page load gets a page id
// from the server and takes the session over. A page another one has taken over learns it at
// once in this browser (a BroadcastChannel), within 3 s from another device (it polls), and from
// the acknowledgement of anything it sends; it then stops taking input and says so, with a
// button to take the session back. Nothing it had recorded is lost: its outbox still delivers.
'use strict';

const $ = (sel) => document.querySelector(sel);
const params = new URLSearchParams(location.search);
const app = { sent: [], outbox: null, sid: null, token: null, page: null, state: null, game: null, t0: 0, base: 0, timer: null, blocked: false };
window.vtApp = app;
const POLL_MS = 3000; // how often a page asks whether it still plays the session

function el(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== false && v !== null && v !== undefined) e.setAttribute(k, v === true ? '' : v);
  }
  for (const k of kids) e.append(k);
  return e;
}

function setSaving(n) {
  $('#saving').hidden = n === 0;
  document.querySelectorAll('button.moveon').forEach((b) => (b.dataset.saving = n > 0 ? '1' : ''));
  document.querySelectorAll('button.moveon').forEach(refreshButton);
}

function refreshButton(b) {
  b.disabled = b.dataset.saving === '1' || b.dataset.blocked === '1';
}

// Milliseconds since the current level started (the server's clock at load, then ours).
function levelMs() {
  return Math.round(app.base + (performance.now() - app.t0));
}

function send(type, payload, ms) {
  // What this page sent, for tests and debugging (the outbox holds only the unacknowledged).
  app.sent.push({ type, payload, page: app.page });
  return app.outbox.push(type, payload, ms === undefined ? levelMs() : ms);
}

// The page's view is behind the server's (another page moved on): fetch the state, show it.
async function outOfStep(ack, ev) {
  if (ev.page === app.page && !app.blocked) await refresh();
}

// Another page plays the session now: take no more input, say so, offer to take it back.
function superseded() {
  if (app.blocked) return;
  block(
    'This study is open in another tab or window',
    'Please go on there. Everything you did here is saved. If that tab or window is closed, you can go on here instead.',
    el('button', { id: 'takeover', onclick: () => takeOver() }, 'Go on here instead'),
  );
}

function block(title, text, ...buttons) {
  app.blocked = true;
  if (app.game) app.game.destroy(), (app.game = null);
  clearInterval(app.timer);
  const note = $('#blocked');
  note.replaceChildren(el('div', { class: 'text' }, el('h2', {}, title), el('p', {}, text), el('div', {}, ...buttons)));
  note.hidden = false;
}

async function takeOver() {
  const start = await api('/api/session', { PROLIFIC_PID: params.get('PROLIFIC_PID'), STUDY_ID: params.get('STUDY_ID'), SESSION_ID: params.get('SESSION_ID') });
  app.page = start.page;
  app.outbox.rename(start.page);
  if (app.bc) app.bc.postMessage({ type: 'takeover', page: app.page });
  app.blocked = false;
  $('#blocked').hidden = true;
  await refresh();
}

function fatal(detail) {
  block('Something went wrong', `The study page could not save what you did (${detail}). Please reload the page: nothing you did is lost.`, el('button', { onclick: () => location.reload() }, 'Reload'));
}

async function api(path, body) {
  const r = await fetch(path, {
    method: body === undefined ? 'GET' : 'POST',
    headers: { 'Content-Type': 'application/json', 'X-Session-Token': app.token || '' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const data = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(data.detail || `HTTP ${r.status}`);
  return data;
}

async function refresh() {
  await app.outbox.flushed();
  app.state = await api(`/api/session/${app.sid}/state`);
  if (!app.blocked) render();
}

// Send, wait until stored, then ask the server where we are.
async function moveOn(type, payload) {
  const ack = await send(type, payload);
  await refresh();
  return ack;
}

function textPage(title, text, buttons) {
  const main = $('#main');
  main.replaceChildren(el('div', { class: 'text' }, el('h2', {}, title), el('p', {}, text), el('div', {}, ...buttons)));
}

// A page of the study's own text: HTML the server has sanitised (web/sanitize.py).
function htmlPage(title, html, buttons) {
  const body = el('div', { class: 'body' });
  body.innerHTML = html;
  $('#main').replaceChildren(el('div', { class: 'text' }, el('h2', {}, title), body, el('div', {}, ...buttons)));
}

function moveonButton(label, onclick, id) {
  const b = el('button', { class: 'moveon', id, onclick: async () => { b.disabled = true; await onclick(); } }, label);
  b.dataset.saving = app.outbox.pending() ? '1' : '';
  refreshButton(b);
  return b;
}

function render() {
  const st = app.state;
  if (app.game) app.game.destroy(), (app.game = null);
  clearInterval(app.timer);
  app.t0 = performance.now();
  app.base = st.elapsed_ms;
  const p = st.progress;
  $('#progress').textContent = st.stage === 'main' ? `Level ${p.main_done + 1} of ${p.main_total}` : '';
  $('#main').dataset.stage = st.stage;
  $('#title').textContent = st.texts.title;
  const t = st.texts;
  const h = st.texts_html || {};
  if (st.stage === 'consent') {
    htmlPage('Consent', h.consent || '', [
      moveonButton('I agree', () => moveOn('consent', { agree: true, version: t.consent_version }), 'agree'),
      moveonButton('I do not agree', () => moveOn('consent', { agree: false, version: t.consent_version }), 'disagree'),
    ]);
  } else if (st.stage === 'instructions') {
    htmlPage('How to play', h.instructions || '', [moveonButton('Start the playground', () => moveOn('instructions_done'), 'continue')]);
  } else if (st.stage === 'debrief') {
    htmlPage('Thank you', h.debrief || '', [moveonButton('Finish', () => moveOn('debrief_done'), 'finish')]);
  } else if (st.stage === 'end') {
    finish();
  } else {
    playLevel(st);
  }
}

function playLevel(st) {
  const main = $('#main');
  const goalText = st.stage === 'playground' ? 'Playground: there is no goal. Try the tools.' : st.level_json.sucText || 'Get the red object into the green area.';
  const title = st.stage === 'practice' ? 'Practice: ' : '';
  const timer = el('span', { class: 'timer', id: 'timer' });
  const note = el('div', { class: 'note', id: 'note' });
  const next = moveonButton('Next level', () => advance(), 'next');
  const reset = el('button', { id: 'reset', onclick: () => app.game.reset() }, 'Reset');
  const holder = el('div', {});
  main.replaceChildren(el('div', { class: 'game' }, el('div', { class: 'bar' }, el('span', { class: 'goal' }, title + goalText), timer), holder, el('div', { class: 'bar' }, reset, next), note));
  const local = { attempts: st.attempts, solved: st.solved };
  const update = () => {
    const s = levelMs() / 1000;
    const limit = st.time_limit_s;
    timer.textContent = limit ? `${fmt(s)} / ${fmt(limit)}` : fmt(s);
    let ok;
    if (st.stage === 'playground') ok = s >= st.playground.min_seconds && local.attempts >= st.playground.min_placements;
    else ok = local.solved || s >= limit;
    next.dataset.blocked = ok ? '' : '1';
    if (st.stage === 'practice' && !local.solved && s >= limit) next.textContent = 'End the study';
    // S1: after the time limit, people were told they could move on.
    if (st.stage === 'main' && !local.solved && s >= limit && !note.dataset.told) {
      note.dataset.told = '1';
      note.className = 'note moveon-ok';
      note.textContent = `${fmt(limit)} have passed: you may move on to the next level.`;
    }
    refreshButton(next);
  };
  app.game = new Game(holder, {
    level: st.level_json,
    speed: params.get('speed'),
    pointerTypes: params.get('touch') === '1' ? ['mouse', 'pen', 'touch'] : ['mouse', 'pen'],
    onPlace: (tool, x, y, success) => {
      local.attempts++;
      note.textContent = '';
      note.className = 'note';
      send('placement', { level: st.level, tool, x, y, legal: true, success });
      if (success) local.solved = true;
      update();
    },
    onIllegal: (tool, x, y, reason) => {
      note.className = 'note';
      note.textContent = "You can't place the tool there.";
      send('illegal_click', { level: st.level, tool, x, y, legal: false, success: null });
    },
    onReset: () => {
      note.textContent = '';
      send('reset', { level: st.level });
    },
    onSuccess: () => {
      note.className = 'note success';
      note.textContent = st.stage === 'playground' ? '' : 'Success! You can go on to the next level.';
      send('success_seen', { level: st.level });
    },
  });
  update();
  app.timer = setInterval(update, 250);
}

function fmt(s) {
  const m = Math.floor(s / 60);
  const r = Math.floor(s % 60);
  return `${m}:${String(r).padStart(2, '0')}`;
}

async function advance() {
  if (app.game) app.game.stop();
  const ack = await send('advance', { level: app.state.level });
  if (ack && ack.accepted === false) $('#note').textContent = ack.reason;
  await refresh();
}

async function finish() {
  await app.outbox.flushed();
  let done;
  for (;;) {
    try {
      // The server gives the code only when it holds every event and placement this page made.
      const made = app.outbox.made[app.page] || { events: 0, placements: 0 };
      done = await api(`/api/session/${app.sid}/complete`, { next_seq: app.outbox.nextSeq, page: app.page, ...made });
      break;
    } catch (e) {
      await new Promise((r) => setTimeout(r, 1000));
      await app.outbox.flushed();
    }
  }
  const titles = { completed: 'All done', no_consent: 'No consent given', withdrawn: 'You have withdrawn', screened_out: 'The study has ended' };
  const link = el('a', { href: done.redirect, id: 'redirect' }, 'Return to Prolific');
  $('#main').replaceChildren(
    el('div', { class: 'text', id: 'done' }, el('h2', {}, titles[done.status] || 'Done'), el('p', {}, 'Your completion code: ', el('span', { class: 'code', id: 'code' }, done.code)), el('p', {}, link)),
  );
  $('#withdraw').hidden = true;
  clearInterval(app.heartbeat);
  if (params.get('noredirect') !== '1') setTimeout(() => (location.href = done.redirect), 5000);
}

function context() {
  const pointer = matchMedia('(pointer: coarse)').matches ? 'coarse' : matchMedia('(pointer: fine)').matches ? 'fine' : 'none';
  return {
    screen: [screen.width, screen.height],
    window: [window.innerWidth, window.innerHeight],
    dpr: window.devicePixelRatio || 1,
    pointer,
    ua: navigator.userAgent.slice(0, 400),
    // Piloting options in the URL, recorded so that such sessions can be excluded.
    speed: Number(params.get('speed')) || 1,
    touch: params.get('touch') === '1',
  };
}

function checkSize() {
  $('#toosmall').hidden = window.innerWidth >= 640 && window.innerHeight >= 480;
}

async function main() {
  const pid = params.get('PROLIFIC_PID');
  const study = params.get('STUDY_ID');
  const session = params.get('SESSION_ID');
  if (!pid || !study || !session) {
    textPage('Missing study link', 'This page must be opened from the study link (it needs PROLIFIC_PID, STUDY_ID and SESSION_ID).', []);
    return;
  }
  const start = await api('/api/session', { PROLIFIC_PID: pid, STUDY_ID: study, SESSION_ID: session });
  app.sid = start.session_id;
  app.token = start.token;
  app.page = start.page;
  app.outbox = new Outbox({
    sessionId: app.sid,
    token: app.token,
    page: app.page,
    nextSeq: start.state.next_seq,
    onChange: setSaving,
    onSuperseded: superseded,
    onOutOfStep: outOfStep,
    onFatal: fatal,
  });
  // This browser's other tabs of the session stop at once; other devices learn it by polling.
  if (window.BroadcastChannel) {
    app.bc = new BroadcastChannel(`vt-session-${app.sid}`);
    app.bc.onmessage = (m) => m.data && m.data.type === 'takeover' && m.data.page !== app.page && superseded();
    app.bc.postMessage({ type: 'takeover', page: app.page });
  }
  app.poll = setInterval(async () => {
    if (app.blocked || !app.state || app.state.stage === 'end') return;
    const p = await api(`/api/session/${app.sid}/page`).catch(() => null);
    if (p && p.active_page && p.active_page !== app.page) superseded();
  }, POLL_MS);
  // Closing or leaving the page with events not yet stored: the browser asks first.
  window.addEventListener('beforeunload', (e) => {
    if (app.outbox.pending()) {
      e.preventDefault();
      e.returnValue = '';
    }
  });
  app.t0 = performance.now();
  app.base = start.state.elapsed_ms;
  send('context', context());
  // Where the participant was, so that time away from a level can be told (the clock runs on).
  const here = () => (app.state && app.state.level) || null;
  for (const type of ['focus', 'blur']) window.addEventListener(type, () => send(type, { level: here() }));
  document.addEventListener('visibilitychange', () => send('visibility', { state: document.visibilityState, level: here() }));
  window.addEventListener('resize', () => checkSize());
  app.heartbeat = setInterval(() => send('heartbeat', {}), 30000);
  checkSize();
  $('#withdraw').addEventListener('click', async (e) => {
    e.preventDefault();
    if (!confirm('Withdraw from the study? Your data so far is kept unless you ask for it to be deleted.')) return;
    await moveOn('withdraw');
  });
  await refresh();
}

main().catch((e) => textPage('Something went wrong', String(e.message || e), []));
