// fdlibm's constants as fdlibm (and trig.js) write them.
#![allow(clippy::excessive_precision, clippy::approx_constant, clippy::eq_op)]

//! fdlibm sine and cosine, as `src/virtualtools/world/js/trig.js` implements them for the JS
//! core (the same algorithms, constants and operation order): Cody-Waite reduction by pi/2
//! split in three parts, then the minimax kernels on [-pi/4, pi/4]. The JS core injects these
//! for every `Math.sin`/`Math.cos` in the bundle, chipmunk-js included, so a body's rotation
//! vector is the same to the bit here.

#[inline]
fn hi(x: f64) -> i32 {
    (x.to_bits() >> 32) as u32 as i32
}

#[inline]
fn from_hi(h: i32) -> f64 {
    f64::from_bits((h as u32 as u64) << 32)
}

const S1: f64 = -1.66666666666666324348e-1;
const S2: f64 = 8.33333333332248946124e-3;
const S3: f64 = -1.98412698298579493134e-4;
const S4: f64 = 2.75573137070700676789e-6;
const S5: f64 = -2.50507602534068634195e-8;
const S6: f64 = 1.58969099521155010221e-10;

const C1: f64 = 4.16666666666666019037e-2;
const C2: f64 = -1.38888888888741095749e-3;
const C3: f64 = 2.48015872894767294178e-5;
const C4: f64 = -2.75573143513906633035e-7;
const C5: f64 = 2.08757232129817482790e-9;
const C6: f64 = -1.13596475577881948265e-11;

// `(x | 0) === 0` in the JS: ToInt32 of a double below 2^-27 in magnitude is always 0.
#[inline]
fn kernel_sin(x: f64, y: f64, iy: i32) -> f64 {
    let ix = hi(x) & 0x7fffffff;
    if ix < 0x3e400000 && (x as i32) == 0 {
        return x;
    }
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    if iy == 0 {
        return x + v * (S1 + z * r);
    }
    x - (z * (0.5 * y - v * r) - y - v * S1)
}

#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let ix = hi(x) & 0x7fffffff;
    if ix < 0x3e400000 && (x as i32) == 0 {
        return 1.0;
    }
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    if ix < 0x3fd33333 {
        return 1.0 - (0.5 * z - (z * r - x * y));
    }
    let qx = if ix > 0x3fe90000 { 0.28125 } else { from_hi(ix - 0x00200000) };
    let hz = 0.5 * z - qx;
    let a = 1.0 - qx;
    a - (hz - (z * r - x * y))
}

const INV_PIO2: f64 = 6.36619772367581382433e-1;
const PIO2_1: f64 = 1.57079632673412561417;
const PIO2_1T: f64 = 6.07710050650619224932e-11;
const PIO2_2: f64 = 6.07710050630396597660e-11;
const PIO2_2T: f64 = 2.02226624879595063154e-21;
const PIO2_3: f64 = 2.02226624871116645580e-21;
const PIO2_3T: f64 = 8.47842766036889956997e-32;
const NPIO2_HW: [i32; 32] = [
    0x3ff921fb, 0x400921fb, 0x4012d97c, 0x401921fb, 0x401f6a7a, 0x4022d97c, 0x4025fdbb, 0x402921fb, 0x402c463a,
    0x402f6a7a, 0x4031475c, 0x4032d97c, 0x40346b9c, 0x4035fdbb, 0x40378fdb, 0x403921fb, 0x403ab41b, 0x403c463a,
    0x403dd85a, 0x403f6a7a, 0x40407e4c, 0x4041475c, 0x4042106c, 0x4042d97c, 0x4043a28c, 0x40446b9c, 0x404534ac,
    0x4045fdbb, 0x4046c6cb, 0x40478fdb, 0x404858eb, 0x404921fb,
];

// x = n * pi/2 + (y0 + y1); returns n. Only for |x| <= 2^19 * pi/2.
fn rem_pio2(x: f64, out: &mut [f64; 2]) -> i32 {
    let hx = hi(x);
    let ix = hx & 0x7fffffff;
    if ix < 0x4002d97c {
        if hx > 0 {
            let mut z = x - PIO2_1;
            if ix != 0x3ff921fb {
                out[0] = z - PIO2_1T;
                out[1] = z - out[0] - PIO2_1T;
            } else {
                z -= PIO2_2;
                out[0] = z - PIO2_2T;
                out[1] = z - out[0] - PIO2_2T;
            }
            return 1;
        }
        let mut z = x + PIO2_1;
        if ix != 0x3ff921fb {
            out[0] = z + PIO2_1T;
            out[1] = z - out[0] + PIO2_1T;
        } else {
            z += PIO2_2;
            out[0] = z + PIO2_2T;
            out[1] = z - out[0] + PIO2_2T;
        }
        return -1;
    }
    let t0 = x.abs();
    let n = (t0 * INV_PIO2 + 0.5) as i32;
    let fnv = n as f64;
    let mut r = t0 - fnv * PIO2_1;
    let mut w = fnv * PIO2_1T;
    if n < 32 && ix != NPIO2_HW[(n - 1) as usize] {
        out[0] = r - w;
    } else {
        let j = ix >> 20;
        out[0] = r - w;
        let mut i = j - ((hi(out[0]) >> 20) & 0x7ff);
        if i > 16 {
            let mut t = r;
            w = fnv * PIO2_2;
            r = t - w;
            w = fnv * PIO2_2T - (t - r - w);
            out[0] = r - w;
            i = j - ((hi(out[0]) >> 20) & 0x7ff);
            if i > 49 {
                t = r;
                w = fnv * PIO2_3;
                r = t - w;
                w = fnv * PIO2_3T - (t - r - w);
                out[0] = r - w;
            }
        }
    }
    out[1] = r - out[0] - w;
    if hx < 0 {
        out[0] = -out[0];
        out[1] = -out[1];
        return -n;
    }
    n
}

// 2^19 * pi/2: beyond it the JS falls back to the runtime's own Math.sin/cos (V8's fdlibm);
// no body's angle gets there, and we refuse rather than guess.
const LARGE: i32 = 0x413921fb;

pub fn sin(x: f64) -> f64 {
    let ix = hi(x) & 0x7fffffff;
    if ix <= 0x3fe921fb {
        return kernel_sin(x, 0.0, 0);
    }
    if ix >= 0x7ff00000 {
        return x - x;
    }
    assert!(ix <= LARGE, "angle beyond 2^19 * pi/2: not ported");
    let mut y = [0.0; 2];
    let n = rem_pio2(x, &mut y);
    match n & 3 {
        0 => kernel_sin(y[0], y[1], 1),
        1 => kernel_cos(y[0], y[1]),
        2 => -kernel_sin(y[0], y[1], 1),
        _ => -kernel_cos(y[0], y[1]),
    }
}

pub fn cos(x: f64) -> f64 {
    let ix = hi(x) & 0x7fffffff;
    if ix <= 0x3fe921fb {
        return kernel_cos(x, 0.0);
    }
    if ix >= 0x7ff00000 {
        return x - x;
    }
    assert!(ix <= LARGE, "angle beyond 2^19 * pi/2: not ported");
    let mut y = [0.0; 2];
    let n = rem_pio2(x, &mut y);
    match n & 3 {
        0 => kernel_cos(y[0], y[1]),
        1 => -kernel_sin(y[0], y[1], 1),
        2 => -kernel_cos(y[0], y[1]),
        _ => kernel_sin(y[0], y[1], 1),
    }
}
