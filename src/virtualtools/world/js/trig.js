// Deterministic sine and cosine for the bundle.
//
// Chipmunk turns every rotating body's angle into a rotation vector with Math.cos/Math.sin on
// every step, so trajectories depend on the last bit of those functions. Engines disagree there:
// node's V8 (like the browsers of the original experiment) uses the classic fdlibm algorithms,
// while current Chromium builds V8 with other trigonometry that differs in the last bit, which
// makes browser trajectories drift from the original's. The bundle therefore replaces
// Math.sin/Math.cos (in chipmunk-js too, at bundle time) with this implementation of the fdlibm
// algorithms: argument reduction by Cody-Waite with pi/2 split in three parts, then the
// minimax polynomials on [-pi/4, pi/4]. It gives node's results bit for bit (tested), so the
// same placement ends in the same state in node and in every browser.
'use strict';

// The high 32-bit word of a double, through aliased typed arrays (of either endianness).
const f64 = new Float64Array(1);
const i32 = new Int32Array(f64.buffer);
f64[0] = 1;
const HI = i32[1] === 0x3ff00000 ? 1 : 0;
const LO = 1 - HI;
function hi(x) {
  f64[0] = x;
  return i32[HI];
}
function fromHi(h) {
  i32[HI] = h;
  i32[LO] = 0;
  return f64[0];
}

const S1 = -1.66666666666666324348e-1;
const S2 = 8.33333333332248946124e-3;
const S3 = -1.98412698298579493134e-4;
const S4 = 2.75573137070700676789e-6;
const S5 = -2.50507602534068634195e-8;
const S6 = 1.58969099521155010221e-10;

const C1 = 4.16666666666666019037e-2;
const C2 = -1.38888888888741095749e-3;
const C3 = 2.48015872894767294178e-5;
const C4 = -2.75573143513906633035e-7;
const C5 = 2.08757232129817482790e-9;
const C6 = -1.13596475577881948265e-11;

// sin on [-pi/4, pi/4] of x + y (y the tail of the reduced argument, used when iy is 1).
function kernelSin(x, y, iy) {
  const ix = hi(x) & 0x7fffffff;
  if (ix < 0x3e400000 && (x | 0) === 0) return x;
  const z = x * x;
  const v = z * x;
  const r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  if (iy === 0) return x + v * (S1 + z * r);
  return x - (z * (0.5 * y - v * r) - y - v * S1);
}

function kernelCos(x, y) {
  const ix = hi(x) & 0x7fffffff;
  if (ix < 0x3e400000 && (x | 0) === 0) return 1;
  const z = x * x;
  const r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  if (ix < 0x3fd33333) return 1 - (0.5 * z - (z * r - x * y));
  const qx = ix > 0x3fe90000 ? 0.28125 : fromHi(ix - 0x00200000);
  const hz = 0.5 * z - qx;
  const a = 1 - qx;
  return a - (hz - (z * r - x * y));
}

const INV_PIO2 = 6.36619772367581382433e-1;
const PIO2_1 = 1.57079632673412561417;
const PIO2_1T = 6.07710050650619224932e-11;
const PIO2_2 = 6.07710050630396597660e-11;
const PIO2_2T = 2.02226624879595063154e-21;
const PIO2_3 = 2.02226624871116645580e-21;
const PIO2_3T = 8.47842766036889956997e-32;
// High words of n * pi/2 for n = 1..32, where the quick reduction could cancel.
const NPIO2_HW = [
  0x3ff921fb, 0x400921fb, 0x4012d97c, 0x401921fb, 0x401f6a7a, 0x4022d97c, 0x4025fdbb, 0x402921fb,
  0x402c463a, 0x402f6a7a, 0x4031475c, 0x4032d97c, 0x40346b9c, 0x4035fdbb, 0x40378fdb, 0x403921fb,
  0x403ab41b, 0x403c463a, 0x403dd85a, 0x403f6a7a, 0x40407e4c, 0x4041475c, 0x4042106c, 0x4042d97c,
  0x4043a28c, 0x40446b9c, 0x404534ac, 0x4045fdbb, 0x4046c6cb, 0x40478fdb, 0x404858eb, 0x404921fb,
];

// x = n * pi/2 + (y0 + y1); returns n, writes y0, y1 into out. Only for |x| <= 2^19 * pi/2.
function remPio2(x, out) {
  const hx = hi(x);
  const ix = hx & 0x7fffffff;
  if (ix < 0x4002d97c) {
    // |x| < 3pi/4: n = +-1, with extra precision next to pi/2 itself.
    if (hx > 0) {
      let z = x - PIO2_1;
      if (ix !== 0x3ff921fb) {
        out[0] = z - PIO2_1T;
        out[1] = z - out[0] - PIO2_1T;
      } else {
        z -= PIO2_2;
        out[0] = z - PIO2_2T;
        out[1] = z - out[0] - PIO2_2T;
      }
      return 1;
    }
    let z = x + PIO2_1;
    if (ix !== 0x3ff921fb) {
      out[0] = z + PIO2_1T;
      out[1] = z - out[0] + PIO2_1T;
    } else {
      z += PIO2_2;
      out[0] = z + PIO2_2T;
      out[1] = z - out[0] + PIO2_2T;
    }
    return -1;
  }
  const t0 = Math.abs(x);
  const n = (t0 * INV_PIO2 + 0.5) | 0;
  const fn = n;
  let r = t0 - fn * PIO2_1;
  let w = fn * PIO2_1T;
  if (n < 32 && ix !== NPIO2_HW[n - 1]) {
    out[0] = r - w;
  } else {
    const j = ix >> 20;
    out[0] = r - w;
    let i = j - ((hi(out[0]) >> 20) & 0x7ff);
    if (i > 16) {
      let t = r;
      w = fn * PIO2_2;
      r = t - w;
      w = fn * PIO2_2T - (t - r - w);
      out[0] = r - w;
      i = j - ((hi(out[0]) >> 20) & 0x7ff);
      if (i > 49) {
        t = r;
        w = fn * PIO2_3;
        r = t - w;
        w = fn * PIO2_3T - (t - r - w);
        out[0] = r - w;
      }
    }
  }
  out[1] = r - out[0] - w;
  if (hx < 0) {
    out[0] = -out[0];
    out[1] = -out[1];
    return -n;
  }
  return n;
}

const LARGE = 0x413921fb; // 2^19 * pi/2: beyond this (never reached by a body's angle) use Math
const native = Math; // not rewritten by the bundler, unlike Math.sin/Math.cos
const y = [0, 0];

function sin(x) {
  const ix = hi(x) & 0x7fffffff;
  if (ix <= 0x3fe921fb) return kernelSin(x, 0, 0);
  if (ix >= 0x7ff00000) return x - x;
  if (ix > LARGE) return native.sin(x);
  const n = remPio2(x, y);
  switch (n & 3) {
    case 0:
      return kernelSin(y[0], y[1], 1);
    case 1:
      return kernelCos(y[0], y[1]);
    case 2:
      return -kernelSin(y[0], y[1], 1);
    default:
      return -kernelCos(y[0], y[1]);
  }
}

function cos(x) {
  const ix = hi(x) & 0x7fffffff;
  if (ix <= 0x3fe921fb) return kernelCos(x, 0);
  if (ix >= 0x7ff00000) return x - x;
  if (ix > LARGE) return native.cos(x);
  const n = remPio2(x, y);
  switch (n & 3) {
    case 0:
      return kernelCos(y[0], y[1]);
    case 1:
      return -kernelSin(y[0], y[1], 1);
    case 2:
      return -kernelCos(y[0], y[1]);
    default:
      return kernelSin(y[0], y[1], 1);
  }
}

module.exports = { sin, cos };
