// A small seeded PRNG (sfc32, seeded through splitmix32) so that every noisy draw is
// reproducible from one 32-bit seed, in node and in the browser alike.
'use strict';

function splitmix32(a) {
  return function next() {
    a = (a + 0x9e3779b9) | 0;
    let z = a;
    z = Math.imul(z ^ (z >>> 16), 0x85ebca6b);
    z = Math.imul(z ^ (z >>> 13), 0xc2b2ae35);
    return (z ^ (z >>> 16)) >>> 0;
  };
}

function makeRng(seed) {
  const init = splitmix32(Number(seed) >>> 0);
  let a = init();
  let b = init();
  let c = init();
  let d = init();
  function uint32() {
    const t = (((a + b) | 0) + d) | 0;
    d = (d + 1) | 0;
    a = b ^ (b >>> 9);
    b = (c + (c << 3)) | 0;
    c = (c << 21) | (c >>> 11);
    c = (c + t) | 0;
    return t >>> 0;
  }
  // Uniform on the open interval (0, 1), 53 bits.
  function uniform() {
    const hi = uint32() >>> 5;
    const lo = uint32() >>> 6;
    return (hi * 67108864 + lo + 0.5) / 9007199254740992;
  }
  function normal(mean, sd) {
    // Box-Muller; one draw per call keeps the stream simple to reason about.
    const u = uniform();
    const v = uniform();
    return mean + sd * Math.sqrt(-2 * Math.log(u)) * Math.cos(2 * Math.PI * v);
  }
  // Normal truncated below at lo, by rejection (bounded; the bound is never met in practice).
  function truncNormalAbove(mean, sd, lo) {
    for (let i = 0; i < 10000; i++) {
      const x = normal(mean, sd);
      if (x >= lo) return x;
    }
    return lo;
  }
  return { uint32, uniform, normal, truncNormalAbove };
}

module.exports = { makeRng };
