//! Overlapping geometry: contours that cross each other (or themselves) resolved into contours
//! that do not, with the same winding number everywhere, before the boundary integral.
//!
//! The renderer gives every contour one fill-rule weight from the winding number just outside
//! it ([`crate::render`]), which is exact when no two contours cross. Self-intersecting paths
//! (a pentagram), overlapping subpaths and stroke outlines (tiny-skia's stroker routes inner
//! joins through the path's vertices, and offsets of tight curves loop) break that. This module
//! finds the contours involved in a crossing and replaces them by non-crossing contours with
//! the same winding number function, so that the renderer's per-contour weights are exact
//! again, for nonzero and even-odd alike, and whatever the other contours of the shape are.
//!
//! **Only where contours actually cross.** [`crossing_groups`] splits every segment into pieces
//! monotone in `x` and `y` (which cannot cross themselves), pairs the pieces whose bounding
//! boxes meet (a sweep over the boxes sorted by `x`), and tests each pair by subdividing both
//! curves (control-point hulls bound Béziers and positive-weight conics) until their boxes are
//! apart or both are below [`TOUCH`] of the coordinates' magnitude (then they meet: reported
//! as crossing, so near-touching is resolved too, which is always safe). A point the two pieces
//! share exactly (consecutive pieces' joint, a vertex visited twice) is excluded by a cone
//! test: when the control points of each piece, seen from the shared point, lie in two
//! disjoint angular sectors, the curves meet only there. Whether paths passing through a shared
//! vertex cross there is decided from their tangent directions (interleaved directions cross;
//! equal directions are reported as crossing). Lines against lines use orientation tests. A
//! shape none of whose contours cross is returned untouched: its curves stay exactly as given.
//!
//! **Resolution.** The contours of one crossing group go to [`linesweeper`]'s sweep-line
//! topology, which splits the curves at their intersections and reports the winding number on
//! both sides of every output piece. For each level `k ≥ 1` present, the boundary of
//! `{w ≥ k}` (and of `{w ≤ −k}`, reversed) comes out as simple closed contours oriented so
//! that the set is inside; their sum has winding number `Σ_k [w ≥ k] − Σ_k [w ≤ −k] = w`
//! everywhere, so the contours of the shape that were not involved (nested around, inside or
//! beside the group) keep their exact curves and still see the right winding. Level sets of
//! consecutive `k` touch only at points when every output piece separates windings that differ
//! by one. Where a piece separates windings differing by more (coincident edges: a path traced
//! twice, a stroke doubling back on itself), level sets would share edges, on which the
//! renderer cannot tell inside from outside; then the group is widened to every contour whose
//! bounding box meets it (repeatedly; the others have winding zero over the widened group's box)
//! and replaced by the boundary of its filled region under the shape's rule.
//!
//! **Accuracy.** linesweeper keeps curves as curves: every output piece is a sub-curve of an
//! input line, quadratic or cubic (the same kind), with its end points moved by at most the
//! sweep tolerance `eps` to the computed intersection points. `eps` is [`EPS_RELATIVE`] times
//! the largest coordinate magnitude (at least 1): 1e-10 px for a 100 px drawing. Measured with
//! two overlapping cubic circles (radii 25 and 20, so magnitude about 100): areas of the union
//! and of the even-odd result within 5e-13 of an independent Green's-theorem integral over the
//! arcs at `eps` = 1e-11, within 3e-10 at 1e-9; a pentagram within 7e-13 of its closed-form
//! areas at either (its output lines are exact sub-lines). `tests/svg_reference.rs` measures the
//! rendered masses: a native pentagram within 1e-12 of the closed forms under both rules. kurbo, and so linesweeper, has no rational curves
//! and no Béziers above degree 3: conics (our exact circles) and Béziers of degree 4 and more
//! *in an involved contour only* are replaced by cubics within [`CURVE_TOLERANCE`] pixels
//! (a rigorous bound: see [`to_cubics`]). Resolution errors (non-finite coordinates, curves
//! that cannot be brought within the tolerance, or a failure inside linesweeper, which is
//! caught) are reported, never a panic.
//!
//! **Library choice.** Compared on the same inputs (pentagram, two overlapping cubic circles,
//! a square traced twice, squares sharing an edge, a circle tangent to a square; both rules):
//!
//! | crate | curves in the output | accuracy | robustness | maintenance |
//! | --- | --- | --- | --- | --- |
//! | `linesweeper` 0.5 | sub-curves of the inputs (lines, quadratics, cubics stay what they were) | end points within `eps` (chosen, f64): areas within 5e-13 at `eps` = 1e-11 | all cases right; exposes the winding number on both sides of every output piece | linebender member's crate, MIT/Apache, on kurbo 0.13 (already in our tree through usvg); beta |
//! | `i_curve` 0.2 | sub-curves, elliptic rational arcs too | topology on an integer grid (i64 engine: areas within 1.4e-12); rational arcs "may no longer lie on their ellipse after snapping" | all cases right; only fixed fill rules (no winding numbers, so no level sets); asserts on bad conversions | new (0.1 → 0.2 within weeks), MIT |
//! | `flo_curves` 0.8 | everything becomes cubic | wrong results: two overlapping circles came back as one circle, the even-odd pentagram with its pentagon filled | its "non-zero" removes every interior subpath (holes lost) | maintained, Apache-2.0 |
//! | `i_overlay` 9 | polygons only: curves must be flattened | flattening error | robust integer topology | well kept, MIT/Apache |
//!
//! `kurbo` itself has no boolean operations. linesweeper is the one that both keeps curves
//! exact and gives winding numbers, which is what resolving only the crossing contours needs.

use crate::curve::{Point, Segment};
use crate::cut::crossings;
use crate::scene::{FillRule, Shape};
use kurbo::{BezPath, PathEl};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// Conics and Béziers of degree ≥ 4 in a contour that goes through the boolean operations are
/// replaced by cubics within this distance, in the shape's units (pixels).
pub const CURVE_TOLERANCE: f64 = 1e-6;

/// linesweeper's tolerance, relative to the largest coordinate magnitude (at least 1).
pub const EPS_RELATIVE: f64 = 1e-12;

/// Two curve pieces whose subdivided hulls still meet when both are smaller than this, relative
/// to the coordinates' magnitude, are taken to meet.
pub const TOUCH: f64 = 1e-10;

/// Most subdivision steps spent on one pair of pieces before they are taken to meet.
const PAIR_BUDGET: usize = 1 << 12;

/// Angles closer than this (radians) are taken as equal when deciding crossings at a vertex.
const ANGLE_EPS: f64 = 1e-9;

/// The shape with its crossing contours resolved (see the module docs), or `None` when no
/// contours cross and the shape is to be rendered as it is.
pub fn resolve(shape: &Shape) -> Result<Option<Shape>, String> {
    let groups = crossing_groups(&shape.contours);
    if groups.is_empty() {
        return Ok(None);
    }
    let n = shape.contours.len();
    let mut replaced = vec![false; n];
    let mut resolved: Vec<Vec<Segment>> = Vec::new();
    for group in groups {
        if group.iter().any(|&c| replaced[c]) {
            // Already taken into a widened group.
            continue;
        }
        let members: Vec<&[Segment]> = group.iter().map(|&c| &shape.contours[c][..]).collect();
        let topology = Topology::new(&members)?;
        if let Some(levels) = topology.level_sets()? {
            for &c in &group {
                replaced[c] = true;
            }
            resolved.extend(levels);
            continue;
        }
        // Coincident edges: widen to every contour whose box meets the group, fill by the rule.
        let wide = widened(&shape.contours, &group, &replaced);
        let members: Vec<&[Segment]> = wide.iter().map(|&c| &shape.contours[c][..]).collect();
        let topology = Topology::new(&members)?;
        for &c in &wide {
            replaced[c] = true;
        }
        resolved.extend(topology.filled(shape.fill_rule)?);
    }
    let mut contours: Vec<Vec<Segment>> = shape
        .contours
        .iter()
        .zip(&replaced)
        .filter(|(_, r)| !**r)
        .map(|(c, _)| c.clone())
        .collect();
    contours.extend(resolved);
    Ok(Some(Shape {
        fill: shape.fill.clone(),
        fill_rule: shape.fill_rule,
        contours,
    }))
}

/// `[x_min, y_min, x_max, y_max]` of points.
type Bbox = [f64; 4];

/// The hull `[x0, y0, x1, y1]` of some points.
pub(crate) fn bbox<'a>(points: impl IntoIterator<Item = &'a Point>) -> Bbox {
    points.into_iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}

fn boxes_meet(a: &Bbox, b: &Bbox) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

/// The contours in `group` and every other not yet replaced contour whose bounding box meets
/// theirs, repeatedly, sorted.
fn widened(contours: &[Vec<Segment>], group: &[usize], replaced: &[bool]) -> Vec<usize> {
    let boxes: Vec<Bbox> = contours
        .iter()
        .map(|c| bbox(c.iter().flat_map(Segment::points)))
        .collect();
    let mut inside: Vec<bool> = (0..contours.len()).map(|c| group.contains(&c)).collect();
    loop {
        let hull = (0..contours.len())
            .filter(|&c| inside[c])
            .fold(bbox(&[]), |h, c| {
                let b = &boxes[c];
                [
                    h[0].min(b[0]),
                    h[1].min(b[1]),
                    h[2].max(b[2]),
                    h[3].max(b[3]),
                ]
            });
        let mut grew = false;
        for c in 0..contours.len() {
            if !inside[c] && !replaced[c] && boxes_meet(&boxes[c], &hull) {
                inside[c] = true;
                grew = true;
            }
        }
        if !grew {
            return (0..contours.len()).filter(|&c| inside[c]).collect();
        }
    }
}

/// One piece of a contour for the crossing test: monotone in `x` and `y`.
struct Piece {
    contour: usize,
    seg: Segment,
    bbox: Bbox,
}

/// The parameters in `(0, 1)` where `seg` turns in `x` or `y`, sorted, without duplicates.
fn turning_parameters(seg: &Segment) -> Vec<f64> {
    let mut ts = Vec::new();
    for axis in 0..2 {
        // Bernstein coefficients of a polynomial with the sign of the coordinate's derivative.
        let coeffs: Vec<f64> = match seg {
            Segment::Bezier(p) => p.windows(2).map(|w| w[1][axis] - w[0][axis]).collect(),
            Segment::Conic(p, w) => {
                // x = N/D: the sign of x' is that of N'D − N D' (see `cut`'s turning points).
                let (x0, x1, x2) = (p[0][axis], p[1][axis], p[2][axis]);
                let (a0, a1, a2) = (x0, 2.0 * (w * x1 - x0), x0 - 2.0 * w * x1 + x2);
                let (d1, d2) = (2.0 * (w - 1.0), 2.0 - 2.0 * w);
                let c = [a1 - a0 * d1, 2.0 * (a2 - a0 * d2), a2 * d1 - a1 * d2];
                vec![c[0], c[0] + 0.5 * c[1], c[0] + c[1] + c[2]]
            }
        };
        if coeffs.len() >= 2 {
            let poly = Segment::Bezier(coeffs.iter().map(|&v| [v, 0.0]).collect());
            ts.extend(crossings(&poly, 0, 0.0));
        }
    }
    ts.retain(|t| *t > 1e-12 && *t < 1.0 - 1e-12);
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|b, a| *b - *a < 1e-12);
    ts
}

/// `seg` split at its turning points, consecutive parts sharing their end points exactly.
fn monotone_parts(seg: &Segment, out: &mut Vec<Segment>) {
    let ts = turning_parameters(seg);
    let mut prev = 0.0;
    let mut last = seg.start();
    for &t in ts.iter().chain([1.0].iter()) {
        let mut part = if prev == 0.0 && t == 1.0 {
            seg.clone()
        } else {
            seg.subsegment(prev, t)
        };
        part.set_start(last);
        if t == 1.0 {
            part.set_end(seg.end());
        }
        last = part.end();
        out.push(part);
        prev = t;
    }
}

/// A contour passing through a joint: the angles of its incoming piece (looking back) and of
/// its outgoing piece there, and the contour.
type Pass = (f64, f64, usize);

/// Exact key of a point (`-0.0` and `0.0` alike).
fn key(p: Point) -> (u64, u64) {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// The direction in which `seg` leaves its end point `at_end == false` (its start) or `true`
/// (its end, looking backwards along it), as an angle; `None` for a degenerate segment.
fn leaving_angle(seg: &Segment, at_end: bool) -> Option<f64> {
    let pts = seg.points();
    let n = pts.len();
    let p = if at_end { pts[n - 1] } else { pts[0] };
    let mut order: Vec<usize> = (0..n).collect();
    if at_end {
        order.reverse();
    }
    order
        .into_iter()
        .map(|k| pts[k])
        .find(|q| *q != p)
        .map(|q| (q[1] - p[1]).atan2(q[0] - p[0]))
}

/// Whether angle `x` lies strictly inside the counter-clockwise arc from `from` to `to`.
fn strictly_between(x: f64, from: f64, to: f64) -> bool {
    let (d, span) = ((x - from).rem_euclid(TAU), (to - from).rem_euclid(TAU));
    d > 0.0 && d < span
}

fn angle_close(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(TAU);
    !(ANGLE_EPS..=TAU - ANGLE_EPS).contains(&d)
}

/// The groups of contours (indices, sorted) that take part in a crossing: contours crossing
/// themselves, and contours crossing each other, joined transitively. Empty when no contours
/// cross (see the module docs for the test).
pub fn crossing_groups(contours: &[Vec<Segment>]) -> Vec<Vec<usize>> {
    let n = contours.len();
    let mut pieces: Vec<Piece> = Vec::new();
    // Passes through joints: (point, incoming direction reversed, outgoing direction, contour).
    let mut passes: HashMap<(u64, u64), Vec<Pass>> = HashMap::new();
    let mut magnitude: f64 = 1.0;
    let mut flagged = vec![false; n];
    let mut parent: Vec<usize> = (0..n).collect();
    for (c, contour) in contours.iter().enumerate() {
        let mut parts: Vec<Segment> = Vec::new();
        for seg in contour {
            if seg
                .points()
                .iter()
                .any(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                // Nothing to test: resolution reports it.
                flagged[c] = true;
                continue;
            }
            if seg.points().iter().all(|p| *p == seg.start()) {
                continue;
            }
            monotone_parts(seg, &mut parts);
        }
        if let (Some(first), Some(last)) = (parts.first(), parts.last())
            && first.start() != last.end()
        {
            // An open contour is closed by a line, as a fill closes it.
            parts.push(Segment::line(last.end(), first.start()));
        }
        for k in 0..parts.len() {
            let (a, b) = (&parts[k], &parts[(k + 1) % parts.len()]);
            if let (Some(i), Some(o)) = (leaving_angle(a, true), leaving_angle(b, false)) {
                passes.entry(key(a.end())).or_default().push((i, o, c));
            }
        }
        for seg in parts {
            let b = bbox(seg.points());
            magnitude = magnitude.max(b[0].abs()).max(b[1].abs());
            magnitude = magnitude.max(b[2].abs()).max(b[3].abs());
            pieces.push(Piece {
                contour: c,
                seg,
                bbox: b,
            });
        }
    }
    fn find(parent: &mut [usize], mut c: usize) -> usize {
        while parent[c] != c {
            parent[c] = parent[parent[c]];
            c = parent[c];
        }
        c
    }
    let join = |a: usize, b: usize, flagged: &mut [bool], parent: &mut [usize]| {
        flagged[a] = true;
        flagged[b] = true;
        let (ra, rb) = (find(parent, a), find(parent, b));
        parent[ra.max(rb)] = ra.min(rb);
    };
    // Crossings at shared vertices.
    for list in passes.values() {
        for i in 0..list.len() {
            for j in i + 1..list.len() {
                let (a1, b1, c1) = list[i];
                let (a2, b2, c2) = list[j];
                let degenerate = [(a1, b1), (a1, a2), (a1, b2), (b1, a2), (b1, b2), (a2, b2)]
                    .iter()
                    .any(|&(x, y)| angle_close(x, y));
                let crossing = strictly_between(a2, a1, b1) != strictly_between(b2, a1, b1);
                if degenerate || crossing {
                    join(c1, c2, &mut flagged, &mut parent);
                }
            }
        }
    }
    // Pairs of pieces whose boxes meet, by a sweep over the boxes sorted by x.
    let tiny = TOUCH * magnitude;
    let mut order: Vec<usize> = (0..pieces.len()).collect();
    order.sort_by(|&a, &b| pieces[a].bbox[0].total_cmp(&pieces[b].bbox[0]));
    for (i, &a) in order.iter().enumerate() {
        for &b in &order[i + 1..] {
            let (pa, pb) = (&pieces[a], &pieces[b]);
            if pb.bbox[0] > pa.bbox[2] {
                break;
            }
            if !boxes_meet(&pa.bbox, &pb.bbox) {
                continue;
            }
            let (ca, cb) = (pa.contour, pb.contour);
            if flagged[ca] && flagged[cb] && find(&mut parent, ca) == find(&mut parent, cb) {
                continue;
            }
            if pieces_meet(&pa.seg, &pb.seg, tiny) {
                join(ca, cb, &mut flagged, &mut parent);
            }
        }
    }
    let mut groups: HashMap<usize, Vec<usize>> = HashMap::new();
    for (c, _) in flagged.iter().enumerate().filter(|(_, f)| **f) {
        {
            let r = find(&mut parent, c);
            groups.entry(r).or_default().push(c);
        }
    }
    let mut out: Vec<Vec<usize>> = groups.into_values().collect();
    out.sort();
    out
}

/// The angular sector `(start, width)` (width below π) that holds every control point of `seg`
/// seen from `p`, or `None` when there is none that narrow.
fn sector(seg: &Segment, p: Point) -> Option<(f64, f64)> {
    let dirs: Vec<[f64; 2]> = seg
        .points()
        .iter()
        .filter(|q| **q != p)
        .map(|q| [q[0] - p[0], q[1] - p[1]])
        .collect();
    let d0 = *dirs.first()?;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for d in &dirs {
        let rel = (d0[0] * d[1] - d0[1] * d[0]).atan2(d0[0] * d[0] + d0[1] * d[1]);
        lo = lo.min(rel);
        hi = hi.max(rel);
    }
    (hi - lo < PI - ANGLE_EPS).then(|| (d0[1].atan2(d0[0]) + lo, hi - lo))
}

/// Whether two sectors from the same apex share only the apex.
fn sectors_apart(a: (f64, f64), b: (f64, f64)) -> bool {
    let s = (b.0 - a.0).rem_euclid(TAU);
    s > a.1 + ANGLE_EPS && s + b.1 < TAU - ANGLE_EPS
}

fn orient(a: Point, b: Point, c: Point) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether two line segments meet (touching counts), not counting a shared end point where
/// they meet at an angle.
fn lines_meet(a: [Point; 2], b: [Point; 2]) -> bool {
    let shared = [a[0], a[1]].iter().any(|p| *p == b[0] || *p == b[1]);
    let (o1, o2) = (orient(a[0], a[1], b[0]), orient(a[0], a[1], b[1]));
    let (o3, o4) = (orient(b[0], b[1], a[0]), orient(b[0], b[1], a[1]));
    if o1 == 0.0 && o2 == 0.0 {
        // Collinear: they overlap when their extents along the line overlap in more than a
        // shared end point.
        let axis = usize::from((a[1][0] - a[0][0]).abs() < (a[1][1] - a[0][1]).abs());
        let (a0, a1) = (a[0][axis].min(a[1][axis]), a[0][axis].max(a[1][axis]));
        let (b0, b1) = (b[0][axis].min(b[1][axis]), b[0][axis].max(b[1][axis]));
        return if shared {
            a0.max(b0) < a1.min(b1)
        } else {
            a0.max(b0) <= a1.min(b1)
        };
    }
    if shared {
        // Not collinear: two lines through one common point meet only there.
        return false;
    }
    let side = |u: f64, v: f64| (u <= 0.0 && v >= 0.0) || (u >= 0.0 && v <= 0.0);
    side(o1, o2) && side(o3, o4)
}

/// Whether two monotone pieces meet anywhere other than at end points they share exactly
/// (where they are apart near the shared point), within `tiny`.
fn pieces_meet(a: &Segment, b: &Segment, tiny: f64) -> bool {
    let is_line = |s: &Segment| matches!(s, Segment::Bezier(p) if p.len() == 2);
    if is_line(a) && is_line(b) {
        let (pa, pb) = (a.points(), b.points());
        return lines_meet([pa[0], pa[1]], [pb[0], pb[1]]);
    }
    let mut shared = Vec::new();
    for p in [a.start(), a.end()] {
        if (p == b.start() || p == b.end()) && !shared.contains(&p) {
            shared.push(p);
        }
    }
    let mut budget = PAIR_BUDGET;
    meet_rec(a, b, &shared, tiny, 0, &mut budget)
}

fn meet_rec(
    a: &Segment,
    b: &Segment,
    shared: &[Point],
    tiny: f64,
    depth: u32,
    budget: &mut usize,
) -> bool {
    let (ba, bb) = (bbox(a.points()), bbox(b.points()));
    if !boxes_meet(&ba, &bb) {
        return false;
    }
    // The shared points still on both parts.
    let ends = |s: &Segment, p: &Point| s.start() == *p || s.end() == *p;
    let active: Vec<Point> = shared
        .iter()
        .filter(|p| ends(a, p) && ends(b, p))
        .copied()
        .collect();
    if let [p] = active[..]
        && let (Some(sa), Some(sb)) = (sector(a, p), sector(b, p))
        && sectors_apart(sa, sb)
    {
        return false;
    }
    let size = |b: &Bbox| (b[2] - b[0]).max(b[3] - b[1]);
    if *budget == 0 || depth >= 60 || (size(&ba) <= tiny && size(&bb) <= tiny) {
        return true;
    }
    *budget -= 1;
    // Split the larger part (both when equal).
    let (sa, sb) = (size(&ba), size(&bb));
    let halves = |s: &Segment| -> [Segment; 2] {
        let (mut l, mut r) = s.split(0.5);
        let m = l.end();
        r.set_start(m);
        l.set_end(m);
        [l, r]
    };
    if sa >= sb {
        let [l, r] = halves(a);
        meet_rec(&l, b, shared, tiny, depth + 1, budget)
            || meet_rec(&r, b, shared, tiny, depth + 1, budget)
    } else {
        let [l, r] = halves(b);
        meet_rec(a, &l, shared, tiny, depth + 1, budget)
            || meet_rec(a, &r, shared, tiny, depth + 1, budget)
    }
}

/// Cubics (each `[p0, p1, p2, p3]`, consecutive ones sharing end points exactly) within
/// `tolerance` of a conic or of a Bézier of degree ≥ 4 (lines, quadratics and cubics are
/// returned as they are, as one piece).
///
/// Each part of the curve (halved until it passes) is replaced by the cubic with the same end
/// points and end derivatives (Hermite). The distance between the part `C(t) = N(t)/D(t)` (for
/// a Bézier, `D = 1`) and its cubic `B(t)` at the same parameter is `|N − B·D| / D`; `N − B·D`
/// is a polynomial whose Bernstein coefficients bound it (convex hull property), and
/// `D ≥ min(1, w)` (its coefficients are `1, w, 1`), so `max |coefficient| / min(1, w)` bounds
/// the distance everywhere: the bound is rigorous, not sampled.
pub fn to_cubics(seg: &Segment, tolerance: f64) -> Result<Vec<[Point; 4]>, String> {
    let mut out = Vec::new();
    match seg {
        Segment::Bezier(p) if p.len() <= 4 => {
            let c = match p.len() {
                2 => [
                    p[0],
                    lerp(p[0], p[1], 1.0 / 3.0),
                    lerp(p[0], p[1], 2.0 / 3.0),
                    p[1],
                ],
                3 => [
                    p[0],
                    lerp(p[0], p[1], 2.0 / 3.0),
                    lerp(p[2], p[1], 2.0 / 3.0),
                    p[2],
                ],
                4 => [p[0], p[1], p[2], p[3]],
                _ => return Err("a segment needs at least two points".into()),
            };
            out.push(c);
        }
        _ => fit_cubics(seg, tolerance, 0, &mut out)?,
    }
    Ok(out)
}

fn lerp(a: Point, b: Point, t: f64) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Bernstein coefficients of degree `n + r` of the polynomial with degree-`n` coefficients `c`.
fn elevate(c: &[Point], r: usize) -> Vec<Point> {
    let n = c.len() - 1;
    (0..=n + r)
        .map(|k| {
            let mut v = [0.0; 2];
            for (j, cj) in c.iter().enumerate() {
                if k >= j && k - j <= r {
                    let f = binomial(n, j) * binomial(r, k - j) / binomial(n + r, k);
                    v[0] += f * cj[0];
                    v[1] += f * cj[1];
                }
            }
            v
        })
        .collect()
}

/// The Hermite cubic of a part, and the bound on its distance from the part.
fn hermite(seg: &Segment) -> ([Point; 4], f64) {
    match seg {
        Segment::Bezier(p) => {
            let n = p.len() - 1;
            let k = n as f64 / 3.0;
            let c = [p[0], lerp(p[0], p[1], k), lerp(p[n], p[n - 1], k), p[n]];
            let e = elevate(&c, n - 3);
            let bound = p
                .iter()
                .zip(&e)
                .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                .fold(0.0, f64::max);
            (c, bound)
        }
        Segment::Conic(p, w) => {
            let k = 2.0 * w / 3.0;
            let c = [p[0], lerp(p[0], p[1], k), lerp(p[2], p[1], k), p[2]];
            // N (degree 2: P0, w P1, P2) elevated to degree 5, minus B·D (degree 3 × 2).
            let n = elevate(&[p[0], [w * p[1][0], w * p[1][1]], p[2]], 3);
            let d = [1.0, *w, 1.0];
            let mut bound: f64 = 0.0;
            for (k5, nk) in n.iter().enumerate() {
                let mut v = *nk;
                for (i, ci) in c.iter().enumerate() {
                    if k5 >= i && k5 - i <= 2 {
                        let f = binomial(3, i) * binomial(2, k5 - i) / binomial(5, k5);
                        v[0] -= f * d[k5 - i] * ci[0];
                        v[1] -= f * d[k5 - i] * ci[1];
                    }
                }
                bound = bound.max(v[0].hypot(v[1]));
            }
            (c, bound / w.min(1.0))
        }
    }
}

fn fit_cubics(
    seg: &Segment,
    tolerance: f64,
    depth: u32,
    out: &mut Vec<[Point; 4]>,
) -> Result<(), String> {
    let (c, bound) = hermite(seg);
    if !bound.is_finite() {
        return Err("a curve with non-finite coordinates".into());
    }
    if bound <= tolerance {
        out.push(c);
        return Ok(());
    }
    if depth >= 24 {
        return Err(format!(
            "a curve could not be brought within {tolerance} of cubics (its conic weight or \
             control points are too extreme)"
        ));
    }
    let (mut l, mut r) = seg.split(0.5);
    let m = l.end();
    l.set_end(m);
    r.set_start(m);
    fit_cubics(&l, tolerance, depth + 1, out)?;
    fit_cubics(&r, tolerance, depth + 1, out)
}

/// The kurbo path of closed contours (conics and high degrees as cubics, see [`to_cubics`]).
fn to_path(contours: &[&[Segment]]) -> Result<BezPath, String> {
    let mut path = BezPath::new();
    let pt = |p: Point| kurbo::Point::new(p[0], p[1]);
    for contour in contours {
        let Some(first) = contour.first() else {
            continue;
        };
        path.move_to(pt(first.start()));
        let mut last = first.start();
        for seg in contour.iter() {
            if seg
                .points()
                .iter()
                .any(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err("a contour has a non-finite coordinate".into());
            }
            // Consecutive segments share their end points in the renderer's sense; a gap is
            // bridged by a line.
            if seg.start() != last {
                path.line_to(pt(seg.start()));
            }
            match seg {
                Segment::Bezier(p) if p.len() == 2 => path.line_to(pt(p[1])),
                Segment::Bezier(p) if p.len() == 3 => path.quad_to(pt(p[1]), pt(p[2])),
                Segment::Bezier(p) if p.len() == 4 => path.curve_to(pt(p[1]), pt(p[2]), pt(p[3])),
                _ => {
                    for c in to_cubics(seg, CURVE_TOLERANCE)? {
                        path.curve_to(pt(c[1]), pt(c[2]), pt(c[3]));
                    }
                }
            }
            last = seg.end();
        }
        path.close_path();
    }
    Ok(path)
}

/// Contours of a kurbo path, every one closed exactly (degenerate segments dropped).
fn from_path(path: &BezPath, reverse: bool) -> Vec<Vec<Segment>> {
    let mut out = Vec::new();
    let mut current: Vec<Segment> = Vec::new();
    let (mut start, mut last) = ([0.0; 2], [0.0; 2]);
    let p = |q: kurbo::Point| [q.x, q.y];
    let mut close = |current: &mut Vec<Segment>, last: Point, start: Point| {
        if current.is_empty() {
            return;
        }
        if last != start {
            current.push(Segment::line(last, start));
        }
        let mut c = std::mem::take(current);
        if reverse {
            c.reverse();
            for s in &mut c {
                match s {
                    Segment::Bezier(q) => q.reverse(),
                    Segment::Conic(q, _) => q.reverse(),
                }
            }
        }
        out.push(c);
    };
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(a) => {
                close(&mut current, last, start);
                start = p(a);
                last = start;
            }
            PathEl::LineTo(a) => {
                let a = p(a);
                if a != last {
                    current.push(Segment::line(last, a));
                }
                last = a;
            }
            PathEl::QuadTo(a, b) => {
                let (a, b) = (p(a), p(b));
                if !(a == last && b == last) {
                    current.push(Segment::Bezier(vec![last, a, b]));
                }
                last = b;
            }
            PathEl::CurveTo(a, b, c) => {
                let (a, b, c) = (p(a), p(b), p(c));
                if !(a == last && b == last && c == last) {
                    current.push(Segment::Bezier(vec![last, a, b, c]));
                }
                last = c;
            }
            PathEl::ClosePath => {
                close(&mut current, last, start);
                last = start;
            }
        }
    }
    close(&mut current, last, start);
    out
}

/// linesweeper's topology of some contours, with their winding numbers.
struct Topology(linesweeper::topology::Topology<i32>);

/// Runs `f`, turning a panic inside linesweeper into an error.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|_| "resolving overlapping contours failed inside linesweeper".to_string())
}

impl Topology {
    fn new(contours: &[&[Segment]]) -> Result<Topology, String> {
        let path = to_path(contours)?;
        let magnitude = contours
            .iter()
            .flat_map(|c| c.iter())
            .flat_map(Segment::points)
            .fold(1.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
        let eps = EPS_RELATIVE * magnitude;
        let top = guarded(|| linesweeper::topology::Topology::<i32>::from_path(&path, eps))?
            .map_err(|e| format!("overlapping contours: {e:?}"))?;
        Ok(Topology(top))
    }

    /// The winding numbers on the two sides of every output piece.
    fn sides(&self) -> Vec<(i32, i32)> {
        self.0
            .segment_indices()
            .map(|s| {
                let h = s.first_half();
                (
                    *self.0.winding_clockwise(h),
                    *self.0.winding_counter_clockwise(h),
                )
            })
            .collect()
    }

    fn contours(
        &self,
        inside: impl Fn(i32) -> bool,
        reverse: bool,
    ) -> Result<Vec<Vec<Segment>>, String> {
        let cs = guarded(|| self.0.contours(|w: &i32| inside(*w)))?;
        Ok(cs
            .contours()
            .flat_map(|c| from_path(&c.path, reverse))
            .collect())
    }

    /// The level-set contours (see the module docs), or `None` when some piece separates
    /// windings that differ by more than one.
    fn level_sets(&self) -> Result<Option<Vec<Vec<Segment>>>, String> {
        let sides = self.sides();
        if sides.iter().any(|(a, b)| (a - b).abs() > 1) {
            return Ok(None);
        }
        let lo = sides.iter().map(|(a, b)| *a.min(b)).min().unwrap_or(0);
        let hi = sides.iter().map(|(a, b)| *a.max(b)).max().unwrap_or(0);
        let mut out = Vec::new();
        for k in 1..=hi {
            out.extend(self.contours(|w| w >= k, false)?);
        }
        for k in 1..=-lo {
            out.extend(self.contours(|w| w <= -k, true)?);
        }
        Ok(Some(out))
    }

    /// The boundary of the region filled under `rule`, winding number one inside.
    fn filled(&self, rule: FillRule) -> Result<Vec<Vec<Segment>>, String> {
        match rule {
            FillRule::NonZero => self.contours(|w| w != 0, false),
            FillRule::EvenOdd => self.contours(|w| w.rem_euclid(2) == 1, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::signed_area;

    fn polygon(p: &[Point]) -> Vec<Segment> {
        (0..p.len())
            .map(|k| Segment::line(p[k], p[(k + 1) % p.len()]))
            .collect()
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Segment> {
        polygon(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    }

    fn pentagram(c: Point, r: f64) -> Vec<Segment> {
        let p: Vec<Point> = (0..5)
            .map(|k| {
                let a = -PI / 2.0 + (2 * k) as f64 * TAU / 5.0;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect();
        polygon(&p)
    }

    #[test]
    fn simple_shapes_are_left_alone() {
        // Nested squares, a square touching another at a corner, the paper's circle.
        let cases = [
            vec![square(0.0, 0.0, 10.0, 10.0), square(2.0, 2.0, 8.0, 8.0)],
            vec![square(0.0, 0.0, 10.0, 10.0), square(10.0, 10.0, 20.0, 20.0)],
            vec![
                crate::paper::circle([5.0, 5.0], 4.0),
                square(9.0, 0.0, 12.0, 3.0),
            ],
            vec![
                crate::paper::circle([5.0, 5.0], 4.0),
                crate::paper::circle([14.0, 5.0], 4.0),
            ],
            // Three triangles touching at a shared vertex without crossing.
            vec![
                polygon(&[[0.0, 0.0], [5.0, 5.0], [0.0, 10.0]]),
                polygon(&[[10.0, 0.0], [5.0, 5.0], [10.0, 10.0], [12.0, 5.0]]),
                polygon(&[[5.0, 5.0], [2.0, 10.0], [8.0, 10.0]]),
            ],
        ];
        for (k, c) in cases.iter().enumerate() {
            assert!(
                crossing_groups(c).is_empty(),
                "case {k}: {:?}",
                crossing_groups(c)
            );
        }
    }

    #[test]
    fn crossings_are_found() {
        type Case = (Vec<Vec<Segment>>, Vec<Vec<usize>>);
        let cases: Vec<Case> = vec![
            (vec![pentagram([10.0, 10.0], 8.0)], vec![vec![0]]),
            (
                vec![
                    square(0.0, 0.0, 10.0, 10.0),
                    square(5.0, 5.0, 15.0, 15.0),
                    square(30.0, 0.0, 31.0, 1.0),
                ],
                vec![vec![0, 1]],
            ),
            // Squares sharing an edge, a square traced twice.
            (
                vec![square(0.0, 0.0, 10.0, 10.0), square(10.0, 0.0, 20.0, 10.0)],
                vec![vec![0, 1]],
            ),
            (
                vec![square(0.0, 0.0, 10.0, 10.0), square(0.0, 0.0, 10.0, 10.0)],
                vec![vec![0, 1]],
            ),
            // A contour crossing itself at a vertex it visits twice (an X through (5, 5)).
            (
                vec![polygon(&[
                    [0.0, 0.0],
                    [5.0, 5.0],
                    [10.0, 10.0],
                    [10.0, 0.0],
                    [5.0, 5.0],
                    [0.0, 10.0],
                ])],
                vec![vec![0]],
            ),
            // Two overlapping circles (conics).
            (
                vec![
                    crate::paper::circle([5.0, 5.0], 4.0),
                    crate::paper::circle([11.0, 5.0], 4.0),
                ],
                vec![vec![0, 1]],
            ),
            // Tangent circles sharing the touching point (equal directions there): conservatively
            // resolved.
            (
                vec![
                    crate::paper::circle([5.0, 5.0], 4.0),
                    crate::paper::circle([13.0, 5.0], 4.0),
                ],
                vec![vec![0, 1]],
            ),
            // A cubic with a loop.
            (
                vec![vec![
                    Segment::Bezier(vec![[0.0, 0.0], [12.0, 10.0], [-2.0, 10.0], [10.0, 0.0]]),
                    Segment::line([10.0, 0.0], [0.0, 0.0]),
                ]],
                vec![vec![0]],
            ),
        ];
        for (k, (c, want)) in cases.iter().enumerate() {
            assert_eq!(&crossing_groups(c), want, "case {k}");
        }
    }

    #[test]
    fn pentagram_levels_keep_the_winding() {
        let (c, r) = ([20.0, 20.0], 15.0);
        let shape = Shape {
            fill: crate::scene::Fill::Solid([0.0, 0.0, 0.0, 1.0]),
            fill_rule: FillRule::EvenOdd,
            contours: vec![pentagram(c, r)],
        };
        let out = resolve(&shape)
            .unwrap()
            .expect("the pentagram crosses itself");
        // Outer star (winding 1 inside) and the central pentagon (winding 2): 2 contours.
        assert_eq!(out.contours.len(), 2);
        assert!(
            crossing_groups(&out.contours).is_empty(),
            "{:?}",
            out.contours
        );
        let ri = r * (72f64.to_radians().cos() / 36f64.to_radians().cos());
        let star = 5.0 * r * ri * 36f64.to_radians().sin();
        let pentagon = 2.5 * ri * ri * 72f64.to_radians().sin();
        let mut areas: Vec<f64> = out.contours.iter().map(|c| signed_area(c)).collect();
        areas.sort_by(f64::total_cmp);
        // Both levels wind like the input (positively).
        assert!((areas[0] - pentagon).abs() < 1e-10, "{areas:?}");
        assert!((areas[1] - star).abs() < 1e-10, "{areas:?}");
    }

    /// The box-filtered total of a shape after resolution.
    fn resolved_area(contours: Vec<Vec<Segment>>, rule: FillRule) -> f64 {
        let shape = Shape {
            fill: crate::scene::Fill::Solid([0.0, 0.0, 0.0, 1.0]),
            fill_rule: rule,
            contours,
        };
        let shape = resolve(&shape).unwrap().unwrap_or(shape);
        crate::render::coverage(&shape, crate::filters::BOX, 48, 48)
            .iter()
            .sum()
    }

    fn reversed(c: &[Segment]) -> Vec<Segment> {
        c.iter()
            .rev()
            .map(|s| {
                let mut p = s.points().to_vec();
                p.reverse();
                Segment::Bezier(p)
            })
            .collect()
    }

    #[test]
    fn untouched_contours_keep_their_winding_inside_and_around_a_crossing() {
        // A pentagram (winding 2 in its pentagon) with an island square in the pentagon, of
        // either orientation, inside a frame square (winding +1 around everything).
        let (c, r) = ([24.0, 24.0], 14.0);
        let ri = r * (72f64.to_radians().cos() / 36f64.to_radians().cos());
        let star = 5.0 * r * ri * 36f64.to_radians().sin();
        let pentagon = 2.5 * ri * ri * 72f64.to_radians().sin();
        let island = square(22.0, 22.0, 26.0, 26.0);
        let frame = square(2.0, 2.0, 46.0, 46.0);
        let (frame_area, island_area) = (44.0 * 44.0, 16.0);
        assert!(signed_area(&pentagram(c, r)) > 0.0 && signed_area(&island) > 0.0);
        let cases = [
            // (contours, rule, area): island same way round: winding 3; reversed: 1.
            (
                vec![pentagram(c, r), island.clone()],
                FillRule::NonZero,
                star,
            ),
            (
                vec![pentagram(c, r), island.clone()],
                FillRule::EvenOdd,
                star - pentagon + island_area,
            ),
            (
                vec![pentagram(c, r), reversed(&island)],
                FillRule::NonZero,
                star,
            ),
            (
                vec![pentagram(c, r), reversed(&island)],
                FillRule::EvenOdd,
                star - pentagon + island_area,
            ),
            // Inside a reversed frame: winding −1 outside the star, 0 in its points, 1 in
            // the pentagon (island 2 or 0).
            (
                vec![reversed(&frame), pentagram(c, r), island.clone()],
                FillRule::NonZero,
                frame_area - (star - pentagon),
            ),
            (
                vec![reversed(&frame), pentagram(c, r), reversed(&island)],
                FillRule::EvenOdd,
                frame_area - (star - pentagon) - island_area,
            ),
        ];
        for (k, (contours, rule, want)) in cases.into_iter().enumerate() {
            let got = resolved_area(contours, rule);
            assert!(
                (got - want).abs() < 1e-9,
                "case {k} {rule:?}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn coincident_edges_are_filled_by_the_rule() {
        // A square traced twice (winding 2: level sets would share every edge), also next to a
        // crossing pair and inside a frame.
        let sq = square(10.0, 10.0, 20.0, 20.0);
        let twice = vec![sq.clone(), sq.clone()];
        assert_eq!(crossing_groups(&twice), vec![vec![0, 1]]);
        assert!((resolved_area(twice.clone(), FillRule::NonZero) - 100.0).abs() < 1e-9);
        assert!(resolved_area(twice, FillRule::EvenOdd).abs() < 1e-9);
        let framed = vec![square(2.0, 2.0, 40.0, 40.0), sq.clone(), sq];
        // Winding 3 in the square, 1 in the rest of the frame.
        assert!((resolved_area(framed.clone(), FillRule::NonZero) - 38.0 * 38.0).abs() < 1e-9);
        assert!((resolved_area(framed, FillRule::EvenOdd) - 38.0 * 38.0).abs() < 1e-9);
    }

    #[test]
    fn conics_become_cubics_within_the_tolerance() {
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let conic = Segment::Conic([[100.0, 0.0], [100.0, 100.0], [0.0, 100.0]], w);
        for tol in [1e-3, 1e-6, 1e-9] {
            let cubics = to_cubics(&conic, tol).unwrap();
            // Independently: every sampled point of the cubics is within tol of the circle.
            let mut worst: f64 = 0.0;
            for c in &cubics {
                let b = Segment::Bezier(c.to_vec());
                for k in 0..=64 {
                    let p = b.eval(k as f64 / 64.0);
                    worst = worst.max((p[0].hypot(p[1]) - 100.0).abs());
                }
            }
            assert!(
                worst <= tol,
                "tolerance {tol}: {worst} with {} cubics",
                cubics.len()
            );
            println!(
                "tolerance {tol:e}: {} cubics, worst radial error {worst:.2e}",
                cubics.len()
            );
            for k in 1..cubics.len() {
                assert_eq!(cubics[k - 1][3], cubics[k][0]);
            }
        }
    }
}
