// The outbox: every event is kept in memory and in localStorage until the server has
// acknowledged it (after its commit), sent one at a time in sequence order, retried with
// back-off. Nothing is ever dropped (docs/experiments.md, "One page at a time"):
//
// * Each page (a load, a reload, a tab) keeps its queue under a key of its own, so two tabs
//   never overwrite each other's. A page that died with events unsent (a reload, a closed tab)
//   leaves its queue behind; the next page of the session in this browser adopts it, under a
//   lock so that only one does, keeps it under its own key and sends it (each event still
//   names the page that made it).
// * A sequence number another page used first (409, `expected`) renumbers the queue from the
//   number the server expects, and the events go again; a network failure or a 5xx is retried
//   with the same number (a replay gets its original acknowledgement, never a second copy).
// * An acknowledgement can say that another page now plays the session (`superseded`) or that
//   the event was stored but out of step with the session: the page is told (onSuperseded,
//   onOutOfStep) and resynchronises or stops taking input.
// * Any other refusal (a malformed event: a bug) stops the outbox with the event kept and the
//   page told (onFatal), which blocks with a visible message.
'use strict';

const ALIVE_MS = 4000; // a page whose heartbeat in localStorage is older than this is dead

class Outbox {
  constructor(opts) {
    this.sid = opts.sessionId;
    this.token = opts.token;
    this.page = opts.page;
    this.onChange = opts.onChange || (() => {});
    this.onSuperseded = opts.onSuperseded || (() => {});
    this.onOutOfStep = opts.onOutOfStep || (() => {});
    this.onFatal = opts.onFatal || (() => {});
    this.nextSeq = opts.nextSeq;
    this.queue = [];
    this.made = {}; // page -> {events, placements}: what each of this page's ids made
    this.sending = false;
    this.stopped = false;
    this.waiters = [];
    this.acks = [];
    this.delay = 250;
    try {
      // The page this tab had before (a reload): its queue is adopted at once.
      this.previous = sessionStorage.getItem(`vt-page-${this.sid}`);
    } catch (e) {
      this.previous = null;
    }
    this.alive();
    this.aliveTimer = setInterval(() => this.alive(), 1000);
    this.adoptTimer = setInterval(() => this.pump(), 3000); // the pump adopts, between two sends
    addEventListener('pagehide', () => this.dying());
    this.pump();
  }

  key(page) {
    return `vt-outbox-${this.sid}-${page}`;
  }

  alive() {
    try {
      localStorage.setItem(`vt-alive-${this.sid}-${this.page}`, String(Date.now()));
      sessionStorage.setItem(`vt-page-${this.sid}`, this.page);
    } catch (e) {
      // Storage disabled: the memory queue still holds everything.
    }
  }

  dying() {
    try {
      localStorage.setItem(`vt-alive-${this.sid}-${this.page}`, '0');
    } catch (e) {}
  }

  // A new page id for this page (it took the session over again); what is queued keeps its own.
  rename(page) {
    const old = this.page;
    this.page = page;
    this.alive();
    this.save();
    try {
      localStorage.removeItem(this.key(old));
      localStorage.removeItem(`vt-alive-${this.sid}-${old}`);
    } catch (e) {}
  }

  save() {
    // Everything queued, adopted events too, under this page's key: alive while it is.
    try {
      localStorage.setItem(this.key(this.page), JSON.stringify(this.queue));
    } catch (e) {
      // Storage full or disabled: the memory queue still holds everything.
    }
    this.onChange(this.queue.length);
  }

  // Take over the queues that dead pages of this session left in this browser. Only from the
  // pump, between two sends: adopted events go first, each tried at its own number before any
  // renumbering (it may be stored already, its acknowledgement lost with the page).
  async adopt() {
    const run = async () => {
      const prefix = `vt-outbox-${this.sid}-`;
      const previous = this.previous;
      const found = [];
      for (let i = 0; i < localStorage.length; i++) {
        const k = localStorage.key(i);
        if (!k || !k.startsWith(prefix)) continue;
        const page = k.slice(prefix.length);
        if (page === this.page) continue;
        const stamp = Number(localStorage.getItem(`vt-alive-${this.sid}-${page}`) || 0);
        // This tab's own previous page (a reload) is dead at once; another tab's when silent.
        if (page !== previous && Date.now() - stamp < ALIVE_MS) continue;
        found.push(page);
      }
      if (!found.length) return;
      const taken = [];
      for (const page of found) {
        try {
          taken.push(...JSON.parse(localStorage.getItem(this.key(page)) || '[]'));
        } catch (e) {}
        localStorage.removeItem(this.key(page));
        localStorage.removeItem(`vt-alive-${this.sid}-${page}`);
      }
      this.queue.unshift(...taken);
      this.save();
    };
    try {
      if (navigator.locks) await navigator.locks.request(`vt-adopt-${this.sid}`, run);
      else await run();
    } catch (e) {
      // Storage disabled: nothing was left behind here.
    }
  }

  // Queue one event of this page; returns a promise of its acknowledgement.
  push(type, payload, clientMs) {
    const ev = { seq: this.nextSeq++, type, payload: payload || {}, client_ms: clientMs === undefined ? null : clientMs, page: this.page };
    const made = (this.made[this.page] = this.made[this.page] || { events: 0, placements: 0 });
    made.events++;
    if (type === 'placement' || type === 'illegal_click') made.placements++;
    this.queue.push(ev);
    this.save();
    const p = new Promise((resolve) => this.waiters.push([ev, resolve]));
    this.pump();
    return p;
  }

  pending() {
    return this.queue.length;
  }

  // Resolves once every queued event is acknowledged.
  flushed() {
    if (!this.queue.length) return Promise.resolve();
    const last = this.queue[this.queue.length - 1];
    return new Promise((resolve) => this.waiters.push([last, resolve]));
  }

  // Waiters hold the event itself (its seq may change when renumbered); an event leaves the
  // queue only when it is acknowledged.
  settle(ack) {
    this.waiters = this.waiters.filter(([e, resolve]) => (this.queue.includes(e) ? true : (resolve(ack), false)));
  }

  renumber(from) {
    let s = from;
    for (const q of this.queue) q.seq = s++;
    this.nextSeq = s;
    this.save();
  }

  async pump() {
    if (this.sending || this.stopped) return;
    this.sending = true;
    try {
      for (;;) {
        await this.adopt();
        if (!this.queue.length || this.stopped) break;
        const ev = this.queue[0];
        let r;
        try {
          r = await fetch(`/api/session/${this.sid}/events`, {
            method: 'POST',
            headers: { 'Content-Type': 'application/json', 'X-Session-Token': this.token },
            body: JSON.stringify(ev),
          });
        } catch (e) {
          await this.backoff();
          continue;
        }
        if (r.status === 200) {
          const ack = await r.json();
          this.queue.shift();
          this.acks.push(ack);
          this.delay = 250;
          this.save();
          this.settle(ack);
          if (ack.superseded && ev.page === this.page) this.onSuperseded();
          if (ack.accepted === false && ack.out_of_step) this.onOutOfStep(ack, ev);
          continue;
        }
        if (r.status >= 500 || r.status === 429) {
          await this.backoff();
          continue;
        }
        const body = await r.json().catch(() => ({}));
        if (r.status === 409 && typeof body.expected === 'number') {
          // Another page used the number first (or a gap): the server says where to go on.
          this.renumber(Math.max(body.expected, 0));
          continue;
        }
        // Refused (malformed: a bug). Kept, and the page says so and stops.
        this.stopped = true;
        this.onFatal(body.detail || `HTTP ${r.status}`, ev);
      }
    } finally {
      this.sending = false;
    }
  }

  backoff() {
    const d = this.delay;
    this.delay = Math.min(this.delay * 2, 5000);
    return new Promise((resolve) => setTimeout(resolve, d));
  }
}

window.Outbox = Outbox;
