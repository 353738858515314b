//! Line segments and propagation in midpoint form: closed forms that replace the quadrature
//! rule where they cost fewer operations.
//!
//! A line segment `p(t) = p0 + t (p1 − p0)` is, about its midpoint `m = (p0 + p1)/2` with
//! half-extent `h = (p1 − p0)/2`, `p = m + h s` for `s ∈ [−1, 1]`, and `dy = h_y ds`. So the
//! moments of Eq. 4 (see [`crate::derive`]) are
//!
//! `M_ab = ∫ x^a y^b dy = Δy · ½∫_{−1}^{1} (m_x + h_x s)^a (m_y + h_y s)^b ds
//!       = Δy Σ_{i + j even} C(a,i) C(b,j) / (i + j + 1) · m_x^{a−i} m_y^{b−j} h_x^i h_y^j`
//!
//! because `½∫_{−1}^{1} s^k ds` is `1/(k+1)` for even `k` and 0 for odd `k`: the odd half of the
//! binomial expansion vanishes. For the small moment sets (box, tent) that is fewer operations
//! than the Gauss–Legendre rule ([`line_moments`] counts them; the code generator takes the
//! cheaper of the two exact routes).
//!
//! Likewise every propagated term (§2.1) `H(y1) − H(y0)` of a polynomial `H = Σ c_k y^k` is
//! `Δy · P(m_y, h_y²)` with `P = Σ_k c_k Σ_{j odd} C(k,j) m_y^{k−j} h_y^{j−1}` ([`propagation`]):
//! one multiply by `Δy` and a polynomial of half the degree in `h_y`, instead of two Horner
//! evaluations and a subtraction that cancels when `y0 ≈ y1`.
//!
//! The box filter's one moment `∫ x dy` over a Bézier of degree `n` is bilinear in the control
//! points: with `x(t) = Σ x_i B_i^n(t)` and `y′(t) = n Σ_j Δy_j B_j^{n−1}(t)`
//! (`Δy_j = y_{j+1} − y_j`), `∫ x dy = Σ_j Δy_j Σ_i V_ij x_i` with
//! `V_ij = n ∫_0^1 B_i^n B_j^{n−1} dt = C(n,i) C(n−1,j) / (2 C(2n−1, i+j))`
//! ([`x_dy_bilinear`]); from degree 4 folded by the curve's reversal symmetry
//! ([`x_dy_folded`]), about `n²` operations against the rule's `(n + 1)(4n + 3)` or so.

use crate::poly::{Poly, Q, q, qi, to_f64};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeMap;

/// The variables of [`line_moment`]'s polynomials, in order: the midpoint and half-extent.
pub const LINE_VARS: [&str; 4] = ["xm", "ym", "hx", "hy"];

fn binomial(n: u32, k: u32) -> Q {
    (0..k).fold(qi(1), |c, i| c * qi((n - i) as i64) / qi((i + 1) as i64))
}

/// `M_ab / Δy` of a line segment, a polynomial in [`LINE_VARS`] (exact).
pub fn line_moment(a: u32, b: u32) -> Poly {
    let mut p = Poly::zero(4);
    for i in 0..=a {
        for j in (i % 2..=b).step_by(2) {
            let c = binomial(a, i) * binomial(b, j) / qi((i + j + 1) as i64);
            p.add_term(vec![a - i, b - j, i, j], c);
        }
    }
    p
}

/// `(H(m + h) − H(m − h)) / (2h)` of a univariate `H`, as a polynomial in `(m, h²)` (exact):
/// `H(y1) − H(y0) = (y1 − y0) · P((y0 + y1)/2, ((y1 − y0)/2)²)`.
pub fn propagation(h: &Poly) -> Poly {
    let c = h.univariate_coeffs(0).expect("univariate");
    let mut p = Poly::zero(2);
    for (k, ck) in c.iter().enumerate() {
        let k = k as u32;
        for j in (1..=k).step_by(2) {
            p.add_term(vec![k - j, (j - 1) / 2], ck * binomial(k, j));
        }
    }
    p
}

/// The coefficients `V_ij` of `∫ x dy = Σ_j Δy_j Σ_i V_ij x_i` over a Bézier of degree `n ≥ 1`
/// (see the module docs), as `V[j][i]`, `j < n`, `i ≤ n`: each `n ∫_0^1 B_i^n B_j^{n−1} dt`,
/// integrated exactly.
pub fn x_dy_bilinear(n: usize) -> Vec<Vec<Q>> {
    let n32 = n as u32;
    // `B_k^m(t)` as a polynomial in `t` (exact).
    let basis = |m: u32, k: u32| {
        let t = Poly::var(1, 0);
        let one_minus = &Poly::one(1) - &t;
        (&t.pow(k) * &one_minus.pow(m - k)).scale(&binomial(m, k))
    };
    (0..n32)
        .map(|j| {
            (0..=n32)
                .map(|i| {
                    let f = (&basis(n32, i) * &basis(n32 - 1, j)).integrate(0);
                    f.eval(&[qi(1)]) * qi(n as i64)
                })
                .collect()
        })
        .collect()
}

/// [`x_dy_bilinear`] folded by the reversal symmetry `V_{n−1−j, n−i} = V_ij` (the curve traced
/// backwards): with `S_k = x_k + x_{n−k}`, `D_k = x_k − x_{n−k}` (`k < n − k`) and, for each
/// pair of differences `j < j′ = n − 1 − j`, `Δy_j P_j + Δy_j′ P_j′ = (Δy_j + Δy_j′) (P_j +
/// P_j′)/2 + (Δy_j − Δy_j′) (P_j − P_j′)/2` (`P_j = Σ_i V_ij x_i`), where `(P_j + P_j′)/2` takes
/// only the `S_k` (and, for even `n`, the middle point `x_{n/2}`) and `(P_j − P_j′)/2` only the
/// `D_k`; for odd `n` the middle difference's `P` takes only the `S_k`. About half the
/// products of the plain form.
#[derive(Clone, Debug, PartialEq)]
pub struct XdyFolded {
    /// Per pair `j`: the coefficients of `S_0, S_1, …` (then `x_{n/2}` for even `n`) in
    /// `(P_j + P_j′)/2`, and of `D_0, D_1, …` in `(P_j − P_j′)/2`.
    pub pairs: Vec<(Vec<Q>, Vec<Q>)>,
    /// For odd `n`, the coefficients of `S_0, S_1, …` in the middle difference's `P`.
    pub middle: Option<Vec<Q>>,
}

/// The folded form of [`x_dy_bilinear`] for degree `n ≥ 1` (see [`XdyFolded`]).
pub fn x_dy_folded(n: usize) -> XdyFolded {
    let v = x_dy_bilinear(n);
    let half = qi(1) / qi(2);
    let folds = n.div_ceil(2);
    let pairs = (0..n / 2)
        .map(|j| {
            let row = &v[j];
            let mut plus: Vec<Q> = (0..folds)
                .map(|k| (&row[k] + &row[n - k]) * &half)
                .collect();
            if n.is_multiple_of(2) {
                plus.push(row[n / 2].clone());
            }
            let minus = (0..folds)
                .map(|k| (&row[k] - &row[n - k]) * &half)
                .collect();
            (plus, minus)
        })
        .collect();
    let middle = (!n.is_multiple_of(2)).then(|| v[n / 2][..folds].to_vec());
    XdyFolded { pairs, middle }
}

/// The box filter's in-cell value as an antiderivative along a curve given by its Taylor
/// coefficients about a point (the runtime's area path for quadratics and cubics): with
/// `x(s) = x₀ + Σ_{i=1}^{n} a_i s^i` and `y(s) = y₀ + Σ_{j=1}^{n} b_j s^j`,
/// `G(s) = ∫₀ˢ (x − x₀) dy = Σ_{m=2}^{2n} c_m s^m`, `c_m = Σ_{i+j=m} (j/m) a_i b_j`. Returned as
/// `c[m − 2]`, the terms `(i, j, j/m)` of `a_i b_j`, found by exact integration of
/// `(x − x₀) y′` in the exact engine (variables `s`, `a_1 … a_n`, `b_1 … b_n`).
///
/// A piece from `s_a` to `s_b` in the cell whose left edge is `x_c` then has the in-cell value
/// `∫ (x − x_c) dy = G(s_b) − G(s_a) + (x₀ − x_c)(y(s_b) − y(s_a))`: one evaluation of `G` per
/// cut point, shared by the two pieces that meet there, instead of a part and its kernel per
/// piece. `G` grows like the square of the curve's extent from `x₀`, so the runtime starts a
/// new expansion every few pixels along the curve.
pub fn x_dy_antiderivative(n: usize) -> Vec<Vec<(usize, usize, Q)>> {
    let vars = 2 * n + 1;
    // x − x₀ and y − y₀ as polynomials in s with symbolic coefficients.
    let series = |first: usize| {
        let mut p = Poly::zero(vars);
        for i in 1..=n {
            let mut e = vec![0; vars];
            e[0] = i as u32;
            e[first + i - 1] = 1;
            p.add_term(e, qi(1));
        }
        p
    };
    let (x, y) = (series(1), series(n + 1));
    let g = (&x * &y.diff(0)).integrate(0);
    let mut c = vec![Vec::new(); 2 * n - 1];
    for (e, coeff) in g.terms() {
        let m = e[0] as usize;
        let i = (1..=n).find(|&i| e[i] == 1).expect("bilinear in a and b");
        let j = (1..=n)
            .find(|&j| e[n + j] == 1)
            .expect("bilinear in a and b");
        c[m - 2].push((i, j, coeff.clone()));
    }
    for terms in &mut c {
        terms.sort_by_key(|&(i, j, _)| (i, j));
    }
    c
}

/// The statement of [`x_dy_antiderivative`] for degree `n`, from Taylor coefficients `a`, `b`
/// (`a[i − 1]` = `a_i`), and its count of operations.
pub fn x_dy_antiderivative_statement(n: usize) -> (TokenStream, usize) {
    let mut flops = 0;
    let coeffs = x_dy_antiderivative(n).into_iter().map(|terms| {
        flops += 3 * terms.len() - 1;
        let terms = terms.iter().map(|(i, j, w)| {
            let (i, j) = (
                Literal::usize_unsuffixed(i - 1),
                Literal::usize_unsuffixed(j - 1),
            );
            // `w = j/m < 1` (`i ≥ 1`): never a unit weight to fold.
            let w = crate::codegen::lit(to_f64(w));
            quote!(#w * a[#i] * b[#j])
        });
        quote!(#(#terms)+*)
    });
    (quote!([#(#coeffs),*]), flops)
}

/// The folded form is taken where it costs at most this share of the plain form's operations:
/// from degree 4 (35 against 47). The cubic's (23 against 29) cost the 1024² tiger more
/// instructions than the plain form (+0.3 %); the folded degree 4–7 kernels cut the
/// high-degree scene's by 5 %.
pub const FOLD_SHARE: f64 = 0.75;

/// The statement of the box filter's Bézier kernel of degree `n ≥ 1`, the one moment
/// `[∫ x dy]` from control points `p`, and its count of operations: [`x_dy_folded`] where that
/// is at most [`FOLD_SHARE`] of the plain [`x_dy_bilinear`]'s operations, else the plain form.
pub fn x_dy_bezier(n: usize) -> (TokenStream, usize) {
    let (folded, plain) = (x_dy_folded_bezier(n), x_dy_plain_bezier(n));
    if folded.1 as f64 <= FOLD_SHARE * plain.1 as f64 {
        folded
    } else {
        plain
    }
}

/// [`x_dy_bezier`] in the plain form `Σ_j Δy_j Σ_i V_ij x_i`.
fn x_dy_plain_bezier(n: usize) -> (TokenStream, usize) {
    let v = x_dy_bilinear(n);
    let sums = v.iter().enumerate().map(|(j, row)| {
        let terms = row.iter().enumerate().map(|(i, c)| {
            let (c, i) = (crate::codegen::lit(to_f64(c)), Literal::usize_unsuffixed(i));
            quote!(#c * p[#i][0])
        });
        let (j0, j1) = (
            Literal::usize_unsuffixed(j),
            Literal::usize_unsuffixed(j + 1),
        );
        quote!((p[#j1][1] - p[#j0][1]) * (#(#terms)+*))
    });
    // Per difference: the difference, n + 1 products and n sums; then n products, n − 1 sums.
    let flops = n * (2 * n + 2) + 2 * n - 1;
    (quote!([#(#sums)+*]), flops)
}

/// [`x_dy_bezier`] in the folded form ([`x_dy_folded`]).
fn x_dy_folded_bezier(n: usize) -> (TokenStream, usize) {
    let XdyFolded { pairs, middle } = x_dy_folded(n);
    let lit = |c: &Q| crate::codegen::lit(to_f64(c));
    let ix = Literal::usize_unsuffixed;
    let folds = n.div_ceil(2);
    let s = (0..folds).map(|k| {
        let (a, b) = (ix(k), ix(n - k));
        quote!(p[#a][0] + p[#b][0])
    });
    let d = (0..folds).map(|k| {
        let (a, b) = (ix(k), ix(n - k));
        quote!(p[#a][0] - p[#b][0])
    });
    let dy = (0..n).map(|j| {
        let (a, b) = (ix(j + 1), ix(j));
        quote!(p[#a][1] - p[#b][1])
    });
    let (nf, nd) = (ix(folds), ix(n));
    // `c₀ · v[0] + c₁ · v[1] + …` of the coefficients `c` and the array `v` (`s` or `d`).
    let weighted = |c: &[Q], v: &Ident| {
        let terms = c.iter().enumerate().map(|(k, c)| {
            let (c, k) = (lit(c), ix(k));
            quote!(#c * #v[#k])
        });
        quote!(#(#terms)+*)
    };
    let (sv, dv) = (format_ident!("s"), format_ident!("d"));
    let mut terms = Vec::new();
    for (j, (plus, minus)) in pairs.iter().enumerate() {
        let (a, b) = (ix(j), ix(n - 1 - j));
        let mut p_plus = weighted(&plus[..folds], &sv);
        if let Some(c) = plus.get(folds) {
            let (c, m) = (lit(c), ix(n / 2));
            p_plus.extend(quote!(+ #c * p[#m][0]));
        }
        let p_minus = weighted(minus, &dv);
        terms.push(quote!(
            (dy[#a] + dy[#b]) * (#p_plus) + (dy[#a] - dy[#b]) * (#p_minus)
        ));
    }
    if let Some(mid) = &middle {
        let (m, p_mid) = (ix(n / 2), weighted(mid, &sv));
        terms.push(quote!(dy[#m] * (#p_mid)));
    }
    let body = quote! {
        let s: [f64; #nf] = [#(#s),*];
        let d: [f64; #nf] = [#(#d),*];
        let dy: [f64; #nd] = [#(#dy),*];
        [#(#terms)+*]
    };
    // The sums and differences, the differences of y; per pair the two sums of `Δy`, the two
    // inner sums and the two products and their sum; the middle's sum and product; the total.
    let plus = folds + usize::from(n.is_multiple_of(2));
    let flops = 2 * folds
        + n
        + pairs.len() * (2 * plus + 2 * folds + 3)
        + middle.as_ref().map_or(0, |_| 2 * folds)
        + (pairs.len() + usize::from(middle.is_some())).saturating_sub(1);
    (body, flops)
}

/// An emitted expression and its count of floating-point operations.
#[derive(Clone, Debug)]
struct Expr {
    /// The tokens.
    pub tokens: TokenStream,
    /// Operations to evaluate it.
    pub flops: usize,
    constant: Option<f64>,
    simple: bool,
}

impl Expr {
    fn constant(v: f64) -> Expr {
        Expr {
            tokens: crate::codegen::lit(v),
            flops: 0,
            constant: Some(v),
            simple: true,
        }
    }

    fn name(id: &Ident) -> Expr {
        Expr {
            tokens: quote!(#id),
            flops: 0,
            constant: None,
            simple: true,
        }
    }

    fn compound(tokens: TokenStream, flops: usize) -> Expr {
        Expr {
            tokens,
            flops,
            constant: None,
            simple: false,
        }
    }

    /// Parenthesised unless a literal (`y * -0.5` is Rust) or a name.
    fn operand(&self) -> TokenStream {
        let t = &self.tokens;
        if self.simple {
            quote!(#t)
        } else {
            quote!((#t))
        }
    }

    /// `factor * self`, with a unit `self` folded (`factor` a name).
    fn times(&self, factor: &Ident) -> Expr {
        match self.constant {
            Some(1.0) => Expr::name(factor),
            _ => {
                let a = self.operand();
                Expr::compound(quote!(#factor * #a), self.flops + 1)
            }
        }
    }
}

/// `Σ_i var^i c_i` by Horner's rule, zero and unit coefficients folded.
fn horner(coeffs: &[Expr], var: &Ident) -> Expr {
    let mut acc: Option<Expr> = None;
    for c in coeffs.iter().rev() {
        let zero = c.constant == Some(0.0);
        acc = Some(match acc {
            None => c.clone(),
            Some(a) if a.constant == Some(0.0) => c.clone(),
            Some(a) => {
                let (neg, prod) = match a.constant {
                    Some(-1.0) => (true, Expr::name(var)),
                    _ => (false, a.times(var)),
                };
                let p = &prod.tokens;
                let flops = prod.flops + c.flops + 1;
                match (zero, neg) {
                    (true, false) => prod,
                    (true, true) => Expr::compound(quote!(-#p), flops),
                    (false, false) => {
                        let t = &c.tokens;
                        Expr::compound(quote!(#t + #p), flops)
                    }
                    (false, true) => {
                        let t = &c.tokens;
                        Expr::compound(quote!(#t - #p), flops)
                    }
                }
            }
        });
    }
    acc.unwrap_or_else(|| Expr::constant(0.0))
}

/// Polynomials `H` of at most this degree are propagated in midpoint form; above it, as the
/// difference of the end values. Those two Horner chains are alike, so the compiler runs them
/// in the two lanes of one SIMD register, and the midpoint form's one chain in `ym` (with its
/// coefficients in `hh`) then costs more instructions, not fewer (measured: Mitchell on
/// Fig. 5 +7 % in the midpoint form, tent −12 %).
pub const MIDPOINT_MAX_DEGREE: u32 = 2;

/// The propagated map's statements: `let h{k} = H_k(y1) − H_k(y0);` for each `H_k` of `polys`
/// (with `y0`, `y1` in scope), in midpoint form `d · P_k(ym, hh)` up to
/// [`MIDPOINT_MAX_DEGREE`]; and their operations.
pub fn propagation_statements(polys: &[Poly]) -> (TokenStream, usize) {
    let (ym, hh, d) = (format_ident!("ym"), format_ident!("hh"), format_ident!("d"));
    let (y0, y1) = (format_ident!("y0"), format_ident!("y1"));
    let (mut uses_d, mut uses_ym, mut uses_hh) = (false, false, false);
    let mut flops = 0;
    let mut body = TokenStream::new();
    for (k, h) in polys.iter().enumerate() {
        let id = format_ident!("h{}", k);
        if h.degree_in(0) > MIDPOINT_MAX_DEGREE {
            let c: Vec<Expr> = h
                .univariate_coeffs(0)
                .expect("univariate")
                .iter()
                .map(|c| Expr::constant(to_f64(c)))
                .collect();
            let (a, b) = (horner(&c, &y1), horner(&c, &y0));
            flops += a.flops + b.flops + 1;
            let (a, b) = (a.tokens, b.operand());
            body.extend(quote!(let #id = #a - #b;));
            continue;
        }
        let p = propagation(h);
        uses_ym |= p.degree_in(0) > 0;
        uses_hh |= p.degree_in(1) > 0;
        // Coefficients of ym^i, each a polynomial in hh.
        let rows: Vec<Expr> = (0..=p.degree_in(0))
            .map(|i| {
                let c: Vec<Expr> = (0..=p.degree_in(1))
                    .map(|l| Expr::constant(to_f64(&p.coeff(&[i, l]))))
                    .collect();
                horner(&c, &hh)
            })
            .collect();
        let e = horner(&rows, &ym);
        let value = match e.constant {
            Some(0.0) => Expr::constant(0.0),
            _ => {
                uses_d = true;
                e.times(&d)
            }
        };
        flops += value.flops;
        let t = value.tokens;
        body.extend(quote!(let #id = #t;));
    }
    let mut head = TokenStream::new();
    if uses_d || uses_hh {
        head.extend(quote!(let d = y1 - y0;));
        flops += 1;
    }
    if uses_ym {
        head.extend(quote!(let ym = 0.5 * (y0 + y1);));
        flops += 2;
    }
    if uses_hh {
        head.extend(quote!(let hy = 0.5 * d; let hh = hy * hy;));
        flops += 2;
    }
    head.extend(body);
    (head, flops)
}

/// The name of a product of [`LINE_VARS`] powers, such as `xm2_hy`.
fn monomial_name(e: &[u32]) -> Ident {
    let parts: Vec<String> = LINE_VARS
        .iter()
        .zip(e)
        .filter(|(_, k)| **k > 0)
        .map(|(v, &k)| match k {
            1 => v.to_string(),
            _ => format!("{v}{k}"),
        })
        .collect();
    format_ident!("{}", parts.join("_"))
}

/// The body of a line segment's moment function (`p: &[[f64; 2]; 2]` in scope), ending in the
/// array of the moments in closed form (see the module documentation), and its operations.
pub fn line_moments(moments: &[(u32, u32)]) -> (TokenStream, usize) {
    let polys: Vec<Poly> = moments.iter().map(|&(a, b)| line_moment(a, b)).collect();
    // Every product of powers used, each built from a smaller one times one variable.
    let mut made: BTreeMap<Vec<u32>, ()> = BTreeMap::new();
    let mut steps: Vec<(Vec<u32>, Vec<u32>, usize)> = Vec::new();
    fn make(
        e: &[u32],
        made: &mut BTreeMap<Vec<u32>, ()>,
        steps: &mut Vec<(Vec<u32>, Vec<u32>, usize)>,
    ) {
        if e.iter().sum::<u32>() <= 1 || made.contains_key(e) {
            return;
        }
        let lower = |k: usize| {
            let mut p = e.to_vec();
            p[k] -= 1;
            p
        };
        let have = |p: &Vec<u32>| p.iter().sum::<u32>() <= 1 || made.contains_key(p);
        // The last variable taken off first, so that names read in order (`hx_hy = hx * hy`).
        let k = (0..4)
            .rev()
            .filter(|&k| e[k] > 0)
            .find(|&k| have(&lower(k)))
            .unwrap_or_else(|| (0..4).max_by_key(|&k| e[k]).expect("non-constant"));
        let pred = lower(k);
        make(&pred, made, steps);
        made.insert(e.to_vec(), ());
        steps.push((e.to_vec(), pred, k));
    }
    let mut used = [false; 4];
    let mut sums = Vec::new();
    let mut flops = 0;
    let dy = format_ident!("dy");
    for p in &polys {
        let mut terms: Vec<(&[u32], &Q)> = p.terms().collect();
        terms.sort_by_key(|(e, _)| (e[2] + e[3], e.to_vec()));
        let mut sum = TokenStream::new();
        for (n, (e, c)) in terms.iter().enumerate() {
            for (u, k) in used.iter_mut().zip(e.iter()) {
                *u |= *k > 0;
            }
            make(e, &mut made, &mut steps);
            let v = to_f64(c);
            let (neg, a) = (v < 0.0, v.abs());
            let body = if a == 1.0 {
                let m = monomial_name(e);
                quote!(#m)
            } else {
                flops += 1;
                let (l, m) = (Literal::f64_unsuffixed(a), monomial_name(e));
                quote!(#l * #m)
            };
            sum.extend(match (n == 0, neg) {
                (true, false) => body,
                (true, true) => quote!(-#body),
                (false, false) => quote!(+ #body),
                (false, true) => quote!(- #body),
            });
        }
        flops += terms.len().saturating_sub(1) + 1;
        sums.push(if terms.len() == 1 && to_f64(terms[0].1) == 1.0 {
            quote!(#dy * #sum)
        } else {
            quote!(#dy * (#sum))
        });
    }
    let mut body = quote!(let dy = p[1][1] - p[0][1];);
    flops += 1;
    let setup = [
        quote!(let xm = 0.5 * (p[0][0] + p[1][0]);),
        quote!(let ym = 0.5 * (p[0][1] + p[1][1]);),
        quote!(let hx = 0.5 * (p[1][0] - p[0][0]);),
        quote!(let hy = 0.5 * dy;),
    ];
    for (k, s) in setup.into_iter().enumerate() {
        if used[k] {
            body.extend(s);
            flops += if k == 3 { 1 } else { 2 };
        }
    }
    for (e, pred, k) in &steps {
        let (id, var) = (monomial_name(e), format_ident!("{}", LINE_VARS[*k]));
        let pred = monomial_name(pred);
        body.extend(quote!(let #id = #pred * #var;));
        flops += 1;
    }
    body.extend(quote!([#(#sums),*]));
    (body, flops)
}

/// Evaluates `M_ab` of the line `p0 → p1` exactly through [`line_moment`] (for tests).
pub fn line_moment_exact(a: u32, b: u32, p0: [Q; 2], p1: [Q; 2]) -> Q {
    let half = q(1, 2);
    let at = [
        (&p0[0] + &p1[0]) * &half,
        (&p0[1] + &p1[1]) * &half,
        (&p1[0] - &p0[0]) * &half,
        (&p1[1] - &p0[1]) * &half,
    ];
    (&p1[1] - &p0[1]) * line_moment(a, b).eval(&at)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `∫ x dy` over the Bézier with control points `(xs, ys)` by the bilinear closed form
    /// `Σ_j Δy_j Σ_i V_ij x_i` ([`x_dy_bilinear`]), in rationals.
    fn bilinear_x_dy(xs: &[Q], ys: &[Q]) -> Q {
        let mut sum = qi(0);
        for (j, row) in x_dy_bilinear(xs.len() - 1).iter().enumerate() {
            let dy = &ys[j + 1] - &ys[j];
            for (i, c) in row.iter().enumerate() {
                sum += &dy * c * &xs[i];
            }
        }
        sum
    }

    /// `∫ x^a y^b dy` along the line by exact integration in `t`: the polynomial
    /// `x(t)^a y(t)^b y'(t)` integrated over `[0, 1]` term by term.
    fn direct(a: u32, b: u32, p0: [Q; 2], p1: [Q; 2]) -> Q {
        let t = Poly::var(1, 0);
        let lerp = |u: &Q, v: &Q| &Poly::constant(1, u.clone()) + &t.scale(&(v - u));
        let (x, y) = (lerp(&p0[0], &p1[0]), lerp(&p0[1], &p1[1]));
        let f = (&x.pow(a) * &y.pow(b))
            .scale(&(&p1[1] - &p0[1]))
            .integrate(0);
        f.eval(&[qi(1)]) - f.eval(&[qi(0)])
    }

    /// The antiderivative's value at `s = 1` against the bilinear closed form of `∫ x dy`
    /// (a different derivation: Bernstein products, [`x_dy_bilinear`]), and at `s = ½` against
    /// the same closed form on the curve's first half (de Casteljau, exact), for a quadratic and
    /// a cubic with rational control points.
    #[test]
    fn x_dy_antiderivative_is_the_exact_integral() {
        // Power (Taylor at s = 0) coefficients of a Bézier's coordinate.
        fn taylor(p: &[Q]) -> Vec<Q> {
            let n = p.len() - 1;
            let mut d = p.to_vec();
            let mut out = Vec::new();
            for j in 0..=n {
                out.push(&d[0] * binomial(n as u32, j as u32));
                for i in 0..n - j {
                    d[i] = &d[i + 1] - &d[i];
                }
            }
            out
        }
        // The left half by de Casteljau at ½.
        fn half(p: &[Q]) -> Vec<Q> {
            let mut row = p.to_vec();
            let mut left = vec![row[0].clone()];
            while row.len() > 1 {
                row = row.windows(2).map(|w| (&w[0] + &w[1]) / qi(2)).collect();
                left.push(row[0].clone());
            }
            left
        }
        let curves: [(Vec<Q>, Vec<Q>); 3] = [
            (
                vec![q(1, 3), q(7, 2), q(-5, 4)],
                vec![q(2, 1), q(-1, 7), q(9, 5)],
            ),
            (
                vec![q(-3, 2), q(11, 3), q(1, 9), q(5, 1)],
                vec![q(4, 3), q(-2, 1), q(13, 6), q(-7, 8)],
            ),
            (
                vec![q(0, 1), q(1, 1), q(1, 1), q(0, 1)],
                vec![q(0, 1), q(0, 1), q(1, 1), q(1, 1)],
            ),
        ];
        for (px, py) in curves {
            let n = px.len() - 1;
            let (a, b) = (taylor(&px), taylor(&py));
            let g = |s: &Q| {
                let mut v = qi(0);
                for (m, terms) in x_dy_antiderivative(n).iter().enumerate() {
                    let mut c = qi(0);
                    for (i, j, w) in terms {
                        c += w * &a[*i] * &b[*j];
                    }
                    let mut pow = qi(1);
                    for _ in 0..m + 2 {
                        pow *= s;
                    }
                    v += c * pow;
                }
                v
            };
            let whole = bilinear_x_dy(&px, &py) - &px[0] * (&py[n] - &py[0]);
            assert_eq!(g(&qi(1)), whole, "degree {n}, s = 1");
            let (hx, hy) = (half(&px), half(&py));
            let left = bilinear_x_dy(&hx, &hy) - &px[0] * (&hy[n] - &hy[0]);
            assert_eq!(g(&q(1, 2)), left, "degree {n}, s = 1/2");
        }
    }

    #[test]
    fn line_moments_equal_the_direct_integral_exactly() {
        let pts = [
            ([q(1, 3), q(-2, 7)], [q(5, 4), q(3, 5)]),
            ([q(0, 1), q(1, 1)], [q(1, 1), q(0, 1)]),
            ([q(-7, 2), q(9, 8)], [q(2, 9), q(-11, 3)]),
        ];
        for (p0, p1) in pts {
            for a in 0..=6 {
                for b in 0..=6 {
                    assert_eq!(
                        line_moment_exact(a, b, p0.clone(), p1.clone()),
                        direct(a, b, p0.clone(), p1.clone()),
                        "M_{a}{b}"
                    );
                }
            }
        }
    }

    #[test]
    fn propagation_is_the_difference_of_the_end_values() {
        // H = 3/5 y − 2 y² + 7/3 y⁵ + y⁶ at y0 = −2/7, y1 = 4/3.
        let h = Poly::from_coeffs(
            1,
            0,
            &[qi(0), q(3, 5), qi(-2), qi(0), qi(0), q(7, 3), qi(1)],
        );
        let (y0, y1) = (q(-2, 7), q(4, 3));
        let half = q(1, 2);
        let (m, hy) = ((&y0 + &y1) * &half, (&y1 - &y0) * &half);
        let got = (&y1 - &y0) * propagation(&h).eval(&[m, &hy * &hy]);
        let want = h.eval(std::slice::from_ref(&y1)) - h.eval(std::slice::from_ref(&y0));
        assert_eq!(got, want);
        assert!(propagation(&Poly::zero(1)).is_zero());
    }

    /// The bilinear form is the binomial closed form, and integrates `x dy` exactly: checked
    /// in rationals against `∫ x(t) y′(t) dt` expanded symbolically for a cubic and a quintic
    /// with rational control points.
    #[test]
    fn x_dy_bilinear_is_the_exact_integral() {
        for n in 1..=7usize {
            let v = x_dy_bilinear(n);
            for (j, row) in v.iter().enumerate() {
                for (i, c) in row.iter().enumerate() {
                    let (i, j, n) = (i as u32, j as u32, n as u32);
                    let want =
                        binomial(n, i) * binomial(n - 1, j) / (qi(2) * binomial(2 * n - 1, i + j));
                    assert_eq!(c, &want, "n = {n}, V[{j}][{i}]");
                }
            }
        }
        for (n, xs, ys) in [
            (
                3,
                vec![q(1, 3), qi(-2), q(7, 5), qi(4)],
                vec![qi(0), q(5, 2), q(-1, 7), qi(3)],
            ),
            (
                5,
                vec![qi(1), q(-3, 4), qi(2), q(9, 7), qi(0), q(-5, 3)],
                vec![q(2, 9), qi(1), qi(-4), q(1, 2), q(8, 3), qi(7)],
            ),
        ] {
            // x(t), y(t) as polynomials in t from their Bernstein forms.
            let t = Poly::var(1, 0);
            let bez = |c: &[Q]| {
                let mut p = Poly::zero(1);
                for (k, c) in c.iter().enumerate() {
                    let k = k as u32;
                    let b = &t.pow(k) * &(&Poly::one(1) - &t).pow(n - k);
                    p = &p + &b.scale(&(binomial(n, k) * c));
                }
                p
            };
            let want = (&bez(&xs) * &bez(&ys).diff(0)).integrate(0).eval(&[qi(1)]);
            assert_eq!(bilinear_x_dy(&xs, &ys), want, "degree {n}");
        }
        // The folded form is the plain one, exactly, for every degree: both evaluated in
        // rationals at rational control points.
        for n in 1..=7usize {
            let xs: Vec<Q> = (0..=n)
                .map(|i| q(2 * (i * i) as i64 - 5, 3 + i as i64))
                .collect();
            let ys: Vec<Q> = (0..=n)
                .map(|i| q(7 - 3 * i as i64, 2 + (i % 3) as i64))
                .collect();
            let sum = |it: &mut dyn Iterator<Item = Q>| it.fold(qi(0), |a, b| a + b);
            let v = x_dy_bilinear(n);
            let dy: Vec<Q> = (0..n).map(|j| &ys[j + 1] - &ys[j]).collect();
            let plain =
                sum(&mut (0..n).map(|j| &dy[j] * &sum(&mut (0..=n).map(|i| &v[j][i] * &xs[i]))));
            let f = x_dy_folded(n);
            let folds = n.div_ceil(2);
            let (s, d): (Vec<Q>, Vec<Q>) = (0..folds)
                .map(|k| (&xs[k] + &xs[n - k], &xs[k] - &xs[n - k]))
                .unzip();
            let mut folded = qi(0);
            for (j, (plus, minus)) in f.pairs.iter().enumerate() {
                let mut pp = sum(&mut (0..folds).map(|k| &plus[k] * &s[k]));
                if n.is_multiple_of(2) {
                    pp += &plus[folds] * &xs[n / 2];
                }
                let pm = sum(&mut (0..folds).map(|k| &minus[k] * &d[k]));
                let (a, b) = (&dy[j], &dy[n - 1 - j]);
                folded += (a + b) * pp + (a - b) * pm;
            }
            if let Some(mid) = &f.middle {
                folded += &dy[n / 2] * sum(&mut (0..folds).map(|k| &mid[k] * &s[k]));
            }
            assert_eq!(folded, plain, "degree {n}");
        }
        // The statements and counts: the cubic's plain (29 operations; folded 23), degree 4's
        // folded (35 against 47).
        assert_eq!(x_dy_folded_bezier(3).1, 23);
        let (body, flops) = x_dy_bezier(3);
        assert_eq!(flops, 29);
        let src = body.to_string();
        assert_eq!(src.matches("p [1] [1] - p [0] [1]").count(), 1, "{src}");
        assert_eq!(x_dy_plain_bezier(4).1, 47);
        let (body, flops) = x_dy_bezier(4);
        assert_eq!(flops, 35);
        let src = body.to_string();
        assert_eq!(src.matches("dy [0] + dy [3]").count(), 1, "{src}");
    }

    #[test]
    fn the_tent_line_kernel_is_small() {
        // The tent's constant-colour moments: x y^0, x y^1, x² y^0, x² y^1.
        let (body, flops) = line_moments(&[(1, 0), (1, 1), (2, 0), (2, 1)]);
        assert!(flops < 34, "{flops} flops, the 2-point rule's 34");
        let src = body.to_string();
        assert!(src.contains("let hx_hy = hx * hy"), "{src}");
        // The box: Δy times the midpoint's x, as the midpoint rule.
        let (body, flops) = line_moments(&[(1, 0)]);
        assert_eq!(flops, 4);
        assert!(body.to_string().ends_with("[dy * xm]"), "{body}");
    }
}
