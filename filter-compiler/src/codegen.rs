//! Code generation: a [`Plan`] becomes straight-line, allocation-free `f64` Rust.
//!
//! For each filter the generated module holds, per variant (`solid`, `linear`):
//!
//! * `{variant}_moments_bezier{n}` for every degree `n` up to the filter's maximum: the
//!   segment moments `M_ab = ∫ x^a y^b dy` by the exact Gauss–Legendre rule (see
//!   [`crate::quadrature`]), with the Bernstein basis values at the nodes and the weights
//!   folded into constant tables, or for lines in closed form where that is cheaper (see
//!   [`crate::midpoint`]); and `{variant}_moments_conic`: the same moments of a conic as
//!   series in its shape parameter `q`, division-free, truncated below 1e-17 (see
//!   `conic_moments_fn`);
//! * `{variant}_combine`: the two linear stages from moments to per-piece in-cell
//!   contributions (Eq. 4), coefficients folded to `f64`, zero terms dropped;
//! * `{variant}_propagate`: `H(y1) − H(y0)` about the midpoint of `[y0, y1]` (see
//!   [`crate::midpoint`]) and its per-piece combination (the accumulator terms of §2.1 and
//!   Eq. 5);
//!
//! plus a unit struct `Kernels` implementing the runtime's `FilterKernels` trait over them.

use crate::derive::{Combination, Plan, Variant, plan};
use crate::filter::{Filter, Structure};
use crate::midpoint::MIDPOINT_MAX_DEGREE;
use crate::poly::{Q, q, to_f64};
use crate::quadrature::{
    CONIC_Q_MAX, CONIC_Q_TIERS, bernstein, bezier_nodes, conic_area_coefficient, conic_area_tiers,
    conic_nodes, conic_series_coefficient, conic_series_terms, gauss_legendre,
};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// Which curve a kernel is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    /// A Bézier curve of the given degree (1 = line).
    Bezier(usize),
    /// A rational quadratic Bézier (conic) in standard form (end weights 1).
    Conic,
}

impl CurveKind {
    /// `line`, `quadratic`, `cubic`, `degree-N`, `conic`.
    pub fn name(self) -> String {
        match self {
            CurveKind::Bezier(1) => "line".into(),
            CurveKind::Bezier(2) => "quadratic".into(),
            CurveKind::Bezier(3) => "cubic".into(),
            CurveKind::Bezier(n) => format!("degree-{n}"),
            CurveKind::Conic => "conic".into(),
        }
    }

    /// Parses the names of [`CurveKind::name`].
    pub fn parse(s: &str) -> Option<CurveKind> {
        match s {
            "line" => Some(CurveKind::Bezier(1)),
            "quadratic" => Some(CurveKind::Bezier(2)),
            "cubic" => Some(CurveKind::Bezier(3)),
            "conic" => Some(CurveKind::Conic),
            _ => s
                .strip_prefix("degree-")
                .and_then(|n| n.parse().ok())
                .filter(|n| *n >= 1)
                .map(CurveKind::Bezier),
        }
    }
}

/// A float literal; negative values as `-lit`.
pub(crate) fn lit(v: f64) -> TokenStream {
    assert!(v.is_finite(), "non-finite constant in generated code");
    if v < 0.0 {
        let l = Literal::f64_unsuffixed(-v);
        quote!(-#l)
    } else {
        let l = Literal::f64_unsuffixed(v);
        quote!(#l)
    }
}

/// An unsuffixed integer literal (`3`, not `3usize`), for indices and lengths.
fn idx(k: usize) -> Literal {
    Literal::usize_unsuffixed(k)
}

fn f64_array(v: &[f64]) -> TokenStream {
    let items = v.iter().map(|x| lit(*x));
    quote!([#(#items),*])
}

/// `Σ c·name[k]` with coefficients folded; `0.0` when empty.
fn sum_expr(c: &Combination, input: impl Fn(usize) -> TokenStream) -> TokenStream {
    let mut terms = c.iter().filter(|(_, w)| !num_traits::Zero::is_zero(w));
    let Some(first) = terms.next() else {
        return quote!(0.0);
    };
    let term = |(k, w): &(usize, Q), first: bool| -> TokenStream {
        let v = to_f64(w);
        let x = input(*k);
        let (neg, a) = (v < 0.0, v.abs());
        let body = if a == 1.0 {
            x
        } else {
            let l = Literal::f64_unsuffixed(a);
            quote!(#l * #x)
        };
        match (first, neg) {
            (true, false) => body,
            (true, true) => quote!(-#body),
            (false, false) => quote!(+ #body),
            (false, true) => quote!(- #body),
        }
    };
    let head = term(first, true);
    let rest = terms.map(|t| term(t, false));
    quote!(#head #(#rest)*)
}

fn moment_doc(moments: &[(u32, u32)]) -> String {
    let list: Vec<String> = moments
        .iter()
        .map(|(a, b)| format!("x^{a} y^{b}"))
        .collect();
    format!("Moments ∫ m dy for m in [{}].", list.join(", "))
}

/// The moment accumulation body: given `x`, `y`, `dy` (weighted) in scope, adds every moment.
fn accumulate(moments: &[(u32, u32)]) -> TokenStream {
    let amax = moments.iter().map(|m| m.0).max().unwrap_or(0);
    let bmax = moments.iter().map(|m| m.1).max().unwrap_or(0);
    let xp = |a: u32| format_ident!("x{}", a);
    let yp = |b: u32| format_ident!("ydy{}", b);
    let mut s = TokenStream::new();
    s.extend(quote!(let x1 = x;));
    for a in 2..=amax {
        let (cur, prev) = (xp(a), xp(a - 1));
        s.extend(quote!(let #cur = #prev * x;));
    }
    s.extend(quote!(let ydy0 = dy;));
    for b in 1..=bmax {
        let (cur, prev) = (yp(b), yp(b - 1));
        s.extend(quote!(let #cur = #prev * y;));
    }
    for (k, (a, b)) in moments.iter().enumerate() {
        let k = idx(k);
        let (xa, yb) = (xp(*a), yp(*b));
        if *a == 0 {
            s.extend(quote!(m[#k] += #yb;));
        } else {
            s.extend(quote!(m[#k] += #xa * #yb;));
        }
    }
    s
}

/// Operations of the Gauss–Legendre moment rule for a Bézier of degree `n`: its nodes and
/// flops (the control points' Bernstein combinations for `x`, `y` and `dy`, the powers, and a
/// multiply-add per moment at each node).
pub fn bezier_rule_flops(n: usize, moments: &[(u32, u32)]) -> (usize, usize) {
    let amax = moments.iter().map(|p| p.0).max().unwrap_or(0) as usize;
    let bmax = moments.iter().map(|p| p.1).max().unwrap_or(0) as usize;
    let powers = amax.saturating_sub(1) + bmax;
    let nodes = bezier_nodes(n, moments);
    let per_node = 2 * (2 * (n + 1) - 1) + (2 * n - 1) + powers + 2 * moments.len();
    (nodes, nodes * per_node)
}

/// Whether a line's moments are computed in closed form ([`crate::midpoint::line_moments`])
/// rather than by the Gauss–Legendre rule: when that costs at most [`CLOSED_FORM_SHARE`] of
/// the rule's operations.
pub fn line_in_closed_form(moments: &[(u32, u32)]) -> bool {
    let (closed, rule) = (
        crate::midpoint::line_moments(moments).1,
        bezier_rule_flops(1, moments).1,
    );
    closed as f64 <= CLOSED_FORM_SHARE * rule as f64
}

/// Whether a Bézier's moments of degree `n ≥ 2` are the box filter's bilinear form
/// ([`crate::midpoint::x_dy_bezier`]) rather than the Gauss–Legendre rule: for the one moment
/// `∫ x dy`, when that costs at most [`CLOSED_FORM_SHARE`] of the rule's operations (the
/// 1024² tiger, whose pieces are cubics: 29 operations against 63, 5 % faster).
pub fn bezier_in_closed_form(n: usize, moments: &[(u32, u32)]) -> bool {
    n >= 2
        && moments == [(1, 0)]
        && crate::midpoint::x_dy_bezier(n).1 as f64
            <= CLOSED_FORM_SHARE * bezier_rule_flops(n, moments).1 as f64
}

/// Whether the filter's solid kernels are the box filter's, so that the runtime may take the
/// area path ([`crate::midpoint::x_dy_antiderivative`]): one piece, at `(0, 0)`, whose in-cell
/// value is the moment `∫ x dy` itself and whose propagated value is `Δy` (checked on the exact
/// maps, not on the filter's name).
pub fn box_area_form(filter: &Filter) -> bool {
    let p = plan(filter, Variant::Solid);
    let (m, y0, y1) = (q(7, 3), q(1, 5), q(4, 7));
    filter.pieces.len() == 1
        && (filter.pieces[0].i, filter.pieces[0].j) == (0, 0)
        && p.in_cell.moments == [(1, 0)]
        && p.combine_exact(std::slice::from_ref(&m)) == [m]
        && p.propagate_exact(&y0, &y1) == [&y1 - &y0]
}

/// The highest Bézier degree of the area path ([`box_area_form`]): the runtime expands curves
/// up to degree 7 in the power basis.
pub const AREA_MAX_DEGREE: usize = 7;

/// The box filter's antiderivative along a Bézier of degree `n` ([`box_area_form`] filters
/// only, `2 ≤ n ≤ AREA_MAX_DEGREE`): `G(s) = ∫₀ˢ (x − x₀) dy` from the curve's Taylor
/// coefficients about a point.
fn antiderivative_fn(n: usize) -> TokenStream {
    let (body, flops) = crate::midpoint::x_dy_antiderivative_statement(n);
    let name = format_ident!("solid_antiderivative_degree{}", n);
    let (nn, nc) = (idx(n), idx(2 * n - 1));
    let doc = format!(
        " The coefficients `c₂ … c_{m}` of `G(s) = ∫₀ˢ (x − x₀) dy = Σ c_m s^m` along the curve \
         of degree {n} `x(s) = x₀ + a₁s + … + a_{n}s^{n}`, `y(s) = y₀ + b₁s + … + b_{n}s^{n}` \
         (`a[i − 1]` = `a_i`): `c_m = Σ_(i+j=m) (j/m) a_i b_j` ({flops} flops; see \
         `filter_compiler::midpoint::x_dy_antiderivative`). A piece from `s_a` to `s_b` in the \
         cell whose left edge is `x_c` has the in-cell value `G(s_b) − G(s_a) + (x₀ − x_c) Δy`.",
        m = 2 * n
    );
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(a: &[f64; #nn], b: &[f64; #nn]) -> [f64; #nc] {
            #body
        }
    }
}

/// The degrees of a filter's area-path kernels ([`antiderivative_fn`]).
fn area_degrees(filter: &Filter) -> std::ops::RangeInclusive<usize> {
    let top = match box_area_form(filter) {
        true => filter.max_curve_degree.min(AREA_MAX_DEGREE),
        false => 0,
    };
    2..=top
}

/// The closed form's operations must be this share of the rule's, or fewer: the rule's
/// nodes are independent chains of the same few operations, the closed form's products of
/// powers one chain, so at equal counts the rule runs faster (measured on Fig. 5: the
/// quadratic B-spline, 80 flops against 87, 3 % slower in closed form; the tent, 27 against
/// 34, 14 % faster with the propagation's change).
pub const CLOSED_FORM_SHARE: f64 = 0.8;

/// The box filter's conic area series: the tiers of up to this many terms are evaluated as
/// this many terms, the longer ones as all of them ([`area_form`]).
const UNROLLED_TERMS: usize = 8;

fn bezier_moments_fn(variant: Variant, n: usize, moments: &[(u32, u32)]) -> TokenStream {
    let name = format_ident!("{}_moments_bezier{}", variant.name(), n);
    let nm = idx(moments.len());
    if n == 1 && line_in_closed_form(moments) {
        let (body, _) = crate::midpoint::line_moments(moments);
        let doc = format!(
            " {} Line segment, in closed form about its midpoint `(xm, ym)` with half-extent \
             `(hx, hy)`: `M_ab = Δy Σ_(i+j even) C(a,i) C(b,j) / (i+j+1) · xm^(a−i) ym^(b−j) \
             hx^i hy^j` (see `filter_compiler::midpoint`).",
            moment_doc(moments)
        );
        // Always inlined, as the trait's `line_solid` is: left a call (its `#[inline]`
        // declined), its moments came back through memory, and Fig. 5's tent coverage took
        // 0.653 ms a render against 0.588 inlined.
        return quote! {
            #[doc = #doc]
            #[inline(always)]
            pub fn #name(p: &[[f64; 2]; 2]) -> [f64; #nm] {
                #body
            }
        };
    }
    if bezier_in_closed_form(n, moments) {
        let (body, _) = crate::midpoint::x_dy_bezier(n);
        let np_closed = idx(n + 1);
        let doc = format!(
            " {} Bézier of degree {n}, in closed form: `Σ_j Δy_j Σ_i V_ij x_i`, \
             `V_ij = C(n,i) C(n−1,j) / (2 C(2n−1, i+j))`, from degree 4 folded by the curve's \
             reversal symmetry (see `filter_compiler::midpoint`).",
            moment_doc(moments)
        );
        return quote! {
            #[doc = #doc]
            #[inline]
            pub fn #name(p: &[[f64; 2]; #np_closed]) -> [f64; #nm] {
                #body
            }
        };
    }
    let nodes_n = bezier_nodes(n, moments);
    let nodes = idx(nodes_n);
    let (t, w) = gauss_legendre(nodes_n);
    let basis: Vec<TokenStream> = t.iter().map(|&t| f64_array(&bernstein(n, t))).collect();
    // Weighted derivative basis: w_k · n · B_i^{n-1}(t_k), applied to control-point differences.
    let dbasis: Vec<TokenStream> = t
        .iter()
        .zip(&w)
        .map(|(&t, &w)| {
            let b: Vec<f64> = bernstein(n - 1, t)
                .iter()
                .map(|v| v * w * n as f64)
                .collect();
            f64_array(&b)
        })
        .collect();
    let np = idx(n + 1);
    let acc = accumulate(moments);
    let xs = (0..=n).map(idx).map(|i| quote!(b[#i] * p[#i][0]));
    let ys = (0..=n).map(idx).map(|i| quote!(b[#i] * p[#i][1]));
    let dys = (0..n).map(idx).map(|i| quote!(d[#i] * dp[#i]));
    let n_lit = idx(n);
    let doc = format!(
        " {} Bézier of degree {n}, {nodes_n}-point Gauss–Legendre rule (exact for these polynomial integrands).",
        moment_doc(moments)
    );
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(p: &[[f64; 2]; #np]) -> [f64; #nm] {
            const B: [[f64; #np]; #nodes] = [#(#basis),*];
            const D: [[f64; #n_lit]; #nodes] = [#(#dbasis),*];
            let dp: [f64; #n_lit] = core::array::from_fn(|i| p[i + 1][1] - p[i][1]);
            let mut m = [0.0f64; #nm];
            for k in 0..#nodes {
                let (b, d) = (&B[k], &D[k]);
                let x = #(#xs)+*;
                let y = #(#ys)+*;
                let dy = #(#dys)+*;
                #acc
            }
            m
        }
    }
}

/// The series pairs `(k, i)` of a moment list: for each `k = a + b + 2` among the moments, the
/// even powers `u^{2i}`, `i < k`, of the numerators (see `conic_moments_fn`).
pub fn series_pairs(moments: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let ks: std::collections::BTreeSet<u32> = moments.iter().map(|(a, b)| a + b + 2).collect();
    ks.iter()
        .flat_map(|&k| (0..k).map(move |i| (k, i)))
        .collect()
}

/// Tiers of the conic series of `moments`: `(bound on |q|, terms)` from the smallest bound of
/// [`CONIC_Q_TIERS`] up to [`CONIC_Q_MAX`], the counts from
/// [`crate::quadrature::conic_series_terms`] rounded up to whole pairs (the series run as two
/// interleaved chains in `q²`: a single Horner chain of up to 30 steps would wait on each
/// multiply-add); bounds that give the same count share the larger bound's tier.
fn conic_tiers(moments: &[(u32, u32)]) -> Vec<(f64, usize)> {
    let mut tiers: Vec<(f64, usize)> = Vec::new();
    for q_max in CONIC_Q_TIERS.iter().rev().chain([&CONIC_Q_MAX]) {
        let n = conic_series_terms(moments, *q_max).next_multiple_of(2);
        if let Some(last) = tiers.last_mut().filter(|t| t.1 == n) {
            last.0 = *q_max;
        } else {
            tiers.push((*q_max, n));
        }
    }
    tiers
}

/// The series count of a list of tiers ([`conic_tiers`], [`conic_area_tiers`]) for the `q` in
/// scope: `if d <= q₁ (w + 1) { n₁ } else … { n_max }` (`d = |w − 1|`, so the test is
/// `|q| ≤ q₁` without a division).
fn tier_select(tiers: &[(f64, usize)]) -> TokenStream {
    let mut select = TokenStream::new();
    for &(q_max, n) in &tiers[..tiers.len() - 1] {
        let (q, n) = (lit(q_max), idx(n));
        select.extend(quote!(if d <= #q * (w + 1.0) { #n } else));
    }
    let most = idx(tiers.last().map_or(1, |t| t.1));
    select.extend(quote!({ #most }));
    select
}

/// Two polynomials `Σ_j G[i_j] (q²)^j` (the indices `i_j` of each, lowest power first) by
/// Estrin's scheme: each half of a polynomial's terms (the lower half a power of two long)
/// summed alike, the upper times `q²` to the half's length. Returns the powers of `q²` used
/// (`let q4 = q2 * q2; …`, `q2` in scope) and the two expressions: `log₂ n` multiply-adds
/// deep instead of Horner's `n − 1`.
fn estrin_pair(polys: [&[usize]; 2]) -> (TokenStream, [TokenStream; 2]) {
    fn level(i: &[usize]) -> TokenStream {
        match i {
            [] => quote!(0.0),
            [k] => {
                let k = idx(*k);
                quote!(G[#k])
            }
            _ => {
                let half = i.len().next_power_of_two() / 2;
                let (lo, hi) = (level(&i[..half]), level(&i[half..]));
                let power = format_ident!("q{}", 2 * half);
                let hi = if i.len() - half > 1 {
                    quote!((#hi))
                } else {
                    hi
                };
                quote!(#lo + #hi * #power)
            }
        }
    }
    let longest = polys.iter().map(|p| p.len()).max().unwrap_or(0);
    let mut powers = TokenStream::new();
    let mut half = 2;
    while half < longest {
        let (prev, next) = (format_ident!("q{}", half), format_ident!("q{}", 2 * half));
        powers.extend(quote!(let #next = #prev * #prev;));
        half *= 2;
    }
    (powers, polys.map(level))
}

/// The box filter's conic kernel (its one moment `∫ x dy`) as the chord's `∫ x dy` plus
/// `g(q)` times the control triangle's signed area, `g` the area between the arc and its chord
/// over the triangle's ([`crate::quadrature::conic_area_coefficient`]): one series in `q`
/// instead of the general form's three. Returns the series part of the kernel and its
/// documentation; `nodes` is the Gauss–Legendre fallback's rule.
fn area_form(nodes: usize) -> (TokenStream, String) {
    let tiers = conic_area_tiers();
    let most = tiers.last().map_or(1, |t| t.1);
    let coeffs: Vec<f64> = (0..most as u32).map(conic_area_coefficient).collect();
    let (g, n) = (f64_array(&coeffs), idx(most));
    // The pieces of a curve cut to cells mostly have tiny |q| (a circle's piece spanning θ
    // has |q| ≈ θ²/16): the tiers of up to UNROLLED_TERMS terms share one straight-line
    // evaluation (a few terms more than the tier needs cost less than the branches between
    // tiers and a loop), the others another, of every term: both by Estrin's scheme
    // ([`estrin_pair`]). Fig. 7 at scale 1 (circles of a few pixels, whose pieces have |q|
    // up to 0.17), against the longer tiers' counts selected and summed by a loop of two
    // Horner chains: 0.165 → 0.155 ms a render (medians of 7 alternated runs of 20, one
    // thread, pinned).
    let split = tiers.partition_point(|t| t.1 <= UNROLLED_TERMS);
    let short = &tiers[..split];
    let unrolled = short.last().map_or(0, |t| t.1);
    let (short_powers, [even, odd]) = estrin_pair([
        &(0..unrolled).step_by(2).collect::<Vec<_>>(),
        &(1..unrolled).step_by(2).collect::<Vec<_>>(),
    ]);
    let q_short = lit(short.last().map_or(0.0, |t| t.0));
    // The longer tiers: all `most` terms by Estrin's scheme in q², no count selected.
    let (even_all, odd_all): (Vec<usize>, Vec<usize>) = (
        (0..most).step_by(2).collect(),
        (1..most).step_by(2).collect(),
    );
    let (powers, [even_long, odd_long]) = estrin_pair([&even_all, &odd_all]);
    let series = quote! {
        /// `g(q) / (1 − q²)`'s coefficients `2(k+1)² / ((2k+1)(2k+3))`, `k = 0, 1, …`.
        const G: [f64; #n] = #g;
        let q = (w - 1.0) / (1.0 + w);
        // Even and odd terms as two polynomials in q², then g = (1 − q²)(g₀ + q g₁).
        let q2 = q * q;
        let chains = if d <= #q_short * (w + 1.0) {
            #short_powers
            [#even, #odd]
        } else {
            // Every term, in Estrin's levels (a few terms more than |q| needs cost less than
            // the branches between counts, and the levels wait on fewer steps than a chain).
            #powers
            [#even_long, #odd_long]
        };
        let g = (1.0 - q2) * (chains[0] + q * chains[1]);
        let (e, f) = ([p[1][0] - p[0][0], p[1][1] - p[0][1]], [p[2][0] - p[0][0], p[2][1] - p[0][1]]);
        let chord = 0.5 * (p[0][0] + p[2][0]) * f[1];
        let triangle = 0.5 * (e[0] * f[1] - e[1] * f[0]);
        m[0] += chord + g * triangle;
    };
    let counts: Vec<String> = tiers
        .iter()
        .map(|(q, n)| format!("{n} terms for |q| ≤ {q}"))
        .collect();
    let doc = format!(
        " {} Rational quadratic in standard form (end weights 1, middle weight `w > 0`): split at \
         t = 1/2 (the halves have weight √((1+w)/2)) until |q| = |w−1|/(w+1) ≤ {CONIC_Q_MAX}, then \
         the chord's ∫ x dy plus g(q) times the control triangle's signed area, g the area \
         between arc and chord over the triangle's, g(q) = (1 − q²) Σ 2(k+1)²/((2k+1)(2k+3)) q^k \
         truncated below 1e-17: {}; evaluated as {unrolled} terms for |q| ≤ {} and as all \
         {most} beyond; a {nodes}-point Gauss–Legendre rule beyond {CONIC_Q_MAX} (at the split \
         depth limit only). See `filter_compiler::quadrature::conic_area_coefficient`.",
        moment_doc(&[(1, 0)]),
        counts.join(", "),
        short.last().map_or(0.0, |t| t.0),
    );
    (series, doc)
}

/// The conic moments `M_ab = ∫ x^a y^b dy` as series in `q`, with no division per point.
///
/// In `u = 2t − 1` a standard-form conic is `x = A(u)/E(u)`, `y = B(u)/E(u)` with `A`, `B`
/// quadratic and `E = 1 − q u²`, `q = (w − 1)/(w + 1)`; then `dy = G/E² du` with `G = B'E −
/// BE' = b₁ + 2(b₂ + q b₀) u + q b₁ u²` (the cubic terms cancel), and `M_ab = ∫_{−1}^{1}
/// A^a B^b G E^{−(a+b+2)} du = Σ_i n_{2i} S_{2i,k}(q)` over the even coefficients of the
/// numerator `N = A^a B^b G`, `k = a + b + 2`, with the series `S_{j,k}` of
/// [`crate::quadrature::conic_series_coefficient`], truncated per bound on `|q|`
/// ([`crate::quadrature::conic_series_terms`]). Beyond [`CONIC_Q_MAX`] (reached only at the
/// split depth limit) the Gauss–Legendre rule of [`crate::quadrature::conic_nodes`] runs.
fn conic_moments_fn(variant: Variant, moments: &[(u32, u32)]) -> TokenStream {
    let name = format_ident!("{}_moments_conic", variant.name());
    let inner = format_ident!("{}_moments_conic_into", variant.name());
    let nm = idx(moments.len());
    let tiers = conic_tiers(moments);
    let most = tiers.last().map_or(1, |t| t.1);
    let pairs = series_pairs(moments);
    let np = idx(pairs.len());
    let rows: Vec<TokenStream> = (0..most)
        .map(|m| {
            let row: Vec<f64> = pairs
                .iter()
                .map(|&(k, i)| conic_series_coefficient(2 * i, k, m as u32))
                .collect();
            f64_array(&row)
        })
        .collect();
    let rows_n = idx(most);
    let select = tier_select(&tiers);
    // Powers A^a and B^b G, as coefficient arrays in u.
    let amax = moments.iter().map(|m| m.0).max().unwrap_or(0);
    let bmax = moments.iter().map(|m| m.1).max().unwrap_or(0);
    let ap = |e: u32| format_ident!("a{}", e);
    let bg = |e: u32| format_ident!("bg{}", e);
    let mut powers = quote!(let a0 = [1.0f64]; let bg0 = g;);
    for e in 1..=amax {
        let (cur, prev, len) = (ap(e), ap(e - 1), idx(2 * e as usize + 1));
        powers.extend(quote!(let #cur: [f64; #len] = times(&#prev, &a);));
    }
    for e in 1..=bmax {
        let (cur, prev, len) = (bg(e), bg(e - 1), idx(2 * e as usize + 3));
        powers.extend(quote!(let #cur: [f64; #len] = times(&#prev, &b);));
    }
    // Each moment: Σ_i s[(k, i)] · n_{2i}, n_{2i} = Σ_j a^a_j (B^b G)_{2i − j}.
    let mut sums = TokenStream::new();
    for (mk, &(a, b)) in moments.iter().enumerate() {
        let k = a + b + 2;
        let (xa, yb) = (ap(a), bg(b));
        let terms: Vec<TokenStream> = (0..k)
            .map(|i| {
                let at = idx(pairs
                    .iter()
                    .position(|&p| p == (k, i))
                    .expect("series pair"));
                let prods: Vec<TokenStream> = (0..=2 * a)
                    .filter(|&j| j <= 2 * i && 2 * i - j <= 2 * b + 2)
                    .map(|j| {
                        let (j, l) = (idx(j as usize), idx((2 * i - j) as usize));
                        quote!(#xa[#j] * #yb[#l])
                    })
                    .collect();
                quote!(s[#at] * (#(#prods)+*))
            })
            .collect();
        let mk = idx(mk);
        sums.extend(quote!(m[#mk] += #(#terms)+*;));
    }
    // The Gauss–Legendre fallback.
    let acc = accumulate(moments);
    let nodes_n = conic_nodes(moments);
    let nodes = idx(nodes_n);
    let (t, wq) = gauss_legendre(nodes_n);
    let basis: Vec<TokenStream> = t.iter().map(|&t| f64_array(&bernstein(2, t))).collect();
    let dbasis: Vec<TokenStream> = t
        .iter()
        .map(|&t| f64_array(&[-2.0 * (1.0 - t), 2.0 * (1.0 - 2.0 * t), 2.0 * t]))
        .collect();
    let wts = f64_array(&wq);
    let counts: Vec<String> = tiers
        .iter()
        .map(|(q, n)| format!("{n} terms for |q| ≤ {q}"))
        .collect();
    let general = quote! {
            /// `S_{2i,k}` coefficients, row `m` for `q^m`, one column per series.
            const S: [[f64; #np]; #rows_n] = [#(#rows),*];
            /// The product of polynomials in `u` (coefficients, lowest first) with a quadratic.
            #[inline(always)]
            fn times<const P: usize, const R: usize>(x: &[f64; P], y: &[f64; 3]) -> [f64; R] {
                let mut out = [0.0; R];
                for (i, x) in x.iter().enumerate() {
                    for (l, y) in y.iter().enumerate() {
                        out[i + l] += x * y;
                    }
                }
                out
            }
            let r = 1.0 / (1.0 + w);
            let (q, h) = ((w - 1.0) * r, 0.5 * r);
            // A(u), B(u): the numerators over 1 − q u².
            let numerator = |c: usize| {
                let (v0, v1, v2) = (p[0][c], w * p[1][c], p[2][c]);
                [(v0 + 2.0 * v1 + v2) * h, 2.0 * (v2 - v0) * h, (v0 - 2.0 * v1 + v2) * h]
            };
            let (a, b) = (numerator(0), numerator(1));
            let g = [b[1], 2.0 * (b[2] + q * b[0]), q * b[1]];
            #powers
            let terms = #select;
            // Even and odd rows summed as two chains in q², then s = s₀ + q s₁.
            let q2 = q * q;
            let mut chains = [[0.0f64; #np]; 2];
            for rows in S[..terms].chunks_exact(2).rev() {
                for (chain, row) in chains.iter_mut().zip(rows) {
                    for (s, c) in chain.iter_mut().zip(row) {
                        *s = *s * q2 + c;
                    }
                }
            }
            let s: [f64; #np] = core::array::from_fn(|i| chains[0][i] + q * chains[1][i]);
            #sums
    };
    let qmax = lit(CONIC_Q_MAX);
    let doc = format!(
        " {} Rational quadratic in standard form (end weights 1, middle weight `w > 0`): split at \
         t = 1/2 (the halves have weight √((1+w)/2)) until |q| = |w−1|/(w+1) ≤ {CONIC_Q_MAX}, then \
         the moments' series in q (u = 2t − 1, x = A(u)/(1 − q u²), y = B(u)/(1 − q u²)), \
         truncated below 1e-17: {}; a {nodes_n}-point Gauss–Legendre rule beyond (at the split \
         depth limit only). See `filter_compiler::codegen::conic_moments_fn`.",
        moment_doc(moments),
        counts.join(", ")
    );
    let (series, doc, inline) = match moments {
        [(1, 0)] => {
            let (series, doc) = area_form(nodes_n);
            (series, doc, true)
        }
        _ => (general, doc, false),
    };
    // The box filter's short series is inlined into the conics' walk with the split left out
    // of line; the general form's longer series stays one function with its split.
    let (outer, outer_attrs, inner_attrs) = if inline {
        let split_doc = format!(
            " [`{name}`] beyond |q| = {CONIC_Q_MAX}: halved until within, or at the depth \
             limit the quadrature; out of line, seldom reached."
        );
        (
            quote! {
                let d = (w - 1.0).abs();
                if d > #qmax * (w + 1.0) {
                    #inner(p, w, &mut m, 0);
                } else {
                    let m = &mut m;
                    #series
                }
            },
            // Inlined (through `conic_solid`) into `polyraster::cut::Cutter::walk_conic`:
            // called per piece, the function made the walk spill its registers around each
            // call; Fig. 7 at scale 8 0.638 → 0.562 ms a render, at scale 1 0.133 → 0.123
            // (box coverage, one thread, pinned, medians of 5 alternated runs of 20); the
            // tent's, in the general form, was 10 % slower so and stays a call.
            quote!(#[inline(always)]),
            quote!(#[doc = #split_doc] #[cold] #[inline(never)]),
        )
    } else {
        (quote!(#inner(p, w, &mut m, 0);), quote!(), quote!())
    };
    quote! {
        #[doc = #doc]
        #outer_attrs
        pub fn #name(p: &[[f64; 2]; 3], w: f64) -> [f64; #nm] {
            let mut m = [0.0f64; #nm];
            #outer
            m
        }

        #inner_attrs
        fn #inner(p: &[[f64; 2]; 3], w: f64, m: &mut [f64; #nm], depth: u32) {
            let d = (w - 1.0).abs();
            if d > #qmax * (w + 1.0) {
                if depth < 64 {
                    // De Casteljau at t = 1/2 in homogeneous coordinates, renormalised.
                    let s = 1.0 / (1.0 + w);
                    let l1 = [(p[0][0] + w * p[1][0]) * s, (p[0][1] + w * p[1][1]) * s];
                    let r1 = [(w * p[1][0] + p[2][0]) * s, (w * p[1][1] + p[2][1]) * s];
                    let mid = [0.5 * (l1[0] + r1[0]), 0.5 * (l1[1] + r1[1])];
                    let w2 = (0.5 * (1.0 + w)).sqrt();
                    #inner(&[p[0], l1, mid], w2, m, depth + 1);
                    #inner(&[mid, r1, p[2]], w2, m, depth + 1);
                    return;
                }
                const B: [[f64; 3]; #nodes] = [#(#basis),*];
                const DB: [[f64; 3]; #nodes] = [#(#dbasis),*];
                const W: [f64; #nodes] = #wts;
                for k in 0..#nodes {
                    let (b, db) = (&B[k], &DB[k]);
                    let (b1, db1) = (w * b[1], w * db[1]);
                    let den = b[0] + b1 + b[2];
                    let dden = db[0] + db1 + db[2];
                    let nx = b[0] * p[0][0] + b1 * p[1][0] + b[2] * p[2][0];
                    let ny = b[0] * p[0][1] + b1 * p[1][1] + b[2] * p[2][1];
                    let dny = db[0] * p[0][1] + db1 * p[1][1] + db[2] * p[2][1];
                    let inv = 1.0 / den;
                    let x = nx * inv;
                    let y = ny * inv;
                    let dy = W[k] * (dny - y * dden) * inv;
                    #acc
                }
                return;
            }
            #series
        }
    }
}

fn combine_fn(plan: &Plan) -> TokenStream {
    let v = plan.variant;
    let name = format_ident!("{}_combine", v.name());
    let nm = idx(plan.in_cell.moments.len());
    let np = idx(plan.pieces);
    let s1: Vec<TokenStream> = plan
        .in_cell
        .stage1
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let id = format_ident!("s{}", k);
            let e = sum_expr(c, |i| {
                let i = idx(i);
                quote!(m[#i])
            });
            quote!(let #id = #e;)
        })
        .collect();
    let outs = stage2_assignments(plan, &plan.in_cell.stage2, |i| {
        let id = format_ident!("s{}", i);
        quote!(#id)
    });
    let (ty, doc) = out_type(v, "in-cell contribution (Eq. 4)");
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(m: &[f64; #nm], out: &mut [#ty; #np]) {
            #(#s1)*
            #outs
        }
    }
}

fn out_type(v: Variant, what: &str) -> (TokenStream, String) {
    match v {
        Variant::Solid => (
            quote!(f64),
            format!(" Per piece, the {what} of a constant colour."),
        ),
        Variant::Linear => (
            quote!([f64; 3]),
            format!(" Per piece, the {what} of the parts [F0, F1, F2] of a linear colour (Eq. 5)."),
        ),
        Variant::Quadratic => (
            quote!([f64; 6]),
            format!(
                " Per piece, the {what} of the parts [F0, …, F5] of a quadratic colour \
                 (weights 1, x, y, x², xy, y²)."
            ),
        ),
    }
}

fn stage2_assignments(
    plan: &Plan,
    stage2: &[Combination],
    input: impl Fn(usize) -> TokenStream,
) -> TokenStream {
    let per = plan.variant.outputs();
    let mut s = TokenStream::new();
    for (k, c) in stage2.iter().enumerate() {
        let e = sum_expr(c, &input);
        let (p, part) = (idx(k / per), idx(k % per));
        match plan.variant {
            Variant::Solid => s.extend(quote!(out[#p] = #e;)),
            Variant::Linear | Variant::Quadratic => s.extend(quote!(out[#p][#part] = #e;)),
        }
    }
    s
}

fn propagate_fn(plan: &Plan) -> TokenStream {
    let v = plan.variant;
    let name = format_ident!("{}_propagate", v.name());
    let np = idx(plan.pieces);
    let (hs, _) = crate::midpoint::propagation_statements(&plan.propagated.polys);
    let outs = stage2_assignments(plan, &plan.propagated.stage2, |i| {
        let id = format_ident!("h{}", i);
        quote!(#id)
    });
    let (ty, doc) = out_type(v, "propagated contribution to the cells on the left (§2.1)");
    let midpoint = plan
        .propagated
        .polys
        .iter()
        .any(|p| p.degree_in(0) <= MIDPOINT_MAX_DEGREE);
    let doc = match midpoint {
        true => format!(
            "{doc} Each `H(y1) − H(y0)` of degree ≤ {MIDPOINT_MAX_DEGREE} as `d · P(ym, hh)` about \
             the midpoint `ym`, with `d = y1 − y0`, `hh = (d/2)²` (see `filter_compiler::midpoint`)."
        ),
        false => doc,
    };
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(y0: f64, y1: f64, out: &mut [#ty; #np]) {
            #hs
            #outs
        }
    }
}

/// What the `filter!` macro and `polyraster inspect` emit for a filter: a module body (items).
pub struct Generated {
    /// The complete module body.
    pub items: TokenStream,
}

/// Generates every kernel of a filter. `krate` is the path of the runtime crate that defines
/// `kernel::FilterKernels` (normally `::polyraster`).
pub fn generate(filter: &Filter, krate: &TokenStream) -> Generated {
    let mut items = TokenStream::new();
    items.extend(header(filter, krate));
    for v in Variant::ALL {
        let p = plan(filter, v);
        for n in 1..=filter.max_curve_degree {
            items.extend(bezier_moments_fn(v, n, &p.in_cell.moments));
        }
        items.extend(conic_moments_fn(v, &p.in_cell.moments));
        items.extend(combine_fn(&p));
        items.extend(propagate_fn(&p));
    }
    for n in area_degrees(filter) {
        items.extend(antiderivative_fn(n));
    }
    items.extend(trait_impl(filter, krate));
    Generated { items }
}

/// Only the kernels of one curve kind (for inspection): moments, combination, propagation.
pub fn generate_for_curve(filter: &Filter, curve: CurveKind) -> TokenStream {
    let mut items = TokenStream::new();
    for v in Variant::ALL {
        let p = plan(filter, v);
        items.extend(match curve {
            CurveKind::Bezier(n) => bezier_moments_fn(v, n, &p.in_cell.moments),
            CurveKind::Conic => conic_moments_fn(v, &p.in_cell.moments),
        });
        items.extend(combine_fn(&p));
        items.extend(propagate_fn(&p));
    }
    if let CurveKind::Bezier(n) = curve
        && area_degrees(filter).contains(&n)
    {
        items.extend(antiderivative_fn(n));
    }
    items
}

fn header(filter: &Filter, krate: &TokenStream) -> TokenStream {
    let name = &filter.name;
    let description = &filter.description;
    let np = idx(filter.pieces.len());
    let pieces = filter.pieces.iter().map(|p| {
        let (i, j) = (p.i as i32, p.j as i32);
        quote!((#i, #j))
    });
    let offset = lit(to_f64(&filter.alignment.offset()));
    let radius = lit(to_f64(&filter.radius()));
    let degree = Literal::u32_unsuffixed(filter.degree());
    let total_degree = Literal::u32_unsuffixed(filter.total_degree());
    let mcd = idx(filter.max_curve_degree);
    let kind = match filter.structure {
        Structure::Separable { .. } => quote!(#krate::kernel::FilterKind::Separable),
        Structure::Radial => quote!(#krate::kernel::FilterKind::Radial),
        Structure::General => quote!(#krate::kernel::FilterKind::General),
    };
    let (fit_error, fit_target) = match &filter.fit {
        Some(f) => {
            let e = lit(f.max_error);
            let t = &f.target;
            (quote!(Some(#e)), quote!(Some(#t)))
        }
        None => (quote!(None), quote!(None)),
    };
    let doc = format!(" Kernels of the `{name}` filter: {description}");
    quote! {
        #![doc = #doc]
        /// Cell offsets `(i, j)` of the pieces: piece `(i, j)` of pixel `ℓ` covers the cell with
        /// lower-left corner `ℓ + (OFFSET + i, OFFSET + j)`.
        pub const PIECES: [(i32, i32); #np] = [#(#pieces),*];
        /// Offset of the cell grid from the pixel grid.
        pub const OFFSET: f64 = #offset;
        /// What the runtime needs to know about the filter.
        pub static INFO: #krate::kernel::FilterInfo = #krate::kernel::FilterInfo {
            name: #name,
            description: #description,
            kind: #kind,
            offset: OFFSET,
            radius: #radius,
            pieces: &PIECES,
            rows: #krate::kernel::PieceRows::of(&PIECES),
            degree: #degree,
            total_degree: #total_degree,
            max_curve_degree: #mcd,
            fit_error: #fit_error,
            fit_target: #fit_target,
        };
    }
}

fn trait_impl(filter: &Filter, krate: &TokenStream) -> TokenStream {
    let np = idx(filter.pieces.len());
    let arms = |v: Variant| -> Vec<TokenStream> {
        (1..=filter.max_curve_degree)
            .map(|n| {
                let f = format_ident!("{}_moments_bezier{}", v.name(), n);
                let len = idx(n + 1);
                quote!(#len => #f(pts.try_into().expect("length checked")))
            })
            .collect()
    };
    let (sa, la, qa) = (
        arms(Variant::Solid),
        arms(Variant::Linear),
        arms(Variant::Quadratic),
    );
    let mcd = idx(filter.max_curve_degree);
    let antiderivative = box_area_form(filter).then(|| {
        let arms = area_degrees(filter).map(|n| {
            let (f, nn) = (format_ident!("solid_antiderivative_degree{}", n), idx(n));
            quote! {
                #nn => c.copy_from_slice(&#f(
                    a.try_into().expect("length checked"),
                    b.try_into().expect("as many coefficients of y as of x"),
                ))
            }
        });
        quote! {
            #[inline]
            fn solid_antiderivative(&self, a: &[f64], b: &[f64], c: &mut [f64]) -> bool {
                match a.len() {
                    #(#arms,)*
                    _ => return false,
                }
                true
            }
        }
    });
    quote! {
        /// The compiled filter, as the runtime's kernel trait.
        #[derive(Clone, Copy, Debug, Default)]
        pub struct Kernels;

        fn pieces_of<T>(out: &mut [T]) -> &mut [T; #np] {
            out.try_into().expect("the output slice has one entry per filter piece")
        }

        fn unsupported_degree(n: usize) -> ! {
            panic!("Bézier degree {} is above this filter's maximum of {}", n, #mcd)
        }

        impl #krate::kernel::FilterKernels for Kernels {
            fn info(&self) -> &'static #krate::kernel::FilterInfo {
                &INFO
            }
            fn bezier_solid(&self, pts: &[[f64; 2]], out: &mut [f64]) {
                let m = match pts.len() {
                    #(#sa,)*
                    n => unsupported_degree(n.saturating_sub(1)),
                };
                solid_combine(&m, pieces_of(out));
            }
            #[inline(always)]
            fn line_solid(&self, pts: &[[f64; 2]; 2], out: &mut [f64]) {
                solid_combine(&solid_moments_bezier1(pts), pieces_of(out));
            }
            fn bezier_linear(&self, pts: &[[f64; 2]], out: &mut [[f64; 3]]) {
                let m = match pts.len() {
                    #(#la,)*
                    n => unsupported_degree(n.saturating_sub(1)),
                };
                linear_combine(&m, pieces_of(out));
            }
            fn bezier_quadratic(&self, pts: &[[f64; 2]], out: &mut [[f64; 6]]) {
                let m = match pts.len() {
                    #(#qa,)*
                    n => unsupported_degree(n.saturating_sub(1)),
                };
                quadratic_combine(&m, pieces_of(out));
            }
            #[inline(always)]
            fn conic_solid(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [f64]) {
                solid_combine(&solid_moments_conic(pts, w), pieces_of(out));
            }
            fn conic_linear(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 3]]) {
                linear_combine(&linear_moments_conic(pts, w), pieces_of(out));
            }
            fn conic_quadratic(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 6]]) {
                quadratic_combine(&quadratic_moments_conic(pts, w), pieces_of(out));
            }
            fn propagate_solid(&self, y0: f64, y1: f64, out: &mut [f64]) {
                solid_propagate(y0, y1, pieces_of(out));
            }
            fn propagate_linear(&self, y0: f64, y1: f64, out: &mut [[f64; 3]]) {
                linear_propagate(y0, y1, pieces_of(out));
            }
            fn propagate_quadratic(&self, y0: f64, y1: f64, out: &mut [[f64; 6]]) {
                quadratic_propagate(y0, y1, pieces_of(out));
            }
            #antiderivative
        }
    }
}

/// Pretty-prints generated items (prettyplease); falls back to the raw tokens if they do not
/// parse as a file (which would be a code generator bug).
pub fn pretty(items: &TokenStream) -> String {
    match syn::parse2::<syn::File>(items.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(_) => items.to_string(),
    }
}

/// A readable identifier for a filter's generated module: `lanczos3` → `lanczos3`,
/// `my-tent` → `my_tent`.
pub fn module_ident(name: &str) -> Ident {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    Ident::new(&format!("filter_{s}"), Span::call_site())
}
