//! Independent references for the cross-crate tests.
//!
//! Nothing here uses the filter compiler's derivation or code generation: the filter pieces are
//! read as plain coefficient lists, their antiderivatives are taken term by term, and the curve
//! integrals are expanded exactly in the curve parameter `t` with big integers.

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};

pub mod boundary;

/// Exact rational.
pub type R = BigRational;

/// Deterministic pseudo-random numbers (SplitMix64), so that failures reproduce.
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in `lo..=hi`.
    pub fn int(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as i64
    }

    /// A uniform f64 in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

type P = [f64; 2];

fn clip(poly: &[P], inside: impl Fn(P) -> bool, cross: impl Fn(P, P) -> P) -> Vec<P> {
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        match (inside(a), inside(b)) {
            (true, true) => out.push(b),
            (true, false) => out.push(cross(a, b)),
            (false, true) => {
                out.push(cross(a, b));
                out.push(b);
            }
            (false, false) => {}
        }
    }
    out
}

/// `poly ∩ [x0, x0+1] × [y0, y0+1]` by Sutherland–Hodgman clipping against the four edges.
pub fn clip_to_pixel(poly: &[P], x0: f64, y0: f64) -> Vec<P> {
    let at_x = |c: f64| move |a: P, b: P| [c, a[1] + (b[1] - a[1]) * (c - a[0]) / (b[0] - a[0])];
    let at_y = |c: f64| move |a: P, b: P| [a[0] + (b[0] - a[0]) * (c - a[1]) / (b[1] - a[1]), c];
    let mut p = clip(poly, |q| q[0] >= x0, at_x(x0));
    p = clip(&p, |q| q[0] <= x0 + 1.0, at_x(x0 + 1.0));
    p = clip(&p, |q| q[1] >= y0, at_y(y0));
    clip(&p, |q| q[1] <= y0 + 1.0, at_y(y0 + 1.0))
}

/// Signed area of `poly ∩ [x0, x0+1] × [y0, y0+1]` by the shoelace formula on
/// [`clip_to_pixel`] (the box filter's exact pixel value for a polygon).
pub fn polygon_pixel_area(poly: &[P], x0: f64, y0: f64) -> f64 {
    polygon_area(&clip_to_pixel(poly, x0, y0))
}

/// Signed area of a polygon (shoelace; positive when counter-clockwise with y up).
pub fn polygon_area(p: &[P]) -> f64 {
    (0..p.len())
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// One term `c · x^a y^b` of a piece polynomial.
pub type Term = (u32, u32, R);

/// Number of parts `F_part` of the kernels (weights `1, x, y, x², xy, y²`).
pub const PARTS: usize = 6;

/// The terms of `F_part` for a piece `h = Σ c x^a y^b`, taken by hand:
/// part 0 `∫_0^x h du`, part 1 `∫_0^x u h du`, part 2 `y ∫_0^x h du`, part 3 `∫_0^x u² h du`,
/// part 4 `y ∫_0^x u h du`, part 5 `y² ∫_0^x h du`.
pub fn antiderivative_terms(h: &[Term], part: usize) -> Vec<Term> {
    // (extra power of u inside the integral, extra power of y outside)
    let (du, dy) = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)][part];
    h.iter()
        .map(|(a, b, c)| {
            let k = a + du + 1;
            (k, b + dy, c / R::from_integer(k.into()))
        })
        .collect()
}

/// Integer polynomial product.
fn mul(a: &[BigInt], b: &[BigInt]) -> Vec<BigInt> {
    if a.is_empty() || b.is_empty() {
        return vec![];
    }
    let mut out = vec![BigInt::zero(); a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        if x.is_zero() {
            continue;
        }
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn binomial(n: usize, k: usize) -> i64 {
    (0..k).fold(1i64, |acc, i| acc * (n - i) as i64 / (i + 1) as i64)
}

/// Power-basis coefficients (in t) of a Bézier coordinate with integer control values.
pub fn bezier_power(ctrl: &[i64]) -> Vec<BigInt> {
    let n = ctrl.len() - 1;
    let mut out = vec![BigInt::zero(); n + 1];
    // B_i^n(t) = C(n,i) t^i (1-t)^{n-i} = C(n,i) Σ_k C(n-i,k) (-1)^k t^{i+k}.
    for (i, &p) in ctrl.iter().enumerate() {
        for k in 0..=n - i {
            let sign = if k % 2 == 0 { 1 } else { -1 };
            out[i + k] += BigInt::from(p * binomial(n, i) * binomial(n - i, k) * sign);
        }
    }
    out
}

/// Exact moments `M_ab = ∫_0^1 x^a y^b y' dt` of a Bézier with control points `X/scale`,
/// `Y/scale` (integers), for `a ≤ amax`, `b ≤ bmax`. Stored as numerators over the common
/// denominator `den · scale^(a+b+1)`.
pub struct ExactMoments {
    num: Vec<Vec<BigInt>>,
    den: BigInt,
    scale: BigInt,
}

impl ExactMoments {
    /// Computes all moments of a Bézier curve.
    pub fn bezier(xs: &[i64], ys: &[i64], scale: i64, amax: u32, bmax: u32) -> Self {
        let x = bezier_power(xs);
        let y = bezier_power(ys);
        let dy: Vec<BigInt> = y
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| c * BigInt::from(k))
            .collect();
        let n = xs.len() - 1;
        let max_deg = n * (amax + bmax + 1) as usize + 1;
        let den = (1..=max_deg as u64 + 1).fold(BigInt::one(), |l, k| l.lcm(&BigInt::from(k)));
        let mut xpow = vec![vec![BigInt::one()]];
        for a in 1..=amax as usize {
            let next = mul(&xpow[a - 1], &x);
            xpow.push(next);
        }
        let mut ypow_dy = vec![dy.clone()];
        for b in 1..=bmax as usize {
            let next = mul(&ypow_dy[b - 1], &y);
            ypow_dy.push(next);
        }
        let mut num = vec![vec![BigInt::zero(); bmax as usize + 1]; amax as usize + 1];
        for (a, xa) in xpow.iter().enumerate() {
            for (b, yb) in ypow_dy.iter().enumerate() {
                let p = mul(xa, yb);
                let mut s = BigInt::zero();
                for (k, c) in p.iter().enumerate() {
                    s += c * (&den / BigInt::from(k + 1));
                }
                num[a][b] = s;
            }
        }
        ExactMoments {
            num,
            den,
            scale: BigInt::from(scale),
        }
    }

    /// `M_ab` as an exact rational.
    pub fn get(&self, a: u32, b: u32) -> R {
        R::new(
            self.num[a as usize][b as usize].clone(),
            &self.den * num_traits::pow(self.scale.clone(), (a + b + 1) as usize),
        )
    }

    /// `Σ c · M_ab` over prepared terms, exactly (integer multiply-adds over one common
    /// denominator; the fraction is not reduced).
    pub fn combine(&self, p: &Prepared) -> R {
        let mut s = BigInt::zero();
        for (a, b, c) in &p.terms {
            s += c * &self.num[*a as usize][*b as usize];
        }
        R::new_raw(
            s,
            &p.den * &self.den * num_traits::pow(self.scale.clone(), p.e as usize),
        )
    }
}

/// Terms `Σ c x^a y^b` rewritten over one denominator for [`ExactMoments::combine`]: with
/// `e = max(a + b + 1)`, `c = n / den` becomes the integer `n · scale^(e − a − b − 1)`.
pub struct Prepared {
    e: u32,
    den: BigInt,
    terms: Vec<(u32, u32, BigInt)>,
}

/// Prepares terms for moments of curves with control points scaled by `scale`.
pub fn prepare(terms: &[Term], scale: i64) -> Prepared {
    let e = terms.iter().map(|t| t.0 + t.1 + 1).max().unwrap_or(1);
    let den = terms.iter().fold(BigInt::one(), |l, t| l.lcm(t.2.denom()));
    let s = BigInt::from(scale);
    let terms = terms
        .iter()
        .map(|(a, b, c)| {
            let ci = c.numer() * (&den / c.denom());
            (
                *a,
                *b,
                ci * num_traits::pow(s.clone(), (e - (a + b + 1)) as usize),
            )
        })
        .collect();
    Prepared { e, den, terms }
}

/// `H(y) = ∫_0^y F(1, v) dv` of terms `F = Σ c x^a y^b`, prepared for exact evaluation at
/// `y = Y/scale`: `H(y)·den·scale^K = Σ_k c_k Y^k` with integer `c_k`.
pub struct PreparedPropagation {
    den: BigInt,
    k: u32,
    coeffs: Vec<BigInt>,
    scale: BigInt,
}

/// Prepares the propagated polynomial of a term list (its antiderivative in y, taken by hand).
pub fn prepare_propagation(terms: &[Term], scale: i64) -> PreparedPropagation {
    // H(y) = Σ c/(b+1) y^(b+1).
    let k = terms.iter().map(|t| t.1 + 1).max().unwrap_or(1);
    let mut h = vec![R::zero(); k as usize + 1];
    for (_, b, c) in terms {
        h[*b as usize + 1] += c / R::from_integer((b + 1).into());
    }
    let den = h.iter().fold(BigInt::one(), |l, c| l.lcm(c.denom()));
    let s = BigInt::from(scale);
    let coeffs = h
        .iter()
        .enumerate()
        .map(|(e, c)| c.numer() * (&den / c.denom()) * num_traits::pow(s.clone(), k as usize - e))
        .collect();
    PreparedPropagation {
        den,
        k,
        coeffs,
        scale: s,
    }
}

impl PreparedPropagation {
    /// `H(Y1/scale) − H(Y0/scale)`, exactly.
    pub fn eval(&self, y0: i64, y1: i64) -> R {
        let horner = |y: i64| {
            let y = BigInt::from(y);
            self.coeffs
                .iter()
                .rev()
                .fold(BigInt::zero(), |acc, c| acc * &y + c)
        };
        R::new_raw(
            horner(y1) - horner(y0),
            &self.den * num_traits::pow(self.scale.clone(), self.k as usize),
        )
    }
}

/// Nearest f64.
pub fn f(v: &R) -> f64 {
    v.to_f64().expect("finite")
}

/// Globally adaptive Gauss–Kronrod (7–15) quadrature of a smooth vector-valued function on
/// `[a, b]` (`f(t, out)` writes `n` values), as in QUADPACK's QAG: the interval with the largest
/// error estimate `max_m |K15 − G7|` is bisected until the estimates sum to at most `tol` (or
/// 10 000 intervals are in use). An independent high-accuracy reference for integrals with no
/// polynomial form (conics).
pub fn gauss_kronrod(f: &dyn Fn(f64, &mut [f64]), n: usize, a: f64, b: f64, tol: f64) -> Vec<f64> {
    const XK: [f64; 8] = [
        0.991_455_371_120_812_6,
        0.949_107_912_342_758_5,
        0.864_864_423_359_769_1,
        0.741_531_185_599_394_4,
        0.586_087_235_467_691_1,
        0.405_845_151_377_397_2,
        0.207_784_955_007_898_5,
        0.0,
    ];
    const WK: [f64; 8] = [
        0.022_935_322_010_529_22,
        0.063_092_092_629_978_55,
        0.104_790_010_322_250_2,
        0.140_653_259_715_525_9,
        0.169_004_726_639_267_9,
        0.190_350_578_064_785_4,
        0.204_432_940_075_298_9,
        0.209_482_141_084_728,
    ];
    const WG: [f64; 4] = [
        0.129_484_966_168_869_7,
        0.279_705_391_489_276_7,
        0.381_830_050_505_118_9,
        0.417_959_183_673_469_4,
    ];
    // (a, b, K15 per component, error estimate)
    let rule = |a: f64, b: f64| -> (f64, f64, Vec<f64>, f64) {
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        let mut v = vec![0.0; n];
        let mut v2 = vec![0.0; n];
        f(c, &mut v);
        let mut k: Vec<f64> = v.iter().map(|x| WK[7] * x).collect();
        let mut g: Vec<f64> = v.iter().map(|x| WG[3] * x).collect();
        for i in 0..7 {
            let d = h * XK[i];
            f(c - d, &mut v);
            f(c + d, &mut v2);
            for m in 0..n {
                let s = v[m] + v2[m];
                k[m] += WK[i] * s;
                if i % 2 == 1 {
                    g[m] += WG[i / 2] * s;
                }
            }
        }
        let err = (0..n)
            .map(|m| ((k[m] - g[m]) * h).abs())
            .fold(0.0, f64::max);
        (a, b, k.iter().map(|x| x * h).collect(), err)
    };
    let mut parts = vec![rule(a, b)];
    loop {
        let total: f64 = parts.iter().map(|p| p.3).sum();
        if total <= tol || parts.len() >= 10_000 {
            break;
        }
        let (worst, _) =
            parts.iter().enumerate().fold(
                (0, -1.0),
                |best, (i, p)| if p.3 > best.1 { (i, p.3) } else { best },
            );
        let (pa, pb, _, _) = parts.swap_remove(worst);
        let mid = 0.5 * (pa + pb);
        parts.push(rule(pa, mid));
        parts.push(rule(mid, pb));
    }
    let mut acc = vec![0.0; n];
    for p in &parts {
        for (a, v) in acc.iter_mut().zip(&p.2) {
            *a += v;
        }
    }
    acc
}
