//! Gauss–Legendre rules on `[0, 1]`, and the node counts that make them exact; for conics,
//! the series in `q` that the generated kernels sum instead.
//!
//! An `N`-point Gauss–Legendre rule integrates every polynomial of degree `≤ 2N − 1` exactly.
//! The integrand of a segment moment `∫ x(t)^a y(t)^b y'(t) dt` over a Bézier curve of degree `n`
//! is a polynomial of degree `n(a + b + 1) − 1`, so `N = ⌈n(a + b + 1)/2⌉` points give the moment
//! exactly: the rule is a closed form of the integral, evaluated with positive weights and no
//! cancellation beyond the integrand's own (see [`crate::derive`] for why this beats expanding
//! the moments symbolically in the control points).

use num_integer::binomial;

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[0, 1]`, nodes increasing.
///
/// Newton's method on the three-term recurrence of the Legendre polynomials, from the
/// Tricomi initial guesses; nodes and weights are accurate to a few ulps.
///
/// ```
/// let (t, w) = filter_compiler::quadrature::gauss_legendre(3);
/// // Exact for t^5: ∫_0^1 t^5 dt = 1/6.
/// let s: f64 = t.iter().zip(&w).map(|(t, w)| w * t.powi(5)).sum();
/// assert!((s - 1.0 / 6.0).abs() < 1e-16);
/// ```
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n >= 1, "a rule needs at least one node");
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // i-th largest root of P_n on [-1, 1].
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-17 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        if d != 0.0 {
            dp = d;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        // Map [-1, 1] → [0, 1]: t = (1 ± x)/2, weight w/2.
        nodes[n - 1 - i] = 0.5 * (1.0 + x);
        nodes[i] = 0.5 * (1.0 - x);
        weights[n - 1 - i] = 0.5 * w;
        weights[i] = 0.5 * w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.5;
    }
    (nodes, weights)
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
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

/// The Bernstein basis `B_i^n(t) = C(n, i) t^i (1 − t)^{n−i}`, `i = 0..=n`.
pub fn bernstein(n: usize, t: f64) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            binomial(n as u64, i as u64) as f64 * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32)
        })
        .collect()
}

/// Gauss points that make every moment `x^a y^b dy` in `moments` exact on a Bézier of degree
/// `n`.
pub fn bezier_nodes(n: usize, moments: &[(u32, u32)]) -> usize {
    moments
        .iter()
        .map(|&(a, b)| (n * (a + b + 1) as usize).div_ceil(2))
        .max()
        .unwrap_or(1)
        .max(1)
}

/// A conic is split at `t = ½` until `|q| ≤ CONIC_Q_MAX`, `q = (w − 1)/(w + 1)`: a
/// quarter circle (`w = √½`, `q ≈ −0.172`) needs no split, so that a whole circle in a cell
/// costs four rules rather than sixteen.
pub const CONIC_Q_MAX: f64 = 0.2;

/// Bound on the relative truncation error of the conic rule.
pub const CONIC_TOLERANCE: f64 = 1e-17;

/// Gauss points for the moments of a rational quadratic with `|q| ≤ CONIC_Q_MAX`.
///
/// In the symmetric parameter `u = 2t − 1` a standard-form conic is `p(u) = P(u)/(1 − q u²)`
/// up to a constant, with `P` quadratic, so the moment integrand is `N(u)(1 − q u²)^{−k}` with
/// `deg N = 2(a + b + 1)` and `k = a + b + 2`. Expanding `(1 − q u²)^{−k} = Σ_m C(m + k − 1,
/// k − 1) q^m u^{2m}`, an `N`-point rule is exact through `m₀ = N − a − b − 2`, and each later
/// term errs by at most `4 max|N|`; so `N` is the least count with
/// `4 Σ_{m > m₀} C(m + k − 1, k − 1) |q|^m ≤ CONIC_TOLERANCE`.
pub fn conic_nodes(moments: &[(u32, u32)]) -> usize {
    conic_nodes_within(moments, CONIC_Q_MAX)
}

/// Smaller bounds on `|q|` for which the generated kernels sum shorter series
/// ([`conic_series_terms`]), largest first: an arc of angle `θ` has `q ≈ −θ²/16`; a conic
/// piece cut to one cell of a circle of radius `r` pixels spans `θ ≲ 1.5/r`, so most pieces of
/// circles wider than a few pixels take the shortest series, while arcs of circles smaller
/// than a pixel, uncut, take the tiers near [`CONIC_Q_MAX`] (an eighth of a circle: `|q| ≈
/// 0.04`). [`conic_nodes_within`] gives the Gauss–Legendre rules of the same bounds.
pub const CONIC_Q_TIERS: [f64; 5] = [1.0 / 8.0, 1.0 / 16.0, 1.0 / 32.0, 1.0 / 512.0, 1.0 / 8192.0];

/// [`conic_nodes`] for conics with `|q| ≤ q_max` (at most [`CONIC_Q_MAX`]): the same bound on
/// the truncation error, which falls with `|q|`.
pub fn conic_nodes_within(moments: &[(u32, u32)], q_max: f64) -> usize {
    most_over_moments(moments, q_max, |k| {
        let mut m0 = 0u64;
        // Tail Σ_{m > m0}: terms decrease geometrically once m ≥ k, sum a generous number.
        while 4.0 * series_tail(q_max, m0 + 1, |m| choose(m, k)) > CONIC_TOLERANCE {
            m0 += 1;
        }
        (m0 + k) as usize
    })
}

/// The largest of `count(k)` over the moments `x^a y^b dy`, `k = a + b + 2` (1 for none), for
/// a bound `q_max` in `(0, CONIC_Q_MAX]`.
fn most_over_moments(moments: &[(u32, u32)], q_max: f64, count: impl Fn(u64) -> usize) -> usize {
    assert!(
        q_max > 0.0 && q_max <= CONIC_Q_MAX,
        "q_max in (0, {CONIC_Q_MAX}]"
    );
    moments
        .iter()
        .map(|&(a, b)| count((a + b + 2) as u64))
        .max()
        .unwrap_or(1)
}

/// `C(m + k − 1, k − 1)` in f64 (it overflows 64-bit integers for the terms summed here).
fn choose(m: u64, k: u64) -> f64 {
    (1..k).fold(1.0, |c, i| c * (m + i) as f64 / i as f64)
}

/// `Σ_{m ≥ from} term(m) q_max^m` over 400 terms (past `m ≥ k` they fall geometrically).
fn series_tail(q_max: f64, from: u64, term: impl Fn(u64) -> f64) -> f64 {
    (from..from + 400)
        .map(|m| term(m) * q_max.powi(m as i32))
        .sum()
}

/// Coefficient `m` of the series `S_{j,k}(q) = ∫_{−1}^{1} u^j (1 − q u²)^{−k} du = Σ_m
/// C(m + k − 1, k − 1) · 2/(j + 2m + 1) · q^m` (`j` even), exactly, rounded once to `f64`.
///
/// A conic moment is `Σ_j n_j S_{j,k}(q)` over the even coefficients `n_j` of its numerator
/// polynomial (see [`conic_nodes`] for the integrand): the generated kernels sum these
/// series in `q` instead of sampling the integrand, without a division per point.
pub fn conic_series_coefficient(j: u32, k: u32, m: u32) -> f64 {
    use num_bigint::BigInt;
    let choose = binomial(BigInt::from(m + k - 1), BigInt::from(k - 1));
    let v = crate::poly::Q::new(choose * 2, BigInt::from(j + 2 * m + 1));
    crate::poly::to_f64(&v)
}

/// Terms of the series [`conic_series_coefficient`] that the moments `x^a y^b dy` need for
/// `|q| ≤ q_max` (at most [`CONIC_Q_MAX`]): the least `M` with `Σ_{m ≥ M} C(m + k − 1, k − 1)
/// · 2/(2m + 1) · q_max^m ≤ CONIC_TOLERANCE` for every `k = a + b + 2`, the tail of the
/// largest series (`j = 0`). The truncation error of a moment is then below
/// `CONIC_TOLERANCE × Σ_j |n_j|`.
pub fn conic_series_terms(moments: &[(u32, u32)], q_max: f64) -> usize {
    most_over_moments(moments, q_max, |k| {
        let term = |m: u64| choose(m, k) * 2.0 / (2 * m + 1) as f64;
        (1..)
            .find(|&m| series_tail(q_max, m, term) <= CONIC_TOLERANCE)
            .unwrap_or(1) as usize
    })
}

/// Coefficient `k` of the series `g(q) / (1 − q²) = Σ_k 2(k+1)² / ((2k+1)(2k+3)) q^k`, exactly,
/// rounded once to `f64`.
///
/// `g(q)` is the area between a standard-form conic arc and its chord over the area of its
/// control triangle (a ratio that affine maps keep, so one arc settles it). For the arc from
/// `(−1, 0)` over `(0, 1)` with weight `w` to `(1, 0)` (triangle area 1), in `u = 2t − 1`:
/// `x = 2u / ((1+w) E)`, `y = w (1 − u²) / ((1+w) E)`, `E = 1 − q u²`, so `x' = 2(1 + q u²) /
/// ((1+w) E²)` and, with `w/(1+w)² = (1 − q²)/4`, the area is `∫ y x' du = (1 − q²)/2
/// ∫_{−1}^{1} (1 − u²)(1 + q u²) E^{−3} du`; expanding `E^{−3} = Σ C(m+2, 2) q^m u^{2m}` and
/// integrating term by term (`∫ (1 − u²) u^{2k} = 4/((2k+1)(2k+3))`) gives the coefficients.
/// At `q = 0` (a parabola) `g = 2/3`, Archimedes' quadrature of the parabola.
pub fn conic_area_coefficient(k: u32) -> f64 {
    let k = k as i64;
    crate::poly::to_f64(&crate::poly::q(
        2 * (k + 1) * (k + 1),
        (2 * k + 1) * (2 * k + 3),
    ))
}

/// Terms of [`conic_area_coefficient`]'s series for `|q| ≤ q_max` (at most [`CONIC_Q_MAX`]):
/// the least `N` with the tail bound `(1 + q_max) c_N q_max^N ≤ CONIC_TOLERANCE` (the
/// coefficients fall towards 1/2, so the tail times `1 − q²` is at most `c_N q^N (1 − q²) /
/// (1 − q)`). The error of `g` is then below `CONIC_TOLERANCE`, that of the moment below
/// `CONIC_TOLERANCE` times the control triangle's area.
pub fn conic_area_terms(q_max: f64) -> usize {
    assert!(
        q_max > 0.0 && q_max <= CONIC_Q_MAX,
        "q_max in (0, {CONIC_Q_MAX}]"
    );
    (1..)
        .find(|&n| {
            (1.0 + q_max) * conic_area_coefficient(n) * q_max.powi(n as i32) <= CONIC_TOLERANCE
        })
        .unwrap_or(1) as usize
}

/// The tiers of [`conic_area_coefficient`]'s series: for each even count `N` of terms up to
/// [`conic_area_terms`]`(CONIC_Q_MAX)` (rounded up to even: the kernels sum it as two chains in
/// `q²`), the largest bound on `|q|` that `N` terms serve (by bisection on the tail bound),
/// smallest first; the last reaches [`CONIC_Q_MAX`]. Unlike the general series' tiers (fixed
/// bounds, [`CONIC_Q_TIERS`]), one per count: the series is short, and a mid-sized circle's
/// pieces (`|q| ≈ 1e-3`) take 6 terms where a fixed bound of `2⁻¹³` would give them 8.
pub fn conic_area_tiers() -> Vec<(f64, usize)> {
    let most = conic_area_terms(CONIC_Q_MAX).next_multiple_of(2);
    let within = |q: f64, n: usize| {
        (1.0 + q) * conic_area_coefficient(n as u32) * q.powi(n as i32) <= CONIC_TOLERANCE
    };
    let mut tiers: Vec<(f64, usize)> = (4..most)
        .step_by(2)
        .map(|n| {
            let (mut lo, mut hi) = (0.0, CONIC_Q_MAX);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if within(mid, n) { lo = mid } else { hi = mid }
            }
            (lo, n)
        })
        .collect();
    // A count whose bound is within 5 % of the largest one is not worth its test.
    tiers.retain(|t| t.0 < 0.95 * CONIC_Q_MAX);
    tiers.push((CONIC_Q_MAX, most));
    tiers
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conic_area_series_is_the_arc_area_and_meets_its_bound() {
        // The area between the arc (−1, 0) → (0, 1) → (1, 0) of weight w and its chord, by a
        // 40-point Gauss–Legendre rule on ∫ y x' dt in t (the integrand is smooth for these
        // weights), against the series.
        let (t, wq) = gauss_legendre(40);
        for w in [0.5, 0.7, 0.9, 1.0, 1.2, 1.5] {
            let q = (w - 1.0) / (w + 1.0);
            let area: f64 = t
                .iter()
                .zip(&wq)
                .map(|(&t, &wt)| {
                    let d = (1.0 - t) * (1.0 - t) + 2.0 * w * t * (1.0 - t) + t * t;
                    let dd = -2.0 * (1.0 - t) + 2.0 * w * (1.0 - 2.0 * t) + 2.0 * t;
                    let (nx, dnx) = (2.0 * t - 1.0, 2.0);
                    let y = 2.0 * w * t * (1.0 - t) / d;
                    wt * y * (dnx * d - nx * dd) / (d * d)
                })
                .sum();
            let n = conic_area_terms(CONIC_Q_MAX);
            let g: f64 = (1.0 - q * q)
                * (0..n as u32)
                    .map(|k| conic_area_coefficient(k) * q.powi(k as i32))
                    .sum::<f64>();
            if q.abs() <= CONIC_Q_MAX {
                assert!(
                    (g - area).abs() < 1e-15,
                    "w = {w}: series {g}, quadrature {area}"
                );
            }
        }
        assert_eq!(conic_area_coefficient(0), 2.0 / 3.0);
        // The tiers: increasing bounds and counts, each count enough for its bound.
        let tiers = conic_area_tiers();
        assert_eq!(tiers.last(), Some(&(CONIC_Q_MAX, 26)));
        for w in tiers.windows(2) {
            assert!(w[0].0 < w[1].0 && w[0].1 < w[1].1, "{tiers:?}");
        }
        for &(q, n) in &tiers {
            assert!(q > 0.0 && conic_area_terms(q) <= n, "{q}: {n} terms");
        }
    }

    #[test]
    fn rules_are_exact_to_degree_2n_minus_1() {
        for n in 1..=40 {
            let (t, w) = gauss_legendre(n);
            let total: f64 = w.iter().sum();
            assert!((total - 1.0).abs() < 1e-14, "n = {n}: weights sum {total}");
            for d in 0..2 * n {
                let s: f64 = t.iter().zip(&w).map(|(t, w)| w * t.powi(d as i32)).sum();
                let exact = 1.0 / (d as f64 + 1.0);
                assert!(
                    (s - exact).abs() < 4e-15,
                    "n = {n}, degree {d}: {s} vs {exact}"
                );
            }
            assert!(t.windows(2).all(|p| p[0] < p[1]));
        }
    }

    #[test]
    fn node_counts() {
        // Box filter on lines: ∫ x dy is degree 1 → one point (the midpoint rule).
        assert_eq!(bezier_nodes(1, &[(1, 0)]), 1);
        assert_eq!(bezier_nodes(3, &[(4, 3), (5, 3), (4, 4)]), 14);
        let n = conic_nodes(&[(1, 0)]);
        assert!((4..=32).contains(&n), "{n}");
    }

    /// The conic series: each coefficient against the integral it stands for (a 60-point
    /// rule, to its own rounding: the identity), and each tier's truncation against the
    /// series summed far beyond it (the bound: within `CONIC_TOLERANCE` of `Σ_j |n_j|`, here
    /// of 1, plus rounding), missed when a third of the terms is kept.
    #[test]
    fn conic_series_meet_their_bound_at_every_tier() {
        let (t60, w60) = gauss_legendre(60);
        let sum = |j: u32, k: u32, q: f64, terms: usize| -> f64 {
            (0..terms as u32)
                .rev()
                .fold(0.0, |s, m| s * q + conic_series_coefficient(j, k, m))
        };
        let mut box_terms = Vec::new();
        for q_max in [CONIC_Q_MAX].iter().chain(&CONIC_Q_TIERS).copied() {
            for (a, b) in [(1, 0), (1, 1), (2, 0), (3, 2), (4, 4)] {
                let terms = conic_series_terms(&[(a, b)], q_max);
                let k = a + b + 2;
                for q in [q_max, -q_max] {
                    for i in 0..k {
                        let j = 2 * i;
                        let full = sum(j, k, q, 400);
                        let integrand =
                            |u: f64| u.powi(j as i32) / (1.0 - q * u * u).powi(k as i32);
                        let rule: f64 = t60
                            .iter()
                            .zip(&w60)
                            .map(|(t, w)| 2.0 * w * integrand(2.0 * t - 1.0))
                            .sum();
                        assert!((full - rule).abs() <= 1e-13 * rule.abs(), "{q} {j} {k}");
                        let err = (sum(j, k, q, terms) - full).abs();
                        let rounding = 8.0 * f64::EPSILON * full.abs();
                        assert!(
                            err <= CONIC_TOLERANCE + rounding,
                            "q = {q}, k = {k}, j = {j}: {err:e}"
                        );
                    }
                    let short = (sum(0, k, q, terms / 3) - sum(0, k, q, 400)).abs();
                    assert!(
                        short > CONIC_TOLERANCE + 8.0 * f64::EPSILON,
                        "q = {q}: {short:e}"
                    );
                }
                if (a, b) == (1, 0) {
                    box_terms.push(terms);
                }
            }
        }
        // Box filter's moment x dy: 27, 21, 15, 12, 7 and 5 terms.
        assert_eq!(box_terms, [27, 21, 15, 12, 7, 5]);
    }

    /// Each tier's rule is exact to rounding (truncation below 1e-17) on the integrands of its class: the
    /// terms `u^{2j} (1 − q u²)^{−k}` at `|q|` = the tier's bound, against their exact integrals
    /// (the binomial series, term by term).
    #[test]
    fn conic_rules_meet_their_bound_at_every_tier() {
        let (t60, w60) = gauss_legendre(60);
        let rule = |n: usize, f: &dyn Fn(f64) -> f64| {
            let (t, w) = if n == 60 {
                (t60.clone(), w60.clone())
            } else {
                gauss_legendre(n)
            };
            // u = 2t − 1 on [−1, 1].
            t.iter()
                .zip(&w)
                .map(|(t, w)| 2.0 * w * f(2.0 * t - 1.0))
                .sum::<f64>()
        };
        // Rounding, not truncation: each value of the (positive) integrand takes at most
        // 2j + k + 2 ≤ 17 roundings, the weighted sum of ≤ 64 terms about 6 more, relative to
        // the sum itself.
        let rounding = 24.0 * f64::EPSILON;
        let mut counts = Vec::new();
        for q_max in [CONIC_Q_MAX].iter().chain(&CONIC_Q_TIERS).copied() {
            for (a, b) in [(1, 0), (1, 1), (2, 0), (3, 2)] {
                let n = conic_nodes_within(&[(a, b)], q_max);
                let k = (a + b + 2) as i32;
                for q in [q_max, -q_max] {
                    // The exact integral over [−1, 1], by the series of (1 − q u²)^{−k}:
                    // Σ_m C(m + k − 1, k − 1) q^m · 2 / (2j + 2m + 1).
                    let exact = |j: i32| {
                        let (mut sum, mut c) = (0.0, 1.0);
                        for m in 0..400 {
                            sum += c * 2.0 / (2 * j + 2 * m + 1) as f64;
                            c *= q * (m + k) as f64 / (m + 1) as f64;
                        }
                        sum
                    };
                    for j in 0..=(a + b + 1) as i32 {
                        let f = |u: f64| u.powi(2 * j) / (1.0 - q * u * u).powi(k);
                        let (got, want) = (rule(n, &f), exact(j));
                        assert!(
                            (got - want).abs() <= rounding * want.abs(),
                            "q = {q}, (a, b) = ({a}, {b}), j = {j}: {got} vs {want}"
                        );
                    }
                    // The check sees truncation: a third of the points miss it.
                    let j = (a + b + 1) as i32;
                    let f = |u: f64| u.powi(2 * j) / (1.0 - q * u * u).powi(k);
                    let (short, want) = (rule(n / 3, &f), exact(j));
                    assert!(
                        (short - want).abs() > rounding * want.abs(),
                        "q = {q}: {short}"
                    );
                }
                counts.push(n);
            }
        }
        // Box filter's moment x dy: 32, 25, 19, 16, 10 and 7 points.
        let box_counts: Vec<usize> = counts.iter().step_by(4).copied().collect();
        assert_eq!(box_counts, [32, 25, 19, 16, 10, 7]);
    }
}
