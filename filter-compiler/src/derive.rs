//! The derivation: from filter pieces to the linear maps that the kernels evaluate.
//!
//! For a piece `h = h^(i,j)` on its cell `[0,1)²` and a colour `c(x,y) = C0 + C1 x + C2 y`
//! (in the cell's local coordinates, the runtime folding the cell origin into `C0`), the
//! paper's Eq. 2 with `α = 0` needs `F_x = ∫_{-∞}^x c h du`, which splits into three parts:
//!
//! * `F0(x, y) = ∫_0^x h(u, y) du` (constant colour, Eq. 2),
//! * `F1(x, y) = ∫_0^x u h(u, y) du` (the `C1 x` term of a linear colour),
//! * `F2(x, y) = y F0(x, y)` (the `C2 y` term),
//!
//! and, for a quadratic colour `c = Σ_{a+b≤2} C_ab x^a y^b` (a linear colour times a linear
//! alpha: the premultiplied colour of a gradient whose alpha varies, `scene-format.md`), three
//! more: `F3 = ∫_0^x u² h du`, `F4 = y F1`, `F5 = y² F0` (Eq. 5 carried one degree further).
//!
//! **In-cell contribution** of a segment `p(t)` lying in the cell (Eq. 4): `∫ F_k(p(t)) p_y'(t)
//! dt`. Every `F_k` is a polynomial `Σ c_ab x^a y^b` with `a ≥ 1`, so the contribution is the
//! linear combination `Σ c_ab M_ab` of the segment's *moments* `M_ab = ∫ x^a y^b dy`. All pieces
//! of a filter share the same moments, so a kernel computes the moments of a segment once
//! and combines them per piece.
//!
//! **Propagated contribution** to the cells on the segment's left (Fig. 4): there `x > 1`, where
//! `F_k(x, y) = F_k(1, y) =: G_k(y)` does not depend on `x`, so the contribution is
//! `H_k(y_end) − H_k(y_start)` with `H_k = ∫_0^y G_k`: it depends only on the end points' `y`,
//! as the paper notes ("treating the curve as a line segment … with x-coordinates equal to one").
//! For a linear colour the runtime accumulates `G0`'s term with the weight `C1` once per pixel
//! stepped (Eq. 5, the linear accumulator) and the others as constants.
//!
//! ## Why moments, and why Gauss–Legendre
//! Expanding `∫ F(p(t)) p_y'(t) dt` symbolically in the control points gives, for a cubic and a
//! bicubic piece, polynomials of degree 10 in 8 variables: tens of thousands of monomials per
//! piece, which would blow up compile time and round badly. Instead the moments are computed
//! by the Gauss–Legendre rule with `⌈n(a+b+1)/2⌉` points, which is an *exact identity* for these
//! polynomial integrands (see [`crate::quadrature`]): a few flops per node and moment, with the
//! Bernstein basis at the nodes folded into constants. Only the combination coefficients
//! `c_ab` — exact rationals derived here — depend on the filter. For line segments and small
//! moment sets (box, tent) the moments' closed form about the segment's midpoint costs fewer
//! operations still, and the code generator takes it instead (see [`crate::midpoint`]); the
//! propagated differences `H(y1) − H(y0)` of low degree likewise.
//!
//! For separable filters (`h = k(x)k(y)`) the combination is factored: `F0 = K_i(x) k_j(y)`,
//! so per piece row `j` the row sums `R_j[a] = Σ_b k_j[b] M_ab` are formed once, and each piece
//! is then `Σ_a K_i[a] R_j[a]`: `O(rows·a·b + pieces·a)` instead of `O(pieces·a·b)`.
//!
//! Both maps are expressed as two linear stages ([`Stage`]): stage 1 builds intermediates from
//! the moments, stage 2 the outputs from the intermediates (identity where nothing factors).

use crate::filter::{Filter, Structure};
use crate::poly::{Poly, Q, qi};
use num_traits::Zero;
use std::collections::BTreeMap;

/// Constant colour (coverage, one output per piece), linear colour (three per piece) or
/// quadratic colour (six per piece).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// `∫ F0 dy` per piece.
    Solid,
    /// `[∫ F0 dy, ∫ F1 dy, ∫ F2 dy]` per piece.
    Linear,
    /// `[∫ F0 dy, …, ∫ F5 dy]` per piece: the weights `1, x, y, x², xy, y²`.
    Quadratic,
}

impl Variant {
    /// Every variant, in the order kernels are generated.
    pub const ALL: [Variant; 3] = [Variant::Solid, Variant::Linear, Variant::Quadratic];
}

impl Variant {
    /// Outputs per piece.
    pub fn outputs(self) -> usize {
        match self {
            Variant::Solid => 1,
            Variant::Linear => 3,
            Variant::Quadratic => 6,
        }
    }

    /// Lower-case name used in generated identifiers.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Solid => "solid",
            Variant::Linear => "linear",
            Variant::Quadratic => "quadratic",
        }
    }
}

/// A sparse linear combination: `Σ coeff · input[index]`.
pub type Combination = Vec<(usize, Q)>;

/// A linear stage: each entry is one value as a combination of the previous stage's values.
pub type Stage = Vec<Combination>;

/// The in-cell map of one variant: moments → intermediates → outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct InCell {
    /// The moments `(a, b)`, `M_ab = ∫ x^a y^b dy`, in the order the kernels store them.
    pub moments: Vec<(u32, u32)>,
    /// Intermediates from moments.
    pub stage1: Stage,
    /// Outputs (piece-major, [`Variant::outputs`] per piece) from intermediates.
    pub stage2: Stage,
}

/// The propagated map of one variant: `H(y1) − H(y0)` of a few polynomials, then combined.
#[derive(Clone, Debug, PartialEq)]
pub struct Propagated {
    /// Univariate polynomials `H(y)` (one variable) with `H(0) = 0`.
    pub polys: Vec<Poly>,
    /// Outputs (piece-major) from the differences `H(y1) − H(y0)`.
    pub stage2: Stage,
}

/// Everything the code generator and the interpreter need for one filter and variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The variant.
    pub variant: Variant,
    /// Number of pieces.
    pub pieces: usize,
    /// In-cell contributions.
    pub in_cell: InCell,
    /// Propagated contributions.
    pub propagated: Propagated,
}

/// The six antiderivatives `[F0, …, F5]` of a piece (two variables): Eq. 2, Eq. 5 and its
/// quadratic extension (weights `1, x, y, x², xy, y²`).
pub fn antiderivatives(h: &Poly) -> [Poly; 6] {
    let x = Poly::var(2, 0);
    let y = Poly::var(2, 1);
    let f0 = h.integrate(0);
    let f1 = (&x * h).integrate(0);
    let f2 = &y * &f0;
    let f3 = (&(&x * &x) * h).integrate(0);
    let f4 = &y * &f1;
    let f5 = &y * &f2;
    [f0, f1, f2, f3, f4, f5]
}

/// `H(y) = ∫_0^y F(1, v) dv` as a univariate polynomial (one variable).
pub fn propagated_poly(f: &Poly) -> Poly {
    let g = f.eval_var(0, &qi(1));
    let h = g.integrate(1);
    // Drop the x variable: h depends on y only.
    let mut out = Poly::zero(1);
    for (e, c) in h.terms() {
        out.add_term(vec![e[1]], c.clone());
    }
    out
}

/// Derives the plan of a filter for a variant.
pub fn plan(filter: &Filter, variant: Variant) -> Plan {
    match &filter.structure {
        Structure::Separable { kernel } => plan_separable(filter, kernel, variant),
        _ => plan_general(filter, variant),
    }
}

fn parts(variant: Variant) -> &'static [usize] {
    match variant {
        Variant::Solid => &[0],
        Variant::Linear => &[0, 1, 2],
        Variant::Quadratic => &[0, 1, 2, 3, 4, 5],
    }
}

fn identity(n: usize) -> Stage {
    (0..n)
        .map(|k| vec![(k, Q::from_integer(1.into()))])
        .collect()
}

/// Generic plan: every output is a combination of moments; stage 2 is the identity.
fn plan_general(filter: &Filter, variant: Variant) -> Plan {
    let mut index: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    let mut combos = Vec::new();
    let mut props = Vec::new();
    // First collect all monomials so that moment order is canonical.
    let fs: Vec<[Poly; 6]> = filter
        .pieces
        .iter()
        .map(|p| antiderivatives(&p.poly))
        .collect();
    for f in &fs {
        for &k in parts(variant) {
            for (e, _) in f[k].terms() {
                index.entry((e[0], e[1])).or_insert(0);
            }
        }
    }
    for (n, v) in index.values_mut().enumerate() {
        *v = n;
    }
    for f in &fs {
        for &k in parts(variant) {
            combos.push(
                f[k].terms()
                    .map(|(e, c)| (index[&(e[0], e[1])], c.clone()))
                    .collect::<Combination>(),
            );
            props.push(propagated_poly(&f[k]));
        }
    }
    let outputs = combos.len();
    Plan {
        variant,
        pieces: filter.pieces.len(),
        in_cell: InCell {
            moments: index.keys().copied().collect(),
            stage1: combos,
            stage2: identity(outputs),
        },
        propagated: Propagated {
            polys: props,
            stage2: identity(outputs),
        },
    }
}

/// Separable plan: row sums over `b` in stage 1, column combinations over `a` in stage 2.
fn plan_separable(filter: &Filter, kernel: &[(i64, Poly)], variant: Variant) -> Plan {
    let x = Poly::var(1, 0);
    let coeffs = |p: Poly| p.univariate_coeffs(0).expect("univariate");
    // Column factors (in x): K_i = ∫_0^x k_i, K1_i = ∫_0^x u k_i(u) du, K2_i = ∫_0^x u² k_i du.
    let cols: Vec<(i64, [Vec<Q>; 3])> = kernel
        .iter()
        .map(|(i, k)| {
            let k1 = &x * k;
            let k2 = &x * &k1;
            (
                *i,
                [
                    coeffs(k.integrate(0)),
                    coeffs(k1.integrate(0)),
                    coeffs(k2.integrate(0)),
                ],
            )
        })
        .collect();
    // Row factors (in y): k_j, y·k_j, y²·k_j.
    let rows: Vec<(i64, [Vec<Q>; 3])> = kernel
        .iter()
        .map(|(j, k)| {
            let r1 = &x * k;
            let r2 = &x * &r1;
            (*j, [coeffs(k.clone()), coeffs(r1), coeffs(r2)])
        })
        .collect();
    // Which (column factor, row factor) pairs each part needs: F0 = K·k, F1 = K1·k,
    // F2 = K·(y k), F3 = K2·k, F4 = K1·(y k), F5 = K·(y² k).
    let pairs: &[(usize, usize)] = match variant {
        Variant::Solid => &[(0, 0)],
        Variant::Linear => &[(0, 0), (1, 0), (0, 1)],
        Variant::Quadratic => &[(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)],
    };
    let mut moments: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    for &(cf, rf) in pairs {
        for (_, c) in &cols {
            for (_, r) in &rows {
                for (a, ca) in c[cf].iter().enumerate() {
                    for (b, rb) in r[rf].iter().enumerate() {
                        if !ca.is_zero() && !rb.is_zero() {
                            moments.entry((a as u32, b as u32)).or_insert(0);
                        }
                    }
                }
            }
        }
    }
    for (n, v) in moments.values_mut().enumerate() {
        *v = n;
    }
    // Stage 1: R[(j, rf)][a] = Σ_b r_j[rf][b] M_ab, for the a's that some column needs.
    let mut stage1: Stage = Vec::new();
    let mut row_index: BTreeMap<(usize, usize, u32), usize> = BTreeMap::new();
    for (jn, (_, r)) in rows.iter().enumerate() {
        for (rf, row) in r.iter().enumerate() {
            if !pairs.iter().any(|p| p.1 == rf) {
                continue;
            }
            let amax = pairs
                .iter()
                .filter(|p| p.1 == rf)
                .flat_map(|&(cf, _)| cols.iter().map(move |(_, c)| c[cf].len()))
                .max()
                .unwrap_or(0);
            for a in 0..amax as u32 {
                let combo: Combination = row
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| !c.is_zero())
                    .filter_map(|(b, c)| moments.get(&(a, b as u32)).map(|&m| (m, c.clone())))
                    .collect();
                if !combo.is_empty() {
                    row_index.insert((jn, rf, a), stage1.len());
                    stage1.push(combo);
                }
            }
        }
    }
    // Stage 2: outputs per piece (j-major, then i), per part.
    let mut stage2: Stage = Vec::new();
    let mut prop_polys: Vec<Poly> = Vec::new();
    let mut prop_index: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut prop_stage2: Stage = Vec::new();
    for (jn, (_, r)) in rows.iter().enumerate() {
        for (_, c) in &cols {
            for &(cf, rf) in pairs {
                stage2.push(
                    c[cf]
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| !v.is_zero())
                        .filter_map(|(a, v)| {
                            row_index.get(&(jn, rf, a as u32)).map(|&s| (s, v.clone()))
                        })
                        .collect(),
                );
                // Propagated: F(1, y) = K(1)·row(y), so H = K(1)·∫_0^y row.
                let k_at_1: Q = c[cf].iter().fold(Q::zero(), |s, v| s + v);
                let p = *prop_index.entry((jn, rf)).or_insert_with(|| {
                    let row = Poly::from_coeffs(1, 0, &r[rf]);
                    prop_polys.push(row.integrate(0));
                    prop_polys.len() - 1
                });
                prop_stage2.push(if k_at_1.is_zero() {
                    vec![]
                } else {
                    vec![(p, k_at_1)]
                });
            }
        }
    }
    Plan {
        variant,
        pieces: filter.pieces.len(),
        in_cell: InCell {
            moments: moments.keys().copied().collect(),
            stage1,
            stage2,
        },
        propagated: Propagated {
            polys: prop_polys,
            stage2: prop_stage2,
        },
    }
}

impl Plan {
    /// Evaluates the in-cell map from moments, exactly (for tests and the interpreter).
    pub fn combine_exact(&self, moments: &[Q]) -> Vec<Q> {
        let s1: Vec<Q> = self
            .in_cell
            .stage1
            .iter()
            .map(|c| dot(c, moments))
            .collect();
        self.in_cell.stage2.iter().map(|c| dot(c, &s1)).collect()
    }

    /// Evaluates the propagated map exactly.
    pub fn propagate_exact(&self, y0: &Q, y1: &Q) -> Vec<Q> {
        let d: Vec<Q> = self
            .propagated
            .polys
            .iter()
            .map(|p| p.eval(std::slice::from_ref(y1)) - p.eval(std::slice::from_ref(y0)))
            .collect();
        self.propagated.stage2.iter().map(|c| dot(c, &d)).collect()
    }
}

fn dot(c: &Combination, v: &[Q]) -> Q {
    c.iter().fold(Q::zero(), |s, (k, w)| s + w * &v[*k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::q;
    use crate::spec::Library;

    fn lib() -> Library {
        Library::parse(
            r#"
[filters.box]
separable = { pieces = [ { from = -0.5, to = 0.5, poly = "1" } ] }
[filters.mitchell]
separable = { family = "mitchell-netravali" }
[filters.pyramid]
cells = [ { x = [-1, 0], y = [-1, 0], poly = "(1 + x)*(1 + y)" },
          { x = [0, 1], y = [-1, 0], poly = "(1 - x)*(1 + y)" },
          { x = [-1, 0], y = [0, 1], poly = "(1 + x)*(1 - y)" },
          { x = [0, 1], y = [0, 1], poly = "(1 - x)*(1 - y)" } ]
[filters.tent]
separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" }, { from = 0, to = 1, poly = "1 - x" } ] }
"#,
        )
        .unwrap()
    }

    #[test]
    fn box_plan_is_the_trapezoid_rule() {
        let f = lib().build("box").unwrap();
        let p = plan(&f, Variant::Solid);
        assert_eq!(p.in_cell.moments, [(1, 0)]);
        // ∫ x dy, and the propagated part is y1 − y0.
        assert_eq!(p.combine_exact(&[q(3, 7)]), [q(3, 7)]);
        assert_eq!(p.propagate_exact(&q(1, 4), &q(3, 4)), [q(1, 2)]);
        let l = plan(&f, Variant::Linear);
        // F1 = x²/2, F2 = x y.
        assert_eq!(l.in_cell.moments, [(1, 0), (1, 1), (2, 0)]);
        let out = l.combine_exact(&[qi(1), qi(2), qi(3)]);
        assert_eq!(out, [qi(1), q(3, 2), qi(2)]);
        // Propagated: G0 = 1, G1 = 1/2, G2 = y → H = y, y/2, y²/2.
        assert_eq!(l.propagate_exact(&qi(0), &qi(1)), [qi(1), q(1, 2), q(1, 2)]);
    }

    #[test]
    fn separable_factoring_equals_the_general_plan() {
        // The same tent as separable pieces and as general cells: identical outputs for any
        // moments.
        let l = lib();
        let sep = l.build("tent").unwrap();
        let gen_ = l.build("pyramid").unwrap();
        for v in Variant::ALL {
            let ps = plan(&sep, v);
            let pg = plan(&gen_, v);
            assert_eq!(ps.in_cell.moments, pg.in_cell.moments);
            let m: Vec<Q> = (0..ps.in_cell.moments.len())
                .map(|k| q(k as i64 * 7 + 3, 11))
                .collect();
            assert_eq!(ps.combine_exact(&m), pg.combine_exact(&m));
            assert_eq!(
                ps.propagate_exact(&q(1, 3), &q(5, 6)),
                pg.propagate_exact(&q(1, 3), &q(5, 6))
            );
        }
        let m = plan(&l.build("mitchell").unwrap(), Variant::Linear);
        // Mitchell: x powers 1..=5, y powers 0..=4.
        assert_eq!(m.in_cell.moments.len(), 5 * 5 - 1);
    }
}
