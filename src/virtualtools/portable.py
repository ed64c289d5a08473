"""Floating-point functions that give the same bits on every CPU, for everything that decides.

Why: a run must be a function of (configuration, level, seed) alone, but the usual
implementations of the transcendental functions are chosen by the CPU at run time. numpy
dispatches ``exp``, ``log``, ``sin``, ``power``... to SIMD kernels (AVX-512 ones misround
``exp`` in about 5 % of cases, glibc's in 0.04 %); glibc picks FMA or SSE2 variants of ``exp``,
``log``, ``pow``, ``sin``, ``atan2`` by ifunc (they disagree in about 0.07 % of cases); scipy's
``ndtr``/``ndtri`` call those; BLAS kernels (``np.dot``, ``@``, ``np.corrcoef``) sum in an
order set by the CPU; and Python's own ``sum`` of floats is compensated from 3.12 on. A
last-bit difference in a policy's width moves a sampled position, and then every later
decision of the run (docs/agents.md, "Portable runs").

What this module uses: only IEEE-754 basic operations, each correctly rounded on every
conforming CPU (+, -, *, /, sqrt; numpy applies each ufunc on its own and never fuses a
multiply with an add, and neither does CPython), exact operations (``frexp``, ``ldexp``,
``rint``, comparisons, bit views), in a fixed order.

* :func:`exp`, :func:`log`: correctly rounded but for inputs within about 2^-85 of a rounding
  boundary (double-double evaluation, Tang's table method), so they equal glibc's wherever
  glibc rounds correctly and never depend on the machine.
* :func:`ndtr`, :func:`ndtri`: cephes's (S. L. Moshier; as scipy.special computes them, the
  same polynomials in the same order) on :func:`exp` and :func:`log`: equal to scipy's but
  where glibc misrounds.
* :func:`sin`, :func:`cos`, :func:`atan2`: correctly rounded, in decimal (scalar; for the
  few calls of level building and observations).
* :func:`hypot`: correctly rounded (double-double), scalar.
* :func:`powi`: integer powers, correctly rounded (double-double).
* :func:`seq_sum`: left-to-right float sum, the order of Python 3.11's ``sum``.

numpy's own reductions (``sum``, ``mean``, ``std`` along an axis) are portable and stay in
use: ``add.reduce`` sums in an order fixed by the array's shape (pairwise blocks of eight), the
same C code for every dispatch target, with no reassociation. So are the Generator's draws
(``random``, ``uniform``, ``integers``, ``choice``, ``normal``): IEEE arithmetic on the bit
stream (the normal's ziggurat consults libm only to accept a rare wedge or tail draw).
"""

from __future__ import annotations

import decimal
import math
import struct
from functools import cache
from typing import Any

import numpy as np

# ----- double-double primitives (elementwise; Dekker, Knuth) -----------------------------------
_SPLIT = 134217729.0  # 2^27 + 1


def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _fast_two_sum(a, b):  # |a| >= |b|
    s = a + b
    return s, b - (s - a)


def _split(a):
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def _two_prod(a, b):
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _dd(d: decimal.Decimal) -> tuple[float, float]:
    """A decimal as the nearest double-double."""
    hi = float(d)
    return hi, float(d - decimal.Decimal(hi))


def _truncate(x: float, bits: int) -> float:
    """x with only its ``bits`` leading significand bits (so that small multiples are exact)."""
    (n,) = struct.unpack("<q", struct.pack("<d", x))
    (t,) = struct.unpack("<d", struct.pack("<q", n & ~((1 << (53 - bits)) - 1)))
    return t


def _context() -> decimal.Context:
    return decimal.Context(prec=60, rounding=decimal.ROUND_HALF_EVEN)


@cache
def _tables() -> dict[str, Any]:
    """Tables and split constants, computed once in decimal (integer arithmetic: no libm)."""
    ctx = _context()
    ln2 = ctx.ln(decimal.Decimal(2))
    step = ctx.divide(ln2, decimal.Decimal(1024))
    l1 = _truncate(float(step), 32)
    l2 = _truncate(float(ctx.subtract(step, decimal.Decimal(l1))), 32)
    l3 = float(ctx.subtract(ctx.subtract(step, decimal.Decimal(l1)), decimal.Decimal(l2)))
    t = [_dd(ctx.exp(ctx.multiply(step, decimal.Decimal(j)))) for j in range(1024)]
    ln2_hi = _truncate(float(ln2), 42)
    logs = [_dd(ctx.ln(ctx.divide(decimal.Decimal(j), decimal.Decimal(1024)))) for j in range(_LOG_J0, _LOG_J1 + 1)]
    return {
        "inv_step": float(ctx.divide(decimal.Decimal(1), step)),
        "l": (l1, l2, l3),
        "exp_hi": np.array([a for a, _ in t]),
        "exp_lo": np.array([b for _, b in t]),
        "ln2": (ln2_hi, float(ctx.subtract(ln2, decimal.Decimal(ln2_hi)))),
        "log_hi": np.array([a for a, _ in logs]),
        "log_lo": np.array([b for _, b in logs]),
    }


_LOG_J0, _LOG_J1 = 724, 1449  # log's table: c = j/1024 over [sqrt(1/2), sqrt(2)]
_EXP_MAX = 709.782712893384  # exp overflows above (the largest x with a finite exp)
_EXP_MIN = -745.1332191019412  # exp is 0 below


def _out(x: Any, y: np.ndarray) -> Any:
    """The result in the caller's kind: a float for a scalar, else an array."""
    return float(y) if np.ndim(x) == 0 and not isinstance(x, np.ndarray) else y


def exp(x: Any) -> Any:
    """e**x, correctly rounded (see the module note); a float for a scalar, else an array."""
    a = np.asarray(x, dtype=float)
    tab = _tables()
    l1, l2, l3 = tab["l"]
    inside = (a <= _EXP_MAX) & (a >= _EXP_MIN)  # False for nan
    plain = bool(inside.all())
    v = a if plain else np.where(inside, a, 0.0)
    n = np.rint(v * tab["inv_step"])
    ni = n.astype(np.int64)
    j, m = ni & 1023, ni >> 10
    # r = v - n * ln2/1024 in double-double: n * l1 and n * l2 are exact (32-bit constants).
    r_hi, r_lo = _two_sum(v - n * l1, -(n * l2))
    r_lo = r_lo - n * l3
    r_hi, r_lo = _fast_two_sum(r_hi, r_lo)
    # exp(r) - 1 for |r| <= ln2/2048: r in double-double, the rest (< 6e-8) in double, whose
    # rounding (< 2^-77 of the result) leaves a wrong rounding about once in 10^7 calls.
    sq = r_hi * r_hi
    rest = 0.5 * sq + sq * r_hi * (1.0 / 6.0 + r_hi * (1.0 / 24.0 + r_hi * (1.0 / 120.0)))
    p_hi, e = _fast_two_sum(r_hi, rest)
    p_lo = e + (r_lo + r_hi * r_lo)
    # 2^(j/1024) * (1 + p)
    t_hi, t_lo = tab["exp_hi"][j], tab["exp_lo"][j]
    q_hi, q_lo = _two_prod(t_hi, p_hi)
    s_hi, s_lo = _two_sum(t_hi, q_hi)
    y = s_hi + (s_lo + (q_lo + (t_lo + t_hi * p_lo + t_lo * p_hi)))
    y = np.ldexp(y, m.astype(np.int32))
    if not plain:
        y = np.where(inside, y, np.where(a > _EXP_MAX, np.inf, np.where(a < _EXP_MIN, 0.0, np.nan)))
    return _out(x, y)


def log(x: Any) -> Any:
    """The natural logarithm, correctly rounded (module note); log(0) = -inf, log(x < 0) = nan."""
    a = np.asarray(x, dtype=float)
    tab = _tables()
    ok = (a >= 2.2250738585072014e-308) & (a <= 1.7976931348623157e308)  # positive, normal
    plain = bool(ok.all())
    if plain:
        v, sub = a, None
    else:
        ok = np.isfinite(a) & (a > 0)
        v = np.where(ok, a, 1.0)
        sub = v < 2.2250738585072014e-308  # subnormal: scale up first (exactly)
        v = np.where(sub, v * (2.0**54 * sub), v)
    f, e = np.frexp(v)  # v = f * 2^e, f in [0.5, 1)
    f, e = f * 2.0, e - 1  # f in [1, 2)
    high = f > 1.4142135623730951
    f = np.where(high, f * 0.5, f)
    e = e + high
    if sub is not None:
        e = e - np.where(sub, 54, 0)
    jf = np.rint(f * 1024.0)
    c = jf / 1024.0
    d = f - c  # exact (Sterbenz)
    r_hi = d / c
    ph, pl = _two_prod(r_hi, c)
    r_lo = ((d - ph) - pl) / c
    # log1p(r) for |r| < 7e-4: r - r^2/2 in double-double, the rest (to r^8) in double.
    sq_hi, sq_lo = _two_prod(r_hi, r_hi)
    t = r_hi * sq_hi
    t = t * (1.0 / 3.0 - r_hi * (0.25 - r_hi * (0.2 - r_hi * (1.0 / 6.0 - r_hi * (1.0 / 7.0 - r_hi * 0.125)))))
    a_hi, a_err = _two_sum(r_hi, -0.5 * sq_hi)
    a_lo = a_err + (r_lo - (0.5 * sq_lo + r_hi * r_lo) + t)
    # e * ln2 + log(c) + log1p(r)
    idx = jf.astype(np.int64) - _LOG_J0
    c_hi, c_lo = tab["log_hi"][idx], tab["log_lo"][idx]
    ln2_hi, ln2_lo = tab["ln2"]
    ef = e.astype(float)
    s1, e1 = _two_sum(ef * ln2_hi, c_hi)
    s2, e2 = _two_sum(s1, a_hi)
    y = s2 + (e1 + e2 + (ef * ln2_lo + c_lo + a_lo))
    if not plain:
        y = np.where(ok, y, np.where(a == 0, -np.inf, np.where(a == np.inf, np.inf, np.nan)))
    return _out(x, y)


def powi(base: Any, k: Any) -> Any:
    """base**k for integers k >= 0 (broadcast), correctly rounded but for near-halfway cases
    (double-double binary powering)."""
    b = np.asarray(base, dtype=float)
    kk = np.asarray(k)
    if not np.issubdtype(kk.dtype, np.integer) or (kk < 0).any():
        raise ValueError(f"powi takes integer exponents >= 0, got {k!r}")
    b, kk = np.broadcast_arrays(b, kk.astype(np.int64))
    acc_hi, acc_lo = np.ones(b.shape), np.zeros(b.shape)
    p_hi, p_lo = b.astype(float), np.zeros(b.shape)
    rest = kk.copy()
    while (rest > 0).any():
        odd = (rest & 1) == 1
        m_hi, m_lo = _dd_mul(acc_hi, acc_lo, p_hi, p_lo)
        acc_hi, acc_lo = np.where(odd, m_hi, acc_hi), np.where(odd, m_lo, acc_lo)
        rest = rest >> 1
        if (rest > 0).any():
            p_hi, p_lo = _dd_mul(p_hi, p_lo, p_hi, p_lo)
    y = acc_hi + acc_lo
    y = np.where(np.isfinite(acc_hi), y, acc_hi)
    return float(y) if np.ndim(y) == 0 and not isinstance(base, np.ndarray) and not isinstance(k, np.ndarray) else y


def _dd_mul(a_hi, a_lo, b_hi, b_lo):
    with np.errstate(invalid="ignore", over="ignore"):
        p, e = _two_prod(a_hi, b_hi)
        e = e + (a_hi * b_lo + a_lo * b_hi)
        s, err = _fast_two_sum(p, e)
    return s, np.where(np.isfinite(s), err, 0.0)


def seq_sum(values: Any) -> float:
    """The float sum of ``values`` left to right from 0.0: Python 3.11's ``sum``, on every
    version (3.12's is compensated)."""
    s = 0.0
    for v in values:
        s += float(v)
    return s


def hypot(x: float, y: float) -> float:
    """sqrt(x*x + y*y), correctly rounded but for near-halfway cases, without overflow."""
    x, y = abs(float(x)), abs(float(y))
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if math.isnan(x) or math.isnan(y):
        return math.nan
    if x < y:
        x, y = y, x
    if x == 0.0:
        return 0.0
    e = math.frexp(x)[1]
    x, y = math.ldexp(x, -e), math.ldexp(y, -e)  # x in [0.5, 1)
    a_hi, a_lo = _two_prod(x, x)
    b_hi, b_lo = _two_prod(y, y)
    h, lo = _two_sum(a_hi, b_hi)
    lo += a_lo + b_lo
    h, lo = _fast_two_sum(h, lo)
    s = math.sqrt(h)
    p, q = _two_prod(s, s)
    return math.ldexp(s + ((h - p) - q + lo) / (2.0 * s), e)


# ----- normal distribution (cephes; see the module note) -----------------------------------------
def _coefs(text: str) -> tuple[float, ...]:
    """Coefficients as printed in cephes (Python parses a literal to the nearest double, as C does)."""
    return tuple(float(t) for t in text.split())


def _polevl(x, coef):
    a = coef[0]
    for c in coef[1:]:
        a = a * x + c
    return a


def _p1evl(x, coef):
    a = x + coef[0]
    for c in coef[1:]:
        a = a * x + c
    return a


_NDTR_P = _coefs(
    """2.46196981473530512524e-10 5.64189564831068821977e-1 7.46321056442269912687e0
    4.86371970985681366614e1 1.96520832956077098242e2 5.26445194995477358631e2 9.34528527171957607540e2
    1.02755188689515710272e3 5.57535335369399327526e2"""
)
_NDTR_Q = _coefs(
    """1.32281951154744992508e1 8.67072140885989742329e1 3.54937778887819891062e2 9.75708501743205489753e2
    1.82390916687909736289e3 2.24633760818710981792e3 1.65666309194161350182e3 5.57535340817727675546e2"""
)
_NDTR_R = _coefs(
    """5.64189583547755073984e-1 1.27536670759978104416e0 5.01905042251180477414e0 6.16021097993053585195e0
    7.40974269950448939160e0 2.97886665372100240670e0"""
)
_NDTR_S = _coefs(
    """2.26052863220117276590e0 9.39603524938001434673e0 1.20489539808096656605e1 1.70814450747565897222e1
    9.60896809063285878198e0 3.36907645100081516050e0"""
)
_NDTR_T = _coefs(
    """9.60497373987051638749e0 9.00260197203842689217e1 2.23200534594684319226e3 7.00332514112805075473e3
    5.55923013010394962768e4"""
)
_NDTR_U = _coefs(
    """3.35617141647503099647e1 5.21357949780152679795e2 4.59432382970980127987e3 2.26290000613890934246e4
    4.92673942608635921086e4"""
)
_MAXLOG = 7.09782712893383996843e2


def ndtr(a: Any) -> Any:
    """The standard normal CDF (cephes ``ndtr``: erf inside |a| < sqrt(2), erfc outside)."""
    v = np.asarray(a, dtype=float)
    x = v * 0.70710678118654752440
    z = np.abs(x)
    out = np.full(v.shape, np.nan)
    inner = z < 1.0
    xi = x[inner]
    zz = xi * xi
    out[inner] = 0.5 + 0.5 * (xi * _polevl(zz, _NDTR_T) / _p1evl(zz, _NDTR_U))
    outer = z >= 1.0  # NaN is in neither
    zo = z[outer]
    q = -zo * zo
    e = exp(np.where(q < -_MAXLOG, 0.0, q))
    near = zo < 8.0
    p = np.where(near, _polevl(zo, _NDTR_P), _polevl(zo, _NDTR_R))
    d = np.where(near, _p1evl(zo, _NDTR_Q), _p1evl(zo, _NDTR_S))
    with np.errstate(invalid="ignore"):  # inf / inf where |a| is infinite, discarded below
        y = np.where(q < -_MAXLOG, 0.0, 0.5 * ((e * p) / d))
    out[outer] = np.where(x[outer] > 0, 1.0 - y, y)
    return _out(a, out)


_NDTRI_P0 = _coefs(
    """-5.99633501014107895267e1 9.80010754185999661536e1 -5.66762857469070293439e1
    1.39312609387279679503e1 -1.23916583867381258016e0"""
)
_NDTRI_Q0 = _coefs(
    """1.95448858338141759834e0 4.67627912898881538453e0 8.63602421390890590575e1 -2.25462687854119370527e2
    2.00260212380060660359e2 -8.20372256168333339912e1 1.59056225126211695515e1
    -1.18331621121330003142e0"""
)
_NDTRI_P1 = _coefs(
    """4.05544892305962419923e0 3.15251094599893866154e1 5.71628192246421288162e1 4.40805073893200834700e1
    1.46849561928858024014e1 2.18663306850790267539e0 -1.40256079171354495875e-1
    -3.50424626827848203418e-2 -8.57456785154685413611e-4"""
)
_NDTRI_Q1 = _coefs(
    """1.57799883256466749731e1 4.53907635128879210584e1 4.13172038254672030440e1 1.50425385692907503408e1
    2.50464946208309415979e0 -1.42182922854787788574e-1 -3.80806407691578277194e-2
    -9.33259480895457427372e-4"""
)
_NDTRI_P2 = _coefs(
    """3.23774891776946035970e0 6.91522889068984211695e0 3.93881025292474443415e0 1.33303460815807542389e0
    2.01485389549179081538e-1 1.23716634817820021358e-2 3.01581553508235416007e-4
    2.65806974686737550832e-6 6.23974539184983293730e-9"""
)
_NDTRI_Q2 = _coefs(
    """6.02427039364742014255e0 3.67983563856160859403e0 1.37702099489081330271e0 2.16236993594496635890e-1
    1.34204006088543189037e-2 3.28014464682127739104e-4 2.89247864745380683936e-6
    6.79019408009981274425e-9"""
)
_EXP_M2 = 0.13533528323661269189  # exp(-2)
_S2PI = 2.50662827463100050242e0


def ndtri(p: Any) -> Any:
    """The inverse of :func:`ndtr` (cephes ``ndtri``): -inf at 0, inf at 1, nan outside [0, 1]."""
    y0 = np.asarray(p, dtype=float)
    out = np.full(y0.shape, np.nan)
    out[y0 == 0.0] = -np.inf
    out[y0 == 1.0] = np.inf
    live = (y0 > 0.0) & (y0 < 1.0)
    flip = y0 > 1.0 - _EXP_M2
    y = np.where(flip, 1.0 - y0, y0)
    central = live & (y > _EXP_M2)
    w = y[central] - 0.5
    w2 = w * w
    out[central] = (w + w * (w2 * _polevl(w2, _NDTRI_P0) / _p1evl(w2, _NDTRI_Q0))) * _S2PI
    tail = live & ~central
    yt = y[tail]
    x = np.sqrt(-2.0 * log(yt))
    x0 = x - log(x) / x
    z = 1.0 / x
    x1 = np.where(
        x < 8.0,
        z * _polevl(z, _NDTRI_P1) / _p1evl(z, _NDTRI_Q1),
        z * _polevl(z, _NDTRI_P2) / _p1evl(z, _NDTRI_Q2),
    )
    xt = x0 - x1
    out[tail] = np.where(flip[tail], xt, -xt)
    return _out(p, out)


# ----- trigonometry, correctly rounded (scalar, in decimal: for cold paths) ---------------------
_TRIG_PREC = 45  # digits: the decimal result is within 1e-45 of the true value before rounding


@cache
def _pi() -> decimal.Decimal:
    """pi to 800 digits (Machin's formula), enough to reduce any double exactly."""
    ctx = decimal.Context(prec=810)

    def atan_inv(k: int) -> decimal.Decimal:
        term, s, n, tiny = ctx.divide(1, k), decimal.Decimal(0), 1, decimal.Decimal(10) ** -815
        while term > tiny:  # every operation through ctx: decimal's operators round to 28 digits
            step = ctx.divide(term, n)
            s = ctx.add(s, step) if n % 4 == 1 else ctx.subtract(s, step)
            term, n = ctx.divide(term, k * k), n + 2
        return s

    return ctx.multiply(4, ctx.subtract(ctx.multiply(4, atan_inv(5)), atan_inv(239)))


def _reduced(x: float) -> tuple[int, decimal.Decimal]:
    """x = n * pi/2 + r with |r| <= pi/4, r in decimal."""
    ctx = decimal.Context(prec=810)
    half = ctx.divide(_pi(), 2)
    d = decimal.Decimal(x)
    n = int(ctx.divide(d, half).to_integral_value(rounding=decimal.ROUND_HALF_EVEN))
    return n, ctx.subtract(d, ctx.multiply(n, half))


def _sin_cos_series(r: decimal.Decimal, odd: bool) -> decimal.Decimal:
    ctx = decimal.Context(prec=_TRIG_PREC + 5)
    r2 = ctx.multiply(r, r)
    term = r if odd else decimal.Decimal(1)
    total, k = term, 1 if odd else 0
    small = decimal.Decimal(10) ** -(_TRIG_PREC + 3)
    while True:
        term = ctx.minus(ctx.divide(ctx.multiply(term, r2), (k + 1) * (k + 2)))
        k += 2
        total = ctx.add(total, term)
        if not term or ctx.abs(term) < ctx.multiply(ctx.abs(total), small):
            return total


def _trig(x: float, shift: int) -> float:
    x = float(x)
    if not math.isfinite(x):
        return math.nan
    if x == 0.0:
        return x if shift == 0 else 1.0
    n, r = _reduced(x)
    q = (n + shift) & 3
    v = _sin_cos_series(r, odd=q in (0, 2))
    return -float(v) if q >= 2 else float(v)


def sin(x: float) -> float:
    """sin(x), correctly rounded."""
    return _trig(x, 0)


def cos(x: float) -> float:
    """cos(x), correctly rounded."""
    return _trig(x, 1)


def _atan(z: decimal.Decimal, ctx: decimal.Context) -> decimal.Decimal:
    """atan(z) for 0 <= z (decimal)."""
    if z > 1:
        return ctx.subtract(ctx.divide(_pi(), 2), _atan(ctx.divide(1, z), ctx))
    halvings = 0
    while z > decimal.Decimal("0.1"):  # atan(z) = 2 atan(z / (1 + sqrt(1 + z^2)))
        z = ctx.divide(z, ctx.add(1, ctx.sqrt(ctx.add(1, ctx.multiply(z, z)))))
        halvings += 1
    z2, term, total, n = ctx.multiply(z, z), z, z, 1
    small = decimal.Decimal(10) ** -(ctx.prec - 2)
    while True:
        term = ctx.minus(ctx.multiply(term, z2))
        n += 2
        step = ctx.divide(term, n)
        total = ctx.add(total, step)
        if not step or ctx.abs(step) < ctx.multiply(ctx.abs(total), small):
            return ctx.multiply(total, 2**halvings)


_PI = 3.141592653589793  # pi rounded to a double; pi/2, pi/4 and 3pi/4 below are exact from it


def atan2(y: float, x: float) -> float:
    """atan2(y, x), correctly rounded; signed zeros and infinities as C99 specifies."""
    x, y = float(x), float(y)
    if math.isnan(x) or math.isnan(y):
        return math.nan
    neg_x, neg_y = math.copysign(1.0, x) < 0, math.copysign(1.0, y) < 0
    special = None
    if y == 0.0:
        special = _PI if neg_x else 0.0
    elif x == 0.0 or (math.isinf(y) and not math.isinf(x)):
        special = _PI / 2
    elif math.isinf(x):
        special = (3 * _PI / 4 if neg_x else _PI / 4) if math.isinf(y) else _PI if neg_x else 0.0
    if special is not None:
        return -special if neg_y else special
    ctx = decimal.Context(prec=_TRIG_PREC + 5)
    a = _atan(ctx.divide(decimal.Decimal(abs(y)), decimal.Decimal(abs(x))), ctx)
    if neg_x:
        a = ctx.subtract(_pi(), a)
    return float(a) if y > 0 else -float(a)
