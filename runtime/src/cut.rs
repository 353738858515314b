//! Cutting curves to the grid of the filter pieces (the paper's `p^(λx,λy)(t)`, §2.1).
//!
//! A filter's cells lie on the lines `offset + k` (`offset` 0 or ½). A segment is split at every
//! parameter where it crosses such a line, found robustly on the Bernstein coefficients of
//! `coordinate − line` (for conics, of the numerator `X − c·D`): subdivision discards intervals
//! whose coefficients share a sign, and a bracketed bisection refines each isolated sign
//! change. Tangencies (no sign change) need no cut; curves lying on a line produce none. The
//! point at each cut is evaluated once and snapped to the line, and both neighbouring pieces
//! end exactly there, so that propagated terms telescope exactly.

use crate::curve::{Point, Segment, de_casteljau};

/// A piece of a segment inside one cell, in that cell's local coordinates (`[0,1]²`).
#[derive(Clone, Debug, PartialEq)]
pub struct CutPiece {
    /// Cell index: the cell spans `[offset + cx, offset + cx + 1) × [offset + cy, offset + cy + 1)`.
    pub cell: (i64, i64),
    /// The piece, translated to the cell's local coordinates.
    pub segment: Segment,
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
            // Exactly one root (Descartes' rule of signs in the Bernstein basis): bisect.
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            let f = |t: f64| bernstein_eval(c, t);
            let flo = a;
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let fm = f(mid);
                if fm == 0.0 {
                    lo = mid;
                    hi = mid;
                    break;
                }
                if (fm < 0.0) == (flo < 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(t0 + (t1 - t0) * 0.5 * (lo + hi));
            return;
        }
        if depth >= 40 || t1 - t0 < 1e-14 {
            // A cluster of roots (tangency or multiple root): a sign change overall matters only.
            if (a < 0.0) != (b < 0.0) && a != 0.0 && b != 0.0 {
                out.push(0.5 * (t0 + t1));
            }
            return;
        }
        let pts: Vec<Point> = c.iter().map(|&v| [v, 0.0]).collect();
        let (l, r) = de_casteljau(&pts, 0.5);
        let l: Vec<f64> = l.iter().map(|p| p[0]).collect();
        let r: Vec<f64> = r.iter().map(|p| p[0]).collect();
        let mid = 0.5 * (t0 + t1);
        rec(&l, t0, mid, depth + 1, out);
        // A root exactly at the midpoint is a crossing if the signs around it differ.
        if l[l.len() - 1] == 0.0 && (l[0] < 0.0) != (r[r.len() - 1] < 0.0) {
            out.push(mid);
        }
        rec(&r, mid, t1, depth + 1, out);
    }
    rec(c, 0.0, 1.0, 0, out);
}

fn bernstein_eval(c: &[f64], t: f64) -> f64 {
    let mut w = c.to_vec();
    let n = w.len();
    for level in 1..n {
        for k in 0..n - level {
            w[k] += t * (w[k + 1] - w[k]);
        }
    }
    w[0]
}

/// Parameters in `(0, 1)` where `seg` crosses the line `axis = c` (sign changes only).
pub fn crossings(seg: &Segment, axis: usize, c: f64) -> Vec<f64> {
    let mut out = Vec::new();
    sign_changes(&seg.crossing_bernstein(axis, c), &mut out);
    out
}

fn set_start(seg: &mut Segment, p: Point) {
    match seg {
        Segment::Bezier(q) => q[0] = p,
        Segment::Conic(q, _) => q[0] = p,
    }
}

fn set_end(seg: &mut Segment, p: Point) {
    match seg {
        Segment::Bezier(q) => {
            let n = q.len();
            q[n - 1] = p;
        }
        Segment::Conic(q, _) => q[2] = p,
    }
}

/// Cuts `seg` at the grid lines `offset + k` and returns its pieces, each in its cell's local
/// coordinates.
pub fn cut(seg: &Segment, offset: f64, out: &mut Vec<CutPiece>) {
    // Crossing parameters with the axis and the line value they lie on.
    let mut cuts: Vec<(f64, usize, f64)> = Vec::new();
    let mut roots = Vec::new();
    for axis in 0..2 {
        let (lo, hi) = seg
            .points()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[axis]), h.max(p[axis]))
            });
        let first = (lo - offset).floor() as i64 + 1;
        let last = (hi - offset).ceil() as i64 - 1;
        for k in first..=last {
            let c = offset + k as f64;
            roots.clear();
            sign_changes(&seg.crossing_bernstein(axis, c), &mut roots);
            cuts.extend(roots.iter().map(|&t| (t, axis, c)));
        }
    }
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Cut points, snapped to their lines; coincident crossings (corners) merge.
    let mut params: Vec<(f64, Point)> = vec![(0.0, seg.start())];
    for (t, axis, c) in cuts {
        if t <= 0.0 || t >= 1.0 {
            continue;
        }
        let mut p = seg.eval(t);
        p[axis] = c;
        let last = params.len() - 1;
        if t - params[last].0 < 1e-15 && last > 0 {
            params[last].1[axis] = c;
            continue;
        }
        params.push((t, p));
    }
    params.push((1.0, seg.end()));
    for w in params.windows(2) {
        let ((a, pa), (b, pb)) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mut piece = seg.subsegment(a, b);
        set_start(&mut piece, pa);
        set_end(&mut piece, pb);
        let mid = seg.eval(0.5 * (a + b));
        let cell = (
            (mid[0] - offset).floor() as i64,
            (mid[1] - offset).floor() as i64,
        );
        let origin = [offset + cell.0 as f64, offset + cell.1 as f64];
        out.push(CutPiece {
            cell,
            segment: piece.map(|q| [q[0] - origin[0], q[1] - origin[1]]),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn tangent_and_on_line_curves_need_no_cut() {
        let mut out = Vec::new();
        // A parabola touching y = 1 from below at t = 1/2: y(t) = 0.5 + 2t(1−t)·1 → max 1.
        cut(
            &Segment::Bezier(vec![[0.2, 0.5], [0.5, 1.5], [0.8, 0.5]]),
            0.0,
            &mut out,
        );
        assert_eq!(out.len(), 1);
        out.clear();
        // On the vertical grid line x = 0.5: cut only by the horizontal lines 1.5 and 2.5.
        cut(&Segment::line([0.5, 1.0], [0.5, 3.0]), 0.5, &mut out);
        assert_eq!(out.len(), 3);
    }
}
