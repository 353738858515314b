//! Fitting non-polynomial filters by piecewise polynomials with exact rational coefficients.
//!
//! The derivation (see [`crate::poly`]) needs every filter piece as an exact polynomial. Filters
//! such as Lanczos, Gaussian or jinc-windowed jinc are not polynomial, so they are approximated
//! here by least squares on unit (pixel-sized) cells, in `f64`, and the result is then rounded
//! to dyadic rationals *in a parameterisation that makes continuity exact*:
//!
//! * 1-D ([`fit_1d`]): each cell is `f_k (1 - s) + f_{k+1} s + s (1 - s) q(s)`, where the knot
//!   values `f_k` are shared by neighbouring cells, so the fit is C0 exactly.
//! * 2-D ([`fit_radial`]): the cell polynomials (total degree `d`) are expanded in a basis built
//!   from grid-vertex values, edge traces, one shared leading coefficient per column / row, and
//!   interior bubbles. Two neighbouring cells build their common edge from the very same rounded
//!   numbers, so their restrictions to it agree identically, in rationals.
//!
//! The least-squares systems are small and solved by hand (Householder QR in 1-D; in 2-D normal
//! equations, with the cell-private bubbles condensed out and an envelope Cholesky factorisation
//! of the rest, plus one step of iterative refinement); everything is deterministic.
//!
//! Accuracy on unit cells (absolute max error, filters peaking at 1): cubic 1-D fits reach
//! 4.2e-3 (Lanczos 2), 2.4e-3 (Lanczos 3), 7.9e-3 (Gaussian σ = 1/2 truncated at 2). Radial
//! jinc-jinc fits need total degree 4 for 1e-2 (7.4e-3 at radius 2, 6.5e-3 at radius 3; degree
//! 5: 2.7e-3 and 2.2e-3): total degree 3 gives 5.3e-2 / 5.5e-2, and no cubic can do better than
//! about 2e-2 on the central cell, even discontinuous and minimax.

use crate::poly::{Poly, Q, from_f64, qi};
use num_bigint::BigInt;
use num_traits::{FromPrimitive, Zero};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// The highest polynomial degree accepted by the fits.
pub const MAX_DEGREE: u32 = 12;

/// First zero of `jinc(r) = 2 J1(πr) / (πr)`, i.e. `j_{1,1} / π`.
pub const JINC_FIRST_ZERO: f64 = 1.219_669_891_266_504_5;

/// Number of significant bits kept when rounding fitted values to dyadic rationals: values are
/// rounded to multiples of `2^(e - ROUND_BITS)`, where `2^e` is the smallest power of two not
/// below the peak of `|f|` (so `2^-48` for filters that peak at 1).
const ROUND_BITS: i32 = 48;

/// Dense samples per unit cell (per axis) for the error measurement.
const ERROR_SAMPLES_1D: usize = 512;
const ERROR_SAMPLES_2D: usize = 32;

/// Gauss–Legendre points per unit interval for [`integral_1d`] / [`integral_radial`].
const INTEGRAL_POINTS: usize = 40;

// ---------------------------------------------------------------------------------------------
// Filter functions
// ---------------------------------------------------------------------------------------------

/// `sin(πx)`, exact (zero) at the integers and accurate for large `|x|`.
fn sin_pi(x: f64) -> f64 {
    // r ∈ [-1, 1], sin(πx) = sin(πr).
    let r = x - 2.0 * (x / 2.0).round();
    // Reflect into [-1/2, 1/2] using sin(π(±1 - r)) = sin(πr).
    let r = if r > 0.5 {
        1.0 - r
    } else if r < -0.5 {
        -1.0 - r
    } else {
        r
    };
    (PI * r).sin()
}

/// `sin(πx) / (πx)`, with `sinc(0) = 1`.
fn sinc(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { sin_pi(x) / (PI * x) }
}

/// `2 J1(πr) / (πr)`, with `jinc(0) = 1`.
fn jinc(r: f64) -> f64 {
    let z = PI * r;
    if z.abs() < 1e-6 {
        // 2 J1(z)/z = 1 - z²/8 + z⁴/192 - …
        1.0 - z * z / 8.0
    } else {
        2.0 * libm::j1(z) / z
    }
}

/// Windowed sinc: sinc(x)·sinc(x/a) for |x| < a, else 0, with sinc(x) = sin(πx)/(πx).
pub fn lanczos(a: u32) -> impl Fn(f64) -> f64 {
    let a = f64::from(a);
    move |x: f64| {
        if x.abs() < a {
            sinc(x) * sinc(x / a)
        } else {
            0.0
        }
    }
}

/// exp(-x²/(2σ²)) (not normalised).
pub fn gaussian(sigma: f64) -> impl Fn(f64) -> f64 {
    let c = 1.0 / (2.0 * sigma * sigma);
    move |x: f64| (-x * x * c).exp()
}

/// jinc(r)·jinc(r·j1/R) for r < R, else 0, where jinc(r) = 2·J1(πr)/(πr) (jinc(0) = 1)
/// and j1 = 1.2196698912665045 is the first zero of jinc (so the window vanishes at r = R).
pub fn jinc_jinc(radius: u32) -> impl Fn(f64) -> f64 {
    let big_r = f64::from(radius);
    move |r: f64| {
        let r = r.abs();
        if r < big_r {
            jinc(r) * jinc(r * JINC_FIRST_ZERO / big_r)
        } else {
            0.0
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Numerical helpers
// ---------------------------------------------------------------------------------------------

/// Gauss–Legendre rule with `n` points on `[0, 1]`: (nodes ascending, weights summing to 1).
/// Nodes are symmetric (`t_i + t_{n-1-i} = 1` up to rounding) by construction.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut xs = vec![0.0; n];
    let mut ws = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Root i of P_n on [-1, 1] (descending from 1), Newton from the Chebyshev-like guess.
        let mut x = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre_and_derivative(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre_and_derivative(n, x);
        if d.is_finite() && d != 0.0 {
            dp = d;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        // Map to [0, 1]: t = (1 + x)/2, weight w/2. x > 0 for small i, so it goes at the top.
        let hi = n - 1 - i;
        if hi == i {
            xs[i] = 0.5;
            ws[i] = w / 2.0;
        } else {
            xs[hi] = (1.0 + x) / 2.0;
            xs[i] = (1.0 - x) / 2.0;
            ws[hi] = w / 2.0;
            ws[i] = w / 2.0;
        }
    }
    (xs, ws)
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = x;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Shifted Legendre polynomials `P̃_j(t) = P_j(2t - 1)`, `j = 0..=n`, at `t`, in `f64`.
fn shifted_legendre_values(n: usize, t: f64) -> Vec<f64> {
    let x = 2.0 * t - 1.0;
    let mut out = Vec::with_capacity(n + 1);
    out.push(1.0);
    if n >= 1 {
        out.push(x);
    }
    for k in 1..n {
        let kf = k as f64;
        let next = ((2.0 * kf + 1.0) * x * out[k] - kf * out[k - 1]) / (kf + 1.0);
        out.push(next);
    }
    out
}

/// Exact integer coefficients (of `t^0, t^1, …`) of the shifted Legendre polynomial
/// `P̃_j(t) = Σ_k (-1)^(j+k) C(j,k) C(j+k,k) t^k`.
fn shifted_legendre_coeffs(j: u32) -> Vec<Q> {
    (0..=j)
        .map(|k| {
            let c = binomial(j, k) * binomial(j + k, k);
            if (j + k).is_multiple_of(2) {
                qi(c)
            } else {
                qi(-c)
            }
        })
        .collect()
}

fn binomial(n: u32, k: u32) -> i64 {
    let mut c: i64 = 1;
    for i in 0..k {
        c = c * i64::from(n - i) / i64::from(i + 1);
    }
    c
}

/// The rounding quantum for values of magnitude up to `peak`: `2^(e - ROUND_BITS)` with
/// `2^e ≥ peak` the smallest such power of two (`2^-ROUND_BITS` when `peak` is 0 or tiny).
fn quantum(peak: f64) -> f64 {
    let mut e = 0i32;
    if peak > 0.0 && peak.is_finite() {
        e = peak.log2().ceil() as i32;
        e = e.clamp(-900, 900);
        // Guard against log2 rounding.
        while 2f64.powi(e) < peak {
            e += 1;
        }
    }
    2f64.powi(e - ROUND_BITS)
}

/// `v` rounded to a multiple of `quantum` (a power of two), as an exact rational.
fn round_dyadic(v: f64, quantum: f64) -> Result<Q, String> {
    let r = (v / quantum).round() * quantum;
    from_f64(r).ok_or_else(|| format!("a fitted value is not finite ({v})"))
}

/// Least squares `min ‖A x - b‖₂` by Householder QR; `a` is row-major `m × n`, `m ≥ n`.
fn lstsq_qr(mut a: Vec<f64>, m: usize, n: usize, mut b: Vec<f64>) -> Result<Vec<f64>, String> {
    debug_assert!(m >= n && a.len() == m * n && b.len() == m);
    for k in 0..n {
        let norm = (k..m).map(|i| a[i * n + k].powi(2)).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Err("least-squares system is rank deficient".into());
        }
        let alpha = if a[k * n + k] > 0.0 { -norm } else { norm };
        // v = a[k.., k] - alpha e_k, stored in place.
        a[k * n + k] -= alpha;
        let vnorm2: f64 = (k..m).map(|i| a[i * n + k].powi(2)).sum();
        for j in k + 1..n {
            let dot: f64 = (k..m).map(|i| a[i * n + k] * a[i * n + j]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in k..m {
                a[i * n + j] -= f * a[i * n + k];
            }
        }
        let dot: f64 = (k..m).map(|i| a[i * n + k] * b[i]).sum();
        let f = 2.0 * dot / vnorm2;
        for i in k..m {
            b[i] -= f * a[i * n + k];
        }
        a[k * n + k] = alpha;
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k * n + j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k * n + k];
    }
    Ok(x)
}

/// A symmetric positive definite matrix in skyline ("envelope") storage: row `i` holds the
/// columns `first[i]..=i` of the lower triangle, contiguously. The Cholesky factor `L` has the
/// same envelope and overwrites the matrix in place.
struct Envelope {
    first: Vec<usize>,
    start: Vec<usize>,
    a: Vec<f64>,
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

impl Envelope {
    /// A zero matrix whose row `i` may be non-zero in columns `first[i]..=i`.
    fn new(first: Vec<usize>) -> Self {
        let mut start = Vec::with_capacity(first.len() + 1);
        let mut len = 0;
        for (i, &f) in first.iter().enumerate() {
            debug_assert!(f <= i);
            start.push(len);
            len += i - f + 1;
        }
        start.push(len);
        Envelope {
            first,
            start,
            a: vec![0.0; len],
        }
    }

    /// Row `i`, columns `from..to` (all inside the envelope).
    fn row(&self, i: usize, from: usize, to: usize) -> &[f64] {
        let base = self.start[i] - self.first[i];
        &self.a[base + from..base + to]
    }

    fn index(&self, i: usize, j: usize) -> usize {
        debug_assert!(self.first[i] <= j && j <= i);
        self.start[i] + j - self.first[i]
    }

    /// Adds `v` to entry `(i, j)` (and, implicitly, `(j, i)`), which must be in the envelope.
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        let k = self.index(r, c);
        self.a[k] += v;
    }

    fn factor(&mut self) -> Result<(), String> {
        for i in 0..self.first.len() {
            for j in self.first[i]..=i {
                let k0 = self.first[i].max(self.first[j]);
                let s = self.a[self.index(i, j)] - dot(self.row(i, k0, j), self.row(j, k0, j));
                let k = self.index(i, j);
                if i == j {
                    if s <= 0.0 || !s.is_finite() {
                        return Err("least-squares normal equations are singular".into());
                    }
                    self.a[k] = s.sqrt();
                } else {
                    self.a[k] = s / self.a[self.index(j, j)];
                }
            }
        }
        Ok(())
    }

    /// Solves `L Lᵀ x = b` after [`Envelope::factor`].
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.first.len();
        let mut y = b.to_vec();
        for i in 0..n {
            let f = self.first[i];
            let s = dot(self.row(i, f, i), &y[f..i]);
            y[i] = (y[i] - s) / self.a[self.index(i, i)];
        }
        for i in (0..n).rev() {
            y[i] /= self.a[self.index(i, i)];
            let xi = y[i];
            let f = self.first[i];
            for (yk, l) in y[f..i].iter_mut().zip(self.row(i, f, i)) {
                *yk -= l * xi;
            }
        }
        y
    }
}

fn check_finite(v: f64, what: &str, at: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} is not finite ({v}) at {at}"))
    }
}

/// `Σ_k c_k t^k` by Horner.
fn horner(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * t + ck)
}

// ---------------------------------------------------------------------------------------------
// 1-D fits
// ---------------------------------------------------------------------------------------------

/// A 1-D piecewise polynomial fit on unit cells [k, k+1], k = -R..R-1 (filter-centred coordinate).
#[derive(Clone, Debug)]
pub struct Fit1d {
    /// (k, p): p is a polynomial in ONE variable (nvars = 1), the local coordinate s = x - k ∈ `[0, 1]`.
    pub cells: Vec<(i64, Poly)>,
    /// max |fit(x) - f(x)| over [-R, R], sampled densely (absolute).
    pub max_error: f64,
}

/// Fit `f` on `[-R, R]` by piecewise polynomials of the given degree (1..=12) on unit cells.
///
/// The fit is C0 *exactly*: it interpolates `f` at the integer knots `-R+1..R-1` (values rounded
/// to dyadic rationals, see below) and is exactly 0 at `±R`. On cell `k` the polynomial is
/// `f_k (1-s) + f_{k+1} s + s(1-s) q(s)` with `s = x - k`; `q` (degree `degree - 2`, expanded in
/// shifted Legendre polynomials) minimises the continuous L2 error on the cell, evaluated by
/// Gauss–Legendre quadrature. Knot values and the Legendre coefficients of `q` are rounded to
/// multiples of `2^(e-48)` (`2^e` the power of two just above the peak of `|f|`, so `2^-48` for
/// filters peaking at 1); values already on that grid, like 0 and 1, stay exact. Every cell
/// coefficient is therefore a dyadic rational.
pub fn fit_1d(f: &dyn Fn(f64) -> f64, radius: u32, degree: u32) -> Result<Fit1d, String> {
    if radius == 0 {
        return Err("fit_1d: the radius must be at least 1 cell".into());
    }
    if degree == 0 || degree > MAX_DEGREE {
        return Err(format!(
            "fit_1d: the degree must be between 1 and {MAX_DEGREE}, got {degree}"
        ));
    }
    let r = i64::from(radius);
    let nq = (2 * degree as usize + 8).max(24);
    let (ts, ws) = gauss_legendre(nq);

    // Sample every cell once (and the knots) to find the peak for the rounding quantum.
    let mut samples = Vec::with_capacity(2 * radius as usize);
    let mut peak: f64 = 0.0;
    for k in -r..r {
        let vals = ts
            .iter()
            .map(|&t| {
                let x = k as f64 + t;
                check_finite(f(x), "fit_1d: the function", x)
            })
            .collect::<Result<Vec<f64>, String>>()?;
        peak = vals.iter().fold(peak, |m, v| m.max(v.abs()));
        samples.push(vals);
    }
    let mut knots_f64 = vec![0.0; 2 * radius as usize + 1];
    for k in -r + 1..r {
        let v = check_finite(f(k as f64), "fit_1d: the function", k as f64)?;
        knots_f64[(k + r) as usize] = v;
        peak = peak.max(v.abs());
    }
    let quant = quantum(peak);
    let knots = knots_f64
        .iter()
        .map(|&v| round_dyadic(v, quant))
        .collect::<Result<Vec<Q>, String>>()?;
    let knots_r: Vec<f64> = knots.iter().map(crate::poly::to_f64).collect();

    // Exact basis pieces (variable s): 1 - s, s, s(1-s) P̃_j(s).
    let s = Poly::var(1, 0);
    let one = Poly::one(1);
    let one_minus_s = &one - &s;
    let bubble = &s * &one_minus_s;
    let nb = degree.saturating_sub(1) as usize; // degree - 2 + 1 coefficients of q
    let bubbles: Vec<Poly> = (0..nb as u32)
        .map(|j| &bubble * &Poly::from_coeffs(1, 0, &shifted_legendre_coeffs(j)))
        .collect();
    // Basis values at the Gauss nodes, scaled by sqrt(weight).
    let basis_at: Vec<Vec<f64>> = ts
        .iter()
        .zip(&ws)
        .map(|(&t, &w)| {
            let sw = w.sqrt();
            shifted_legendre_values(nb, t)
                .iter()
                .take(nb)
                .map(|p| sw * t * (1.0 - t) * p)
                .collect()
        })
        .collect();

    let mut cells = Vec::with_capacity(2 * radius as usize);
    for (idx, k) in (-r..r).enumerate() {
        let (a, b) = (&knots[idx], &knots[idx + 1]);
        let (af, bf) = (knots_r[idx], knots_r[idx + 1]);
        let mut p = &one_minus_s.scale(a) + &s.scale(b);
        if nb > 0 {
            let mut mat = Vec::with_capacity(nq * nb);
            let mut rhs = Vec::with_capacity(nq);
            for (g, (&t, &w)) in ts.iter().zip(&ws).enumerate() {
                mat.extend_from_slice(&basis_at[g]);
                let resid = samples[idx][g] - (af * (1.0 - t) + bf * t);
                rhs.push(w.sqrt() * resid);
            }
            let c = lstsq_qr(mat, nq, nb, rhs).map_err(|e| format!("fit_1d: {e}"))?;
            for (cj, bj) in c.iter().zip(&bubbles) {
                p = &p + &bj.scale(&round_dyadic(*cj, quant).map_err(|e| format!("fit_1d: {e}"))?);
            }
        }
        cells.push((k, p));
    }
    let max_error = max_error_1d(&cells, f, 1.0);
    Ok(Fit1d { cells, max_error })
}

/// Same sampling as `max_error` inside [`Fit1d`], for arbitrary cells (so the caller can
/// re-measure after it rescales the cells): max over x of |Σ cells(x) - scale·f(x)|.
///
/// Every cell index present is sampled at `s = j/512`, `j = 0..=512` (both end points, from
/// inside the cell, so a jump at a knot would show); cells with the same index are summed.
/// Points outside all cells are not sampled.
pub fn max_error_1d(cells: &[(i64, Poly)], f: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    let mut by_cell: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    for (k, p) in cells {
        let c = by_cell.entry(*k).or_default();
        for (e, v) in p.terms() {
            let d = e[0] as usize;
            if c.len() <= d {
                c.resize(d + 1, 0.0);
            }
            c[d] += crate::poly::to_f64(v);
        }
    }
    let mut err: f64 = 0.0;
    for (k, c) in &by_cell {
        for j in 0..=ERROR_SAMPLES_1D {
            let t = j as f64 / ERROR_SAMPLES_1D as f64;
            let x = *k as f64 + t;
            let e = (horner(c, t) - scale * f(x)).abs();
            // NaN propagates as an infinite error.
            err = if e.is_nan() {
                f64::INFINITY
            } else {
                err.max(e)
            };
        }
    }
    err
}

/// `∫ f` over `[-R, R]`: Gauss–Legendre with 40 points on every unit interval, so accurate to
/// rounding for functions that are analytic on each cell (kinks only at integers).
pub fn integral_1d(f: &dyn Fn(f64) -> f64, radius: u32) -> f64 {
    let (ts, ws) = gauss_legendre(INTEGRAL_POINTS);
    let r = i64::from(radius);
    (-r..r)
        .map(|k| {
            ts.iter()
                .zip(&ws)
                .map(|(&t, &w)| w * f(k as f64 + t))
                .sum::<f64>()
        })
        .sum()
}

// ---------------------------------------------------------------------------------------------
// 2-D radial fits
// ---------------------------------------------------------------------------------------------

/// A 2-D fit on unit cells [i, i+1]×[j, j+1], i, j = -R..R-1.
#[derive(Clone, Debug)]
pub struct Fit2d {
    /// ((i, j), p): p has nvars = 2, local coordinates `(x - i, y - j) ∈ [0,1]²`, total degree ≤ d.
    pub cells: Vec<((i64, i64), Poly)>,
    /// max |fit(x, y) - profile(|(x, y)|)| over [-R, R]², sampled densely (absolute).
    pub max_error: f64,
}

/// One local basis function of a cell (local coordinates `u, v ∈ [0,1]`, total degree `d`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Local {
    /// Bilinear hat of corner `(cu, cv) ∈ {0,1}²`.
    Vertex(u8, u8),
    /// `(1-v)·u(1-u)P̃_j(u)` (bottom), `v·u(1-u)P̃_j(u)` (top), `j ≤ d-3`.
    Bottom(u32),
    Top(u32),
    /// `(1-u)·v(1-v)P̃_j(v)` (left), `u·v(1-v)P̃_j(v)` (right), `j ≤ d-3`.
    Left(u32),
    Right(u32),
    /// `u(1-u)P̃_{d-2}(u)`: carries the `u^d` coefficient, shared by the column.
    ColumnLead,
    /// `v(1-v)P̃_{d-2}(v)`: carries the `v^d` coefficient, shared by the row.
    RowLead,
    /// `u(1-u)v(1-v)P̃_a(u)P̃_b(v)`, `a + b ≤ d-4`.
    Bubble(u32, u32),
}

fn local_basis(d: u32) -> Vec<Local> {
    let mut out = vec![
        Local::Vertex(0, 0),
        Local::Vertex(1, 0),
        Local::Vertex(0, 1),
        Local::Vertex(1, 1),
    ];
    for j in 0..d.saturating_sub(2) {
        out.extend([
            Local::Bottom(j),
            Local::Top(j),
            Local::Left(j),
            Local::Right(j),
        ]);
    }
    out.extend([Local::ColumnLead, Local::RowLead]);
    for a in 0..d.saturating_sub(3) {
        for b in 0..d.saturating_sub(3) - a {
            out.push(Local::Bubble(a, b));
        }
    }
    out
}

impl Local {
    /// The exact polynomial (2 variables, `u` = 0, `v` = 1).
    fn poly(self, d: u32) -> Poly {
        let u = Poly::var(2, 0);
        let v = Poly::var(2, 1);
        let one = Poly::one(2);
        let omu = &one - &u;
        let omv = &one - &v;
        let bu = &u * &omu;
        let bv = &v * &omv;
        let leg_u = |j: u32| Poly::from_coeffs(2, 0, &shifted_legendre_coeffs(j));
        let leg_v = |j: u32| Poly::from_coeffs(2, 1, &shifted_legendre_coeffs(j));
        match self {
            Local::Vertex(cu, cv) => {
                let fu = if cu == 0 { &omu } else { &u };
                let fv = if cv == 0 { &omv } else { &v };
                fu * fv
            }
            Local::Bottom(j) => &(&omv * &bu) * &leg_u(j),
            Local::Top(j) => &(&v * &bu) * &leg_u(j),
            Local::Left(j) => &(&omu * &bv) * &leg_v(j),
            Local::Right(j) => &(&u * &bv) * &leg_v(j),
            Local::ColumnLead => &bu * &leg_u(d - 2),
            Local::RowLead => &bv * &leg_v(d - 2),
            Local::Bubble(a, b) => &(&(&bu * &bv) * &leg_u(a)) * &leg_v(b),
        }
    }

    /// Value in `f64` from precomputed shifted Legendre values at `u` and `v`.
    fn eval(self, d: u32, u: f64, v: f64, lu: &[f64], lv: &[f64]) -> f64 {
        let bu = u * (1.0 - u);
        let bv = v * (1.0 - v);
        match self {
            Local::Vertex(cu, cv) => {
                (if cu == 0 { 1.0 - u } else { u }) * (if cv == 0 { 1.0 - v } else { v })
            }
            Local::Bottom(j) => (1.0 - v) * bu * lu[j as usize],
            Local::Top(j) => v * bu * lu[j as usize],
            Local::Left(j) => (1.0 - u) * bv * lv[j as usize],
            Local::Right(j) => u * bv * lv[j as usize],
            Local::ColumnLead => bu * lu[d as usize - 2],
            Local::RowLead => bv * lv[d as usize - 2],
            Local::Bubble(a, b) => bu * bv * lu[a as usize] * lv[b as usize],
        }
    }
}

/// Global degrees of freedom of the C0 spline space on the `2R × 2R` grid (besides the
/// bubbles, which are local to a cell).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Global {
    Vertex(i64, i64),
    /// Edge from `(i, j)` to `(i+1, j)`, coefficient `k`.
    HEdge(i64, i64, u32),
    /// Edge from `(i, j)` to `(i, j+1)`, coefficient `k`.
    VEdge(i64, i64, u32),
    Column(i64),
    Row(i64),
}

/// The global DOF that local basis function `l` of cell `(i, j)` belongs to (`None` for the
/// bubbles, which belong to the cell alone).
fn global_of(l: Local, i: i64, j: i64) -> Option<Global> {
    Some(match l {
        Local::Vertex(cu, cv) => Global::Vertex(i + i64::from(cu), j + i64::from(cv)),
        Local::Bottom(k) => Global::HEdge(i, j, k),
        Local::Top(k) => Global::HEdge(i, j + 1, k),
        Local::Left(k) => Global::VEdge(i, j, k),
        Local::Right(k) => Global::VEdge(i + 1, j, k),
        Local::ColumnLead => Global::Column(i),
        Local::RowLead => Global::Row(j),
        // Bubbles are private to their cell (condensed out of the global system).
        Local::Bubble(..) => return None,
    })
}

/// Numbers the global DOFs grid row by grid row (small envelope for the Cholesky factor), with
/// the column DOFs, which couple a whole column, last.
fn number_globals(r: i64, d: u32) -> BTreeMap<Global, usize> {
    let ne = d.saturating_sub(2);
    let mut order = Vec::new();
    for j in -r..=r {
        for i in -r..=r {
            order.push(Global::Vertex(i, j));
        }
        for i in -r..r {
            for k in 0..ne {
                order.push(Global::HEdge(i, j, k));
            }
        }
        if j < r {
            for i in -r..=r {
                for k in 0..ne {
                    order.push(Global::VEdge(i, j, k));
                }
            }
            order.push(Global::Row(j));
        }
    }
    for i in -r..r {
        order.push(Global::Column(i));
    }
    order.into_iter().enumerate().map(|(n, g)| (g, n)).collect()
}

/// Fit `h(x, y) = profile(sqrt(x²+y²))` on `[-R,R]²` by one polynomial of total degree `d`
/// (2..=12) per unit cell, with EXACT C0 continuity across every cell edge (the two cells'
/// polynomials agree identically along the shared edge, in rationals).
///
/// The spline is parameterised by its values at the grid vertices, its edge traces (degree `d`:
/// `s(1-s)·P̃_k(s)` corrections, `k ≤ d-3`, on top of the linear interpolant of the end points),
/// one `x^d` coefficient per column of cells, one `y^d` coefficient per row of cells and, for
/// `d ≥ 4`, interior bubbles `x y (1-x)(1-y)·P̃_a(x)P̃_b(y)` (local coordinates). As in
/// [`fit_1d`], the fit *interpolates* the profile at every grid vertex (so it is exactly 0 at
/// the boundary vertices of a profile that vanishes for `r ≥ R`, and exactly the peak value at
/// the centre when that is dyadic, like 1); the other numbers are fitted by continuous least
/// squares over the whole square (Gauss–Legendre points in every cell). Everything is rounded to
/// multiples of `2^(e-48)` (`2^e` the power of two just above the peak of `|profile|`) and each
/// cell polynomial is then built exactly from the rounded numbers, so two cells sharing an edge
/// build it from the same values. The outer edges are not forced to vanish between the
/// vertices (they are of the order of `max_error` there).
pub fn fit_radial(
    profile: &dyn Fn(f64) -> f64,
    radius: u32,
    total_degree: u32,
) -> Result<Fit2d, String> {
    if radius == 0 {
        return Err("fit_radial: the radius must be at least 1 cell".into());
    }
    let d = total_degree;
    if !(2..=MAX_DEGREE).contains(&d) {
        return Err(format!(
            "fit_radial: the total degree must be between 2 and {MAX_DEGREE} (total degree 1 \
             has no useful C0 spline space on a square grid), got {d}"
        ));
    }
    let r = i64::from(radius);
    let locals = local_basis(d);
    let nl = locals.len();
    // The bubbles come last in `locals`; they are eliminated cell by cell (static condensation),
    // so the global system only holds vertex, edge, column and row DOFs.
    let nb = locals
        .iter()
        .filter(|l| matches!(l, Local::Bubble(..)))
        .count();
    let ne = nl - nb;
    let globals = number_globals(r, d);
    let n = globals.len();
    let eval_profile = |x: f64, y: f64| {
        let rr = x.hypot(y);
        check_finite(profile(rr), "fit_radial: the profile", rr)
    };

    // Gauss grid in a cell and the local basis there (the same in every cell).
    let ng = (d as usize + 7).max(10);
    let (ts, ws) = gauss_legendre(ng);
    let leg: Vec<Vec<f64>> = ts
        .iter()
        .map(|&t| shifted_legendre_values(d as usize, t))
        .collect();
    let mut phi = Vec::with_capacity(ng * ng * nl);
    let mut wts = Vec::with_capacity(ng * ng);
    for (a, &u) in ts.iter().enumerate() {
        for (b, &v) in ts.iter().enumerate() {
            wts.push(ws[a] * ws[b]);
            for l in &locals {
                phi.push(l.eval(d, u, v, &leg[a], &leg[b]));
            }
        }
    }

    // Sample the profile: Gauss points of every cell, and the grid vertices.
    let ncells = (2 * radius as usize).pow(2);
    let mut targets = Vec::with_capacity(ncells);
    let mut cell_dofs = Vec::with_capacity(ncells);
    let mut peak: f64 = 0.0;
    for i in -r..r {
        for j in -r..r {
            let mut h = Vec::with_capacity(ng * ng);
            for &u in &ts {
                for &v in &ts {
                    let val = eval_profile(i as f64 + u, j as f64 + v)?;
                    peak = peak.max(val.abs());
                    h.push(val);
                }
            }
            targets.push(h);
            cell_dofs.push(
                locals[..ne]
                    .iter()
                    .map(|&l| globals[&global_of(l, i, j).expect("not a bubble")])
                    .collect::<Vec<usize>>(),
            );
        }
    }
    let quant_vertices = {
        let mut v = Vec::new();
        for i in -r..=r {
            for j in -r..=r {
                let val = eval_profile(i as f64, j as f64)?;
                peak = peak.max(val.abs());
                v.push((globals[&Global::Vertex(i, j)], val));
            }
        }
        v
    };
    let quant = quantum(peak);
    // The vertex DOFs are fixed (identity rows of the normal equations).
    let mut fixed: Vec<Option<f64>> = vec![None; n];
    for &(g, val) in &quant_vertices {
        fixed[g] = Some(crate::poly::to_f64(&round_dyadic(val, quant)?));
    }

    // The cell Gram matrix G = Σ_s w_s φ_s φ_sᵀ is the same in every cell.
    let mut gram = vec![0.0; nl * nl];
    for (s, &w) in wts.iter().enumerate() {
        let row = &phi[s * nl..(s + 1) * nl];
        for (a, &pa) in row.iter().enumerate() {
            for (gab, &pb) in gram[a * nl..(a + 1) * nl].iter_mut().zip(row) {
                *gab += w * pa * pb;
            }
        }
    }
    // Static condensation: with E the non-bubble and B the bubble functions, K = G_BB⁻¹ G_BE
    // and the condensed cell matrix S = G_EE - G_EB K; the bubbles then follow from
    // x_B = G_BB⁻¹ m_B - K x_E.
    let mut gbb = Envelope::new(vec![0; nb]);
    for a in 0..nb {
        for b in 0..=a {
            gbb.add(a, b, gram[(ne + a) * nl + ne + b]);
        }
    }
    gbb.factor()
        .map_err(|e| format!("fit_radial: bubbles: {e}"))?;
    let mut kmat = vec![0.0; nb * ne];
    for e in 0..ne {
        let col: Vec<f64> = (0..nb).map(|b| gram[(ne + b) * nl + e]).collect();
        for (b, v) in gbb.solve(&col).into_iter().enumerate() {
            kmat[b * ne + e] = v;
        }
    }
    let mut schur = vec![0.0; ne * ne];
    for a in 0..ne {
        for e in 0..ne {
            let gk: f64 = (0..nb)
                .map(|b| gram[a * nl + ne + b] * kmat[b * ne + e])
                .sum();
            schur[a * ne + e] = gram[a * nl + e] - gk;
        }
    }
    // m_E - Kᵀ m_B, and G_BB⁻¹ m_B - K x_E.
    let condense = |m: &[f64]| -> Vec<f64> {
        (0..ne)
            .map(|e| m[e] - (0..nb).map(|b| kmat[b * ne + e] * m[ne + b]).sum::<f64>())
            .collect()
    };
    let bubbles = |m: &[f64], xe: &[f64]| -> Vec<f64> {
        let y = gbb.solve(&m[ne..]);
        (0..nb)
            .map(|b| y[b] - dot(&kmat[b * ne..(b + 1) * ne], xe))
            .collect()
    };
    // Σ_s w_s φ_s (h_s - φ_s·x) for one cell's samples `h` and local DOF values `x`.
    let moments = |h: &[f64], x: &[f64]| -> Vec<f64> {
        let mut m = vec![0.0; nl];
        for (s, &hv) in h.iter().enumerate() {
            let row = &phi[s * nl..(s + 1) * nl];
            let res = wts[s] * (hv - dot(row, x));
            for (ma, &pa) in m.iter_mut().zip(row) {
                *ma += res * pa;
            }
        }
        m
    };

    // Envelope of the normal matrix: the free DOFs of one cell are coupled to each other.
    let mut first: Vec<usize> = (0..n).collect();
    for dofs in &cell_dofs {
        let free = || dofs.iter().copied().filter(|&g| fixed[g].is_none());
        if let Some(m) = free().min() {
            for g in free() {
                first[g] = first[g].min(m);
            }
        }
    }
    let mut normal = Envelope::new(first);
    let mut rhs = vec![0.0; n];
    for (g, fx) in fixed.iter().enumerate() {
        if let Some(v) = *fx {
            normal.add(g, g, 1.0);
            rhs[g] = v;
        }
    }
    let zeros = vec![0.0; nl];
    let cell_moments: Vec<Vec<f64>> = targets.iter().map(|h| moments(h, &zeros)).collect();
    for (m, dofs) in cell_moments.iter().zip(&cell_dofs) {
        let mc = condense(m);
        for (a, &ga) in dofs.iter().enumerate() {
            if fixed[ga].is_some() {
                continue;
            }
            rhs[ga] += mc[a];
            for (b, &gb) in dofs.iter().enumerate() {
                let sab = schur[a * ne + b];
                if let Some(val) = fixed[gb] {
                    rhs[ga] -= sab * val;
                } else if b <= a {
                    // Distinct local functions belong to distinct globals, so every unordered
                    // pair of globals is visited once per cell here.
                    normal.add(ga, gb, sab);
                }
            }
        }
    }
    normal.factor().map_err(|e| format!("fit_radial: {e}"))?;
    let mut sol = normal.solve(&rhs);
    let local_values =
        |sol: &[f64], dofs: &[usize]| -> Vec<f64> { dofs.iter().map(|&g| sol[g]).collect() };
    let mut cell_bubbles: Vec<Vec<f64>> = cell_moments
        .iter()
        .zip(&cell_dofs)
        .map(|(m, dofs)| bubbles(m, &local_values(&sol, dofs)))
        .collect();

    // One step of iterative refinement against the sampled residual.
    let mut rhs2 = vec![0.0; n];
    let mut residual_moments = Vec::with_capacity(ncells);
    for ((h, dofs), xb) in targets.iter().zip(&cell_dofs).zip(&cell_bubbles) {
        let mut x = local_values(&sol, dofs);
        x.extend_from_slice(xb);
        let res = moments(h, &x);
        for (&g, rc) in dofs.iter().zip(condense(&res)) {
            if fixed[g].is_none() {
                rhs2[g] += rc;
            }
        }
        residual_moments.push(res);
    }
    let dx = normal.solve(&rhs2);
    for ((x, dxi), fx) in sol.iter_mut().zip(&dx).zip(&fixed) {
        *x = fx.unwrap_or(*x + dxi);
    }
    for ((xb, res), dofs) in cell_bubbles
        .iter_mut()
        .zip(&residual_moments)
        .zip(&cell_dofs)
    {
        for (x, d) in xb.iter_mut().zip(bubbles(res, &local_values(&dx, dofs))) {
            *x += d;
        }
    }

    // Round to integer multiples of the quantum and rebuild every cell exactly: the local basis
    // has integer coefficients, so the cell polynomial is quantum × an integer polynomial.
    let to_int = |v: f64| {
        BigInt::from_f64((v / quant).round())
            .ok_or_else(|| format!("fit_radial: a fitted value is not finite ({v})"))
    };
    let global_ints = sol
        .iter()
        .map(|&v| to_int(v))
        .collect::<Result<Vec<BigInt>, String>>()?;
    let quant_q = from_f64(quant).expect("a power of two");
    let local_ints: Vec<Vec<((u32, u32), BigInt)>> = locals
        .iter()
        .map(|l| {
            l.poly(d)
                .terms()
                .map(|(e, c)| {
                    debug_assert!(c.is_integer());
                    ((e[0], e[1]), c.to_integer())
                })
                .collect()
        })
        .collect();
    let mut cells = Vec::with_capacity(ncells);
    let mut per_cell = cell_dofs.iter().zip(&cell_bubbles);
    for i in -r..r {
        for j in -r..r {
            let (dofs, xb) = per_cell.next().expect("one entry per cell");
            let mut ints: Vec<BigInt> = dofs.iter().map(|&g| global_ints[g].clone()).collect();
            for &v in xb {
                ints.push(to_int(v)?);
            }
            let mut acc: BTreeMap<(u32, u32), BigInt> = BTreeMap::new();
            for (terms, k) in local_ints.iter().zip(&ints) {
                if k.is_zero() {
                    continue;
                }
                for (e, c) in terms {
                    *acc.entry(*e).or_default() += c * k;
                }
            }
            let mut p = Poly::zero(2);
            for ((a, b), v) in acc {
                p.add_term(vec![a, b], Q::from_integer(v) * &quant_q);
            }
            cells.push(((i, j), p));
        }
    }
    let max_error = max_error_2d(&cells, profile, 1.0);
    Ok(Fit2d { cells, max_error })
}

/// Same sampling as `max_error` inside [`Fit2d`], for arbitrary cells: the max over a
/// `33 × 33` grid in every cell present (edges included, from inside the cell; cells with the
/// same index are summed) of `|Σ cells(x, y) - scale·profile(sqrt(x²+y²))|`.
pub fn max_error_2d(cells: &[((i64, i64), Poly)], profile: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    let mut by_cell: BTreeMap<(i64, i64), BTreeMap<(u32, u32), f64>> = BTreeMap::new();
    for (ij, p) in cells {
        let c = by_cell.entry(*ij).or_default();
        for (e, v) in p.terms() {
            *c.entry((e[0], e[1])).or_insert(0.0) += crate::poly::to_f64(v);
        }
    }
    let ns = ERROR_SAMPLES_2D;
    let mut err: f64 = 0.0;
    for ((i, j), terms) in &by_cell {
        let du = terms.keys().map(|e| e.0).max().unwrap_or(0) as usize;
        let dv = terms.keys().map(|e| e.1).max().unwrap_or(0) as usize;
        // Coefficients as a dense (du+1) × (dv+1) table: p(u, v) = Σ_a u^a Σ_b c_ab v^b.
        let mut table = vec![vec![0.0; dv + 1]; du + 1];
        for (&(a, b), &c) in terms {
            table[a as usize][b as usize] = c;
        }
        for bv in 0..=ns {
            let v = bv as f64 / ns as f64;
            let inner: Vec<f64> = table.iter().map(|row| horner(row, v)).collect();
            for au in 0..=ns {
                let u = au as f64 / ns as f64;
                let x = *i as f64 + u;
                let y = *j as f64 + v;
                let e = (horner(&inner, u) - scale * profile(x.hypot(y))).abs();
                err = if e.is_nan() {
                    f64::INFINITY
                } else {
                    err.max(e)
                };
            }
        }
    }
    err
}

/// `∫∫ profile(sqrt(x²+y²)) dx dy` over the square `[-R, R]²`; for a profile that vanishes for
/// `r ≥ R` (like [`jinc_jinc`]) this is the disc integral `2π ∫_0^R r·profile(r) dr`.
///
/// Computed in polar coordinates (so a kink of the profile at an integer radius costs no
/// accuracy): the disc part on unit intervals of `r` and the four corners outside the disc by
/// symmetry over `θ ∈ [0, π/4]`, all with 40-point Gauss–Legendre rules.
pub fn integral_radial(profile: &dyn Fn(f64) -> f64, radius: u32) -> f64 {
    let (ts, ws) = gauss_legendre(INTEGRAL_POINTS);
    let big_r = f64::from(radius);
    let disc: f64 = (0..radius)
        .map(|k| {
            ts.iter()
                .zip(&ws)
                .map(|(&t, &w)| {
                    let rr = f64::from(k) + t;
                    w * rr * profile(rr)
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        * 2.0
        * PI;
    // Corners: 8 × ∫_0^{π/4} ∫_R^{R/cosθ} profile(r) r dr dθ.
    let corner: f64 = ts
        .iter()
        .zip(&ws)
        .map(|(&tt, &wt)| {
            let theta = tt * PI / 4.0;
            let r1 = big_r / theta.cos();
            let len = r1 - big_r;
            let inner: f64 = ts
                .iter()
                .zip(&ws)
                .map(|(&t, &w)| {
                    let rr = big_r + t * len;
                    w * rr * profile(rr)
                })
                .sum();
            wt * inner * len
        })
        .sum::<f64>()
        * (PI / 4.0)
        * 8.0;
    disc + corner
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::{q, to_f64};
    use std::time::Instant;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn filter_functions_have_their_defining_values() {
        let l3 = lanczos(3);
        assert_eq!(l3(0.0), 1.0);
        for k in 1..=4 {
            assert_eq!(l3(k as f64), 0.0, "lanczos(3) at {k}");
            assert_eq!(l3(-(k as f64)), 0.0, "lanczos(3) at -{k}");
        }
        // sinc(1/2) sinc(1/6) = (2/π)(sin(π/6)·6/π).
        let want = (2.0 / PI) * (0.5 * 6.0 / PI);
        assert!(close(l3(0.5), want, 1e-15), "{}", l3(0.5));
        assert_eq!(l3(3.5), 0.0);

        let g = gaussian(0.5);
        assert_eq!(g(0.0), 1.0);
        assert!(close(g(1.0), (-2.0f64).exp(), 1e-16));
        assert!(close(g(-0.3), (-0.18f64).exp(), 1e-16));

        for big_r in [2u32, 3] {
            let jj = jinc_jinc(big_r);
            assert_eq!(jj(0.0), 1.0);
            let rr = f64::from(big_r);
            assert!(jj(rr - 1e-12).abs() < 1e-11);
            assert_eq!(jj(rr), 0.0);
            // The window itself vanishes at R (to rounding): jinc(j1) ≈ 0.
            assert!(
                jinc(JINC_FIRST_ZERO).abs() < 1e-15,
                "{}",
                jinc(JINC_FIRST_ZERO)
            );
            // Continuity through the small-argument branch.
            assert!(close(jj(1e-7), jj(2e-6), 1e-10));
        }
        // jinc(1/2) = 2 J1(π/2)/(π/2) with J1(π/2) = 0.566824088905873937711…
        assert!(close(jinc(0.5), 4.0 * 0.566_824_088_905_873_9 / PI, 1e-15));
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let (ts, ws) = gauss_legendre(7);
        for k in 0..14 {
            let s: f64 = ts.iter().zip(&ws).map(|(t, w)| w * t.powi(k)).sum();
            assert!(close(s, 1.0 / f64::from(k + 1), 1e-15), "t^{k}: {s}");
        }
        for (a, b) in ts.iter().zip(ts.iter().rev()) {
            assert!(close(a + b, 1.0, 1e-16));
        }
    }

    #[test]
    fn shifted_legendre_exact_matches_recurrence() {
        for j in 0..=12u32 {
            let p = Poly::from_coeffs(1, 0, &shifted_legendre_coeffs(j));
            for &t in &[0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
                let rec = shifted_legendre_values(12, t)[j as usize];
                assert!(close(p.eval_f64(&[t]), rec, 1e-8 * (1.0 + rec.abs())));
            }
            assert_eq!(p.eval(&[qi(1)]), qi(1));
        }
    }

    fn assert_c0_1d(fit: &Fit1d, radius: u32) {
        let r = i64::from(radius);
        assert_eq!(fit.cells.len(), 2 * radius as usize);
        for (w, (k, p)) in fit.cells.iter().enumerate() {
            assert_eq!(*k, w as i64 - r);
            assert_eq!(p.nvars(), 1);
        }
        for pair in fit.cells.windows(2) {
            let left = pair[0].1.eval(&[qi(1)]);
            let right = pair[1].1.eval(&[qi(0)]);
            assert_eq!(left, right, "C0 at knot {}", pair[1].0);
        }
        assert_eq!(fit.cells[0].1.eval(&[qi(0)]), qi(0));
        assert_eq!(fit.cells.last().unwrap().1.eval(&[qi(1)]), qi(0));
    }

    /// Every coefficient is a dyadic rational.
    fn assert_dyadic(p: &Poly) {
        for (_, c) in p.terms() {
            let d = c.denom();
            assert_eq!(
                d & (d - num_bigint::BigInt::from(1)),
                num_bigint::BigInt::from(0),
                "{c}"
            );
        }
    }

    #[test]
    fn fit_1d_lanczos_and_gaussian() {
        type Case = (&'static str, Box<dyn Fn(f64) -> f64>, u32, f64);
        let cases: [Case; 3] = [
            // Measured: 4.211e-3, 2.421e-3, 7.942e-3 (the Gaussian's includes its forced zero
            // at ±2, where exp(-8) ≈ 3.4e-4).
            ("lanczos2", Box::new(lanczos(2)), 2, 4.3e-3),
            ("lanczos3", Box::new(lanczos(3)), 3, 2.5e-3),
            ("gaussian(1/2)", Box::new(gaussian(0.5)), 2, 8.1e-3),
        ];
        for (name, f, radius, tol) in cases {
            let t0 = Instant::now();
            let fit = fit_1d(&*f, radius, 3).unwrap();
            let dt = t0.elapsed();
            println!("{name}: max_error = {:.3e} ({dt:?})", fit.max_error);
            assert!(fit.max_error < tol, "{name}: {}", fit.max_error);
            assert_c0_1d(&fit, radius);
            for (k, p) in &fit.cells {
                assert!(p.degree_in(0) <= 3);
                assert_dyadic(p);
                // Interpolates the knot (rounded to 2^-48).
                let kv = to_f64(&p.eval(&[qi(0)]));
                if *k > -(radius as i64) {
                    assert!(close(kv, f(*k as f64), 4e-15), "{name} knot {k}");
                }
            }
            // Re-measuring the same cells reproduces the figure; scaling both by 2 doubles it.
            assert_eq!(max_error_1d(&fit.cells, &*f, 1.0), fit.max_error);
            let doubled: Vec<(i64, Poly)> = fit
                .cells
                .iter()
                .map(|(k, p)| (*k, p.scale(&qi(2))))
                .collect();
            assert!(close(
                max_error_1d(&doubled, &*f, 2.0),
                2.0 * fit.max_error,
                1e-15
            ));
        }
        // Lanczos is zero at the interior integers: exactly, after rounding.
        let fit = fit_1d(&lanczos(3), 3, 3).unwrap();
        for (k, p) in &fit.cells {
            let want = if *k == 0 { qi(1) } else { qi(0) };
            assert_eq!(p.eval(&[qi(0)]), want, "knot {k}");
        }
        // Higher degree is better.
        let f5 = fit_1d(&lanczos(3), 3, 5).unwrap();
        assert!(
            f5.max_error < fit.max_error / 10.0,
            "{} vs {}",
            f5.max_error,
            fit.max_error
        );
        // Degree 12 on a support where the Gaussian has decayed (exp(-32) ≈ 1e-14 at ±4;
        // at ±2 the forced zero alone would cost exp(-8) ≈ 3.4e-4).
        let f12 = fit_1d(&gaussian(0.5), 4, 12).unwrap();
        assert!(f12.max_error < 1e-9, "{}", f12.max_error);
        let l12 = fit_1d(&lanczos(3), 3, 12).unwrap();
        assert!(l12.max_error < 2e-11, "{}", l12.max_error);
        assert_c0_1d(&l12, 3);
        assert_c0_1d(&f12, 4);
    }

    #[test]
    fn fit_1d_recovers_piecewise_cubics() {
        // (2 - |x|)^3 is a cubic on every cell and vanishes at ±2; a global cubic too.
        let b = |x: f64| (2.0 - x.abs()).powi(3) / 8.0;
        let g = |x: f64| 0.1 * (x * x - 4.0) * (x + 0.3);
        for f in [&b as &dyn Fn(f64) -> f64, &g] {
            let fit = fit_1d(f, 2, 3).unwrap();
            assert!(fit.max_error < 1e-12, "{}", fit.max_error);
            assert_c0_1d(&fit, 2);
        }
        // (2 - x)^3 / 8 on [0, 1] is 1 - 3/2 s + 3/4 s^2 - 1/8 s^3: recovered exactly
        // (every value involved is dyadic).
        let fit = fit_1d(&b, 2, 3).unwrap();
        let want = Poly::from_coeffs(1, 0, &[qi(1), q(-3, 2), q(3, 4), q(-1, 8)]);
        assert_eq!(fit.cells[2].1, want);
        // Linear interpolation (degree 1) of a linear hat is exact too.
        let hat = |x: f64| 1.0 - x.abs() / 3.0;
        let lin = fit_1d(&hat, 3, 1).unwrap();
        assert!(lin.max_error < 1e-14, "{}", lin.max_error);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let f = lanczos(2);
        assert!(fit_1d(&f, 2, 0).unwrap_err().contains("degree"));
        assert!(fit_1d(&f, 2, 13).unwrap_err().contains("degree"));
        assert!(fit_1d(&f, 0, 3).unwrap_err().contains("radius"));
        let p = jinc_jinc(2);
        assert!(fit_radial(&p, 2, 0).unwrap_err().contains("degree"));
        assert!(fit_radial(&p, 2, 1).unwrap_err().contains("degree"));
        assert!(fit_radial(&p, 2, 13).unwrap_err().contains("degree"));
        assert!(fit_radial(&p, 0, 3).unwrap_err().contains("radius"));
        let nan = |_: f64| f64::NAN;
        assert!(fit_1d(&nan, 1, 3).unwrap_err().contains("finite"));
        assert!(fit_radial(&nan, 1, 3).unwrap_err().contains("finite"));
    }

    fn cell_map(fit: &Fit2d) -> BTreeMap<(i64, i64), &Poly> {
        fit.cells.iter().map(|(ij, p)| (*ij, p)).collect()
    }

    fn eval_fit(cells: &BTreeMap<(i64, i64), &Poly>, x: f64, y: f64) -> f64 {
        let (i, j) = (x.floor() as i64, y.floor() as i64);
        cells[&(i, j)].eval_f64(&[x - i as f64, y - j as f64])
    }

    /// Fits jinc_jinc(R) with total degree d, checks exact C0, vertex interpolation and
    /// symmetry, and returns the fit.
    fn check_radial(radius: u32, d: u32) -> Fit2d {
        let prof = jinc_jinc(radius);
        let t0 = Instant::now();
        let fit = fit_radial(&prof, radius, d).unwrap();
        let dt = t0.elapsed();
        println!(
            "radial{radius} d={d}: max_error = {:.3e} ({dt:?})",
            fit.max_error
        );
        let r = i64::from(radius);
        assert_eq!(fit.cells.len(), (2 * radius as usize).pow(2));
        let cells = cell_map(&fit);
        assert_eq!(cells.len(), fit.cells.len());
        let zero = Poly::zero(2);
        let one = Poly::one(2);
        let mut shared_edges = 0;
        for (&(i, j), p) in &cells {
            assert!((-r..r).contains(&i) && (-r..r).contains(&j));
            assert_eq!(p.nvars(), 2);
            assert!(p.total_degree() <= d);
            assert_dyadic(p);
            // Right neighbour: x = 1 here equals x = 0 there, identically in y (exact).
            if let Some(q) = cells.get(&(i + 1, j)) {
                let edge = p.substitute(0, &one);
                assert_eq!(
                    edge,
                    q.substitute(0, &zero),
                    "edge x = {}, cell row {j}",
                    i + 1
                );
                assert!(edge.degree_in(0) == 0 && !edge.is_zero());
                shared_edges += 1;
            }
            if let Some(q) = cells.get(&(i, j + 1)) {
                let edge = p.substitute(1, &one);
                assert_eq!(
                    edge,
                    q.substitute(1, &zero),
                    "edge y = {}, cell column {i}",
                    j + 1
                );
                shared_edges += 1;
            }
            // Interpolates the profile at the cell corners (rounded to 2^-48).
            for (cu, cv) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let at = p.eval(&[qi(cu), qi(cv)]);
                let want = prof(((i + cu) as f64).hypot((j + cv) as f64));
                assert!(close(to_f64(&at), want, 4e-15));
                if (i + cu).abs() == r || (j + cv).abs() == r {
                    assert_eq!(at, qi(0), "boundary vertex");
                }
            }
        }
        assert_eq!(shared_edges, 2 * (2 * r) * (2 * r - 1));
        assert_eq!(
            cells[&(0, 0)].eval(&[qi(0), qi(0)]),
            qi(1),
            "the peak is exact"
        );
        // Symmetry under x↔y and sign flips (up to rounding of the least squares).
        let rf = f64::from(radius);
        let mut asym: f64 = 0.0;
        for a in 0..41 {
            for b in 0..41 {
                let x = -rf + 2.0 * rf * (a as f64 + 0.37) / 41.0;
                let y = -rf + 2.0 * rf * (b as f64 + 0.61) / 41.0;
                let v = eval_fit(&cells, x, y);
                for (xx, yy) in [(y, x), (-x, y), (x, -y), (-y, -x)] {
                    asym = asym.max((v - eval_fit(&cells, xx, yy)).abs());
                }
            }
        }
        assert!(asym < 1e-11, "asymmetry {asym}");
        assert_eq!(max_error_2d(&fit.cells, &prof, 1.0), fit.max_error);
        fit
    }

    // Total degree 3 cannot reach 1e-2 on unit cells: on the central cell [0,1]² of jinc_jinc(2)
    // the best (discontinuous, per-cell) L2 cubic is off by 5.6e-2 and even the minimax cubic
    // by 2.06e-2 (Lawson iteration; 1.4e-2 for jinc_jinc(3)). See `degree_3_floor` below.
    #[test]
    fn fit_radial_jinc2_cubic() {
        let fit = check_radial(2, 3);
        assert!(fit.max_error < 5.4e-2, "{}", fit.max_error);
        assert!(fit.max_error > 2e-2, "{}", fit.max_error);
    }

    #[test]
    fn fit_radial_jinc3_cubic() {
        let fit = check_radial(3, 3);
        assert!(fit.max_error < 5.6e-2, "{}", fit.max_error);
    }

    #[test]
    fn fit_radial_higher_degrees_reach_1e_2() {
        let e4 = check_radial(2, 4).max_error;
        assert!(e4 < 7.5e-3, "{e4}");
        let e4 = check_radial(3, 4).max_error;
        assert!(e4 < 6.6e-3, "{e4}");
        let e5 = check_radial(2, 5).max_error;
        assert!(e5 < 2.8e-3, "{e5}");
        let e5 = check_radial(3, 5).max_error;
        assert!(e5 < 2.2e-3, "{e5}");
        let e2 = check_radial(2, 2).max_error;
        assert!(e2 > 5.4e-2, "{e2}");
    }

    #[test]
    fn degree_3_floor() {
        // Unconstrained per-cell L2 fit by the 10 monomials of total degree ≤ 3 on [0,1]².
        let prof = jinc_jinc(2);
        let (ts, ws) = gauss_legendre(16);
        let mons: Vec<(i32, i32)> = (0..=3)
            .flat_map(|a| (0..=3 - a).map(move |b| (a, b)))
            .collect();
        let mut mat = Vec::new();
        let mut rhs = Vec::new();
        for (&u, &wu) in ts.iter().zip(&ws) {
            for (&v, &wv) in ts.iter().zip(&ws) {
                let sw = (wu * wv).sqrt();
                mat.extend(mons.iter().map(|&(a, b)| sw * u.powi(a) * v.powi(b)));
                rhs.push(sw * prof(u.hypot(v)));
            }
        }
        let c = lstsq_qr(mat, 256, mons.len(), rhs).unwrap();
        let mut err: f64 = 0.0;
        for a in 0..=32 {
            for b in 0..=32 {
                let (u, v) = (a as f64 / 32.0, b as f64 / 32.0);
                let p: f64 = mons
                    .iter()
                    .zip(&c)
                    .map(|(&(i, j), c)| c * u.powi(i) * v.powi(j))
                    .sum();
                err = err.max((p - prof(u.hypot(v))).abs());
            }
        }
        assert!(err > 5e-2 && err < 6e-2, "{err}");
    }

    /// Exact rank of a matrix of rationals (Gaussian elimination).
    fn rank(mut m: Vec<Vec<Q>>) -> usize {
        use num_traits::Zero;
        let cols = m.first().map_or(0, Vec::len);
        let mut rank = 0;
        for c in 0..cols {
            let Some(p) = (rank..m.len()).find(|&r| !m[r][c].is_zero()) else {
                continue;
            };
            m.swap(rank, p);
            let (top, rest) = m.split_at_mut(rank + 1);
            let pivot = &top[rank];
            for row in rest {
                let f = &row[c] / &pivot[c];
                for (x, y) in row[c..].iter_mut().zip(&pivot[c..]) {
                    *x -= &f * y;
                }
            }
            rank += 1;
        }
        rank
    }

    #[test]
    fn local_basis_is_a_basis_of_total_degree_d() {
        for d in 2..=7u32 {
            let basis = local_basis(d);
            assert_eq!(basis.len() as u32, (d + 1) * (d + 2) / 2, "d = {d}");
            let mons: Vec<Vec<u32>> = (0..=d)
                .flat_map(|a| (0..=d - a).map(move |b| vec![a, b]))
                .collect();
            let polys: Vec<Poly> = basis.iter().map(|l| l.poly(d)).collect();
            for (l, p) in basis.iter().zip(&polys) {
                assert!(p.total_degree() <= d, "{l:?}");
                // The f64 evaluation matches the exact polynomial.
                let (u, v) = (0.3, 0.85);
                let lu = shifted_legendre_values(d as usize, u);
                let lv = shifted_legendre_values(d as usize, v);
                assert!(close(l.eval(d, u, v, &lu, &lv), p.eval_f64(&[u, v]), 1e-12));
            }
            let m = polys
                .iter()
                .map(|p| mons.iter().map(|e| p.coeff(e)).collect())
                .collect();
            assert_eq!(rank(m), mons.len(), "d = {d}");
        }
    }

    #[test]
    fn fit_radial_reproduces_polynomials() {
        // Radial polynomials of degree 2 and 4 lie in the spline spaces (d = 2 and d = 6).
        let p = |r: f64| 1.0 - r * r / 8.0;
        let fit = fit_radial(&p, 2, 2).unwrap();
        assert!(fit.max_error < 1e-13, "{}", fit.max_error);
        let p4 = |r: f64| (1.0 - r * r / 2.0).powi(2);
        let fit = fit_radial(&p4, 1, 6).unwrap();
        assert!(fit.max_error < 1e-13, "{}", fit.max_error);
    }

    #[test]
    fn integrals() {
        // 2π ∫_0^R r·jinc(r)·jinc(r·j1/R) dr, by mpmath (30 digits, quadrature split at integers).
        for (radius, want) in [
            (2u32, 1.332_459_899_405_214_9),
            (3, 1.245_461_988_535_324_8),
        ] {
            let got = integral_radial(&jinc_jinc(radius), radius);
            assert!(close(got, want, 1e-14), "R={radius}: {got} vs {want}");
        }
        // ∫ lanczos over its support (mpmath).
        let l2 = integral_1d(&lanczos(2), 2);
        assert!(close(l2, 1.009_789_840_618_732_3, 1e-14), "{l2}");
        let l3 = integral_1d(&lanczos(3), 3);
        assert!(close(l3, 0.997_055_345_954_339_7, 1e-14), "{l3}");
        assert!(close(
            integral_1d(&gaussian(0.7), 2),
            1.747_139_173_933_934_5,
            1e-14
        ));
        // A radial Gaussian over the square: (√(2π)σ erf(R/(√2σ)))² — here erf ≈ 1 - 2e-9 … so
        // compare with the product of two 1-D integrals.
        let g = gaussian(0.7);
        let one_d = integral_1d(&g, 2);
        let two_d = integral_radial(&g, 2);
        assert!(
            close(two_d, one_d * one_d, 1e-13),
            "{two_d} vs {}",
            one_d * one_d
        );
        // ∫ exp(-2x²) over ℝ = √(π/2); the tail beyond 4 is ~1e-15.
        assert!(close(
            integral_1d(&gaussian(0.5), 4),
            (PI / 2.0).sqrt(),
            1e-14
        ));
        // ∫ lanczos(1)-like hat: ∫_{-3}^{3} (1 - |x|/3) = 3.
        assert!(close(
            integral_1d(&|x: f64| 1.0 - x.abs() / 3.0, 3),
            3.0,
            1e-14
        ));
        // Polynomial exactness of the 2-D rule: ∫∫_{[-1,1]²} (x² + y²) = 8/3.
        assert!(close(integral_radial(&|r: f64| r * r, 1), 8.0 / 3.0, 1e-14));
    }
}
