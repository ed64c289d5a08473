//! The core's seeded generator (`rng.js`: sfc32 seeded through splitmix32) and the draws the
//! noise model makes from it, with V8's `Math.log` (fdlibm's `__ieee754_log`, which V8 ports
//! in `ieee754.cc`) so that every draw has the JS core's bits. Written from rng.js and from
//! fdlibm's e_log.c (Sun Microsystems, freely redistributable; see NOTICE).

/// sfc32 seeded by four splitmix32 outputs (rng.js `makeRng`).
#[derive(Clone, Debug)]
pub struct Rng {
    a: u32,
    b: u32,
    c: u32,
    d: u32,
}

fn splitmix32(state: &mut u32) -> u32 {
    *state = state.wrapping_add(0x9e37_79b9);
    let mut z = *state;
    z = (z ^ (z >> 16)).wrapping_mul(0x85eb_ca6b);
    z = (z ^ (z >> 13)).wrapping_mul(0xc2b2_ae35);
    z ^ (z >> 16)
}

impl Rng {
    pub fn new(seed: u32) -> Rng {
        let mut s = seed;
        let a = splitmix32(&mut s);
        let b = splitmix32(&mut s);
        let c = splitmix32(&mut s);
        let d = splitmix32(&mut s);
        Rng { a, b, c, d }
    }

    pub fn uint32(&mut self) -> u32 {
        let t = self.a.wrapping_add(self.b).wrapping_add(self.d);
        self.d = self.d.wrapping_add(1);
        self.a = self.b ^ (self.b >> 9);
        self.b = self.c.wrapping_add(self.c << 3);
        self.c = self.c.rotate_left(21); // (c << 21) | (c >>> 11)
        self.c = self.c.wrapping_add(t);
        t
    }

    /// Uniform on (0, 1), 53 bits.
    pub fn uniform(&mut self) -> f64 {
        let hi = (self.uint32() >> 5) as f64;
        let lo = (self.uint32() >> 6) as f64;
        (hi * 67108864.0 + lo + 0.5) / 9007199254740992.0
    }

    /// Box-Muller, one draw per call: mean + sd * sqrt(-2 log u) * cos(2 pi v).
    pub fn normal(&mut self, mean: f64, sd: f64) -> f64 {
        let u = self.uniform();
        let v = self.uniform();
        mean + sd * (-2.0 * log(u)).sqrt() * crate::trig::cos(2.0 * std::f64::consts::PI * v)
    }

    /// A normal draw truncated below at `lo`, by rejection (at most 10,000 tries, then `lo`).
    pub fn trunc_normal_above(&mut self, mean: f64, sd: f64, lo: f64) -> f64 {
        for _ in 0..10000 {
            let x = self.normal(mean, sd);
            if x >= lo {
                return x;
            }
        }
        lo
    }
}

const LN2_HI: f64 = f64::from_bits(0x3fe62e42_fee00000);
const LN2_LO: f64 = f64::from_bits(0x3dea39ef_35793c76);
const TWO54: f64 = f64::from_bits(0x43500000_00000000);
const LG1: f64 = f64::from_bits(0x3fe55555_55555593);
const LG2: f64 = f64::from_bits(0x3fd99999_9997fa04);
const LG3: f64 = f64::from_bits(0x3fd24924_94229359);
const LG4: f64 = f64::from_bits(0x3fcc71c5_1d8e78af);
const LG5: f64 = f64::from_bits(0x3fc74664_96cb03de);
const LG6: f64 = f64::from_bits(0x3fc39a09_d078c69f);
const LG7: f64 = f64::from_bits(0x3fc2f112_df3e5244);

fn hi(x: f64) -> i32 {
    (x.to_bits() >> 32) as u32 as i32
}
fn lo(x: f64) -> u32 {
    x.to_bits() as u32
}
fn with_hi(x: f64, h: i32) -> f64 {
    f64::from_bits(((h as u32 as u64) << 32) | lo(x) as u64)
}

/// fdlibm's `__ieee754_log` (V8's `Math.log`), step for step.
pub fn log(mut x: f64) -> f64 {
    let mut hx = hi(x);
    let lx = lo(x);
    let mut k: i32 = 0;
    if hx < 0x0010_0000 {
        if ((hx & 0x7fff_ffff) as u32 | lx) == 0 {
            return f64::NEG_INFINITY; // log(+-0) = -inf
        }
        if hx < 0 {
            return f64::NAN; // log(-#) = NaN
        }
        k -= 54;
        x *= TWO54; // subnormal: scale up
        hx = hi(x);
    }
    if hx >= 0x7ff0_0000 {
        return x + x;
    }
    k += (hx >> 20) - 1023;
    hx &= 0x000f_ffff;
    let i = (hx + 0x95f64) & 0x10_0000;
    x = with_hi(x, hx | (i ^ 0x3ff0_0000)); // normalise x or x/2
    k += i >> 20;
    let f = x - 1.0;
    if (0x000f_ffff & (2 + hx)) < 3 {
        // |f| < 2^-20
        if f == 0.0 {
            if k == 0 {
                return 0.0;
            }
            let dk = k as f64;
            return dk * LN2_HI + dk * LN2_LO;
        }
        let r = f * f * (0.5 - f64::from_bits(0x3fd5_5555_5555_5555) * f);
        if k == 0 {
            return f - r;
        }
        let dk = k as f64;
        return dk * LN2_HI - ((r - dk * LN2_LO) - f);
    }
    let s = f / (2.0 + f);
    let dk = k as f64;
    let z = s * s;
    let mut i = hx - 0x6147a;
    let w = z * z;
    let j = 0x6b851 - hx;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    i |= j;
    let r = t2 + t1;
    if i > 0 {
        let hfsq = 0.5 * f * f;
        if k == 0 {
            f - (hfsq - s * (hfsq + r))
        } else {
            dk * LN2_HI - ((hfsq - (s * (hfsq + r) + dk * LN2_LO)) - f)
        }
    } else if k == 0 {
        f - s * (f - r)
    } else {
        dk * LN2_HI - ((s * (f - r) - dk * LN2_LO) - f)
    }
}
