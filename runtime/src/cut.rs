//! Cutting curves to the grid of the filter pieces (the paper's `p^(λx,λy)(t)`, §2.1).
//!
//! A filter's cells lie on the lines `offset + k` (`offset` 0 or ½). A segment is split at every
//! parameter where it crosses such a line, found robustly on the Bernstein coefficients of
//! `coordinate − line` (for conics, of the numerator `X − c·D`): subdivision discards intervals
//! whose coefficients share a sign, and a bracketed bisection refines each isolated sign
//! change. Tangencies (no sign change) need no cut, except a turning point exactly on a line
//! (a cusp there may pass through it); curves lying on a line produce none. The
//! point at each cut is evaluated once and snapped to the line, and both neighbouring pieces
//! end exactly there, so that propagated terms telescope exactly.
//!
//! For the box filter the pieces of Béziers of degree 2 to 7 need not be built at all
//! ([`Cutter::cut_area`]): a piece's in-cell value `∫ (x − x_c) dy` is the difference of an
//! antiderivative `G` of the curve between its cut points (plus `(o_x − x_c) Δy`), so each cut
//! point costs one evaluation of `G`, shared by the pieces on either side, where the other path
//! builds each part from its ends and tangents and runs the kernel on it. `G` is expanded about
//! a recent cut point ([`Expansion`], [`EXPANSION_REACH`]) to keep its rounding that of a piece.

use crate::curve::{ConicPower, Curve, Point, PowerForm, Rest, Segment};

/// A piece of a segment inside one cell, in that cell's local coordinates (`[0,1]²`).
#[derive(Clone, Debug, PartialEq)]
pub struct CutPiece {
    /// Cell index: the cell spans `[offset + cx, offset + cx + 1) × [offset + cy, offset + cy + 1)`.
    pub cell: (i64, i64),
    /// The piece, translated to the cell's local coordinates.
    pub segment: Segment,
}

/// `⌊x⌋` as an integer, saturating like `x.floor() as i64` (NaN gives 0), without the libm
/// call that `floor` costs on targets without SSE 4.1.
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    i.saturating_sub(((i as f64) > x) as i64)
}

/// The index of the cell holding the coordinate `v` on a grid of lines `offset + k`:
/// `⌊v − offset⌋`, clamped to `±10¹⁷` (cells that far out are all outside any window, and the
/// walks' steps from them cannot overflow). Comparisons rather than `f64::clamp` and a plain
/// subtraction rather than [`floor_i64`]'s saturating one: the walks find several per run.
#[inline(always)]
fn cell_index(v: f64, offset: f64) -> i64 {
    let x = clamp_to(v - offset, -1e17, 1e17);
    let i = x as i64;
    i - ((i as f64) > x) as i64
}

/// `⌈x⌉` as an integer, saturating like `x.ceil() as i64` (see [`floor_i64`]).
#[inline(always)]
fn ceil_i64(x: f64) -> i64 {
    let i = x as i64;
    i.saturating_add(((i as f64) < x) as i64)
}

/// `a.max(b)` by one comparison, for numbers that are not NaN: [`f64::max`]'s NaN rules cost
/// about six instructions more, several percent of the hot loops here.
#[inline(always)]
fn max_of(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `a.min(b)` by one comparison, for numbers that are not NaN (see [`max_of`]).
#[inline(always)]
fn min_of(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `t.clamp(lo, hi)` by comparisons (a NaN stays NaN, as with [`f64::clamp`]; see [`max_of`]).
#[inline(always)]
fn clamp_to(t: f64, lo: f64, hi: f64) -> f64 {
    if t < lo {
        lo
    } else if t > hi {
        hi
    } else {
        t
    }
}

/// Largest number of Bernstein coefficients handled on the stack (degree 12, the compiler's
/// limit, plus one).
const MAX_COEFFS: usize = 13;

/// Splits Bernstein coefficients at `t = ½` (de Casteljau), on the stack.
fn halve(c: &[f64]) -> ([f64; MAX_COEFFS], [f64; MAX_COEFFS]) {
    let n = c.len();
    let mut work = [0.0; MAX_COEFFS];
    work[..n].copy_from_slice(c);
    let (mut l, mut r) = ([0.0; MAX_COEFFS], [0.0; MAX_COEFFS]);
    for level in 0..n {
        l[level] = work[0];
        r[n - 1 - level] = work[n - 1 - level];
        for k in 0..n - 1 - level {
            work[k] = 0.5 * (work[k] + work[k + 1]);
        }
    }
    (l, r)
}

/// Roots in `(0, 1)` of the polynomial with Bernstein coefficients `c` where it changes sign.
fn sign_changes(c: &[f64], out: &mut Vec<f64>) {
    fn rec(c: &[f64], t0: f64, t1: f64, depth: u32, out: &mut Vec<f64>) {
        // Sign changes of the coefficients, zeros skipped: by Descartes' rule of signs in the
        // Bernstein basis they bound the roots in the open interval. None: no crossing (this
        // also ends the search for curves lying on the line, whose coefficients are all zero).
        let mut changes = 0;
        let mut last = 0.0f64;
        for &v in c {
            if v != 0.0 {
                if last != 0.0 && (v < 0.0) != (last < 0.0) {
                    changes += 1;
                }
                last = v;
            }
        }
        if changes == 0 {
            return;
        }
        let (a, b) = (c[0], c[c.len() - 1]);
        if changes == 1 && a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0) {
            // Exactly one root (Descartes' rule of signs in the Bernstein basis).
            let t = solve_bracketed(|t| bernstein_eval(c, t), 0.0, 1.0, a, b);
            out.push(t0 + (t1 - t0) * t);
            return;
        }
        if depth >= 40 || t1 - t0 < 1e-14 {
            // A cluster of roots (tangency or multiple root): a sign change overall matters only.
            if (a < 0.0) != (b < 0.0) && a != 0.0 && b != 0.0 {
                out.push(0.5 * (t0 + t1));
            }
            return;
        }
        let n = c.len();
        let (l, r) = halve(c);
        let mid = 0.5 * (t0 + t1);
        rec(&l[..n], t0, mid, depth + 1, out);
        // A root exactly at the midpoint is a crossing if the signs around it differ.
        if l[n - 1] == 0.0 && (l[0] < 0.0) != (r[n - 1] < 0.0) {
            out.push(mid);
        }
        rec(&r[..n], mid, t1, depth + 1, out);
    }
    assert!(c.len() <= MAX_COEFFS, "degree above the supported maximum");
    rec(c, 0.0, 1.0, 0, out);
}

fn bernstein_eval(c: &[f64], t: f64) -> f64 {
    let n = c.len();
    let mut w = [0.0; MAX_COEFFS];
    w[..n].copy_from_slice(c);
    for level in 1..n {
        for k in 0..n - level {
            w[k] += t * (w[k + 1] - w[k]);
        }
    }
    w[0]
}

/// The root of `f` in `[a, b]`, where `f(a) = fa` and `f(b) = fb` have opposite signs: the
/// Illinois variant of regula falsi, with a bisection every third step so that the bracket
/// always shrinks, until it is a few ulps wide.
fn solve_bracketed(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
) -> f64 {
    let mut side = 0;
    for step in 0..200 {
        let mut t = if step % 3 == 2 {
            0.5 * (a + b)
        } else {
            (a * fb - b * fa) / (fb - fa)
        };
        if !(t > a && t < b) {
            t = 0.5 * (a + b);
            if !(t > a && t < b) {
                break;
            }
        }
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if (ft < 0.0) == (fa < 0.0) {
            (a, fa) = (t, ft);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (t, ft);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if b - a <= 4.0 * f64::EPSILON * max_of(max_of(a.abs(), b.abs()), 1e-300) {
            break;
        }
    }
    if fa.abs() <= fb.abs() { a } else { b }
}

/// A polynomial's value and first three derivatives at a point, `(p, p', p'', p''')`.
type Derivs = (f64, f64, f64, f64);

/// A polynomial's first four Taylor coefficients at a point, `(p, p′, p″/2, p‴/6)`.
type Taylor = (f64, f64, f64, f64);

/// The [`Taylor`] coefficients from the [`Derivs`] `(p, p′, p″, p‴)`.
#[inline(always)]
fn taylor((p, d, dd, ddd): Derivs) -> Taylor {
    (p, d, 0.5 * dd, ddd * (1.0 / 6.0))
}

/// [`Derivs`] at `t` of the polynomial with Bernstein coefficients `c` (degree `m = c.len() −
/// 1 ≥ 3`): de Casteljau down to the four values `w₀ … w₃` of the last cubic, one more level to
/// `a₀, a₁, a₂` and to `b₀, b₁`, then `p = b₀ + t (b₁ − b₀)`, `p' = m (b₁ − b₀)`, `p'' = m (m −
/// 1) Δ²a₀`, `p''' = m (m − 1) (m − 2) Δ³w₀`.
fn bernstein_eval_d3(c: &[f64], t: f64) -> Derivs {
    match c.len() {
        5 => bernstein_eval_d3_n::<5>(c, t),
        6 => bernstein_eval_d3_n::<6>(c, t),
        7 => bernstein_eval_d3_n::<7>(c, t),
        8 => bernstein_eval_d3_n::<8>(c, t),
        _ => bernstein_eval_d3_n::<MAX_COEFFS>(c, t),
    }
}

/// [`bernstein_eval_d3`] on the first `c.len() ≤ N` coefficients, in an array of `N` (fixed
/// sizes unroll).
#[inline(always)]
fn bernstein_eval_d3_n<const N: usize>(c: &[f64], t: f64) -> Derivs {
    let n = c.len();
    debug_assert!((4..=N).contains(&n));
    let mut w = [0.0; N];
    w[..n].copy_from_slice(c);
    for level in 1..n - 3 {
        for k in 0..n - level {
            w[k] += t * (w[k + 1] - w[k]);
        }
    }
    let m = (n - 1) as f64;
    let a = [0, 1, 2].map(|k| w[k] + t * (w[k + 1] - w[k]));
    let (b0, b1) = (a[0] + t * (a[1] - a[0]), a[1] + t * (a[2] - a[1]));
    (
        b0 + t * (b1 - b0),
        m * (b1 - b0),
        m * (m - 1.0) * (a[2] - 2.0 * a[1] + a[0]),
        m * (m - 1.0) * (m - 2.0) * (w[3] - 3.0 * (w[2] - w[1]) - w[0]),
    )
}

/// The root in `[t0, t1]` of `A t² + B t + C`, known to change sign there (the values at the
/// ends are `f0`, `f1`): the numerically stable quadratic formula, falling back to bracketing
/// if rounding puts both roots outside.
fn quadratic_root((a, b, c): (f64, f64, f64), (t0, t1): (f64, f64), (f0, f1): (f64, f64)) -> f64 {
    let slack = 1e-12;
    let inside = |t: f64| t >= t0 - slack && t <= t1 + slack;
    if a.abs() <= 1e-14 * (b.abs() + c.abs()) {
        let t = -c / b;
        if inside(t) {
            return clamp_to(t, t0, t1);
        }
    } else {
        let disc = max_of(b * b - 4.0 * a * c, 0.0);
        let q = -0.5 * (b + disc.sqrt().copysign(b));
        // The root sought is where the polynomial rises if `f1 > f0` (derivative `+√disc`),
        // falls otherwise: `(−b ± √disc) / 2a`, which is `q / a` when the sign before the
        // root is the opposite of `b`'s and `c / q` otherwise — one division, chosen before
        // it is made. The other root only if rounding put this one outside.
        let rising = f1 > f0;
        let (num, den) = if rising == (b < 0.0) { (q, a) } else { (c, q) };
        let t = num / den;
        if t.is_finite() && inside(t) {
            return clamp_to(t, t0, t1);
        }
        for t in [q / a, c / q] {
            if t.is_finite() && inside(t) {
                return clamp_to(t, t0, t1);
            }
        }
    }
    solve_bracketed(|t| (a * t + b) * t + c, t0, t1, f0, f1)
}

/// Coefficients of the power forms kept for Béziers of degree 4 to 7 (above, the power
/// basis's coefficients grow like binomials and the Bernstein form is kept).
const POWER_MAX: usize = 8;

/// The power form `Σ kⱼ tʲ` of each coordinate of a Bézier of degree 4 to 7, for evaluating
/// its crossings (by [`estrin_d3`]) and cut points (by Horner's rule) in `O(n)` rather than de
/// Casteljau's `O(n²)`: `kⱼ = C(n, j) Δʲb₀`, the forward differences of the control points.
#[derive(Clone, Copy)]
struct HighPower {
    k: [[f64; POWER_MAX]; 2],
    n: usize,
}

impl HighPower {
    fn of(seg: &Curve) -> Option<HighPower> {
        let p = seg.points();
        if seg.weight().is_some() {
            return None;
        }
        Some(match p.len() {
            5 => HighPower::of_n::<5>(p),
            6 => HighPower::of_n::<6>(p),
            7 => HighPower::of_n::<7>(p),
            8 => HighPower::of_n::<8>(p),
            _ => return None,
        })
    }

    /// [`HighPower::of`] for `N` control points (the loops unrolled, the binomials constants).
    #[inline(always)]
    fn of_n<const N: usize>(p: &[Point]) -> HighPower {
        let mut k = [[0.0; POWER_MAX]; 2];
        for (axis, k) in k.iter_mut().enumerate() {
            let mut d = [0.0; N];
            for (d, q) in d.iter_mut().zip(p) {
                *d = q[axis];
            }
            let mut binomial = 1.0;
            for (j, k) in k[..N].iter_mut().enumerate() {
                *k = binomial * d[0];
                for i in 0..N - 1 - j {
                    d[i] = d[i + 1] - d[i];
                }
                binomial = binomial * (N - 1 - j) as f64 / (j + 1) as f64;
            }
        }
        HighPower { k, n: N }
    }

    /// Per coordinate, the Taylor coefficients about `t` after the constant, `a₁ … a_n`
    /// (zeros after), for `N` coefficients (`n = N − 1`): the power form shifted by repeated
    /// synthetic division.
    #[inline(always)]
    fn taylor_n<const N: usize>(&self, t: f64) -> [[f64; 7]; 2] {
        // A loop over the axes rather than `map`, whose closure stayed a call (4 % of the
        // high-degree scene's render at scale 8).
        let mut out = [[0.0; 7]; 2];
        for (a, mut k) in out.iter_mut().zip(self.k) {
            // After pass `j`, `k[j]` is the coefficient of `s^j` in `p(t + s)`.
            for j in 0..N {
                for i in (j..N - 1).rev() {
                    k[i] += t * k[i + 1];
                }
                if j > 0 {
                    a[j - 1] = k[j];
                }
            }
        }
        out
    }

    /// The point at `t`.
    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        match self.n {
            5 => self.point_n::<5>(t),
            6 => self.point_n::<6>(t),
            7 => self.point_n::<7>(t),
            _ => self.point_n::<8>(t),
        }
    }

    /// [`HighPower::point`] for `N` coefficients.
    #[inline(always)]
    fn point_n<const N: usize>(&self, t: f64) -> Point {
        [horner::<N>(&self.k[0], t), horner::<N>(&self.k[1], t)]
    }
}

/// The point of `seg` at `t`: by its power form where it has one of degree 4 to 7 (`high`, in
/// `O(n)`), else by [`Curve::eval`].
#[inline(always)]
fn point_at(seg: &Curve, high: Option<&HighPower>, t: f64) -> Point {
    match high {
        Some(high) => high.point(t),
        None => seg.eval(t),
    }
}

/// `Σ kⱼ tʲ` over the first `N` coefficients.
#[inline(always)]
fn horner<const N: usize>(k: &[f64; POWER_MAX], t: f64) -> f64 {
    let mut f = k[N - 1];
    for j in (0..N - 1).rev() {
        f = f * t + k[j];
    }
    f
}

/// [`Derivs`] at `t` of `Σ kⱼ tʲ` over the first `N ≤ 8` coefficients `k`, its derivatives'
/// coefficients given (`derivs`), each by Estrin's scheme: `(k₀ + k₁t) + t²(k₂ + k₃t) + t⁴(…)`,
/// three levels of independent multiply-adds where Horner's rule chains `N − 1` (a root
/// search waits on each evaluation: the high-degree scene renders 8 % faster at scale 1).
#[inline(always)]
fn estrin_d3<const N: usize>(
    k: &[f64; POWER_MAX],
    derivs: &[[f64; POWER_MAX]; 3],
    t: f64,
) -> Derivs {
    let (t2, t4) = (t * t, t * t * (t * t));
    // The first `len` coefficients of `c` (`len` a constant once inlined: the zeros fold).
    let estrin = |c: &[f64; POWER_MAX], len: usize| {
        let pair = |i: usize| match (i < len, i + 1 < len) {
            (true, true) => c[i] + c[i + 1] * t,
            (true, false) => c[i],
            _ => 0.0,
        };
        let (q0, q1) = (pair(0) + pair(2) * t2, pair(4) + pair(6) * t2);
        if len > 4 { q0 + q1 * t4 } else { q0 }
    };
    (
        estrin(k, N),
        estrin(&derivs[0], N - 1),
        estrin(&derivs[1], N - 2),
        estrin(&derivs[2], N - 3),
    )
}

/// Coordinate `axis` of a segment, prepared once for its crossings with many lines
/// `axis = c`, in the form its roots are found from (only that form is built: a segment is
/// prepared twice each time it is cut, and most are cut into a few pieces).
enum AxisPoly {
    /// Lines and conics: the crossing condition's Bernstein coefficients before `c` is
    /// subtracted (`X − c D`, whose middle coefficient carries the weight; 1 for lines and
    /// unweighted quadratics), solved in closed form ([`closed_root`]); `n` points.
    Closed { b: [f64; 3], n: usize, weight: f64 },
    /// Cubics: `((k3 t + k2) t + k1) t + k0`.
    Cubic([f64; 4]),
    /// Degrees 4 to 7: the coordinate's power form and its derivatives' ([`HighAxis`]); `n`
    /// coefficients.
    High { axis: HighAxis, n: usize },
    /// Higher degrees: the Bernstein coefficients.
    Bernstein { b: [f64; MAX_COEFFS], n: usize },
}

impl AxisPoly {
    fn new(seg: &Curve, axis: usize, (power, high): Powers) -> AxisPoly {
        let p = seg.points();
        let n = p.len();
        if n <= 3 {
            let mut b = [0.0; 3];
            for (b, q) in b.iter_mut().zip(p) {
                *b = q[axis];
            }
            let weight = seg.weight().unwrap_or(1.0);
            return AxisPoly::Closed { b, n, weight };
        }
        if let Some(pf) = power {
            return AxisPoly::Cubic(pf.axis(axis));
        }
        if let Some(high) = high {
            let axis = HighAxis::of(high, axis);
            return AxisPoly::High { axis, n };
        }
        let mut b = [0.0; MAX_COEFFS];
        for (b, q) in b.iter_mut().zip(p) {
            *b = q[axis];
        }
        AxisPoly::Bernstein { b, n }
    }

    /// A cubic's coordinate's [`Taylor`] coefficients at `t`.
    #[inline(always)]
    fn cubic_taylor(k: &[f64; 4], t: f64) -> Taylor {
        let v = ((k[3] * t + k[2]) * t + k[1]) * t + k[0];
        let d = (3.0 * k[3] * t + 2.0 * k[2]) * t + k[1];
        (v, d, 3.0 * k[3] * t + k[2], k[3])
    }
}

/// The parameter in `[t0, t1]` where the coordinate `v` of a line or a conic (`poly`) equals
/// `c`, `v` being monotone there with `f0 = v(t0) − c` and `f1 = v(t1) − c` of opposite signs:
/// closed forms (a conic's crossing condition `X − c D = 0` is a quadratic). Higher degrees go
/// through [`Cutter::chain`].
fn closed_root(
    (b, n, w): (&[f64; 3], usize, f64),
    c: f64,
    (t0, t1): (f64, f64),
    (f0, f1): (f64, f64),
) -> f64 {
    match n {
        2 => clamp_to((b[0] - c) / (b[0] - b[1]), t0, t1),
        _ => {
            debug_assert_eq!(n, 3, "lines and conics only");
            let b = [b[0] - c, w * (b[1] - c), b[2] - c];
            quadratic_root(
                (b[0] - 2.0 * b[1] + b[2], 2.0 * (b[1] - b[0]), b[0]),
                (t0, t1),
                (f0, f1),
            )
        }
    }
}

/// A starting point for Newton between `t0` and `t1` (in either order), the function's value
/// `f0` at `t0` and `f1` at `t1`: the root `t0 + s` of `f0 + d s + ½ dd s²` nearest the
/// tangent's (which a vanishing `d`, at a turning point, does not have; then the one towards
/// `t1`), else the secant's.
#[inline(always)]
fn taylor_start(f0: f64, d: f64, dd: f64, (t0, t1): (f64, f64), f1: f64) -> f64 {
    let disc = d * d - 2.0 * dd * f0;
    let s = if disc >= 0.0 && d != 0.0 {
        -2.0 * f0 / (d + disc.sqrt().copysign(d))
    } else if d == 0.0 && dd * f0 < 0.0 {
        (-2.0 * f0 / dd).sqrt().copysign(t1 - t0)
    } else {
        -f0 / d
    };
    inside_or_secant(t0 + s, (t0, t1), (f0, f1))
}

/// `t` if it lies strictly between `t0` and `t1` (in either order), else the secant's root
/// through `(t0, f0)` and `(t1, f1)`.
#[inline(always)]
fn inside_or_secant(t: f64, (t0, t1): (f64, f64), (f0, f1): (f64, f64)) -> f64 {
    if t > min_of(t0, t1) && t < max_of(t0, t1) {
        t
    } else {
        (t0 * f1 - t1 * f0) / (f1 - f0)
    }
}

/// The common case of the safeguarded search, without [`newton_bracketed`]'s bookkeeping: up
/// to four steps of Chebyshev's third-order iteration from `start`, `fd(t)` giving the
/// [`Derivs`] of the function at `t`, provided every point stays inside `(t0, t1)`; `None`
/// otherwise, for the safeguarded iteration.
///
/// The step is the root of the function's quadratic Taylor polynomial by series reversion,
/// `h = u − α u²` (`u = −f/f′`, `α = f″/(2f′)`): the root is `u − α u² + (2α² − β) u³ + O(u⁴)`
/// (`β = f‴/(6f′)`), so the step's error is of the third order. It is accepted once the
/// bound `(2α² + |β|) |u|³` on that term (no cancellation) is below an ulp of the point.
#[inline(always)]
fn chebyshev_unguarded(
    fd: impl Fn(f64) -> Derivs,
    (t0, t1): (f64, f64),
    start: f64,
) -> Option<f64> {
    let mut t = start;
    for _ in 0..4 {
        let (f, d, dd, ddd) = fd(t);
        let r = 1.0 / d;
        let (next, done) = chebyshev_step(t, (-f * r, 0.5 * dd * r, ddd * r * (1.0 / 6.0)));
        if !(next > t0 && next < t1) {
            return None;
        }
        if done {
            return Some(next);
        }
        t = next;
    }
    None
}

/// Chebyshev's step from `t` with `u = −f/f′`, `α`, `β` ([`chebyshev_unguarded`]): the next
/// point `t + u − α u²`, and whether it is accepted, the bound `(2α² + |β|) |u|³` below an ulp
/// of it (the caller tests the bracket). Also the step of [`Cutter::chain`]'s roots.
#[inline(always)]
fn chebyshev_step(t: f64, (u, a, b): (f64, f64, f64)) -> (f64, bool) {
    let next = t + u * (1.0 - a * u);
    let ulp = 2.0 * f64::EPSILON * max_of(next.abs(), 1e-300);
    (next, (2.0 * a * a + b.abs()) * (u * u * u).abs() <= ulp)
}

/// The root in `[t0, t1]` of a function monotone there whose value at `t0` is `f0` (of the
/// opposite sign to its value at `t1`), from its [`Derivs`] `fd(t) = (f, f′, f″, f‴)` (the
/// third unused): Newton from `start`, bisecting whenever a step leaves the bracket, so that
/// the bracket shrinks every step. It stops when a step no longer moves `t` or when the
/// step's predicted error `|f″| s² / (2 |f′|)` (quadratic convergence) is below an ulp.
#[inline(always)]
fn newton_bracketed(fd: impl Fn(f64) -> Derivs, (t0, t1): (f64, f64), f0: f64, start: f64) -> f64 {
    let (mut lo, mut hi, mut flo) = (t0, t1, f0);
    let mut t = start;
    if !(t > lo && t < hi) {
        t = 0.5 * (lo + hi);
    }
    for _ in 0..100 {
        let (f, d, dd, _) = fd(t);
        if f == 0.0 {
            return t;
        }
        if (f < 0.0) == (flo < 0.0) {
            (lo, flo) = (t, f);
        } else {
            hi = t;
        }
        let step = f / d;
        let newton = t - step;
        if newton > lo && newton < hi {
            let ulp = 2.0 * f64::EPSILON * max_of(newton.abs(), 1e-300);
            if step.abs() <= ulp || (dd * step * step).abs() <= ulp * 2.0 * d.abs() {
                return newton;
            }
            t = newton;
        } else {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= 0.0 || mid == t {
                return mid;
            }
            t = mid;
        }
    }
    t
}

/// Parameters in `(0, 1)` where `seg` crosses the line `axis = c` (sign changes only).
pub fn crossings(seg: &Segment, axis: usize, c: f64) -> Vec<f64> {
    let mut out = Vec::new();
    sign_changes(&seg.crossing_bernstein(axis, c), &mut out);
    out
}

/// The parameters in `(0, 1)` where coordinate `axis` of `seg` has a turning point, sorted:
/// between them the coordinate is monotone.
fn turning_points(seg: &Curve, axis: usize, out: &mut Vec<f64>) {
    out.clear();
    let p = seg.points();
    match seg.weight() {
        None if p.len() == 2 => {}
        None if p.len() <= 4 => {
            // Quadratics and cubics: the derivative is of degree ≤ 2, solved in closed form.
            let d: Vec3 = if p.len() == 3 {
                let (d0, d1) = (p[1][axis] - p[0][axis], p[2][axis] - p[1][axis]);
                [d0, 0.5 * (d0 + d1), d1]
            } else {
                [
                    p[1][axis] - p[0][axis],
                    p[2][axis] - p[1][axis],
                    p[3][axis] - p[2][axis],
                ]
            };
            quadratic_bernstein_roots(d, out);
        }
        None => {
            // The derivative's Bernstein coefficients are n (p_{k+1} − p_k).
            let mut d = [0.0; MAX_COEFFS];
            for k in 0..p.len() - 1 {
                d[k] = p[k + 1][axis] - p[k][axis];
            }
            sign_changes(&d[..p.len() - 1], out);
        }
        Some(w) => {
            // x = N/D (Bernstein coefficients `(x₀, w x₁, x₂)` and `(1, w, 1)`): the sign of
            // x′ is that of N′D − N D′ = 2 (w (x₁ − x₀) B₀ + (x₂ − x₀) B₁ / 2 + w (x₂ − x₁) B₂)
            // in the Bernstein basis of degree 2 (the numerator of a rational quadratic's
            // derivative, `w₀w₁ Δ₀`, `w₀w₂ (x₂ − x₀) / 2`, `w₁w₂ Δ₁` for weights `w₀, w₁, w₂`;
            // checked against sampling in the tests): from the control points' differences, so
            // that an end's tangent along an axis (a circular arc's quarter ends) gives
            // exactly no turning point there rather than one an ulp inside.
            let (x0, x1, x2) = (p[0][axis], p[1][axis], p[2][axis]);
            quadratic_bernstein_roots([w * (x1 - x0), 0.5 * (x2 - x0), w * (x2 - x1)], out);
        }
    }
    out.sort_by(f64::total_cmp);
}

type Vec3 = [f64; 3];

/// The roots in `(0, 1)` of the quadratic with Bernstein coefficients `b` (power form
/// `A t² + B t + C`), in closed form by the stable formula. A nearly vanishing discriminant
/// counts as a double root, so that a near-tangency is not missed (an extra split point where
/// the coordinate is monotone anyway is harmless).
fn quadratic_bernstein_roots(b: Vec3, out: &mut Vec<f64>) {
    let (a, bb, c) = (b[0] - 2.0 * b[1] + b[2], 2.0 * (b[1] - b[0]), b[0]);
    let scale = b[0].abs().max(b[1].abs()).max(b[2].abs());
    if scale == 0.0 {
        return;
    }
    let push = |t: f64, out: &mut Vec<f64>| {
        if t > 0.0 && t < 1.0 {
            out.push(t);
        }
    };
    if a.abs() <= 1e-12 * scale {
        if bb != 0.0 {
            push(-c / bb, out);
        }
        return;
    }
    let disc = bb * bb - 4.0 * a * c;
    if disc < -1e-12 * scale * scale {
        return;
    }
    if disc <= 1e-12 * scale * scale {
        push(-bb / (2.0 * a), out);
        return;
    }
    let q = -0.5 * (bb + disc.sqrt().copysign(bb));
    push(q / a, out);
    if q != 0.0 {
        push(c / q, out);
    }
}

/// The cells that can affect an image: columns `x.0 ..= x.1` and rows `y.0 ..= y.1`.
///
/// Cutting drops the parts of a segment left of these columns or outside these rows (no pixel
/// sees them: contributions only propagate leftwards, along their own row). Parts right of the
/// columns only propagate, and the propagated contribution of a piece depends on its end
/// points' `y` alone (§2.1), so they are replaced by vertical lines in column `x.1 + 1`. The work
/// of cutting is thus bounded by the window, however far a segment reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First and last column.
    pub x: (i64, i64),
    /// First and last row.
    pub y: (i64, i64),
}

impl Window {
    /// No clipping (within the range of `i64` cell indices that `f64` coordinates reach).
    pub const ALL: Window = Window {
        x: (-(1 << 60), 1 << 60),
        y: (-(1 << 60), 1 << 60),
    };

    /// The cells that affect the pixels `col0 .. col0 + width × row0 .. row0 + rows` (given as
    /// `(col0, width)` and `(row0, rows)`) through a filter whose pieces have offsets `pieces`
    /// (pixel `ℓ`'s piece `(i, j)` lies in cell `ℓ + (i, j)`).
    pub fn for_pixels(
        (col0, width): (i64, usize),
        (row0, rows): (i64, usize),
        pieces: &[(i32, i32)],
    ) -> Window {
        let (mut i0, mut i1, mut j0, mut j1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
        for &(i, j) in pieces {
            (i0, i1) = (i0.min(i as i64), i1.max(i as i64));
            (j0, j1) = (j0.min(j as i64), j1.max(j as i64));
        }
        Window {
            x: (col0 + i0, col0 + width as i64 - 1 + i1),
            y: (row0 + j0, row0 + rows as i64 - 1 + j1),
        }
    }
}

/// The parameters in `(0, 1)` where each coordinate (`x`, `y`) of a segment has a turning
/// point, sorted: between them it is monotone. Found once for a segment cut many times
/// ([`Cutter::cut_turning`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Turns([Vec<f64>; 2], Runs);

/// For a conic or a cubic Bézier, the bounds of the runs between its turning points, merged
/// in order: `0`, up to four turning points, `1`, and how many runs ([`walk`]); for other
/// curves none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Runs([f64; 6], usize);

impl Turns {
    /// The turning points of `seg` (none for lines).
    pub fn of(seg: &Curve) -> Turns {
        let mut turns = Turns::default();
        for (axis, t) in turns.0.iter_mut().enumerate() {
            turning_points(seg, axis, t);
        }
        if seg.weight().is_some() || seg.points().len() == 4 {
            let mut all: Vec<f64> = turns.0.iter().flatten().copied().collect();
            all.sort_by(f64::total_cmp);
            let (mut bounds, mut runs) = ([0.0, 1.0, 1.0, 1.0, 1.0, 1.0], 1);
            for t in all {
                if t > bounds[runs - 1] && t < 1.0 && runs < 5 {
                    (bounds[runs], bounds[runs + 1]) = (t, 1.0);
                    runs += 1;
                }
            }
            turns.1 = Runs(bounds, runs);
        }
        turns
    }
}

/// Reusable scratch space for cutting, so that cutting allocates nothing once warm.
#[derive(Default)]
pub struct Cutter {
    turns: Vec<f64>,
    /// Crossings: parameter, axis, line, and the cell index on that axis just after
    /// ([`UNKNOWN`] where the crossing alone does not say): horizontal lines, vertical lines.
    cuts: Vec<Crossing>,
    xcuts: Vec<Crossing>,
    /// Parameter intervals of the segment inside the window's rows.
    inside: Vec<(f64, f64)>,
    /// Cut points: parameter, point, tangent (quadratics and cubics), and per axis the cell
    /// index from there on ([`SAME`]: unchanged, [`UNKNOWN`]: to be found from the piece).
    params: Vec<(f64, Point, Point, [i64; 2])>,
    /// The area path ([`Cutter::cut_area`]): per cut point, the `x` origin of the
    /// [`Expansion`] in use after it.
    origins: Vec<f64>,
}

/// The power forms of a segment, where it has one: quadratics and cubics, degrees 4 to 7.
type Powers<'a> = (Option<&'a PowerForm>, Option<&'a HighPower>);

/// The lines a coordinate crosses where it is monotone, for [`Cutter::crossings`]: on `axis`,
/// the `lines.1` lines `offset + k` from `k = lines.0` up (`ascending`) or down, those inside
/// `range` (the values' range, ends excluded), in the parameter interval `t` where the
/// coordinate goes from `v.0` to `v.1`.
#[derive(Clone, Copy)]
struct Monotone {
    axis: usize,
    offset: f64,
    lines: (i64, i64),
    ascending: bool,
    range: (f64, f64),
    t: (f64, f64),
    v: (f64, f64),
}

impl Monotone {
    /// The lines crossed, in parameter order: each line's index and coordinate.
    fn crossed(
        &self,
    ) -> impl ExactSizeIterator<Item = (i64, f64)> + DoubleEndedIterator + Clone + use<> {
        let Monotone {
            offset,
            lines: (mut first, count),
            ascending,
            range: (lo, hi),
            ..
        } = *self;
        let step = if ascending { 1 } else { -1 };
        let inside = |line: i64| {
            let c = offset + line as f64;
            c > lo && c < hi
        };
        // The lines' coordinates are a unit apart, so only the first and the last can fall
        // on the range's ends.
        let mut count = count.max(0) as usize;
        if count > 0 && !inside(first) {
            (first, count) = (first + step, count - 1);
        }
        if count > 0 && !inside(first + step * (count as i64 - 1)) {
            count -= 1;
        }
        (0..count).map(move |n| {
            let line = first + step * n as i64;
            (line, offset + line as f64)
        })
    }

    /// The crossing of `line` (coordinate `c`) at `t`, with the cell index after it.
    fn crossing(&self, t: f64, (line, c): (i64, f64)) -> Crossing {
        (t, self.axis, c, line - (!self.ascending) as i64)
    }
}

/// A crossing of a grid line: parameter, axis, line coordinate, cell index after it.
type Crossing = (f64, usize, f64, i64);

/// A cell index not known from the crossings (found from the piece's middle).
const UNKNOWN: i64 = i64::MIN;
/// A cell index unchanged by a cut point.
const SAME: i64 = i64::MAX;

impl Cutter {
    /// An empty cutter.
    pub fn new() -> Cutter {
        Cutter::default()
    }

    /// Cuts `seg` at the grid lines `offset + k` within `window` (see [`Window`]) and calls
    /// `emit(cell, piece)` for each piece in order along the segment, the piece in its cell's
    /// local coordinates (`[0,1]²`).
    pub fn cut(
        &mut self,
        seg: &Curve,
        offset: f64,
        window: &Window,
        emit: impl FnMut((i64, i64), &Curve),
    ) {
        self.cut_turning(seg, None, offset, window, emit)
    }

    /// [`Cutter::cut`] with the segment's turning points found beforehand (`turns`, from
    /// [`Turns::of`]; `None`: found here), for a segment cut many times (once per band).
    pub fn cut_turning(
        &mut self,
        seg: &Curve,
        turns: Option<&Turns>,
        offset: f64,
        window: &Window,
        emit: impl FnMut((i64, i64), &Curve),
    ) {
        let none = |_: &[f64], _: &[f64], _: &mut [f64]| false;
        let (what, mut no_area) = ((seg, turns, offset, window), |_, _, _, _| {});
        self.cut_pieces::<false, false>(what, none, emit, &mut no_area)
    }

    /// Whether [`Cutter::cut_area`] takes `seg`: Béziers of degree 2 to 7.
    pub fn area_path(seg: &Curve) -> bool {
        seg.weight().is_none() && (3..=POWER_MAX).contains(&seg.points().len())
    }

    /// Cuts a line (`seg.is_line()`) as [`Cutter::cut`] but hands each piece to `emit`
    /// ([`LinePieces`]), its ends in the cell's coordinates, without building it (for the line
    /// kernels).
    #[inline(always)]
    pub fn cut_line_ends(seg: &Curve, offset: f64, window: &Window, emit: impl LinePieces) {
        debug_assert!(seg.is_line());
        walk_line(seg.start(), seg.end(), offset, window, emit)
    }

    /// The box filter's area path for Béziers of degree 2 to 7 ([`Cutter::area_path`]): cuts as
    /// [`Cutter::cut_turning`] but hands each piece as `emit(cell, value, y0, y1)`, its in-cell
    /// value `∫ (x − x_c) dy` and its ends' cell-local `y`, without building it. The values
    /// come from the filter's antiderivative (`antiderivative(a, b)`, the coefficients of
    /// [`FilterKernels::solid_antiderivative`](crate::kernel::FilterKernels::solid_antiderivative))
    /// of an [`Expansion`] of the curve about a recent cut point: `G(s_b) − G(s_a) + (o_x −
    /// x_c) Δy`, one evaluation of `G` per cut point, shared by the two pieces that meet there.
    pub fn cut_area(
        &mut self,
        seg: &Curve,
        turns: Option<&Turns>,
        offset: f64,
        window: &Window,
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        mut emit: impl AreaSink,
    ) {
        debug_assert!(Cutter::area_path(seg));
        let (what, none) = ((seg, turns, offset, window), |_: (i64, i64), _: &Curve| {});
        match seg.points().len() {
            3 | 4 => self.cut_pieces::<true, false>(what, antiderivative, none, &mut emit),
            _ => self.cut_pieces::<true, true>(what, antiderivative, none, &mut emit),
        }
    }

    /// [`Cutter::cut_area`] for a quadratic Bézier, walked cell by cell as lines are: the runs
    /// between its turning points clipped to the window, each crossing a closed-form root found
    /// when the walk reaches it, each cell stepped by the crossing's direction. The pieces'
    /// values agree with [`Cutter::cut_area`]'s to the rounding of the cut points (a turning
    /// point on a grid line may split a piece the other does not), in about half of its
    /// instructions (Fig. 6 bottom, whose rings are quadratics: 2.19 → 1.16 M a render).
    /// Rendering takes this way; [`Cutter::cut_area`] keeps the general one for
    /// quadratics, against which this is tested (as for cubics, [`Cutter::walk_cubic`], and
    /// degrees 4 to 7, [`Cutter::walk_high`]).
    pub fn walk_area(
        seg: &Curve,
        offset: f64,
        window: &Window,
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        mut emit: impl AreaSink,
    ) {
        if misses(seg, offset, window) {
            return;
        }
        let pf = PowerForm::of(seg).expect("a quadratic Bézier has a power form");
        let curve = QuadraticWalk::new(seg, &pf, &antiderivative);
        walk(curve, offset, window, &mut emit)
    }

    /// The box filter's values for a conic (`seg.weight()` is `Some`), walked as
    /// [`Cutter::walk_area`] walks quadratics: each piece built as a sub-conic in its cell's
    /// coordinates ([`ConicPower::part`]) and handed to `value(points, weight)` (the filter's
    /// conic kernel), whose value goes to `emit` as [`Cutter::cut_area`]'s do. `turns` are the
    /// conic's ([`Turns::of`]). The values agree with the kernel's on [`Cutter::cut_turning`]'s
    /// pieces to the rounding of the cut points, in 0.6 of the instructions at scale 8 (Fig. 7,
    /// whose circles are conics: 14.64 → 8.9 M a render; 2.96 → 1.76 M at scale 1).
    pub fn walk_conic(
        seg: &Curve,
        turns: &Turns,
        offset: f64,
        window: &Window,
        value: impl ConicArea,
        mut emit: impl AreaSink,
    ) {
        if misses(seg, offset, window) {
            return;
        }
        let w = seg.weight().expect("a conic has a weight");
        let curve = ConicWalk {
            seg,
            turns,
            w,
            power: ConicPower::of(seg),
            value,
            t0: (0.0, 1.0),
        };
        walk(curve, offset, window, &mut emit)
    }

    /// [`Cutter::cut_area`] for a cubic Bézier, walked cell by cell as [`Cutter::walk_area`]
    /// walks quadratics: the runs between the turning points in `turns` ([`Turns::of`]) of
    /// both axes, each crossing's root found when the walk reaches it by a chain from the
    /// run's start (fourth-order starts: a cubic's Taylor polynomial about any point is the
    /// cubic itself), as [`Cutter::walk_high`] finds them. The values agree
    /// with [`Cutter::cut_area`]'s to the rounding of the cut points (tested). The 1024² tiger,
    /// whose paths are cubics: 45.8 → 40.0 M instructions a render, 4 to 11 % faster; the
    /// gradient icon at scale 1 0.132 → 0.122 M.
    pub fn walk_cubic(
        seg: &Curve,
        turns: &Turns,
        offset: f64,
        window: &Window,
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        mut emit: impl AreaSink,
    ) {
        if misses(seg, offset, window) {
            return;
        }
        let pf = PowerForm::of(seg).expect("a cubic Bézier has a power form");
        debug_assert_eq!(seg.points().len(), 4);
        let curve = CubicWalk {
            seg,
            expansion: Expansion::at::<false>((Some(&pf), None), 0.0, seg.start(), &antiderivative),
            pf,
            turns,
            antiderivative: &antiderivative,
            g0: 0.0,
        };
        walk(curve, offset, window, &mut emit)
    }

    /// [`Cutter::cut_area`] for a Bézier of degree 4 to 7, walked cell by cell as
    /// [`Cutter::walk_area`] walks quadratics: the runs between the turning points in `turns`
    /// ([`Turns::of`]) of both axes, each crossing's root found when the walk reaches it, by a
    /// chain from the run's start like [`Cutter::cut_area`]'s, nothing stored, sorted or found
    /// again from a piece's middle. The high-degree scene at scale 8: 2.77 → 2.41 M instructions a
    /// render, 0.345 → 0.29 ms; at scale 1, 0.299 → 0.268 M. The values agree with
    /// [`Cutter::cut_area`]'s to the rounding of the power forms (tested).
    pub fn walk_high(
        seg: &Curve,
        turns: &Turns,
        offset: f64,
        window: &Window,
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        mut emit: impl AreaSink,
    ) {
        if misses(seg, offset, window) {
            return;
        }
        let (a, e) = (&antiderivative, &mut emit);
        match seg.points().len() {
            5 => walk(HighWalk::<_, 5>::new(seg, turns, a), offset, window, e),
            6 => walk(HighWalk::<_, 6>::new(seg, turns, a), offset, window, e),
            7 => walk(HighWalk::<_, 7>::new(seg, turns, a), offset, window, e),
            8 => walk(HighWalk::<_, 8>::new(seg, turns, a), offset, window, e),
            _ => panic!("walk_high takes Béziers of degree 4 to 7"),
        }
    }

    /// [`Cutter::cut_turning`] (`AREA` false: pieces to `emit`) and [`Cutter::cut_area`]
    /// (`AREA` true: values to `area`; `HIGH`: a curve of degree 4 to 7, else a quadratic or
    /// cubic).
    #[inline(always)]
    fn cut_pieces<const AREA: bool, const HIGH: bool>(
        &mut self,
        (seg, turns, offset, window): (&Curve, Option<&Turns>, f64, &Window),
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        mut emit: impl FnMut((i64, i64), &Curve),
        area: &mut impl AreaSink,
    ) {
        if seg.is_line() {
            return cut_line(seg.start(), seg.end(), offset, window, emit);
        }
        let pts = seg.points();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in pts {
            for axis in 0..2 {
                lo[axis] = min_of(lo[axis], p[axis]);
                hi[axis] = max_of(hi[axis], p[axis]);
            }
        }
        // The curve lies in the hull of its control points (conics too: positive weights).
        let edge = |k: i64| offset + k as f64;
        let (top, bottom) = (edge(window.y.0), edge(window.y.1 + 1));
        if hi[1] <= top || lo[1] >= bottom || hi[0] < edge(window.x.0) {
            return;
        }
        self.cuts.clear();
        let power = PowerForm::of(seg);
        let high = HighPower::of(seg);
        // Horizontal lines inside the window's rows and on its borders, then the parameter
        // intervals between them that lie inside the rows: only there are vertical lines cut.
        self.crossings(
            (
                seg,
                (power.as_ref(), high.as_ref()),
                turns.map(|t| &t.0[1][..]),
            ),
            1,
            offset,
            (lo[1], hi[1]),
            window.y,
            &[(0.0, 1.0)],
        );
        self.inside.clear();
        if lo[1] >= top && hi[1] <= bottom {
            self.inside.push((0.0, 1.0));
        } else {
            // After a crossing, the row it enters says; before the first (and after a
            // turning point on a line, whose row the crossing does not give), the middle's y.
            let mut t0 = 0.0;
            for k in 0..=self.cuts.len() {
                let t1 = self.cuts.get(k).map_or(1.0, |c| c.0);
                if t1 > t0 {
                    let inside = match k.checked_sub(1).map(|k| self.cuts[k].3) {
                        Some(row) if row != UNKNOWN => (window.y.0..=window.y.1).contains(&row),
                        _ => {
                            let y = point_at(seg, high.as_ref(), 0.5 * (t0 + t1))[1];
                            y > top && y < bottom
                        }
                    };
                    if inside {
                        match self.inside.last_mut() {
                            Some(last) if last.1 == t0 => last.1 = t1,
                            _ => self.inside.push((t0, t1)),
                        }
                    }
                }
                t0 = t1;
            }
        }
        // Both lists come out in parameter order; merged, y first on ties.
        let ys = std::mem::replace(&mut self.cuts, std::mem::take(&mut self.xcuts));
        self.cuts.clear();
        let inside = std::mem::take(&mut self.inside);
        self.crossings(
            (
                seg,
                (power.as_ref(), high.as_ref()),
                turns.map(|t| &t.0[0][..]),
            ),
            0,
            offset,
            (lo[0], hi[0]),
            window.x,
            &inside,
        );
        self.inside = inside;
        let xs = std::mem::replace(&mut self.cuts, ys);
        debug_assert!(xs.is_sorted_by(|a, b| a.0 <= b.0));
        debug_assert!(self.cuts.is_sorted_by(|a, b| a.0 <= b.0));
        // Cut points, snapped to their lines; coincident crossings (corners) merge. Quadratics
        // and cubics carry the tangent there too, from which their parts are built.
        let at = |t: f64| match &power {
            Some(pf) => pf.eval_d(t),
            None => (point_at(seg, high.as_ref(), t), [f64::NAN; 2]),
        };
        self.params.clear();
        // The area path: the expansion in use, and each cut point's `G` as the end of the piece
        // before it and as the start of the piece after it (0 where a new expansion starts),
        // with the expansion's `x` origin from there on in `origins`.
        let mut expansion = Expansion::default();
        let powers = (power.as_ref(), high.as_ref());
        if AREA {
            expansion = Expansion::at::<HIGH>(powers, 0.0, seg.start(), &antiderivative);
            self.origins.clear();
            self.origins.push(expansion.o[0]);
        }
        // The tangent at an end (of quadratics and cubics: see `at`).
        let tangent = |t: f64| match &power {
            Some(pf) => pf.eval_d(t).1,
            None => [f64::NAN; 2],
        };
        let start = if AREA { [0.0; 2] } else { tangent(0.0) };
        self.params.push((0.0, seg.start(), start, [UNKNOWN; 2]));
        let (mut i, mut j) = (0, 0);
        while i < self.cuts.len() || j < xs.len() {
            let (t, axis, c, cell) =
                if j == xs.len() || (i < self.cuts.len() && self.cuts[i].0 <= xs[j].0) {
                    i += 1;
                    self.cuts[i - 1]
                } else {
                    j += 1;
                    xs[j - 1]
                };
            if t <= 0.0 || t >= 1.0 {
                continue;
            }
            let last = self.params.len() - 1;
            if t - self.params[last].0 < 1e-15 && last > 0 {
                self.params[last].1[axis] = c;
                self.params[last].3[axis] = cell;
                continue;
            }
            // Snapped by selection, not by storing into the array at a run-time index (whose
            // 8-byte store the next 16-byte load of the point cannot forward from).
            let (p, d) = if AREA {
                let p = match powers {
                    (Some(pf), _) if !HIGH => pf.point(t),
                    (None, Some(high)) if HIGH => high.point(t),
                    _ => unreachable!("the area path takes Béziers of degree 2 to 7"),
                };
                let g = expansion.g::<HIGH>(t);
                if expansion.out_of_reach(p) {
                    expansion = Expansion::at::<HIGH>(powers, t, p, &antiderivative);
                    (p, [g, 0.0])
                } else {
                    (p, [g, g])
                }
            } else {
                at(t)
            };
            if AREA {
                self.origins.push(expansion.o[0]);
            }
            let (p, set) = if axis == 0 {
                ([c, p[1]], [cell, SAME])
            } else {
                ([p[0], c], [SAME, cell])
            };
            self.params.push((t, p, d, set));
        }
        self.xcuts = xs;
        let end = if AREA {
            [expansion.g::<HIGH>(1.0), 0.0]
        } else {
            tangent(1.0)
        };
        self.params.push((1.0, seg.end(), end, [SAME; 2]));
        let mut piece = Curve::line([0.0; 2], [0.0; 2]);
        // Degrees 4 to 7: the curve right of the last part built.
        let mut rest = Rest::NONE;
        // The cell of the piece, stepped at each cut point by the crossing's direction; found
        // from the piece's middle only where that does not say (the first piece, turning
        // points on a line, re-entering the window's rows: outside them vertical lines are
        // not cut, so the column is lost).
        let mut cell = [UNKNOWN; 2];
        for k in 0..self.params.len() - 1 {
            let ((a, pa, da, set), (b, pb, db, _)) = (self.params[k], self.params[k + 1]);
            for (cell, set) in cell.iter_mut().zip(set) {
                if set != SAME {
                    *cell = set;
                }
            }
            if b <= a {
                continue;
            }
            // Whether `piece` holds this part yet.
            let mut built = false;
            if cell.contains(&UNKNOWN) {
                let mid = match &power {
                    Some(pf) if AREA => pf.point(0.5 * (a + b)),
                    None if AREA => point_at(seg, high.as_ref(), 0.5 * (a + b)),
                    Some(pf) => {
                        pf.part_into((pa, da), (pb, db), b - a, &mut piece);
                        built = true;
                        pf.part_mid(&piece)
                    }
                    None => point_at(seg, high.as_ref(), 0.5 * (a + b)),
                };
                for axis in 0..2 {
                    if cell[axis] == UNKNOWN {
                        cell[axis] = floor_i64(mid[axis] - offset);
                    }
                }
            }
            if cell[1] < window.y.0 || cell[1] > window.y.1 {
                cell[0] = UNKNOWN;
                continue;
            }
            let cell = (cell[0], cell[1]);
            if cell.0 < window.x.0 {
                continue;
            }
            if cell.0 > window.x.1 {
                // Right of the window: only the end points' y matter.
                let cell = (window.x.1 + 1, cell.1);
                let y0 = edge(cell.1);
                if AREA {
                    area.piece(cell, 0.5 * (pb[1] - pa[1]), pa[1] - y0, pb[1] - y0);
                    continue;
                }
                piece = Curve::line([0.5, pa[1] - y0], [0.5, pb[1] - y0]);
                emit(cell, &piece);
                continue;
            }
            let (x0, y0) = (edge(cell.0), edge(cell.1));
            if AREA {
                // `G(b) − G(a)` in the expansion from `a` on, plus `(o_x − x_c) Δy`.
                let v = (db[0] - da[1]) + (self.origins[k] - x0) * (pb[1] - pa[1]);
                area.piece(cell, v, pa[1] - y0, pb[1] - y0);
                continue;
            }
            match &power {
                // Built in the cell's coordinates from the translated ends (rather than
                // translated after: reading back the points just written would stall).
                Some(pf) if !built => {
                    let (la, lb) = ([pa[0] - x0, pa[1] - y0], [pb[0] - x0, pb[1] - y0]);
                    pf.part_into((la, da), (lb, db), b - a, &mut piece);
                }
                Some(_) => piece.translate(x0, y0),
                None => seg.next_part_into(&mut rest, (a, b), (pa, pb), [x0, y0], &mut piece),
            }
            emit(cell, &piece);
        }
    }

    /// Appends the crossings of `run` ([`Monotone`]), in parameter order, for a coordinate of
    /// degree 3 or more (`taylor(t)` its [`Taylor`] coefficients `(f, f′, f″/2, f‴/6)` at `t`;
    /// `CUBIC`: a cubic, whose Taylor polynomial about any point is the cubic itself).
    ///
    /// Each line's root is near the last one's, one unit of the coordinate on. The chain from
    /// line to line runs through the *starting points*: a line's start is the series
    /// reversion, to the line's value, about the last start, whose evaluation (value,
    /// derivatives, one division) also gives the last root by one more step. So most roots
    /// cost one evaluation and one division, and the chain's links do not wait on the roots'
    /// steps and tests. Against a chain through the roots (each root's start the series about
    /// the last root, a Chebyshev step after each evaluation), the 1024² tiger renders 3–5 %
    /// faster, the gradient icon and the high-degree scene at scale 1 4 %.
    ///
    /// With `α = f″/(2f′)`, `β = f‴/(6f′)`, `u = −f/f′`, the series is
    /// `u − α u² + (2α² − β) u³ + 5α(β − α²) u⁴` (exact to the fourth order for cubics; the
    /// last term dropped above). It gives each line's start. The root's step from its start is
    /// Chebyshev's, `u − α u²`, accepted once the next term's bound `(2α² + |β|) |u|³` is below
    /// an ulp of the root ([`chebyshev_unguarded`]). A root that fails its test (about one in
    /// five of the tiger's, just past a turning point, where `α u` is large), or a start outside
    /// the bracket, goes the safeguarded way. For cubics the fourth-order step from the start,
    /// with the bound `(14α⁴ + 21α²|β| + 3β²) |u|⁵`, left one root in ten to it, but its longer
    /// chain cost more than that saves: the tiger renders 3–4 % faster with Chebyshev's (its
    /// instructions 39.9 → 38.7 M).
    ///
    /// A run of [`TWO_CHAINS`] lines or more is chained from both ends at once, the first half
    /// of its lines from the start up and the rest from the end down, one link of each per
    /// step: a link waits on the last one's evaluation and division, so a single chain leaves
    /// the processor waiting where two independent ones overlap (the high-degree scene at
    /// scale 8 −7 %, the tiger −1 to −2 %).
    fn chain<const CUBIC: bool>(&mut self, taylor: impl Fn(f64) -> Taylor, run: Monotone) {
        let ((t0, t1), (v0, v1)) = (run.t, run.v);
        let lines = run.crossed();
        let n = lines.len();
        let mut front = Link::at(&taylor, (t0, v0));
        if n < TWO_CHAINS {
            for line in lines {
                let t = front.next::<CUBIC, true>(&taylor, line.1, (t1, v1));
                self.cuts.push(run.crossing(t, line));
            }
            return;
        }
        // A chain from each end, meeting in the middle: the two are independent, so the
        // processor runs their links side by side (each link waits on the last one's
        // evaluation and division).
        let mut back = Link::at(&taylor, (t1, v1));
        let base = self.cuts.len();
        self.cuts.resize(base + n, (0.0, 0, 0.0, 0));
        let (ahead, behind) = self.cuts[base..].split_at_mut(n.div_ceil(2));
        let mut backwards = behind.iter_mut().rev().zip(lines.clone().rev());
        for (slot, line) in ahead.iter_mut().zip(lines) {
            *slot = run.crossing(front.next::<CUBIC, true>(&taylor, line.1, (t1, v1)), line);
            if let Some((slot, line)) = backwards.next() {
                *slot = run.crossing(back.next::<CUBIC, false>(&taylor, line.1, (t0, v0)), line);
            }
        }
    }

    /// [`Cutter::chain`] for a coordinate of degree 4 to 7 in power form (`N` coefficients,
    /// [`AxisPoly::High`]).
    #[inline(always)]
    fn chain_high<const N: usize>(&mut self, axis: &HighAxis, run: Monotone) {
        self.chain::<false>(|t| axis.taylor::<N>(t), run)
    }

    /// Appends the crossings of `seg` with the lines `offset + k` of `axis`, `k` in
    /// `range.0 ..= range.1 + 1` (the window's lines and borders), found only within the
    /// parameter intervals `within`. `span` is the control points' range on that axis; `given`
    /// the segment's turning points on that axis, if known.
    fn crossings(
        &mut self,
        (seg, powers, given): (&Curve, Powers, Option<&[f64]>),
        axis: usize,
        offset: f64,
        span: (f64, f64),
        range: (i64, i64),
        within: &[(f64, f64)],
    ) {
        let first = floor_i64(span.0 - offset).saturating_add(1).max(range.0);
        let last = ceil_i64(span.1 - offset).saturating_sub(1).min(range.1 + 1);
        if first > last || within.is_empty() {
            return;
        }
        let mut found = std::mem::take(&mut self.turns);
        if given.is_none() {
            turning_points(seg, axis, &mut found);
        }
        let turns = given.unwrap_or(&found);
        let poly = AxisPoly::new(seg, axis, powers);
        // Between turning points the coordinate is monotone: each line between the values at
        // the ends of an interval is crossed exactly once in it.
        for &(w0, w1) in within {
            let mut t0 = w0;
            let mut v0 = if w0 == 0.0 {
                seg.start()[axis]
            } else {
                point_at(seg, powers.1, w0)[axis]
            };
            let stops = turns
                .iter()
                .copied()
                .filter(|&t| t > w0 && t < w1)
                .chain([w1]);
            for t1 in stops {
                let v1 = if t1 == 1.0 {
                    seg.end()[axis]
                } else {
                    point_at(seg, powers.1, t1)[axis]
                };
                let (a, b) = (min_of(v0, v1), max_of(v0, v1));
                let kf = floor_i64(a - offset).saturating_add(1).max(first);
                let kl = ceil_i64(b - offset).saturating_sub(1).min(last);
                let ascending = v1 > v0;
                let run = Monotone {
                    axis,
                    offset,
                    lines: (if ascending { kf } else { kl }, (kl - kf + 1).max(0)),
                    ascending,
                    range: (a, b),
                    t: (t0, t1),
                    v: (v0, v1),
                };
                match &poly {
                    // Lines and conics: closed forms, each root bracketed by the last.
                    &AxisPoly::Closed { ref b, n, weight } => {
                        let (mut lo, mut vlo) = (t0, v0);
                        for (line, c) in run.crossed() {
                            let t = closed_root((b, n, weight), c, (lo, t1), (vlo - c, v1 - c));
                            self.cuts.push(run.crossing(t, (line, c)));
                            (lo, vlo) = (t, c);
                        }
                    }
                    AxisPoly::Cubic(k) => self.chain::<true>(|t| AxisPoly::cubic_taylor(k, t), run),
                    AxisPoly::High { axis, n } => match n {
                        5 => self.chain_high::<5>(axis, run),
                        6 => self.chain_high::<6>(axis, run),
                        7 => self.chain_high::<7>(axis, run),
                        _ => self.chain_high::<8>(axis, run),
                    },
                    &AxisPoly::Bernstein { ref b, n } => {
                        self.chain::<false>(|t| taylor(bernstein_eval_d3(&b[..n], t)), run)
                    }
                }
                // A turning point exactly on a line, which no interval's open range contains, is
                // cut: the coordinate may pass through it (a cusp, a stationary inflection), and
                // at a tangency the cut keeps the pieces' midpoints off the line (both pieces
                // lie in the same cell).
                let k = floor_i64(v1 - offset);
                if t1 < w1 && offset + k as f64 == v1 && (first..=last).contains(&k) {
                    self.cuts.push((t1, axis, v1, UNKNOWN));
                }
                (t0, v0) = (t1, v1);
            }
        }
        self.turns = found;
    }
}

/// Runs of at least this many crossings are chained from both ends ([`Cutter::chain`]).
const TWO_CHAINS: usize = 3;

/// One chain of [`Cutter::chain`]: the last start `s`, the coordinate's [`Taylor`]
/// coefficients there and `r = 1 / f′` there (shared by the next line's start and the
/// correction of the last root), and the last root with its line's coordinate.
struct Link {
    s: f64,
    at: Taylor,
    r: f64,
    prev: f64,
    cprev: f64,
}

impl Link {
    /// A chain from the run's end `t` (coordinate `v`).
    #[inline(always)]
    fn at(taylor: &impl Fn(f64) -> Taylor, (t, v): (f64, f64)) -> Link {
        let (_, d, h, g) = taylor(t);
        Link {
            s: t,
            at: (v, d, h, g),
            r: 1.0 / d,
            prev: t,
            cprev: v,
        }
    }

    /// The root for the line `c`, the chain's next (towards higher parameters if `FORWARD`);
    /// `far` is the run's other end and its coordinate, the bracket's far side.
    #[inline(always)]
    fn next<const CUBIC: bool, const FORWARD: bool>(
        &mut self,
        taylor: &impl Fn(f64) -> Taylor,
        c: f64,
        far: (f64, f64),
    ) -> f64 {
        let (lo, hi) = if FORWARD {
            (self.prev, far.0)
        } else {
            (far.0, self.prev)
        };
        let (v, _, h, g) = self.at;
        let r = self.r;
        let mut start = self.s + series::<CUBIC>((c - v) * r, h * r, g * r);
        if !(start > lo && start < hi) {
            // From a turning point (`f′ = 0`), or overshot: the quadratic Taylor
            // polynomial's root about the last root, else the secant.
            let (_, d, h, _) = taylor(self.prev);
            start = taylor_start(self.cprev - c, d, 2.0 * h, (self.prev, far.0), far.1 - c);
        }
        self.at = taylor(start);
        let (v, d, h, g) = self.at;
        self.r = 1.0 / d;
        let r = self.r;
        // Chebyshev's step from the start, for cubics too: the start is close, and the
        // fourth-order step's longer chain and bound cost more than the extra roots its
        // test would accept.
        let (t, done) = chebyshev_step(start, ((c - v) * r, h * r, g * r));
        let t = if t > lo && t < hi && done {
            t
        } else {
            let eval = |t| {
                let (v, d, h, g) = taylor(t);
                (v - c, d, 2.0 * h, 6.0 * g)
            };
            let f_lo = if FORWARD { self.cprev - c } else { far.1 - c };
            // On from the step just taken where it stayed in the bracket: most of the roots
            // that fail the test miss it by a little (near a turning point at scale 1).
            let from = if t > lo && t < hi { t } else { start };
            chebyshev_unguarded(eval, (lo, hi), from)
                .unwrap_or_else(|| newton_bracketed(eval, (lo, hi), f_lo, from))
        };
        self.s = start;
        (self.prev, self.cprev) = (t, c);
        t
    }
}

/// The series reversion of [`Cutter::chain`] after `s = 0`, from `u` and the point's `α`,
/// `β`: `u − α u² + (2α² − β) u³`, and `+ 5α(β − α²) u⁴` for cubics.
#[inline(always)]
fn series<const CUBIC: bool>(u: f64, a: f64, b: f64) -> f64 {
    let aa = a * a;
    if CUBIC {
        // Grouped for a shorter chain.
        let (u2, p1, p2) = (u * u, 1.0 - a * u, (2.0 * aa - b) + 5.0 * a * (b - aa) * u);
        u * (p1 + p2 * u2)
    } else {
        u * (1.0 - a * u + (2.0 * aa - b) * u * u)
    }
}

/// Where [`Cutter::cut_area`] hands its pieces: `piece(cell, value, y0, y1)`, the piece's
/// in-cell value and its ends' cell-local `y`. A trait rather than only a closure so that an
/// accumulator's method can be inlined into the cutting loop (`#[inline(always)]`, which a
/// closure cannot carry); closures implement it.
pub trait AreaSink {
    /// One piece.
    fn piece(&mut self, cell: (i64, i64), value: f64, y0: f64, y1: f64);
}

impl<F: FnMut((i64, i64), f64, f64, f64)> AreaSink for F {
    #[inline(always)]
    fn piece(&mut self, cell: (i64, i64), value: f64, y0: f64, y1: f64) {
        self(cell, value, y0, y1)
    }
}

/// Where [`Cutter::walk_conic`] finds its pieces' values: `area(p, w)`, the in-cell value
/// `∫ x dy` of the conic piece `p` (relative to its cell's corner) of standard-form weight `w`.
/// A trait, as [`AreaSink`], so that a kernel's series can be inlined into the walk
/// (`#[inline(always)]`); closures implement it.
pub trait ConicArea {
    /// The piece's value.
    fn area(&mut self, p: &[Point; 3], w: f64) -> f64;
}

impl<F: FnMut(&[Point; 3], f64) -> f64> ConicArea for F {
    #[inline(always)]
    fn area(&mut self, p: &[Point; 3], w: f64) -> f64 {
        self(p, w)
    }
}

/// How far along a curve (in pixels, `|Δx| + |Δy|` from its origin) an [`Expansion`] is used
/// before a new one starts at the next cut point. `G` is of the order of this distance times
/// the `y` travelled, and its rounding errors with it: at 8 px the area path's pixels agree
/// with the part-and-kernel path's within 7e-13 on the 1024² tiger, 5e-13 on Fig. 6 bottom at
/// scale 8, 4e-13 on the high-degree scene (the paths' own differences from an independent
/// quadrature are about as large: `tests/paper_scenes.rs`); one expansion per segment (no
/// reach) differed by 2e-11 and, at scale 64, by 2e-9. New expansions cost little: the tiger's
/// renders take 79.0 M instructions at 8 px (88.7 M on the part-and-kernel path), about 1 %
/// fewer at 16 px.
pub const EXPANSION_REACH: f64 = 8.0;

/// The box filter's antiderivative along a Bézier of degree 2 to 7 about the point at
/// parameter `t` (the area path, [`Cutter::cut_area`]): `G(s) = ∫ (x − o_x) dy` from `t` to
/// `t + s`, `o = p(t)`, as `s² (c₂ + c₃s + … + c_2n s^(2n−2))` with the coefficients of the
/// filter's [`FilterKernels::solid_antiderivative`](crate::kernel::FilterKernels::solid_antiderivative)
/// from the curve's Taylor coefficients at `t`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Expansion {
    t: f64,
    o: Point,
    /// `c₂ … c_2n`, zeros after.
    c: [f64; 13],
    /// The curve's degree `n`.
    degree: usize,
}

impl Expansion {
    /// The expansion about parameter `t`, whose point is `o`, of the quadratic or cubic in
    /// `powers`, or (`HIGH`) of its curve of degree 4 to 7 ([`Expansion::at_high`] for its
    /// number of control points).
    #[inline(always)]
    fn at<const HIGH: bool>(
        (power, high): Powers,
        t: f64,
        o: Point,
        antiderivative: &impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
    ) -> Expansion {
        let mut c = [0.0; 13];
        let (done, degree) = match (power, high) {
            (Some(pf), _) if !HIGH => {
                // A quadratic as a cubic whose third coefficients are zero (so its
                // coefficients `c₅`, `c₆` are too): one kernel, of constant sizes.
                let [a, b] = pf.taylor(t);
                (antiderivative(&a, &b, &mut c[..5]), pf.degree())
            }
            (None, Some(high)) if HIGH => {
                return match high.n {
                    5 => Expansion::at_high::<5>(high, t, o, antiderivative),
                    6 => Expansion::at_high::<6>(high, t, o, antiderivative),
                    7 => Expansion::at_high::<7>(high, t, o, antiderivative),
                    _ => Expansion::at_high::<8>(high, t, o, antiderivative),
                };
            }
            _ => unreachable!("the area path takes Béziers of degree 2 to 7"),
        };
        debug_assert!(done, "the filter has the area form for degree {degree}");
        Expansion { t, o, c, degree }
    }

    /// [`Expansion::at`] for a Bézier of `N` control points (degree 4 to 7, [`HighWalk`]), the
    /// degree a constant: its Taylor coefficients by [`HighPower::taylor_n`] and the
    /// antiderivative's slices of constant lengths, with no dispatch on the degree.
    #[inline(always)]
    fn at_high<const N: usize>(
        high: &HighPower,
        t: f64,
        o: Point,
        antiderivative: &impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
    ) -> Expansion {
        debug_assert_eq!(high.n, N);
        let mut c = [0.0; 13];
        let [a, b] = high.taylor_n::<N>(t);
        let done = antiderivative(&a[..N - 1], &b[..N - 1], &mut c[..2 * N - 3]);
        debug_assert!(done, "the filter has the area form for degree {}", N - 1);
        Expansion {
            t,
            o,
            c,
            degree: N - 1,
        }
    }

    /// The value `G(b) − G(a) + (o_x − corner_x) Δy` of a walked piece ([`Walked::value`]):
    /// from the cut point whose `G` is `g0` to the one whose `G` is `g`, its ends snapped to
    /// `(start, p)`.
    #[inline(always)]
    fn piece(&self, g0: f64, g: f64, (start, p): (Point, Point), corner: Point) -> f64 {
        (g - g0) + (self.o[0] - corner[0]) * (p[1] - start[1])
    }

    /// The walk's cut point at `t` (the curve's point `raw`, whose `G` is `g`) is the last
    /// ([`Walked::advance`]) on a quadratic or cubic `pf`: a new expansion there if `raw` is out
    /// of reach (`G` there is 0 in it), else `G` there is `g`; returns `G` there.
    #[inline(always)]
    fn advance(
        &mut self,
        g: f64,
        (t, raw): (f64, Point),
        pf: &PowerForm,
        antiderivative: &impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
    ) -> f64 {
        if self.out_of_reach(raw) {
            *self = Expansion::at::<false>((Some(pf), None), t, raw, antiderivative);
            0.0
        } else {
            g
        }
    }

    /// [`Expansion::advance`] for a Bézier of `N` control points (degree 4 to 7), the new
    /// expansion by [`Expansion::at_high`].
    #[inline(always)]
    fn advance_high<const N: usize>(
        &mut self,
        g: f64,
        (t, raw): (f64, Point),
        high: &HighPower,
        antiderivative: &impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
    ) -> f64 {
        if self.out_of_reach(raw) {
            *self = Expansion::at_high::<N>(high, t, raw, antiderivative);
            0.0
        } else {
            g
        }
    }

    /// Whether the point `p` of the curve lies more than [`EXPANSION_REACH`] from the origin
    /// (`|Δx| + |Δy|`), so that a new expansion starts there.
    #[inline(always)]
    fn out_of_reach(&self, p: Point) -> bool {
        (p[0] - self.o[0]).abs() + (p[1] - self.o[1]).abs() > EXPANSION_REACH
    }

    /// `G` at `t` for a quadratic, whose `c₅` and `c₆` are zero ([`Expansion::at`]): the same
    /// value as [`Expansion::g`]'s, in fewer operations.
    #[inline(always)]
    fn g_quadratic(&self, t: f64) -> f64 {
        debug_assert!(self.degree == 2 && self.c[3] == 0.0 && self.c[4] == 0.0);
        estrin_g::<3>(&self.c, t - self.t)
    }

    /// [`Expansion::g`] for a Bézier of `N` control points (degree 4 to 7), the degree a
    /// constant (an expansion of [`Expansion::at_high`]).
    #[inline(always)]
    fn g_high<const N: usize>(&self, t: f64) -> f64 {
        debug_assert_eq!(self.degree, N - 1);
        let s = t - self.t;
        match N {
            5 => estrin_g::<7>(&self.c, s),
            6 => estrin_g::<9>(&self.c, s),
            7 => estrin_g::<11>(&self.c, s),
            _ => estrin_g::<13>(&self.c, s),
        }
    }

    /// `G` at the curve's parameter `t` (Estrin's scheme: levels of independent multiply-adds),
    /// for a curve of degree 4 to 7 (`HIGH`, [`Expansion::g_high`] for its degree) or a
    /// quadratic or cubic.
    #[inline(always)]
    fn g<const HIGH: bool>(&self, t: f64) -> f64 {
        match self.degree {
            _ if !HIGH => estrin_g::<5>(&self.c, t - self.t),
            4 => self.g_high::<5>(t),
            5 => self.g_high::<6>(t),
            6 => self.g_high::<7>(t),
            _ => self.g_high::<8>(t),
        }
    }
}

/// `s² Σ_{j<M} c_j s^j` by Estrin's scheme.
#[inline(always)]
fn estrin_g<const M: usize>(c: &[f64; 13], s: f64) -> f64 {
    let (s2, s4) = (s * s, s * s * (s * s));
    let pair = |i: usize| match (i < M, i + 1 < M) {
        (true, true) => c[i] + c[i + 1] * s,
        (true, false) => c[i],
        _ => 0.0,
    };
    let quad = |i: usize| pair(i) + pair(i + 2) * s2;
    let sum = match M {
        0..=4 => quad(0),
        5..=8 => quad(0) + quad(4) * s4,
        _ => (quad(0) + quad(4) * s4) + (quad(8) + quad(12) * s4) * (s4 * s4),
    };
    s2 * sum
}

/// A curve walked cell by cell ([`walk`]): a quadratic Bézier ([`QuadraticWalk`]), a conic
/// ([`ConicWalk`]), a cubic ([`CubicWalk`]) or a Bézier of degree 4 to 7 ([`HighWalk`]). It
/// gives the runs on which it is monotone on both axes, its points, the roots of its crossings
/// with grid lines (closed forms, or a chain from cubics up), and each piece's value.
trait Walked {
    /// The crossings of one axis on the runs where that coordinate rises or falls.
    type Roots: Root;
    /// The curve.
    fn curve(&self) -> &Curve;
    /// The runs' bounds (an array).
    type Bounds: Copy + std::ops::Index<usize, Output = f64>;
    /// The runs' bounds: `0`, the turning points of `x` and `y` in `(0, 1)` in order, `1`;
    /// and how many runs there are.
    fn runs(&self) -> (Self::Bounds, usize);
    /// The point at `t` inside `(0, 1)`.
    fn point(&self, t: f64) -> Point;
    /// The roots on `axis` where that coordinate rises (`ascending`) or falls, on the run
    /// `from` one parameter and coordinate `to` another (the roots are asked for in order).
    fn roots(&self, axis: usize, ascending: bool, run: RunEnds) -> Self::Roots;
    /// What the curve keeps of a cut point ([`Walked::at`]).
    type At: Copy;
    /// What the curve keeps of the cut point at `t` (the Béziers' `G`, the conic's
    /// homogeneous weight): found once, for the piece it ends and the one it starts.
    fn at(&self, t: f64) -> Self::At;
    /// The value `∫ (x − corner_x) dy` of the piece from the last cut point (snapped to
    /// `start`) to the cut point `at` at `t` (snapped to `p`).
    fn value(&mut self, at: (f64, Self::At), ends: (Point, Point), corner: Point) -> f64;
    /// The cut point `at` at `t` (the curve's point `raw`) is the last one.
    fn advance(&mut self, at: (f64, Self::At), raw: Point);
}

/// The parameter where a coordinate monotone on a run crosses a line ([`Walked::roots`]).
trait Root {
    /// Whether [`walk`] inlines each of its calls for roots ([`next_root`]): for the chains
    /// of cubics and higher degrees, which the compiler leaves out of line otherwise.
    const INLINE: bool = false;
    /// The parameter in `(lo, hi)` where the coordinate is `v`, known to lie there (clamped
    /// into it against rounding); `lo` is the last root asked for (or the run's start).
    fn root(&mut self, v: f64, bracket: (f64, f64)) -> f64;
}

/// A run's ends for [`Walked::roots`]: `((t₀, v₀), (t₁, v₁))`, their parameters and the
/// coordinate there.
type RunEnds = ((f64, f64), (f64, f64));

/// The box filter's area path for a [`Walked`] curve (conics, Béziers of degree 2 to 7), as
/// [`walk_line`] walks lines: the curve is split at its turning points into runs monotone on
/// both axes, each run clipped to the window's rows and to the right of its first column by the
/// roots of those border lines, then walked cell by cell, merging its crossings with vertical
/// and horizontal grid lines in parameter order. Each crossing is a root ([`Walked::roots`])
/// found only when the walk reaches it, and each cell's step is the crossing's direction, so
/// nothing is stored, sorted or found again from a piece's middle. Each piece's value is the
/// curve's ([`Walked::value`]) in its cell (right of the window, `Δy / 2` in the column after
/// it). A turning point is no cut point where the cells on both sides are the same. The
/// callers first leave out the curves that give nothing in the window ([`misses`]).
#[inline(always)]
fn walk<W: Walked>(curve: W, offset: f64, window: &Window, area: &mut impl AreaSink) {
    let seg = curve.curve();
    let (first, last) = (seg.start(), seg.end());
    let edge = |i: i64| offset + i as f64;
    let cell_of = |v: f64| cell_index(v, offset);
    let (top, bottom, left) = (edge(window.y.0), edge(window.y.1 + 1), edge(window.x.0));
    debug_assert!(!misses(seg, offset, window));
    let last_x = window.x.1 + 1;
    let mut walk = Walk {
        curve,
        cell: (0, 0),
        start: first,
        open: false,
    };
    let (bounds, runs) = walk.curve.runs();
    let point = |walk: &Walk<W>, t: f64| {
        if t == 0.0 {
            first
        } else if t == 1.0 {
            last
        } else {
            walk.curve.point(t)
        }
    };
    for r in 0..runs {
        let (ta, tb) = (bounds[r], bounds[r + 1]);
        let (pa, pb) = (point(&walk, ta), point(&walk, tb));
        // Clipped to the rows, then to the right of the first column; clipped ends snapped.
        // Only where a run crosses a border (few do) are its roots there found.
        let (ya, yb) = (pa[1], pb[1]);
        let (y_lo, y_hi) = (min_of(ya, yb), max_of(ya, yb));
        let (mut t0, mut t1, mut a, mut b) = (ta, tb, pa, pb);
        let skip = if y_hi <= top || y_lo >= bottom {
            true
        } else if y_lo < top || y_hi > bottom || min_of(pa[0], pb[0]) < left {
            match clip_run(&walk.curve, ((ta, tb), (pa, pb)), (top, bottom, left)) {
                Some(clipped) => {
                    (t0, t1, a, b) = clipped;
                    false
                }
                None => true,
            }
        } else {
            false
        };
        // The lines crossed, in parameter order, and the cell at the start (as `walk_line`).
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (xa, xb, ya, yb) = (a[0], b[0], a[1], b[1]);
        let (mut kx, kx_end, sx) = crossed_lines((xa, xb), dx > 0.0, offset, last_x);
        let (mut ky, ky_end, sy) = crossed_lines((ya, yb), dy > 0.0, offset, NO_CAP);
        let cx = if dx == 0.0 {
            cell_of(xa)
        } else {
            kx - (sx > 0) as i64
        };
        let cy = if dy == 0.0 {
            cell_of(ya)
        } else {
            ky - (sy > 0) as i64
        };
        let mut cell = (cx.min(last_x), cy);
        // The walk goes on across a turning point, in the same cell or (the point on a grid
        // line) the next; it stops where the run starts clipped or outside.
        if walk.open && (skip || t0 > ta) {
            let c = walk.cell;
            walk.cut((offset, window), area, ta, (pa, pa), c);
            walk.open = false;
        } else if walk.open && cell != walk.cell {
            walk.cut((offset, window), area, ta, (pa, pa), cell);
        }
        if skip {
            continue;
        }
        if !walk.open {
            let raw = point(&walk, t0);
            walk.cut((offset, window), area, t0, (raw, a), cell);
        }
        let (mut x, mut y) = (
            walk.curve.roots(0, dx > 0.0, ((t0, xa), (t1, xb))),
            walk.curve.roots(1, dy > 0.0, ((t0, ya), (t1, yb))),
        );
        let x_done = |k: i64| dx == 0.0 || if sx > 0 { k >= kx_end } else { k <= kx_end };
        let y_done = |k: i64| dy == 0.0 || if sy > 0 { k >= ky_end } else { k <= ky_end };
        // Each root bracketed by the last on its axis: in order, however close. Through a
        // closure, which the compiler inlines by itself where the root is short; the chains of
        // [`Root::INLINE`] roots through a function inlined into each call, where as a closure
        // called from four places they stayed calls: so the 1024² tiger 3.07 → 2.80 ms a
        // render, the high-degree scene at scale 8 0.154 → 0.144 (box coverage, one thread,
        // pinned, medians of 5 alternated runs of 20). Every root so made Fig. 7's conics 4 %
        // slower.
        let next_x_at = |x: &mut W::Roots, k: i64, lo: f64| {
            if x_done(k) {
                f64::INFINITY
            } else {
                x.root(edge(k), (lo, t1))
            }
        };
        let next_y_at = |y: &mut W::Roots, k: i64, lo: f64| {
            if y_done(k) {
                f64::INFINITY
            } else {
                y.root(edge(k), (lo, t1))
            }
        };
        macro_rules! next {
            ($roots:ident, $at:ident, $done:ident, $k:expr, $lo:expr) => {
                if <W::Roots as Root>::INLINE {
                    next_root(&mut $roots, $done($k), edge($k), ($lo, t1))
                } else {
                    $at(&mut $roots, $k, $lo)
                }
            };
        }
        let (mut next_x, mut next_y) = (
            next!(x, next_x_at, x_done, kx, t0),
            next!(y, next_y_at, y_done, ky, t0),
        );
        loop {
            // (Comparisons rather than `f64::min` and `max`, whose NaN rules cost six
            // instructions each; nothing here is NaN.)
            let t = if next_x < next_y { next_x } else { next_y };
            if t >= t1 {
                break;
            }
            let raw = walk.curve.point(t);
            let (p, step) = if (next_x - next_y).abs() < 1e-15 {
                // A grid corner.
                let p = [edge(kx), edge(ky)];
                (kx, ky) = (kx + sx, ky + sy);
                next_x = next!(x, next_x_at, x_done, kx, next_x);
                next_y = next!(y, next_y_at, y_done, ky, next_y);
                (p, (sx, sy))
            } else if next_x < next_y {
                let p = [edge(kx), raw[1]];
                kx += sx;
                next_x = next!(x, next_x_at, x_done, kx, next_x);
                (p, (sx, 0))
            } else {
                let p = [raw[0], edge(ky)];
                ky += sy;
                next_y = next!(y, next_y_at, y_done, ky, next_y);
                (p, (0, sy))
            };
            cell = ((cell.0 + step.0).min(last_x), cell.1 + step.1);
            if t > t0 {
                walk.cut((offset, window), area, t, (raw, p), cell);
            } else {
                walk.cell = cell;
            }
        }
        if t1 < tb || tb == 1.0 {
            // Clipped, or the segment's end.
            let raw = point(&walk, t1);
            walk.cut((offset, window), area, t1, (raw, b), cell);
            walk.open = false;
        }
    }
}

/// The root of [`walk`]'s next line `line` on an axis, bracketed by the last root on that axis
/// and the run's end; infinity once the run's lines on that axis are `done`. For the
/// [`Root::INLINE`] roots, inlined into each of the walk's calls.
#[inline(always)]
fn next_root<R: Root>(roots: &mut R, done: bool, line: f64, bracket: (f64, f64)) -> f64 {
    if done {
        f64::INFINITY
    } else {
        roots.root(line, bracket)
    }
}

/// Whether a walk ([`walk`]) of `seg` would give nothing in `window`: the curve lies in its
/// control points' hull (conics' too: positive weights), and that lies above or below the
/// window's rows or left of its first column; or the control points' `y` are all one, where
/// every piece's value and `Δy` vanish. Tested before a walk's curve is prepared (power
/// forms, the first expansion): a band cuts every curve of the shapes reaching it, and most
/// of a shape's curves miss most of its bands.
#[inline(always)]
fn misses(seg: &Curve, offset: f64, window: &Window) -> bool {
    let edge = |i: i64| offset + i as f64;
    let (top, bottom, left) = (edge(window.y.0), edge(window.y.1 + 1), edge(window.x.0));
    let (mut lo, mut hi, mut right) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in seg.points() {
        (lo, hi, right) = (min_of(lo, p[1]), max_of(hi, p[1]), max_of(right, p[0]));
    }
    hi <= top || lo >= bottom || right < left || lo == hi
}

/// A run of [`walk`] from `ta` to `tb` (the points `pa`, `pb`, on both axes monotone) clipped
/// to the rows between `top` and `bottom`, then to the right of `left`, by the roots of those
/// lines: the clipped run's parameters and ends, snapped onto the lines; `None` if nothing is
/// left.
#[inline(always)]
fn clip_run<W: Walked>(
    curve: &W,
    ((ta, tb), (pa, pb)): ((f64, f64), (Point, Point)),
    (top, bottom, left): (f64, f64, f64),
) -> Option<(f64, f64, Point, Point)> {
    let (mut t0, mut t1, mut a, mut b) = (ta, tb, pa, pb);
    let (ya, yb) = (pa[1], pb[1]);
    // (The borders through `black_box`: their roots, the same for every run, would otherwise
    // be hoisted out of the runs' loop, and found for every curve whether clipped or not.)
    let (top, bottom, left) = std::hint::black_box((top, bottom, left));
    let (enter, leave, before, after) = if yb > ya {
        (top, bottom, ya < top, yb > bottom)
    } else {
        (bottom, top, ya > bottom, yb < top)
    };
    let mut y = curve.roots(1, yb > ya, ((ta, ya), (tb, yb)));
    if before {
        t0 = y.root(enter, (ta, tb));
        a = [curve.point(t0)[0], enter];
    }
    if after {
        t1 = y.root(leave, (t0, tb));
        b = [curve.point(t1)[0], leave];
    }
    if a[0] < left && b[0] < left {
        return None;
    }
    let mut x = curve.roots(0, b[0] > a[0], ((t0, a[0]), (t1, b[0])));
    if b[0] > a[0] && a[0] < left {
        t0 = x.root(left, (t0, t1));
        a = [left, curve.point(t0)[1]];
    } else if b[0] < a[0] && b[0] < left {
        t1 = x.root(left, (t0, t1));
        b = [left, curve.point(t1)[1]];
    }
    (t0 < t1).then_some((t0, t1, a, b))
}

/// The state of [`walk`]: the curve, the piece being walked (its cell and start), whether
/// there is one.
struct Walk<W> {
    curve: W,
    cell: (i64, i64),
    start: Point,
    open: bool,
}

impl<W: Walked> Walk<W> {
    /// A cut point at `t`, the curve's point `raw` there snapped to `p`: hands the piece being
    /// walked, from its start to `p`, to `area` (if the walk is open and the piece's cell in
    /// the window's rows and not left of it); then `p` starts the next piece, in `cell`.
    #[inline(always)]
    fn cut(
        &mut self,
        (offset, window): (f64, &Window),
        area: &mut impl AreaSink,
        t: f64,
        (raw, p): (Point, Point),
        cell: (i64, i64),
    ) {
        let at = (t, self.curve.at(t));
        let (c, start) = (self.cell, self.start);
        if self.open && c.1 >= window.y.0 && c.1 <= window.y.1 && c.0 >= window.x.0 {
            let (dy, y0) = (p[1] - start[1], offset + c.1 as f64);
            if c.0 > window.x.1 {
                area.piece((window.x.1 + 1, c.1), 0.5 * dy, start[1] - y0, p[1] - y0);
            } else {
                let corner = [offset + c.0 as f64, y0];
                let v = self.curve.value(at, (start, p), corner);
                area.piece(c, v, start[1] - y0, p[1] - y0);
            }
        }
        self.curve.advance(at, raw);
        (self.start, self.cell, self.open) = (p, cell, true);
    }
}

/// A quadratic Bézier walked ([`walk`]) on the area path ([`Cutter::walk_area`]): each piece's
/// value from one `G` of the [`Expansion`] in use per cut point (a new one where the point is
/// [`EXPANSION_REACH`] from its origin), `G(b) − G(a) + (o_x − x_c) Δy`.
struct QuadraticWalk<'a, A> {
    seg: &'a Curve,
    pf: &'a PowerForm,
    roots: [QuadRoots; 2],
    antiderivative: &'a A,
    expansion: Expansion,
    /// `G` at the last cut point.
    g0: f64,
}

impl<'a, A: Fn(&[f64], &[f64], &mut [f64]) -> bool> QuadraticWalk<'a, A> {
    fn new(seg: &'a Curve, pf: &'a PowerForm, antiderivative: &'a A) -> Self {
        let pts = seg.points();
        QuadraticWalk {
            seg,
            pf,
            roots: [0, 1].map(|a| QuadRoots::new([pts[0][a], pts[1][a], pts[2][a]])),
            antiderivative,
            expansion: Expansion::at::<false>((Some(pf), None), 0.0, seg.start(), antiderivative),
            g0: 0.0,
        }
    }
}

impl<A: Fn(&[f64], &[f64], &mut [f64]) -> bool> Walked for QuadraticWalk<'_, A> {
    type Roots = Ahead<QuadRoots>;

    fn curve(&self) -> &Curve {
        self.seg
    }

    type Bounds = [f64; 6];

    #[inline(always)]
    fn runs(&self) -> ([f64; 6], usize) {
        // Between the turning points of `x` and `y` (where `2 a t + b = 0`).
        let mut turns = self.roots.map(|r| -r.b / (2.0 * r.a));
        if turns[1] < turns[0] {
            turns.swap(0, 1);
        }
        let (mut bounds, mut runs) = ([0.0, 1.0, 1.0, 1.0, 1.0, 1.0], 1);
        for t in turns {
            if t > bounds[runs - 1] && t < 1.0 {
                (bounds[runs], bounds[runs + 1]) = (t, 1.0);
                runs += 1;
            }
        }
        (bounds, runs)
    }

    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        self.pf.point_quadratic(t)
    }

    #[inline(always)]
    fn roots(&self, axis: usize, ascending: bool, (_, (_, far)): RunEnds) -> Ahead<QuadRoots> {
        Ahead::new(self.roots[axis].oriented(ascending), ascending, far)
    }

    /// `G` at the cut point.
    type At = f64;

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.expansion.g_quadratic(t)
    }

    #[inline(always)]
    fn value(&mut self, (_, g): (f64, f64), ends: (Point, Point), corner: Point) -> f64 {
        self.expansion.piece(self.g0, g, ends, corner)
    }

    #[inline(always)]
    fn advance(&mut self, (t, g): (f64, f64), raw: Point) {
        self.g0 = self
            .expansion
            .advance(g, (t, raw), self.pf, self.antiderivative);
    }
}

/// A conic walked ([`walk`]) on the area path ([`Cutter::walk_conic`]): each piece built as
/// a sub-conic ([`ConicPower::part`]) from the last cut point to the next and valued by the
/// filter's conic kernel.
struct ConicWalk<'a, V> {
    seg: &'a Curve,
    turns: &'a Turns,
    /// The weight.
    w: f64,
    power: ConicPower,
    value: V,
    /// The parameter of the last cut point and the homogeneous weight there.
    t0: (f64, f64),
}

impl<V: ConicArea> Walked for ConicWalk<'_, V> {
    type Roots = ConicRoots;

    fn curve(&self) -> &Curve {
        self.seg
    }

    type Bounds = [f64; 6];

    #[inline(always)]
    fn runs(&self) -> ([f64; 6], usize) {
        // Between the turning points of `x` and `y` (up to two each), merged beforehand.
        let Runs(bounds, runs) = self.turns.1;
        (bounds, runs)
    }

    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        let (p, w) = (self.seg.points(), self.w);
        let (b0, b1, b2) = ((1.0 - t) * (1.0 - t), 2.0 * w * t * (1.0 - t), t * t);
        let r = 1.0 / (b0 + b1 + b2);
        [
            (b0 * p[0][0] + b1 * p[1][0] + b2 * p[2][0]) * r,
            (b0 * p[0][1] + b1 * p[1][1] + b2 * p[2][1]) * r,
        ]
    }

    #[inline(always)]
    fn roots(&self, axis: usize, ascending: bool, _: RunEnds) -> ConicRoots {
        let p = self.seg.points();
        ConicRoots {
            b: [p[0][axis], p[1][axis], p[2][axis]],
            w: self.w,
            ascending,
        }
    }

    /// The homogeneous weight at the cut point.
    type At = f64;

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.power.weight_at(t)
    }

    #[inline(always)]
    fn value(&mut self, (t, d): (f64, f64), ends: (Point, Point), corner: Point) -> f64 {
        let (t0, d0) = self.t0;
        let (p, w) = self.power.part((t0, t), (d0, d), ends, corner);
        self.value.area(&p, w)
    }

    #[inline(always)]
    fn advance(&mut self, at: (f64, f64), _: Point) {
        self.t0 = at;
    }
}

/// A Bézier of degree 4 to 7 (`N` control points) walked ([`walk`]) on the area path
/// ([`Cutter::walk_high`]): as [`QuadraticWalk`], each piece's value from one `G` of the
/// [`Expansion`] in use per cut point; the crossings' roots from [`HighRoots`]. The expansions
/// are made and evaluated for the constant `N` ([`Expansion::at_high`], [`Expansion::g_high`])
/// rather than through the degree held at run time: the high-degree scene at scale 8 2.32 →
/// 2.26 M instructions a render, 0.171 → 0.158 ms (box coverage, one thread, pinned, medians of
/// 9 alternated runs of 20); renders bitwise the same.
struct HighWalk<'a, A, const N: usize> {
    seg: &'a Curve,
    high: HighPower,
    /// Each coordinate's power form and its first three derivatives'.
    axes: [HighAxis; 2],
    /// The runs' bounds, merged from the turning points of both axes.
    runs: ([f64; RUNS_MAX + 1], usize),
    antiderivative: &'a A,
    expansion: Expansion,
    /// `G` at the last cut point.
    g0: f64,
}

/// Most runs of a curve of degree 7, whose coordinates have up to 6 turning points each.
const RUNS_MAX: usize = 2 * (POWER_MAX - 2) + 1;

impl<'a, A: Fn(&[f64], &[f64], &mut [f64]) -> bool, const N: usize> HighWalk<'a, A, N> {
    fn new(seg: &'a Curve, turns: &Turns, antiderivative: &'a A) -> Self {
        debug_assert_eq!(seg.points().len(), N);
        let high = HighPower::of_n::<N>(seg.points());
        let mut all = [1.0; 2 * (POWER_MAX - 2)];
        let n = turns.0[0].len() + turns.0[1].len();
        debug_assert!(n <= all.len(), "{n} turning points");
        for (slot, &t) in all.iter_mut().zip(turns.0[0].iter().chain(&turns.0[1])) {
            *slot = t;
        }
        let n = n.min(all.len());
        all[..n].sort_unstable_by(f64::total_cmp);
        let (mut bounds, mut runs) = ([1.0; RUNS_MAX + 1], 1);
        bounds[0] = 0.0;
        for t in all {
            if t > bounds[runs - 1] && t < 1.0 && runs < RUNS_MAX {
                (bounds[runs], bounds[runs + 1]) = (t, 1.0);
                runs += 1;
            }
        }
        HighWalk {
            seg,
            high,
            axes: [0, 1].map(|axis| HighAxis::of(&high, axis)),
            runs: (bounds, runs),
            antiderivative,
            expansion: Expansion::at_high::<N>(&high, 0.0, seg.start(), antiderivative),
            g0: 0.0,
        }
    }
}

impl<A: Fn(&[f64], &[f64], &mut [f64]) -> bool, const N: usize> Walked for HighWalk<'_, A, N> {
    type Roots = HighRoots<N>;

    fn curve(&self) -> &Curve {
        self.seg
    }

    type Bounds = [f64; RUNS_MAX + 1];

    #[inline(always)]
    fn runs(&self) -> ([f64; RUNS_MAX + 1], usize) {
        self.runs
    }

    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        self.high.point_n::<N>(t)
    }

    #[inline(always)]
    fn roots(&self, axis: usize, _: bool, (from, to): RunEnds) -> HighRoots<N> {
        let axis = self.axes[axis];
        let link = Link::at(&|t| axis.taylor::<N>(t), from);
        HighRoots { axis, link, to }
    }

    /// `G` at the cut point.
    type At = f64;

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.expansion.g_high::<N>(t)
    }

    #[inline(always)]
    fn value(&mut self, (_, g): (f64, f64), ends: (Point, Point), corner: Point) -> f64 {
        self.expansion.piece(self.g0, g, ends, corner)
    }

    #[inline(always)]
    fn advance(&mut self, (t, g): (f64, f64), raw: Point) {
        self.g0 = self
            .expansion
            .advance_high::<N>(g, (t, raw), &self.high, self.antiderivative);
    }
}

/// A cubic Bézier walked ([`walk`]) on the area path ([`Cutter::walk_cubic`]): as
/// [`QuadraticWalk`], each piece's value from one `G` of the [`Expansion`] in use per cut
/// point; the crossings' roots from [`CubicRoots`].
struct CubicWalk<'a, A> {
    seg: &'a Curve,
    pf: PowerForm,
    /// The turning points, with the runs' bounds merged.
    turns: &'a Turns,
    antiderivative: &'a A,
    expansion: Expansion,
    /// `G` at the last cut point.
    g0: f64,
}

impl<A: Fn(&[f64], &[f64], &mut [f64]) -> bool> Walked for CubicWalk<'_, A> {
    type Roots = CubicRoots;

    fn curve(&self) -> &Curve {
        self.seg
    }

    type Bounds = [f64; 6];

    #[inline(always)]
    fn runs(&self) -> ([f64; 6], usize) {
        // Between the turning points of `x` and `y` (up to two each), merged beforehand.
        let Runs(bounds, runs) = self.turns.1;
        (bounds, runs)
    }

    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        self.pf.point(t)
    }

    #[inline(always)]
    fn roots(&self, axis: usize, _: bool, (from, to): RunEnds) -> CubicRoots {
        let k = self.pf.axis(axis);
        let link = Link::at(&|t| AxisPoly::cubic_taylor(&k, t), from);
        CubicRoots { k, link, to }
    }

    /// `G` at the cut point.
    type At = f64;

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.expansion.g::<false>(t)
    }

    #[inline(always)]
    fn value(&mut self, (_, g): (f64, f64), ends: (Point, Point), corner: Point) -> f64 {
        self.expansion.piece(self.g0, g, ends, corner)
    }

    #[inline(always)]
    fn advance(&mut self, (t, g): (f64, f64), raw: Point) {
        self.g0 = self
            .expansion
            .advance(g, (t, raw), &self.pf, self.antiderivative);
    }
}

/// The crossings of one coordinate of a [`CubicWalk`] on a run, in order: one chain of
/// [`Cutter::chain`] ([`Link`], the cubic's Taylor coefficients exact about any point, so the
/// fourth-order start) from the run's start towards its end `to` (parameter, coordinate), one
/// link a line as the walk reaches it, as [`HighRoots`].
struct CubicRoots {
    /// The coordinate's power form, `k₀ … k₃`.
    k: [f64; 4],
    link: Link,
    to: (f64, f64),
}

impl Root for CubicRoots {
    const INLINE: bool = true;

    #[inline(always)]
    fn root(&mut self, c: f64, _: (f64, f64)) -> f64 {
        let CubicRoots { k, link, to } = self;
        link.next::<true, true>(&|t| AxisPoly::cubic_taylor(k, t), c, *to)
    }
}

/// One coordinate of a Bézier of degree 4 to 7 in power form ([`HighPower`]) with the
/// coefficients of its first three derivatives, for [`estrin_d3`].
#[derive(Clone, Copy)]
struct HighAxis {
    power: [f64; POWER_MAX],
    derivs: [[f64; POWER_MAX]; 3],
}

impl HighAxis {
    fn of(high: &HighPower, axis: usize) -> HighAxis {
        let power = high.k[axis];
        let mut derivs = [[0.0; POWER_MAX]; 3];
        let mut prev = power;
        for d in &mut derivs {
            for j in 0..POWER_MAX - 1 {
                d[j] = (j + 1) as f64 * prev[j + 1];
            }
            prev = *d;
        }
        HighAxis { power, derivs }
    }

    /// The coordinate's [`Taylor`] coefficients at `t` (`N` coefficients), by Estrin's scheme
    /// ([`estrin_d3`]). (Horner's rule with the derivatives carried along, the synthetic
    /// divisions, took 2 % fewer instructions on the high-degree scene but 7 % more time: a
    /// chain waits on each evaluation, and Estrin's levels are shorter.)
    #[inline(always)]
    fn taylor<const N: usize>(&self, t: f64) -> Taylor {
        taylor(estrin_d3::<N>(&self.power, &self.derivs, t))
    }
}

/// The crossings of one coordinate of a [`HighWalk`] on a run, in order: one chain of
/// [`Cutter::chain`] ([`Link`], its Taylor coefficients by [`estrin_d3`]) from the run's start
/// `Link::at` towards its end `to` (parameter, coordinate), one link a line as the walk reaches
/// it. The walk's two axes are two independent chains: the processor can overlap one's links
/// with the other's (which is asked next depends on both roots).
struct HighRoots<const N: usize> {
    axis: HighAxis,
    link: Link,
    to: (f64, f64),
}

impl<const N: usize> Root for HighRoots<N> {
    const INLINE: bool = true;

    #[inline(always)]
    fn root(&mut self, c: f64, _: (f64, f64)) -> f64 {
        let HighRoots { axis, link, to } = self;
        link.next::<false, true>(&|t| axis.taylor::<N>(t), c, *to)
    }
}

/// One coordinate of a conic, `X / D` with the Bernstein coefficients `(b₀, w b₁, b₂)` and `(1,
/// w, 1)`, for the roots of its crossings with grid lines where it rises (`ascending`) or falls
/// ([`ConicWalk`]): the crossing of `v` is a root of the quadratic `X − v D`, whose Bernstein
/// coefficients `(b₀ − v, w (b₁ − v), b₂ − v)` are formed from the differences (exact where
/// the line is near the control points, as the grid lines a conic far from the origin crosses
/// are). The coordinate's derivative has the sign of `X′ − v D′` at a crossing (`D > 0`), so the
/// root sought is the one where the quadratic rises or falls as the coordinate does, chosen as
/// [`QuadRoots::oriented`] chooses it, here per line (the quadratic's `b` depends on `v`).
#[derive(Clone, Copy)]
struct ConicRoots {
    b: [f64; 3],
    w: f64,
    ascending: bool,
}

/// Found as the walk asks for each, not a line ahead as [`Ahead`] finds a quadratic's: Fig. 7
/// took 4–10 % longer so (its conics' runs are short, a quarter circle's at most, and one root
/// each found for nothing), and 3–11 % longer still with no root found past a run's end.
impl Root for ConicRoots {
    #[inline(always)]
    fn root(&mut self, v: f64, bracket: (f64, f64)) -> f64 {
        let (e0, e1, e2) = (self.b[0] - v, self.w * (self.b[1] - v), self.b[2] - v);
        let (a, b) = ((e0 - e1) + (e2 - e1), 2.0 * (e1 - e0));
        let t = monotone_root((a, b, e0), self.ascending == b.is_sign_positive());
        clamp_root(t, bracket)
    }
}

/// One coordinate `a t² + b t + c` of a quadratic Bézier, for the roots of its crossings with
/// grid lines where it is monotone ([`walk_quadratic`]): `a = (b₀ − b₁) + (b₂ − b₁)` and `b =
/// 2 (b₁ − b₀)` from the control points' differences (exact where they are close, as grid
/// crossings of a curve far from the origin are).
#[derive(Clone, Copy)]
struct QuadRoots {
    a: f64,
    b: f64,
    c: f64,
    /// Whether the root sought is `c′ / q` (rather than `q / a`), by the direction.
    over_q: bool,
}

impl QuadRoots {
    fn new(b: [f64; 3]) -> QuadRoots {
        QuadRoots {
            a: (b[0] - b[1]) + (b[2] - b[1]),
            b: 2.0 * (b[1] - b[0]),
            c: b[0],
            over_q: false,
        }
    }

    /// For the runs where the coordinate rises (`ascending`) or falls. The roots of `a t² + b t
    /// + c′` are `q / a` and `c′ / q`, `q = −(b + sgn(b) √D) / 2` (no cancellation), and the
    /// derivative `2 a t + b` is `∓ sgn(b) √D` at them: the one where it has the run's sign is
    /// `c′ / q` if that sign is `b`'s, else `q / a`. So the choice is made once for a run (and
    /// it is `c′ / q` where `a` vanishes).
    fn oriented(self, ascending: bool) -> QuadRoots {
        QuadRoots {
            over_q: ascending == self.b.is_sign_positive(),
            ..self
        }
    }
}

impl LineRoot for QuadRoots {
    #[inline(always)]
    fn raw(&self, v: f64) -> f64 {
        monotone_root((self.a, self.b, self.c - v), self.over_q)
    }
}

/// The root of `a t² + b t + c` chosen by `over_q` ([`QuadRoots::oriented`]): `c / q` or `q /
/// a` with `q = −(b + sgn(b) √D) / 2`, not yet clamped into its bracket ([`Ahead`]). A
/// negative `D` (rounding at a turning point) gives 0; `q = 0` (a double root at the bracket's
/// start) gives NaN, which the clamp takes to the bracket's start.
#[inline(always)]
fn monotone_root((a, b, c): (f64, f64, f64), over_q: bool) -> f64 {
    let d = b * b - 4.0 * a * c;
    let d = if d > 0.0 { d } else { 0.0 };
    let q = -0.5 * (b + d.sqrt().copysign(b));
    if over_q { c / q } else { q / a }
}

/// A coordinate whose crossing with each grid line has a closed form, found from the line
/// alone (a quadratic Bézier's): [`Ahead`] finds them a line ahead.
trait LineRoot {
    /// The root for the line `v`, unclamped ([`monotone_root`]).
    fn raw(&self, v: f64) -> f64;
}

/// The crossings of a [`LineRoot`] coordinate on a run, each found one line ahead: when the
/// walk asks for line `v`'s root, the root of the next line on (`v + step`) is found too, and
/// handed when the walk asks for that line. A walk's next step waits on the root of the line
/// it asks for; found one step earlier, that root no longer lies on the chain of steps (a
/// root's square root and division are most of a step's wait), and the processor finds it
/// while the walk values the pieces between. Each root is the same as found on demand (the
/// same operations on the same line), clamped into its bracket (the last root on the axis
/// and the run's end, [`clamp_root`]) when handed out. No root is found past the run's end
/// (whose lines the walk does not ask for). Fig. 6 bottom (quadratics): at scale 8 0.81 →
/// 0.74 ms a render, at scale 1 0.079 → 0.075 ms (the root past each run's end found too, 0.78
/// and 0.081 ms); medians of 5 alternated runs of 20, one thread, pinned.
#[derive(Clone, Copy)]
struct Ahead<R> {
    roots: R,
    /// The next line on, and its root.
    next: (f64, f64),
    /// `1` where the coordinate rises, `−1` where it falls.
    step: f64,
    /// The coordinate at the run's end, times `step`: lines from there on are not crossed.
    far: f64,
}

impl<R: LineRoot> Ahead<R> {
    fn new(roots: R, ascending: bool, far: f64) -> Ahead<R> {
        let step = if ascending { 1.0 } else { -1.0 };
        Ahead {
            roots,
            next: (f64::NAN, f64::NAN),
            step,
            far: far * step,
        }
    }
}

impl<R: LineRoot> Root for Ahead<R> {
    #[inline(always)]
    fn root(&mut self, v: f64, bracket: (f64, f64)) -> f64 {
        let t = if v == self.next.0 {
            self.next.1
        } else {
            self.roots.raw(v)
        };
        let on = v + self.step;
        if on * self.step < self.far {
            self.next = (on, self.roots.raw(on));
        }
        clamp_root(t, bracket)
    }
}

/// A root `t` clamped into its bracket `(lo, hi)` against rounding, with comparisons rather
/// than `f64::max` and `min` (whose NaN rules cost six instructions each): a NaN gives `lo`.
#[inline(always)]
fn clamp_root(t: f64, (lo, hi): (f64, f64)) -> f64 {
    let t = if t > lo { t } else { lo };
    if t < hi { t } else { hi }
}

/// The grid lines `offset + k` that a walk crosses on one axis going monotonely from `a` to `b`
/// (ends on a line are not crossed): `(first, end, step)`, the lines `first`, `first + step`,
/// … before `end`, none beyond the line `cap` (the window's right border for `x`: the cells
/// right of it are one column, [`Window`]; [`NO_CAP`] for `y`), going `up` or down. The walk's
/// cell at `a` is `first − 1` going up, `first` going down.
#[inline(always)]
fn crossed_lines((a, b): (f64, f64), up: bool, offset: f64, cap: i64) -> (i64, i64, i64) {
    let (ca, cb) = (cell_index(a, offset), cell_index(b, offset));
    let on_line = |v: f64, cell: i64| offset + cell as f64 == v;
    if up {
        let end = cb + !on_line(b, cb) as i64;
        (ca + 1, end.min(cap + 1), 1)
    } else {
        ((ca - on_line(a, ca) as i64).min(cap), cb, -1)
    }
}

/// No cap on the lines of [`crossed_lines`].
const NO_CAP: i64 = 1 << 62;

/// The line fast path of [`Cutter::cut`]: the pieces of [`walk_line`] as lines.
fn cut_line(
    p0: Point,
    p1: Point,
    offset: f64,
    window: &Window,
    mut emit: impl FnMut((i64, i64), &Curve),
) {
    // One line, its end points rewritten for each piece (no fresh Curve per piece).
    let mut line = Curve::line(p0, p1);
    walk_line(p0, p1, offset, window, |cell, a, b| {
        line.set_start(a);
        line.set_end(b);
        emit(cell, &line)
    })
}

/// Where a line's walk ([`Cutter::cut_line_ends`]) hands its pieces, their ends in the cell's
/// local coordinates. Closures `emit(cell, a, b)` implement it.
pub trait LinePieces {
    /// Whether the line walk inlines the sink into each of its two calls for pieces: for the
    /// box filter's (its line kernel and [`crate::accumulate::Accumulator::add_area`]), which
    /// as a closure stayed a call per piece (Fig. 5 at scale 1 0.383 → 0.313 ms a render, Fig.
    /// 6 top at scale 8 0.265 → 0.236; box coverage, one thread, pinned, medians of 5
    /// alternated runs of 20); larger sinks (other filters' pieces) stay a call: the tent's,
    /// inlined so, took 6 % longer.
    const INLINE: bool = false;
    /// The piece from `a` to `b` in `cell`.
    fn piece(&mut self, cell: (i64, i64), a: Point, b: Point);

    /// A piece right of the window, in the column after it (`cell.0`): the vertical line `x =
    /// 1/2` from `y0` to `y1`. Everything right of the window reaches it only through the
    /// propagated values, which depend on the ends' `y` alone; a sink can add them without the
    /// in-cell kernel.
    #[inline(always)]
    fn right(&mut self, cell: (i64, i64), y0: f64, y1: f64) {
        self.piece(cell, [0.5, y0], [0.5, y1])
    }

    /// `n` whole rows right of the window, in the column after it: [`LinePieces::right`] in
    /// the rows `cell.1`, `cell.1 + step`, …, each from the grid line `offset + k` at its
    /// start to the next (`step` is 1 going down, −1 going up).
    #[inline(always)]
    fn rows(&mut self, cell: (i64, i64), n: usize, step: i64, offset: f64) {
        for j in 0..n as i64 {
            let row = cell.1 + j * step;
            let (y0, y1) = whole_row(row, step, offset);
            self.right((cell.0, row), y0, y1);
        }
    }
}

/// The cell-local ends `(y0, y1)` of a piece crossing the whole row `row` (from the grid line
/// `offset + row` to `offset + row + 1`, or back for `step` −1): `0` and the row's height.
#[inline(always)]
pub fn whole_row(row: i64, step: i64, offset: f64) -> (f64, f64) {
    let (top, bottom) = (offset + row as f64, offset + (row + 1) as f64);
    if step > 0 {
        (0.0, bottom - top)
    } else {
        (bottom - top, 0.0)
    }
}

impl<F: FnMut((i64, i64), Point, Point)> LinePieces for F {
    #[inline(always)]
    fn piece(&mut self, cell: (i64, i64), a: Point, b: Point) {
        self(cell, a, b)
    }
}

/// Walks the line from `p0` to `p1` through the cells of `window` and hands each piece to
/// `emit` ([`LinePieces`]), its ends in the cell's local coordinates (right of the window, in
/// the column after it, as the vertical line `x = 1/2` between the ends' `y`:
/// [`LinePieces::right`]). The line is first clipped to the window's rows and to the right of
/// its first column, then walked cell by cell, merging its (monotone) crossings with vertical
/// and horizontal grid lines in parameter order; no sorting, no root finding. In the column
/// right of the window only horizontal lines are crossed until the line leaves it: those rows
/// are walked by a loop of their own. Horizontal lines contribute nothing (`dy = 0` in every
/// integral) and are skipped.
#[inline(always)]
fn walk_line<E: LinePieces>(p0: Point, p1: Point, offset: f64, window: &Window, mut emit: E) {
    let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
    if dy == 0.0 {
        return;
    }
    let edge = |k: i64| offset + k as f64;
    let (top, bottom, left) = (edge(window.y.0), edge(window.y.1 + 1), edge(window.x.0));
    // Clip the parameter range: rows, then the left border; the clipped ends are snapped.
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let (mut a, mut b) = (p0, p1);
    let (ty_top, ty_bottom) = ((top - p0[1]) / dy, (bottom - p0[1]) / dy);
    let (enter, leave) = if dy > 0.0 {
        ((ty_top, top), (ty_bottom, bottom))
    } else {
        ((ty_bottom, bottom), (ty_top, top))
    };
    if enter.0 > t0 {
        t0 = enter.0;
        a = [p0[0] + t0 * dx, enter.1];
    }
    if leave.0 < t1 {
        t1 = leave.0;
        b = [p0[0] + t1 * dx, leave.1];
    }
    if t0 >= t1 {
        return;
    }
    if a[0] < left && b[0] < left {
        return;
    }
    if dx != 0.0 {
        let tl = (left - p0[0]) / dx;
        if dx > 0.0 && tl > t0 {
            t0 = tl;
            a = [left, p0[1] + tl * dy];
        } else if dx < 0.0 && tl < t1 {
            t1 = tl;
            b = [left, p0[1] + tl * dy];
        }
        if t0 >= t1 {
            return;
        }
    }
    // The lines crossed, in parameter order: x lines between a and b up to the right border
    // (line window.x.1 + 1) included, y lines between a and b.
    let cell_of = |v: f64| cell_index(v, offset);
    let last_x = window.x.1 + 1;
    let (xa, xb) = (a[0], b[0]);
    let (mut kx, kx_end, sx) = crossed_lines((xa, xb), dx > 0.0, offset, last_x);
    let (ya, yb) = (a[1], b[1]);
    let (mut ky, ky_end, sy) = crossed_lines((ya, yb), dy > 0.0, offset, NO_CAP);
    let x_done = |k: i64| if sx > 0 { k >= kx_end } else { k <= kx_end };
    let y_done = |k: i64| if sy > 0 { k >= ky_end } else { k <= ky_end };
    let (rdx, rdy) = (1.0 / dx, 1.0 / dy);
    let tx = |k: i64| (edge(k) - p0[0]) * rdx;
    let ty = |k: i64| (edge(k) - p0[1]) * rdy;
    // The cell the walk is in: a line crossed in the positive direction is the next cell's
    // left (lower) edge, in the negative direction the current cell's own; a vertical line
    // lies in the cell right of it (`⌊x⌋`). Each crossing steps it, so no piece's cell needs
    // a floor.
    let mut cell = (
        if dx == 0.0 {
            cell_of(xa)
        } else {
            kx - (sx > 0) as i64
        },
        ky - (sy > 0) as i64,
    );
    let mut start = a;
    // Emits the piece from `start` to `end` in `cell`, in the cell's local coordinates:
    // inlined into its two calls for the sinks that ask ([`LinePieces::INLINE`]), else
    // through a closure, which the compiler leaves a call where the sink is large.
    macro_rules! piece {
        ($emit:expr, $cell:expr, $start:expr, $end:expr) => {{
            let (emit, cell, start, end): (&mut E, (i64, i64), Point, Point) =
                ($emit, $cell, $start, $end);
            if cell.1 < window.y.0 || cell.1 > window.y.1 || cell.0 < window.x.0 {
                // Outside the window's rows or left of it.
            } else if cell.0 > window.x.1 {
                let (cell, oy) = ((window.x.1 + 1, cell.1), edge(cell.1));
                emit.right(cell, start[1] - oy, end[1] - oy);
            } else {
                let (ox, oy) = (edge(cell.0), edge(cell.1));
                emit.piece(
                    cell,
                    [start[0] - ox, start[1] - oy],
                    [end[0] - ox, end[1] - oy],
                );
            }
        }};
    }
    let piece =
        |emit: &mut E, cell: (i64, i64), start: Point, end: Point| piece!(emit, cell, start, end);
    // The next crossing of each kind, found again only for the kind crossed.
    let next_x_at = |k: i64| {
        if dx != 0.0 && !x_done(k) {
            tx(k)
        } else {
            f64::INFINITY
        }
    };
    let next_y_at = |k: i64| if !y_done(k) { ty(k) } else { f64::INFINITY };
    let (mut next_x, mut next_y) = (next_x_at(kx), next_y_at(ky));
    loop {
        if cell.0 > window.x.1 {
            // Right of the window (where the line goes on to its end, or comes from), the
            // piece's start on a horizontal line: the whole rows crossed before the border's
            // line (or a corner) is next, or the line ends, are handed at once, with the cells
            // and ends the loop below would give them. (Right of the window no piece's `x` is
            // used, so the start's is left as it is.)
            let row0 = cell.1;
            while next_y < t1
                && next_y < next_x
                && (next_x - next_y).abs() >= 1e-15
                && next_y > t0
                && start[1] == edge(ky - sy)
            {
                start[1] = edge(ky);
                ky += sy;
                next_y = next_y_at(ky);
                cell.1 += sy;
            }
            if cell.1 != row0 {
                // Within the window's rows.
                let (lo, hi) = if sy > 0 {
                    (row0, cell.1 - 1)
                } else {
                    (cell.1 + 1, row0)
                };
                let (lo, hi) = (lo.max(window.y.0), hi.min(window.y.1));
                if lo <= hi {
                    let from = if sy > 0 { lo } else { hi };
                    emit.rows((last_x, from), (hi - lo + 1) as usize, sy, offset);
                }
            }
        }
        let t = if next_x < next_y { next_x } else { next_y };
        if t >= t1 {
            break;
        }
        let (p, step) = if (next_x - next_y).abs() < 1e-15 {
            // A grid corner.
            let p = [edge(kx), edge(ky)];
            kx += sx;
            ky += sy;
            (next_x, next_y) = (next_x_at(kx), next_y_at(ky));
            (p, (sx, sy))
        } else if next_x < next_y {
            let p = [edge(kx), p0[1] + t * dy];
            kx += sx;
            next_x = next_x_at(kx);
            (p, (sx, 0))
        } else {
            let p = [p0[0] + t * dx, edge(ky)];
            ky += sy;
            next_y = next_y_at(ky);
            (p, (0, sy))
        };
        if t > t0 {
            if E::INLINE {
                piece!(&mut emit, cell, start, p);
            } else {
                piece(&mut emit, cell, start, p);
            }
            start = p;
        }
        cell = (cell.0 + step.0, cell.1 + step.1);
    }
    if E::INLINE {
        piece!(&mut emit, cell, start, b);
    } else {
        piece(&mut emit, cell, start, b);
    }
}

/// Cuts `seg` at the grid lines `offset + k` and returns its pieces, each in its cell's local
/// coordinates (a convenience over [`Cutter`], which allocates nothing).
pub fn cut(seg: &Segment, offset: f64, out: &mut Vec<CutPiece>) {
    cut_in(seg, offset, &Window::ALL, out)
}

/// As [`cut`], within `window`.
pub fn cut_in(seg: &Segment, offset: f64, window: &Window, out: &mut Vec<CutPiece>) {
    Cutter::new().cut(&Curve::of(seg), offset, window, |cell, piece| {
        out.push(CutPiece {
            cell,
            segment: piece.to_segment(),
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The area path against the part-and-kernel path, piece by piece: the same cells in the
    /// same order, the same ends, and the box kernel's value of each part within the rounding of
    /// the cut points (3e-14 to 2e-12 here; the kernels' exactness is tested in
    /// `tests/exact_kernels.rs`, both paths against a quadrature in `tests/paper_scenes.rs`), for
    /// a quadratic, a looping cubic, cubics 60 px long (several expansions) near the origin and
    /// 3000 px from it, a quintic near the origin and a curve of degree 7 far from it.
    #[test]
    fn area_path_values_are_the_box_kernel_on_the_parts() {
        let kernels = crate::filters::BOX;
        let antiderivative =
            |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
        let far = |p: Vec<Point>| {
            p.into_iter()
                .map(|[x, y]| [x + 3000.25, y + 2000.5])
                .collect()
        };
        let curves: Vec<Vec<Point>> = vec![
            vec![[0.3, 0.2], [9.7, 13.1], [17.2, 1.4]],
            vec![[1.5, 7.25], [12.0, -4.0], [0.25, 3.0], [6.5, 9.5]],
            vec![[0.1, 0.3], [20.0, 55.0], [44.0, -30.0], [60.2, 41.7]],
            far(vec![[0.1, 0.3], [20.0, 55.0], [44.0, -30.0], [60.2, 41.7]]),
            vec![
                [2.0, 1.0],
                [-5.0, 26.0],
                [34.0, 7.0],
                [0.0, -13.0],
                [39.0, 22.0],
                [15.5, 0.5],
            ],
            far(vec![
                [0.0, 5.0],
                [30.0, 0.0],
                [-4.0, 42.0],
                [29.0, 9.0],
                [2.0, -26.0],
                [43.0, 4.0],
                [6.0, 30.5],
                [25.0, 12.0],
            ]),
        ];
        let window = Window::ALL;
        let mut cutter = Cutter::new();
        for pts in curves {
            let seg = Curve::of(&Segment::Bezier(pts));
            let mut parts = Vec::new();
            cutter.cut(&seg, 0.0, &window, |cell, piece| {
                let mut v = [0.0];
                kernels.bezier_solid(piece.points(), &mut v);
                parts.push((cell, v[0], piece.start()[1], piece.end()[1]));
            });
            let mut values = Vec::new();
            cutter.cut_area(
                &seg,
                None,
                0.0,
                &window,
                antiderivative,
                |cell, v, y0, y1| values.push((cell, v, y0, y1)),
            );
            assert_eq!(parts.len(), values.len());
            assert!(parts.len() > 20, "{} pieces", parts.len());
            // Both paths round the curve's points at the cut parameters (and the area path its
            // Taylor coefficients there), to a few ulps of the coordinates' magnitude `X` per
            // degree `n`: `8 ε X n`.
            let x = seg
                .points()
                .iter()
                .flatten()
                .fold(1.0f64, |m, v| m.max(v.abs()));
            let n = seg.points().len() - 1;
            let tolerance = 8.0 * f64::EPSILON * x * n as f64;
            for (p, v) in parts.iter().zip(&values) {
                assert_eq!((p.0, p.2, p.3), (v.0, v.2, v.3));
                assert!((p.1 - v.1).abs() < tolerance, "{p:?} against {v:?}");
            }
        }
    }

    /// Uniform numbers in `[0, 1)` from a xorshift generator seeded with `state`.
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `v`, or for a third of the uniform numbers `r`, put on a grid line or half-way.
    fn snapped(v: f64, r: f64) -> f64 {
        match (r * 6.0) as u32 {
            0 => v.round(),
            1 => v.round() + 0.5,
            _ => v,
        }
    }

    /// A random grid offset and window of up to 13 × 13 cells near the origin, from the
    /// uniform numbers of `rand`.
    fn random_window(rand: &mut impl FnMut() -> f64) -> (f64, Window) {
        let offset = if rand() < 0.5 { 0.0 } else { 0.5 };
        let (x0, y0) = ((rand() * 14.0) as i64 - 2, (rand() * 14.0) as i64 - 2);
        let window = Window {
            x: (x0, x0 + (rand() * 12.0) as i64),
            y: (y0, y0 + (rand() * 12.0) as i64),
        };
        (offset, window)
    }

    /// Per cell, the sums of the pieces' values and of their `Δy`, and how many pieces.
    type Sums = std::collections::BTreeMap<(i64, i64), (f64, f64, usize)>;

    /// Adds a piece to `sums`.
    fn add(sums: &mut Sums, cell: (i64, i64), v: f64, y0: f64, y1: f64) {
        let s = sums.entry(cell).or_default();
        *s = (s.0 + v, s.1 + (y1 - y0), s.2 + 1);
    }

    /// Asserts that two cuttings of the curve with control points `pts` agree cell by cell,
    /// to the rounding of the cut points: `8 ε X n` per piece (`X` the largest coordinate, `n`
    /// the degree), as in `area_path_values_are_the_box_kernel_on_the_parts`, and `g` more
    /// per piece for the values and for `Δy` (the rounding of the power forms' evaluations,
    /// [`power_rounding`]).
    fn sums_agree(walked: &Sums, general: &Sums, (pts, g): (&[Point], (f64, f64)), what: &str) {
        let x = pts.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
        let per_piece = 8.0 * f64::EPSILON * x * (pts.len() - 1).max(2) as f64;
        for cell in walked.keys().chain(general.keys()) {
            let (a, b) = (walked.get(cell), general.get(cell));
            let (a, b) = (
                a.copied().unwrap_or_default(),
                b.copied().unwrap_or_default(),
            );
            let pieces = (a.2 + b.2) as f64;
            let tolerance = per_piece * pieces;
            assert!(
                (a.0 - b.0).abs() <= (tolerance + g.0 * pieces)
                    && (a.1 - b.1).abs() <= (tolerance + g.1 * pieces),
                "{what}, cell {cell:?}: walked {a:?}, general {b:?}"
            );
        }
    }

    /// The cubic (0, 0), (1, 1), (0, 1), (1, 0), which has a cusp at `t = ½`, `(½, ¾)`, scaled
    /// by 4, moved to put the cusp at `at`, and raised to degree `n − 1` (the same curve).
    fn cusp_at(at: Point, n: usize) -> Vec<Point> {
        let mut cusp: Vec<Point> = [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]]
            .map(|p| [at[0] - 2.0 + 4.0 * p[0], at[1] - 3.0 + 4.0 * p[1]])
            .to_vec();
        while cusp.len() < n {
            // Degree elevation: `q_k = (k p_{k−1} + (m − k) p_k) / m`, `m` the new degree.
            let m = cusp.len() as f64;
            cusp = (0..=cusp.len())
                .map(|k| {
                    let (a, b) = (cusp[k.saturating_sub(1)], cusp[k.min(cusp.len() - 1)]);
                    let (u, v) = (k as f64 / m, 1.0 - k as f64 / m);
                    [u * a[0] + v * b[0], u * a[1] + v * b[1]]
                })
                .collect();
        }
        cusp
    }

    /// The walk of a Bézier of degree 3 to 7: [`Cutter::walk_cubic`] or [`Cutter::walk_high`].
    fn walk_bezier(
        seg: &Curve,
        turns: &Turns,
        (offset, window): (f64, &Window),
        antiderivative: impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
        emit: impl AreaSink,
    ) {
        match seg.points().len() {
            4 => Cutter::walk_cubic(seg, turns, offset, window, antiderivative, emit),
            _ => Cutter::walk_high(seg, turns, offset, window, antiderivative, emit),
        }
    }

    /// A cusp on a grid corner ([`cusp_at`] (6, 7), degrees 3 to 7), where the curve's `x`
    /// has a triple root on the line `x = 6` and its `y` a double one on `y = 7`: the walk
    /// ends the run there (a turning point of `y`) and cuts nothing else at the corner, so the
    /// cells either side get the branches whole, `Δy = ±1` exactly, with values against a
    /// 40-digit quadrature (mpmath, from `y = 6` to the cusp and back) within `8 ε X n`. (The
    /// general cut finds the triple root `x = 6` to its conditioning, `δt ≈ 2e-6`, and moves
    /// 8e-11 of `Δy` across the line.)
    #[test]
    fn a_cusp_on_a_grid_corner_is_cut_there() {
        let kernels = crate::filters::BOX;
        let antiderivative =
            |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
        for n in 4..=8 {
            let pts = cusp_at([6.0, 7.0], n);
            let seg = Curve::of(&Segment::Bezier(pts));
            let turns = Turns::of(&seg);
            let mut sums = Sums::new();
            walk_bezier(
                &seg,
                &turns,
                (0.0, &Window::ALL),
                antiderivative,
                |cell, v, y0, y1| add(&mut sums, cell, v, y0, y1),
            );
            let tolerance = 8.0 * f64::EPSILON * 8.0 * (n - 1) as f64;
            for (cell, value, dy) in [
                ((5, 6), 0.846_039_928_216_099_8, 1.0),
                ((6, 6), -0.153_960_071_783_900_2, -1.0),
            ] {
                let (v, d, _) = sums[&cell];
                assert_eq!(d, dy, "degree {}, cell {cell:?}", n - 1);
                assert!(
                    (v - value).abs() < tolerance,
                    "degree {}, cell {cell:?}: {v} against {value}",
                    n - 1
                );
            }
        }
    }

    /// Bounds on the differences that rounding makes to a piece's value and to its `Δy` on the
    /// area path of a Bézier of degree `n` from 3 to 7 between two cuttings whose cut points
    /// differ in their last bits. The cut points are evaluations of the power forms `Σ kⱼ tʲ`
    /// by Horner's rule, the values differences `G(b) − G(a)` of polynomials of degree `2n` in
    /// `s ∈ [−1, 1]` ([`Expansion`]) by Estrin's scheme. A polynomial `Σ cⱼ sʲ` of degree `m`
    /// evaluates with an error below `γ₂ₘ Σ |cⱼ| ≈ 2m ε Σ |cⱼ|` by Horner's rule (Higham,
    /// *Accuracy and Stability of Numerical Algorithms*, §5.1), below that by Estrin's (fewer
    /// levels); twice that for a piece's two ends, twice again for the two cuttings. For `G`,
    /// the largest `Σ |cⱼ|` of the expansions about 65 points of the curve, doubled for the
    /// points between. (`G`'s slope times the roots' own differences, an ulp or two, is within
    /// [`sums_agree`]'s `8 ε X n`.) Where a curve's high differences are large against its
    /// coordinates, these bounds are much larger than the values: on a closed quartic through
    /// 2 to 10, both cuttings' values differ from an independent 40-digit quadrature by up to
    /// 3e-13 on pieces of about 0.3.
    fn power_rounding(
        seg: &Curve,
        antiderivative: &impl Fn(&[f64], &[f64], &mut [f64]) -> bool,
    ) -> (f64, f64) {
        let n = seg.points().len() - 1;
        let (high, pf) = (HighPower::of(seg), PowerForm::of(seg));
        let g = (0..=64)
            .map(|k| {
                let t = k as f64 / 64.0;
                let e = match (&high, &pf) {
                    (Some(high), _) => {
                        let powers = (None, Some(high));
                        Expansion::at::<true>(powers, t, high.point(t), antiderivative)
                    }
                    (None, Some(pf)) => {
                        Expansion::at::<false>((Some(pf), None), t, pf.point(t), antiderivative)
                    }
                    _ => unreachable!("Béziers of degree 3 to 7"),
                };
                e.c.iter().map(|c| c.abs()).sum::<f64>()
            })
            .fold(0.0, f64::max);
        let k = match (&high, &pf) {
            (Some(high), _) => high.k.map(|k| k.iter().map(|k| k.abs()).sum::<f64>()),
            _ => [0, 1].map(|a| pf.unwrap().axis(a).iter().map(|k| k.abs()).sum::<f64>()),
        };
        let bound = |degree: usize, sum: f64| 4.0 * (2 * degree) as f64 * f64::EPSILON * sum;
        (bound(2 * n, 2.0 * g), bound(n, k[0].max(k[1])))
    }

    /// The walk ([`walk`]) against the general cutting, cell by cell: the sums of the pieces'
    /// values and of their `Δy` in each cell agree to the rounding of the cut points
    /// ([`sums_agree`]). Quadratics are
    /// checked against the general area path (`Cutter::cut_pieces`, which finds every crossing
    /// first, merges them and finds cells from the pieces' middles), conics against the
    /// general cut's pieces ([`Cutter::cut_turning`]) valued by the box filter's conic kernel.
    /// For 3000 control polygons, a third of their coordinates on grid lines or half-way (ends,
    /// turning points and tangencies on lines), each as a quadratic and as a conic of a random
    /// weight (ellipses, parabolas, hyperbolas, from `0.02` to `20`), in random windows (clipped
    /// rows, a left column inside the curve, parts right of the window), with both grid
    /// offsets; and for degenerate ones: collinear control points, a control point on an end,
    /// closed, horizontal, vertical, far from the origin, quarter circles.
    #[test]
    fn the_walk_matches_the_general_cut() {
        let kernels = crate::filters::BOX;
        let antiderivative =
            |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
        let mut rand = uniform(0x2545_f491_4f6c_dd1d_u64);
        let mut cases: Vec<(Vec<Point>, f64, Window)> = [
            vec![[1.0, 1.0], [5.0, 5.0], [9.0, 9.0]],
            vec![[1.5, 2.0], [1.5, 2.0], [7.25, 9.5]],
            vec![[2.0, 3.0], [8.0, 11.0], [2.0, 3.0]],
            vec![[0.5, 4.0], [6.0, 4.0], [11.0, 4.0]],
            vec![[3.0, 0.5], [3.0, 6.0], [3.0, 11.0]],
            vec![[3.5, 0.5], [3.5, 6.0], [3.5, 11.0]],
            vec![[0.0, 0.0], [4.0, 8.0], [8.0, 0.0]],
            vec![[9.0, 5.0], [9.0, 1.0], [5.0, 1.0]],
            vec![[3000.3, 2000.2], [3009.7, 2013.1], [3017.2, 2001.4]],
        ]
        .into_iter()
        .flat_map(|p| {
            [
                (p.clone(), 0.0, Window::ALL),
                (p.clone(), 0.5, Window::ALL),
                (
                    p,
                    0.0,
                    Window {
                        x: (3, 6),
                        y: (2, 5),
                    },
                ),
            ]
        })
        .collect();
        for _ in 0..3000 {
            let mut coordinate = |span: f64| {
                let v = span * rand() - 4.0;
                snapped(v, rand())
            };
            let pts = (0..3)
                .map(|_| [coordinate(24.0), coordinate(24.0)])
                .collect();
            let (offset, window) = random_window(&mut rand);
            cases.push((pts, offset, window));
        }
        let mut cutter = Cutter::new();
        for (pts, offset, window) in cases {
            let compare = |walked: &Sums, general: &Sums, what: &str| {
                let what = format!("{what} {pts:?} offset {offset} {window:?}");
                sums_agree(walked, general, (&pts, (0.0, 0.0)), &what)
            };
            // As a quadratic.
            let seg = Curve::of(&Segment::Bezier(pts.clone()));
            let (mut walked, mut general) = (Sums::new(), Sums::new());
            Cutter::walk_area(&seg, offset, &window, antiderivative, |cell, v, y0, y1| {
                add(&mut walked, cell, v, y0, y1)
            });
            cutter.cut_pieces::<true, false>(
                (&seg, None, offset, &window),
                antiderivative,
                |_, _: &Curve| {},
                &mut |cell, v, y0, y1| add(&mut general, cell, v, y0, y1),
            );
            compare(&walked, &general, "quadratic");
            // As a conic.
            let w = match (rand() * 4.0) as u32 {
                0 => std::f64::consts::FRAC_1_SQRT_2,
                1 => 1.0,
                _ => (40.0 * rand() - 20.0f64).exp2().clamp(0.02, 20.0),
            };
            let p = [pts[0], pts[1], pts[2]];
            let seg = Curve::of(&Segment::Conic(p, w));
            let turns = Turns::of(&seg);
            let (mut walked, mut general) = (Sums::new(), Sums::new());
            let value = |p: &[Point; 3], w: f64| {
                let mut v = [0.0];
                kernels.conic_solid(p, w, &mut v);
                v[0]
            };
            Cutter::walk_conic(&seg, &turns, offset, &window, value, |cell, v, y0, y1| {
                add(&mut walked, cell, v, y0, y1)
            });
            cutter.cut_turning(&seg, Some(&turns), offset, &window, |cell, piece| {
                let mut v = [0.0];
                match piece.weight() {
                    Some(w) => {
                        let q = piece.points();
                        kernels.conic_solid(&[q[0], q[1], q[2]], w, &mut v);
                    }
                    None => kernels.line_solid(&[piece.start(), piece.end()], &mut v),
                }
                add(&mut general, cell, v[0], piece.start()[1], piece.end()[1]);
            });
            compare(&walked, &general, &format!("conic w {w}"));
        }
    }

    /// The walk of Béziers of degree 3 to 7 ([`Cutter::walk_cubic`], [`Cutter::walk_high`])
    /// against the general area path ([`Cutter::cut_area`], which finds every crossing first,
    /// merges them and finds cells from the pieces' middles), cell by cell ([`sums_agree`]):
    /// for 600 control polygons of each degree (points of a random cubic across 24 cells, each
    /// moved by up to 1.5: curves with up to six turning points an axis whose high differences
    /// stay moderate), a third of their coordinates on grid lines or half-way (ends, turning
    /// points and tangencies on lines), in random windows (clipped rows, a left column inside
    /// the curve, parts right of the window), with both grid offsets; and for degenerate ones:
    /// collinear control points, repeated points, closed, horizontal, vertical, far from the
    /// origin, a cusp.
    #[test]
    fn the_cubic_and_high_degree_walks_match_the_general_cut() {
        let kernels = crate::filters::BOX;
        let antiderivative =
            |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
        let mut rand = uniform(0x6a09_e667_f3bc_c908_u64);
        let mut cases: Vec<(Vec<Point>, f64, Window)> = Vec::new();
        let clipped = Window {
            x: (3, 6),
            y: (2, 5),
        };
        for n in 4..=8 {
            let line = |a: Point, b: Point| -> Vec<Point> {
                (0..n)
                    .map(|k| {
                        let t = k as f64 / (n - 1) as f64;
                        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                    })
                    .collect()
            };
            let mut repeated = vec![[1.5, 2.0]; n - 1];
            repeated.push([9.25, 10.5]);
            let mut closed = line([2.0, 3.0], [8.0, 11.0]);
            closed[n - 1] = closed[0];
            closed[n / 2] = [10.0, 1.0];
            let zigzag: Vec<Point> = (0..n)
                .map(|k| [1.0 + 1.5 * k as f64, if k % 2 == 0 { 1.0 } else { 9.0 }])
                .collect();
            // A cusp inside a cell, at (6.3, 7.4) (on a grid corner: below).
            let cusp = cusp_at([6.3, 7.4], n);
            let far: Vec<Point> = zigzag
                .iter()
                .map(|p| [p[0] + 3000.3, p[1] + 2000.2])
                .collect();
            for pts in [
                line([1.0, 1.0], [9.0, 9.0]),
                line([0.5, 4.0], [11.0, 4.0]),
                line([3.0, 0.5], [3.0, 11.0]),
                line([3.5, 0.5], [3.5, 11.0]),
                repeated,
                closed,
                zigzag,
                cusp,
                far,
            ] {
                for (offset, window) in [(0.0, Window::ALL), (0.5, Window::ALL), (0.0, clipped)] {
                    cases.push((pts.clone(), offset, window));
                }
            }
            for _ in 0..600 {
                // A cubic across 24 cells raised to degree `n − 1`, each control point moved
                // by up to 1.5 (up to six turning points an axis), a third of the coordinates
                // then put on a grid line or half-way.
                let cubic: Vec<Point> = (0..4)
                    .map(|_| [24.0 * rand() - 4.0, 24.0 * rand() - 4.0])
                    .collect();
                let cubic = Curve::of(&Segment::Bezier(cubic));
                let pts = (0..n)
                    .map(|k| {
                        let p = cubic.eval(k as f64 / (n - 1) as f64);
                        [p[0] + 3.0 * rand() - 1.5, p[1] + 3.0 * rand() - 1.5]
                            .map(|v| snapped(v, rand()))
                    })
                    .collect();
                let (offset, window) = random_window(&mut rand);
                cases.push((pts, offset, window));
            }
        }
        let (mut cutter, mut cut) = (Cutter::new(), 0);
        let count = cases.len();
        for (pts, offset, window) in cases {
            let seg = Curve::of(&Segment::Bezier(pts.clone()));
            let turns = Turns::of(&seg);
            let (mut walked, mut general) = (Sums::new(), Sums::new());
            walk_bezier(
                &seg,
                &turns,
                (offset, &window),
                antiderivative,
                |cell, v, y0, y1| add(&mut walked, cell, v, y0, y1),
            );
            cutter.cut_area(
                &seg,
                Some(&turns),
                offset,
                &window,
                antiderivative,
                |cell, v, y0, y1| add(&mut general, cell, v, y0, y1),
            );
            let what = format!(
                "degree {} {pts:?} offset {offset} {window:?}",
                pts.len() - 1
            );
            let g = power_rounding(&seg, &antiderivative);
            sums_agree(&walked, &general, (&pts, g), &what);
            cut += !general.is_empty() as usize;
        }
        // Not vacuous: most curves have pieces in their windows.
        assert!(cut > count / 2, "{cut} of {count} curves cut");
    }

    /// A conic's turning points ([`Turns::of`]) against its points sampled by the rational
    /// form ([`Curve::eval`]): between them each coordinate is monotone at 4000 samples, and
    /// each is an extremum (the points a little before and after lie on the same side), for
    /// 2000 random conics of weights 0.02 to 20; and a quarter circle, whose ends' tangents lie
    /// along the axes, has none.
    #[test]
    fn conic_turning_points_are_the_extrema() {
        let mut rand = uniform(0x9e37_79b9_7f4a_7c15_u64);
        let quarter = [[72.0, 56.0], [72.0, 48.0], [64.0, 48.0]];
        let seg = Curve::of(&Segment::Conic(quarter, std::f64::consts::FRAC_1_SQRT_2));
        assert!(Turns::of(&seg).0.iter().all(Vec::is_empty));
        for _ in 0..2000 {
            let p: [Point; 3] = std::array::from_fn(|_| [20.0 * rand() - 10.0, 20.0 * rand()]);
            let w = (12.0 * rand() - 6.0f64).exp2().clamp(0.02, 20.0);
            let seg = Curve::of(&Segment::Conic(p, w));
            let turns = Turns::of(&seg);
            for axis in 0..2 {
                let v = |t: f64| seg.eval(t)[axis];
                let ts = &turns.0[axis];
                let bounds: Vec<f64> = [0.0].iter().chain(ts).chain(&[1.0]).copied().collect();
                for run in bounds.windows(2) {
                    let n = 4000;
                    let vs: Vec<f64> = (0..=n)
                        .map(|k| v(run[0] + (run[1] - run[0]) * k as f64 / n as f64))
                        .collect();
                    let rising = vs[n] >= vs[0];
                    for pair in vs.windows(2) {
                        let step = if rising {
                            pair[1] - pair[0]
                        } else {
                            pair[0] - pair[1]
                        };
                        assert!(
                            step >= -1e-12,
                            "{p:?} {w} axis {axis}: not monotone in {run:?}"
                        );
                    }
                }
                for (k, &t) in ts.iter().enumerate() {
                    // A quarter of the way to the nearest turning point or end.
                    let h = 0.25 * (t - bounds[k]).min(bounds[k + 2] - t);
                    let (before, after) = (v(t - h) - v(t), v(t + h) - v(t));
                    assert!(
                        before * after > 0.0,
                        "{p:?} {w} axis {axis}: {t} is no extremum ({before}, {after})"
                    );
                }
            }
        }
    }

    #[test]
    fn integer_floor_and_ceil_match_the_float_ones() {
        for x in [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            1e-300,
            -1e-300,
            4503599627370497.0,
            -4503599627370497.0,
            9.3e18,
            -9.3e18,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "floor {x}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "ceil {x}");
        }
        for k in -1000..1000 {
            let x = k as f64 * 0.37;
            assert_eq!(floor_i64(x), x.floor() as i64);
            assert_eq!(ceil_i64(x), x.ceil() as i64);
        }
    }

    /// Lines reaching right of the window (random, a third of the ends on grid lines or
    /// half-way; steep and shallow, going down and up, offsets 0 and ½, windows clipping
    /// rows): [`walk_line`]'s pieces, its whole rows right of the window ([`LinePieces::rows`])
    /// among them, are in order the pieces between the line's crossings found independently
    /// (every grid line's parameter, sorted), each in the cell of its midpoint (left of the
    /// window and outside its rows none, right of it in the column after it as `x = 1/2`), their
    /// ends within 1e-12; and whole rows are handed in every line with more than two pieces
    /// right of the window.
    #[test]
    fn lines_right_of_the_window_are_cut_at_every_grid_line() {
        /// Records the pieces, whole rows as pieces, and how many times rows came whole.
        struct Record<'a>(&'a mut Vec<((i64, i64), Point, Point)>, &'a mut usize);
        impl LinePieces for Record<'_> {
            fn piece(&mut self, cell: (i64, i64), a: Point, b: Point) {
                self.0.push((cell, a, b))
            }
            fn rows(&mut self, (x, row): (i64, i64), n: usize, step: i64, _: f64) {
                for j in 0..n as i64 {
                    let (y0, y1) = if step > 0 { (0.0, 1.0) } else { (1.0, 0.0) };
                    self.0.push(((x, row + j * step), [0.5, y0], [0.5, y1]));
                }
                *self.1 += 1;
            }
        }
        let mut rand = uniform(0x5eed_11e5);
        let (mut lines, mut whole) = (0, 0);
        for _ in 0..2000 {
            let (offset, window) = random_window(&mut rand);
            let mut point = || {
                let (x, y) = (rand() * 40.0 - 5.0, rand() * 18.0 - 3.0);
                [snapped(x, rand()), snapped(y, rand())]
            };
            let (p0, p1) = (point(), point());
            let edge = |k: i64| offset + k as f64;
            // The reference: the parameters of every crossing, vertical lines up to the right
            // border's, sorted; the pieces between them.
            let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
            let mut ts = vec![0.0, 1.0];
            for k in -10..60 {
                if dx != 0.0 && k <= window.x.1 + 1 {
                    ts.push((edge(k) - p0[0]) / dx);
                }
                if dy != 0.0 {
                    ts.push((edge(k) - p0[1]) / dy);
                }
            }
            ts.retain(|t| (0.0..=1.0).contains(t));
            ts.sort_by(f64::total_cmp);
            ts.dedup_by(|b, a| *b - *a < 1e-12);
            let at = |t: f64| [p0[0] + t * dx, p0[1] + t * dy];
            let mut expected = Vec::new();
            for w in ts.windows(2) {
                let (a, b, m) = (at(w[0]), at(w[1]), at(0.5 * (w[0] + w[1])));
                let cell = (floor_i64(m[0] - offset), floor_i64(m[1] - offset));
                if dy == 0.0 || cell.1 < window.y.0 || cell.1 > window.y.1 || cell.0 < window.x.0 {
                    continue;
                }
                let oy = edge(cell.1);
                expected.push(if cell.0 > window.x.1 {
                    ((window.x.1 + 1, cell.1), [0.5, a[1] - oy], [0.5, b[1] - oy])
                } else {
                    let ox = edge(cell.0);
                    (cell, [a[0] - ox, a[1] - oy], [b[0] - ox, b[1] - oy])
                });
            }
            let (mut got, mut batches) = (Vec::new(), 0);
            walk_line(p0, p1, offset, &window, Record(&mut got, &mut batches));
            let what = format!("{p0:?} → {p1:?}, offset {offset}, window {window:?}");
            assert_eq!(got.len(), expected.len(), "{what}: {got:?}");
            for (g, e) in got.iter().zip(&expected) {
                let close = |p: Point, q: Point| (p[0] - q[0]).abs().max((p[1] - q[1]).abs());
                assert!(
                    g.0 == e.0 && close(g.1, e.1).max(close(g.2, e.2)) < 1e-12,
                    "{what}: {g:?} {e:?}"
                );
            }
            if expected.iter().filter(|e| e.0.0 > window.x.1).count() > 2 {
                lines += 1;
                whole += (batches > 0) as usize;
            }
        }
        assert!(lines > 300 && whole == lines, "{whole} of {lines}");
    }

    #[test]
    fn a_diagonal_line_is_cut_at_every_grid_line() {
        let mut out = Vec::new();
        cut(&Segment::line([0.25, 0.5], [2.75, 1.75]), 0.0, &mut out);
        let cells: Vec<(i64, i64)> = out.iter().map(|p| p.cell).collect();
        assert_eq!(cells, [(0, 0), (1, 0), (1, 1), (2, 1)]);
        for p in &out {
            for q in p.segment.points() {
                assert!(
                    (-1e-12..=1.0 + 1e-12).contains(&q[0])
                        && (-1e-12..=1.0 + 1e-12).contains(&q[1]),
                    "{p:?}"
                );
            }
        }
        // Consecutive pieces meet exactly (in global coordinates).
        for w in out.windows(2) {
            let e = w[0].segment.end();
            let s = w[1].segment.start();
            let ge = [e[0] + w[0].cell.0 as f64, e[1] + w[0].cell.1 as f64];
            let gs = [s[0] + w[1].cell.0 as f64, s[1] + w[1].cell.1 as f64];
            assert_eq!(ge, gs);
        }
    }

    /// Every cut point of cubics and of Béziers of degree 5 to 7 (the root chains of
    /// [`Cutter::chain`]) against the crossings found independently: the curve's Bernstein sum
    /// sampled densely and each sign change of `coordinate − line` bisected to the last bit.
    /// Each piece's start lies on its grid line, at the other coordinate of one of those
    /// crossings to within 1e-12, and there are as many pieces as crossings plus one.
    #[test]
    fn cut_points_are_the_crossings_to_the_last_bits() {
        let value = |p: &[Point], axis: usize, t: f64| {
            let m = p.len() - 1;
            let choose = |i: usize| (0..i).fold(1.0, |c, k| c * (m - k) as f64 / (k + 1) as f64);
            (0..=m)
                .map(|i| choose(i) * t.powi(i as i32) * (1.0 - t).powi((m - i) as i32) * p[i][axis])
                .sum::<f64>()
        };
        let curves: Vec<Vec<Point>> = vec![
            vec![[0.3, 0.2], [9.7, 1.1], [-3.2, 8.4], [7.9, 6.6]],
            vec![[1.5, 7.25], [12.0, -4.0], [0.25, 3.0], [6.5, 9.5]],
            vec![
                [0.1, 0.1],
                [4.0, 11.0],
                [8.0, -6.0],
                [3.0, 9.0],
                [12.5, 2.5],
            ],
            vec![
                [2.0, 1.0],
                [-5.0, 6.0],
                [14.0, 7.0],
                [0.0, -3.0],
                [9.0, 12.0],
                [5.5, 0.5],
            ],
            vec![
                [0.0, 5.0],
                [10.0, 0.0],
                [-4.0, 12.0],
                [9.0, 9.0],
                [2.0, -6.0],
                [13.0, 4.0],
                [6.0, 10.5],
            ],
        ];
        for pts in &curves {
            for offset in [0.0, 0.5] {
                let mut crossings: Vec<(usize, f64, f64)> = Vec::new();
                for axis in 0..2 {
                    let n = 20_000;
                    for k in -20..40 {
                        let c = offset + k as f64;
                        let f = |t: f64| value(pts, axis, t) - c;
                        for i in 0..n {
                            let (mut a, mut b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                            // Sign changes only; an end of the curve on a line is no cut.
                            let ends = (i == 0 && f(a) == 0.0) || (i == n - 1 && f(b) == 0.0);
                            if (f(a) < 0.0) == (f(b) < 0.0) || ends {
                                continue;
                            }
                            for _ in 0..80 {
                                let m = 0.5 * (a + b);
                                if (f(m) < 0.0) == (f(a) < 0.0) {
                                    a = m;
                                } else {
                                    b = m;
                                }
                            }
                            crossings.push((axis, c, value(pts, 1 - axis, 0.5 * (a + b))));
                        }
                    }
                }
                let mut out = Vec::new();
                cut(&Segment::Bezier(pts.clone()), offset, &mut out);
                assert_eq!(out.len(), crossings.len() + 1, "{pts:?} offset {offset}");
                for p in &out[1..] {
                    let s = p.segment.start();
                    let g = [
                        s[0] + offset + p.cell.0 as f64,
                        s[1] + offset + p.cell.1 as f64,
                    ];
                    let near = crossings
                        .iter()
                        .filter(|&&(axis, c, _)| g[axis] == c)
                        .map(|&(axis, _, other)| (g[1 - axis] - other).abs())
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        near < 1e-12,
                        "{pts:?} offset {offset}: {g:?} off by {near:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn tangent_and_on_line_curves_need_no_cut() {
        let mut out = Vec::new();
        // A parabola touching y = 0.9 from below at t = 1/2: y(t) = 0.5 + 2t(1−t)·0.8 → max
        // 0.9, no line crossed.
        cut(
            &Segment::Bezier(vec![[0.2, 0.5], [0.5, 1.3], [0.8, 0.5]]),
            0.0,
            &mut out,
        );
        assert_eq!(out.len(), 1);
        out.clear();
        // Touching y = 1 exactly: cut at the tangency, both pieces in the same cell.
        cut(
            &Segment::Bezier(vec![[0.2, 0.5], [0.5, 1.5], [0.8, 0.5]]),
            0.0,
            &mut out,
        );
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|p| p.cell == (0, 0)));
        out.clear();
        // A cusp exactly on x = 4: (1,1) (7,7) (1,7) (7,1) has x' = 18(1 − 2t)² ≥ 0, zero at
        // t = ½ where x = 4, a turning point of the derivative the coordinate passes through.
        cut(
            &Segment::Bezier(vec![[1.0, 1.0], [7.0, 7.0], [1.0, 7.0], [7.0, 1.0]]),
            0.0,
            &mut out,
        );
        let at_cusp = out
            .iter()
            .filter(|p| p.segment.start() == [0.0, 0.5])
            .count();
        assert_eq!(at_cusp, 1, "{out:?}");
        assert!(out.iter().all(|p| {
            let q = p.segment.eval(0.5);
            (0.0..=1.0).contains(&q[0]) && (0.0..=1.0).contains(&q[1])
        }));
        out.clear();
        // On the vertical grid line x = 0.5: cut only by the horizontal lines 1.5 and 2.5.
        cut(&Segment::line([0.5, 1.0], [0.5, 3.0]), 0.5, &mut out);
        assert_eq!(out.len(), 3);
    }

    /// `bernstein_eval_d3`, and for degrees 4 to 7 Estrin on [`HighPower`]'s coefficients,
    /// against the explicit Bernstein sums of the polynomial and of its first three
    /// differences (`p' = m Σ Δc_i B_i^{m−1}`, `p'' = m(m−1) Σ Δ²c_i B_i^{m−2}`, `p''' =
    /// m(m−1)(m−2) Σ Δ³c_i B_i^{m−3}`).
    #[test]
    fn bernstein_value_and_derivatives() {
        let basis = |m: usize, i: usize, t: f64| {
            let choose = (0..i).fold(1.0, |c, k| c * (m - k) as f64 / (k + 1) as f64);
            choose * t.powi(i as i32) * (1.0 - t).powi((m - i) as i32)
        };
        let sum = |c: &[f64], t: f64| -> f64 {
            let m = c.len() - 1;
            c.iter().enumerate().map(|(i, c)| c * basis(m, i, t)).sum()
        };
        let diff = |c: &[f64]| -> Vec<f64> { c.windows(2).map(|w| w[1] - w[0]).collect() };
        for c in [
            vec![3.0, -1.0, 4.5, 2.0],
            vec![0.5, 2.0, -7.0, 1.0, 3.25],
            vec![1.0, -3.0, 2.5, 8.0, -0.5, 4.0],
            vec![6.0, 0.25, -5.0, 3.0, 7.5, -2.0, 1.0],
            vec![-2.0, 9.0, 1.5, -4.0, 6.0, 0.0, 2.0, -1.0],
        ] {
            let m = (c.len() - 1) as f64;
            let pts: Vec<Point> = c.iter().map(|&v| [v, -2.0 * v]).collect();
            let curve = Curve::of(&Segment::Bezier(pts));
            let high = HighPower::of(&curve);
            assert_eq!(high.is_some(), (5..=8).contains(&c.len()));
            let poly = AxisPoly::new(&curve, 0, (None, high.as_ref()));
            let high_at = |t: f64| match &poly {
                AxisPoly::High { axis, n } => {
                    let (power, derivs) = (&axis.power, &axis.derivs);
                    match n {
                        5 => estrin_d3::<5>(power, derivs, t),
                        6 => estrin_d3::<6>(power, derivs, t),
                        7 => estrin_d3::<7>(power, derivs, t),
                        _ => estrin_d3::<8>(power, derivs, t),
                    }
                }
                _ => unreachable!("degrees 4 to 7 take the power form"),
            };
            for t in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
                let want = (
                    sum(&c, t),
                    m * sum(&diff(&c), t),
                    m * (m - 1.0) * sum(&diff(&diff(&c)), t),
                    m * (m - 1.0) * (m - 2.0) * sum(&diff(&diff(&diff(&c))), t),
                );
                let mut got = vec![bernstein_eval_d3(&c, t)];
                if let Some(high) = high {
                    got.push(high_at(t));
                    let p = high.point(t);
                    assert!((p[0] - want.0).abs() < 1e-13 && (p[1] + 2.0 * want.0).abs() < 1e-13);
                }
                for (f, d, dd, ddd) in got {
                    assert!((f - want.0).abs() < 1e-13, "{c:?} {t}: {f} vs {}", want.0);
                    assert!((d - want.1).abs() < 1e-12, "{c:?} {t}: {d} vs {}", want.1);
                    assert!((dd - want.2).abs() < 1e-11, "{c:?} {t}: {dd} vs {}", want.2);
                    assert!(
                        (ddd - want.3).abs() < 1e-10,
                        "{c:?} {t}: {ddd} vs {}",
                        want.3
                    );
                }
            }
        }
    }
}
