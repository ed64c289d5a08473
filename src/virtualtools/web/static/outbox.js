// The outbox: every event is kept in memory and in localStorage until the server has
// acknowledged it (after its commit), sent one at a time in sequence order, retried with
// back-off. A reload picks up what was not yet acknowledged and sends it first.
'use strict';

class Outbox {
  constructor(sessionId, token, nextSeq, onChange) {
    this.sid = sessionId;
    this.token = token;
    this.key = `vt-outbox-${sessionId}`;
    this.onChange = onChange || (() => {});
    this.queue = [];
    try {
      this.queue = JSON.parse(localStorage.getItem(this.key) || '[]');
    } catch (e) {
      this.queue = [];
    }
    this.queue = this.queue.filter((e) => e.seq >= nextSeq);
    this.nextSeq = this.queue.length ? this.queue[this.queue.length - 1].seq + 1 : nextSeq;
    this.sending = false;
    this.waiters = [];
    this.acks = [];
    this.delay = 250;
    this.save();
    this.pump();
  }

  save() {
    try {
      localStorage.setItem(this.key, JSON.stringify(this.queue));
    } catch (e) {
      // Storage full or disabled: the memory queue still holds everything.
    }
    this.onChange(this.queue.length);
  }

  // Queue one event; returns a promise of its acknowledgement.
  push(type, payload, clientMs) {
    const ev = { seq: this.nextSeq++, type, payload: payload || {}, client_ms: clientMs === undefined ? null : clientMs };
    this.queue.push(ev);
    this.save();
    const p = new Promise((resolve) => this.waiters.push([ev.seq, resolve]));
    this.pump();
    return p;
  }

  pending() {
    return this.queue.length;
  }

  // Resolves once every queued event is acknowledged.
  flushed() {
    if (!this.queue.length) return Promise.resolve();
    const last = this.queue[this.queue.length - 1].seq;
    return new Promise((resolve) => this.waiters.push([last, resolve]));
  }

  settle(seq, ack) {
    const keep = [];
    for (const [s, resolve] of this.waiters) {
      if (s <= seq) resolve(ack);
      else keep.push([s, resolve]);
    }
    this.waiters = keep;
  }

  async pump() {
    if (this.sending) return;
    this.sending = true;
    try {
      while (this.queue.length) {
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
          this.settle(ev.seq, ack);
          continue;
        }
        if (r.status >= 500 || r.status === 429) {
          await this.backoff();
          continue;
        }
        const body = await r.json().catch(() => ({}));
        if (r.status === 409 && typeof body.expected === 'number' && body.expected > ev.seq) {
          // Stored before (its acknowledgement was lost): drop what the server already has.
          while (this.queue.length && this.queue[0].seq < body.expected) this.queue.shift();
          this.save();
          this.settle(body.expected - 1, { seq: body.expected - 1, stored: true });
          continue;
        }
        if (r.status === 409 && typeof body.expected === 'number') {
          // The server expects an earlier number (nothing of ours got lost server-side):
          // renumber what is queued from there.
          let s = body.expected;
          for (const q of this.queue) q.seq = s++;
          this.nextSeq = s;
          this.save();
          continue;
        }
        // Refused (the flow moved on, or the event is malformed): log it and go on.
        console.warn('event refused', ev, r.status, body.detail);
        this.queue.shift();
        this.save();
        this.settle(ev.seq, { seq: ev.seq, stored: false, refused: body.detail || r.status });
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
