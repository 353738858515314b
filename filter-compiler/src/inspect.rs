//! Generated-kernel inspection: formatted source, operation counts, exact coefficients as JSON.

use crate::codegen::{
    CurveKind, bezier_in_closed_form, bezier_rule_flops, generate_for_curve, line_in_closed_form,
    pretty,
};
use crate::derive::{Plan, Variant, plan};
use crate::filter::{Filter, integral_piece};
use crate::midpoint::{line_moments, propagation_statements, x_dy_bezier};
use crate::quadrature::{CONIC_Q_MAX, conic_area_terms, conic_series_terms};
use num_traits::Zero;
use serde_json::{Value, json};

/// Operation counts of the kernels of one curve kind and variant.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct KernelStats {
    /// `solid` or `linear`.
    pub variant: &'static str,
    /// Quadrature nodes of the moment rule (Béziers; 0 for lines in closed form, see
    /// [`crate::midpoint`]), or the most terms of the moments' series in `q` (conics, for `|q|`
    /// up to the split bound).
    pub nodes: usize,
    /// Moments per segment.
    pub moments: usize,
    /// Floating-point operations to compute the moments of one segment (excluding conic
    /// subdivision).
    pub moment_flops: usize,
    /// Floating-point operations to combine moments into every piece's contribution.
    pub combine_flops: usize,
    /// Floating-point operations for the propagated contributions.
    pub propagate_flops: usize,
}

fn stage_flops(stage: &[Vec<(usize, crate::poly::Q)>]) -> usize {
    stage
        .iter()
        .map(|c| {
            let t = c.iter().filter(|(_, w)| !w.is_zero()).count();
            // One multiply per term whose weight is not ±1, and t − 1 additions.
            let muls = c
                .iter()
                .filter(|(_, w)| {
                    let v = crate::poly::to_f64(w).abs();
                    v != 0.0 && v != 1.0
                })
                .count();
            muls + t.saturating_sub(1)
        })
        .sum()
}

/// Counts the operations of a plan's kernels for a curve kind.
pub fn stats(plan: &Plan, curve: CurveKind) -> KernelStats {
    let m = &plan.in_cell.moments;
    let amax = m.iter().map(|p| p.0).max().unwrap_or(0) as usize;
    let bmax = m.iter().map(|p| p.1).max().unwrap_or(0) as usize;
    let (nodes, moment_flops) = match curve {
        CurveKind::Bezier(1) if line_in_closed_form(m) => (0, line_moments(m).1),
        CurveKind::Bezier(n) if bezier_in_closed_form(n, m) => (0, x_dy_bezier(n).1),
        CurveKind::Bezier(n) => bezier_rule_flops(n, m),
        CurveKind::Conic if m[..] == [(1, 0)] => {
            // See `codegen::area_form`: q (3), a multiply-add per term, g (4), the chord and
            // the triangle (11), the sum (3).
            let terms = conic_area_terms(CONIC_Q_MAX).next_multiple_of(2);
            (terms, 21 + 2 * terms)
        }
        CurveKind::Conic => {
            // See `codegen::conic_moments_fn`: q, the numerators A, B and G (25), the powers
            // of A and B·G (a quadratic factor each: 6 per coefficient), one multiply-add per
            // term of each series, and each moment's sum of products.
            let terms = conic_series_terms(m, CONIC_Q_MAX);
            let (amax, bmax) = (amax as u32, bmax as u32);
            let series: usize = crate::codegen::series_pairs(m).len();
            let powers: u32 = (2..=amax).map(|e| 6 * (2 * e - 1)).sum::<u32>()
                + (1..=bmax).map(|e| 6 * (2 * e + 1)).sum::<u32>();
            let sums: u32 = m
                .iter()
                .map(|&(a, b)| {
                    (0..a + b + 2)
                        .map(|i| {
                            let prods = (0..=2 * a)
                                .filter(|&j| j <= 2 * i && 2 * i - j <= 2 * b + 2)
                                .count() as u32;
                            2 * prods + 1
                        })
                        .sum::<u32>()
                })
                .sum();
            (
                terms,
                25 + powers as usize + 2 * terms * series + sums as usize,
            )
        }
    };
    let propagate_flops =
        propagation_statements(&plan.propagated.polys).1 + stage_flops(&plan.propagated.stage2);
    KernelStats {
        variant: plan.variant.name(),
        nodes,
        moments: m.len(),
        moment_flops,
        combine_flops: stage_flops(&plan.in_cell.stage1) + stage_flops(&plan.in_cell.stage2),
        propagate_flops,
    }
}

/// The formatted generated source of a filter's kernels for one curve kind, every variant.
pub fn kernel_source(filter: &Filter, curve: CurveKind) -> String {
    pretty(&generate_for_curve(filter, curve))
}

/// Statistics of every variant.
pub fn kernel_stats(filter: &Filter, curve: CurveKind) -> Vec<KernelStats> {
    Variant::ALL
        .into_iter()
        .map(|v| stats(&plan(filter, v), curve))
        .collect()
}

/// The exact piece coefficients as JSON, rationals as strings:
/// `{"name", "kind", "alignment", "offset", "radius", "pieces": [{"i", "j", "integral",
/// "terms": [{"x": a, "y": b, "c": "p/q"}]}], "fit"}`. Coordinates are each cell's local
/// `(x, y) ∈ [0,1]²`.
pub fn pieces_json(filter: &Filter) -> Value {
    let pieces: Vec<Value> = filter
        .pieces
        .iter()
        .map(|p| {
            let terms: Vec<Value> = p
                .poly
                .terms()
                .map(|(e, c)| json!({"x": e[0], "y": e[1], "c": c.to_string()}))
                .collect();
            json!({
                "i": p.i,
                "j": p.j,
                "poly": p.poly.display(&["x", "y"]).to_string(),
                "integral": integral_piece(&p.poly).to_string(),
                "terms": terms,
            })
        })
        .collect();
    json!({
        "name": filter.name,
        "description": filter.description,
        "kind": filter.kind(),
        "alignment": match filter.alignment {
            crate::filter::Alignment::Edge => "edge",
            crate::filter::Alignment::Centre => "centre",
        },
        "offset": filter.alignment.offset().to_string(),
        "radius": filter.radius().to_string(),
        "degree": filter.degree(),
        "total_degree": filter.total_degree(),
        "integral": filter.integral().to_string(),
        "fit": filter.fit.as_ref().map(|f| json!({"target": f.target, "max_error": f.max_error})),
        "pieces": pieces,
    })
}
