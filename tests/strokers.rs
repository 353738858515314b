//! Accuracy of the two stroke expanders polyraster can use (issue 5, item 4): tiny-skia's
//! (re-exported by usvg) and kurbo's, each set up as `polyraster::svg` would use it, measured on
//! the same paths against references written here, which share no code with either stroker.
//!
//! * **Distance.** With round joins and caps the true stroke is exactly the set of points
//!   within `r = w / 2` of the path, so every point of the boundary of the filled outline must
//!   be at distance `r` from the path. The outline is sampled (17 points per segment) and each
//!   sample's distance to the source curves is found by dense sampling and Newton's method on
//!   the squared distance. A sample that is not on the boundary of the filled region (inner
//!   join detours, the inner offset of a curve tighter than `r`: the outline has a nonzero
//!   winding number on both sides of it, found by casting rays against the outline flattened to
//!   1e-9 px) is left out. The error is the largest `|dist − r|`, in device pixels.
//! * **Area.** Where the stroke has a closed-form area (a segment with any cap, a polyline
//!   with any join, square frames, a circle of cubics: `w` × its arc length, dashes), the area
//!   of the outline's nonzero fill (Green's theorem on the pieces of the outline that bound the
//!   fill, Gauss–Legendre of order 4, exact for cubics) against it, in px².
//! * **Segments** of the outline: lines, quadratics, cubics.
//!
//! Both strokers work at the same nominal tolerance, `TOL` = 1/4096 device pixel: tiny-skia
//! on the path moved to its centre and scaled up by `polyraster::svg::STROKE_OVERSAMPLING`
//! (its tolerance is a quarter of a unit; for outlines that would then reach past
//! `polyraster::svg::STROKE_MAGNITUDE`, less, [`tol`]), kurbo in f64 with `tolerance = TOL` in
//! the path's space. The table is printed
//! with `cargo test -p polyraster-tests --test strokers -- --nocapture`.
//!
//! What it shows (and why `polyraster::svg` keeps tiny-skia's stroker): on offset curves both
//! are within about `TOL`, kurbo with 3 to 16 times fewer segments (cubics instead of
//! quadratics); kurbo 0.13 draws round joins and caps at a fixed tolerance of 1e-3 of the
//! half-width whatever the tolerance asked (quarter-circle cubics, off by 2.7e-4 `r`: 2.7e-3 px
//! at `w` = 20 px), tiny-skia's stay within 5e-5 px; on straight outlines tiny-skia's `f32`
//! coordinates move areas by up to 5e-4 px², kurbo's f64 by 1e-12. The test asserts
//! tiny-skia's bounds: `TOL` at the middles of its segments (where it checks its tolerance),
//! [`UNCHECKED`] × `TOL` along them, plus `f32` rounding; areas within the outline's length
//! times those.

use std::f64::consts::PI;
use std::fmt::Write as _;
use usvg::tiny_skia_path as tsp;

type P = [f64; 2];

/// The tolerance both strokers are asked for, in device pixels.
const TOL: f64 = 1.0 / 4096.0;

/// tiny-skia's set-up in `polyraster::svg`.
const OVERSAMPLING: f64 = polyraster::svg::STROKE_OVERSAMPLING;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Join {
    Miter,
    Bevel,
    Round,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Cap {
    Butt,
    Square,
    Round,
}

/// A piece of a source path.
#[derive(Clone, Copy, Debug)]
enum Seg {
    Line(P, P),
    Cubic([P; 4]),
}

#[derive(Clone, Debug)]
struct Sub {
    segs: Vec<Seg>,
    closed: bool,
}

struct Case {
    name: String,
    path: Vec<Sub>,
    width: f64,
    join: Join,
    cap: Cap,
    miter_limit: f64,
    dash: Option<(Vec<f64>, f64)>,
    /// Device = `diag(scale)` · user space; the strokers work in user space.
    scale: [f64; 2],
    /// For round joins and caps: the curves whose `r`-neighbourhood is the stroke (the path,
    /// or its dashes), in user space.
    tube: Option<Vec<Seg>>,
    /// The exact area of the stroke in user space.
    area: Option<f64>,
}

/// A closed contour of Bézier segments (control points, degree 1 to 3).
type Contour = Vec<Vec<P>>;

/// Ends the contour being read from a stroker's outline: closed by a line back to its start
/// if it is not closed, and moved to `out`.
fn close(cur: &mut Contour, out: &mut Vec<Contour>, last: P, start: P) {
    if !cur.is_empty() {
        if last != start {
            cur.push(vec![last, start]);
        }
        out.push(std::mem::take(cur));
    }
}

/// The value of `x` rounded to `f32` (usvg's coordinates), back in f64.
fn f32r(x: f64) -> f64 {
    f64::from(x as f32)
}

fn pt(x: f64, y: f64) -> P {
    [f32r(x), f32r(y)]
}

// ---------------------------------------------------------------------------------------------
// Bézier helpers (written here, independent of both strokers and of polyraster).

fn bez(c: &[P], t: f64) -> P {
    let mut q: Vec<P> = c.to_vec();
    for k in (1..q.len()).rev() {
        for i in 0..k {
            q[i] = [
                q[i][0] + t * (q[i + 1][0] - q[i][0]),
                q[i][1] + t * (q[i + 1][1] - q[i][1]),
            ];
        }
    }
    q[0]
}

/// Control points of the derivative.
fn deriv(c: &[P]) -> Vec<P> {
    let n = (c.len() - 1) as f64;
    c.windows(2)
        .map(|w| [n * (w[1][0] - w[0][0]), n * (w[1][1] - w[0][1])])
        .collect()
}

fn seg_points(s: &Seg) -> Vec<P> {
    match *s {
        Seg::Line(a, b) => vec![a, b],
        Seg::Cubic(c) => c.to_vec(),
    }
}

/// Gauss–Legendre nodes and weights on [0, 1], order 4 (exact for degree ≤ 7).
fn gauss4() -> [(f64, f64); 4] {
    let (a, b) = (
        (3.0 / 7.0 - 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt(),
        (3.0 / 7.0 + 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt(),
    );
    let (wa, wb) = ((18.0 + 30f64.sqrt()) / 36.0, (18.0 - 30f64.sqrt()) / 36.0);
    [
        ((1.0 - b) / 2.0, wb / 2.0),
        ((1.0 - a) / 2.0, wa / 2.0),
        ((1.0 + a) / 2.0, wa / 2.0),
        ((1.0 + b) / 2.0, wb / 2.0),
    ]
}

/// Arc length of a curve (Gauss–Legendre on 64 sub-intervals).
fn arc_length(c: &[P]) -> f64 {
    let d = deriv(c);
    let n = 64;
    let mut sum = 0.0;
    for k in 0..n {
        for &(t, w) in &gauss4() {
            let v = bez(&d, (k as f64 + t) / n as f64);
            sum += w * v[0].hypot(v[1]) / n as f64;
        }
    }
    sum
}

/// Distance from `q` to a source curve: dense samples, then Newton's method on
/// `(B(t) − q) · B'(t) = 0` from every local minimum of the samples.
fn dist_seg(q: P, s: &Seg) -> f64 {
    match *s {
        Seg::Line(a, b) => {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t =
                (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (a[0] + t * dx - q[0]).hypot(a[1] + t * dy - q[1])
        }
        Seg::Cubic(c) => {
            const N: usize = 96;
            let d1 = deriv(&c);
            let d2 = deriv(&d1);
            let f = |t: f64| {
                let p = bez(&c, t);
                (p[0] - q[0]).hypot(p[1] - q[1])
            };
            let samples: Vec<f64> = (0..=N).map(|k| f(k as f64 / N as f64)).collect();
            let mut best = f64::INFINITY;
            for k in 0..=N {
                let lo = if k == 0 {
                    f64::INFINITY
                } else {
                    samples[k - 1]
                };
                let hi = if k == N {
                    f64::INFINITY
                } else {
                    samples[k + 1]
                };
                if samples[k] > lo || samples[k] > hi {
                    continue;
                }
                let mut t = k as f64 / N as f64;
                best = best.min(samples[k]);
                for _ in 0..40 {
                    let (p, v, a) = (bez(&c, t), bez(&d1, t), bez(&d2, t));
                    let e = [p[0] - q[0], p[1] - q[1]];
                    let g = e[0] * v[0] + e[1] * v[1];
                    let dg = v[0] * v[0] + v[1] * v[1] + e[0] * a[0] + e[1] * a[1];
                    // Not convex here (or NaN): Newton would climb; the samples stand.
                    if dg.is_nan() || dg <= 0.0 {
                        break;
                    }
                    let next = (t - g / dg).clamp(0.0, 1.0);
                    if next == t {
                        break;
                    }
                    t = next;
                    best = best.min(f(t));
                }
            }
            best
        }
    }
}

fn dist(q: P, tube: &[Seg]) -> f64 {
    tube.iter()
        .map(|s| dist_seg(q, s))
        .fold(f64::INFINITY, f64::min)
}

/// An outline flattened lazily for winding numbers.
struct Winding<'a> {
    segs: Vec<&'a [P]>,
    boxes: Vec<[f64; 4]>,
    flat: Vec<Option<Vec<P>>>,
}

/// Flattening tolerance of the winding-number rays, px.
const FLAT: f64 = 1e-9;

impl<'a> Winding<'a> {
    fn new(contours: &'a [Contour]) -> Self {
        let segs: Vec<&[P]> = contours.iter().flatten().map(|s| &s[..]).collect();
        let boxes = segs
            .iter()
            .map(|s| {
                s.iter().fold(
                    [f64::INFINITY, f64::INFINITY, -f64::INFINITY, -f64::INFINITY],
                    |b, p| {
                        [
                            b[0].min(p[0]),
                            b[1].min(p[1]),
                            b[2].max(p[0]),
                            b[3].max(p[1]),
                        ]
                    },
                )
            })
            .collect();
        let flat = vec![None; segs.len()];
        Winding { segs, boxes, flat }
    }

    fn flattened(s: &[P]) -> Vec<P> {
        let n = s.len() - 1;
        if n == 1 {
            return s.to_vec();
        }
        let dd = s
            .windows(3)
            .map(|w| (w[2][0] - 2.0 * w[1][0] + w[0][0]).hypot(w[2][1] - 2.0 * w[1][1] + w[0][1]))
            .fold(0.0, f64::max);
        // Chord error ≤ max |B''| / (8 N²), |B''| ≤ n (n − 1) max |Δ²P|.
        let m = ((n * (n - 1)) as f64 * dd / (8.0 * FLAT))
            .sqrt()
            .ceil()
            .max(1.0) as usize;
        (0..=m).map(|k| bez(s, k as f64 / m as f64)).collect()
    }

    /// Winding number about `q` (ray towards +x).
    fn at(&mut self, q: P) -> i32 {
        let mut w = 0;
        for i in 0..self.segs.len() {
            let b = self.boxes[i];
            if q[1] < b[1] || q[1] > b[3] || q[0] > b[2] {
                continue;
            }
            let poly = self.flat[i].get_or_insert_with(|| Self::flattened(self.segs[i]));
            for e in poly.windows(2) {
                let (a, c) = (e[0], e[1]);
                if (a[1] <= q[1]) != (c[1] <= q[1]) {
                    let x = a[0] + (q[1] - a[1]) * (c[0] - a[0]) / (c[1] - a[1]);
                    if x > q[0] {
                        w += if c[1] > a[1] { 1 } else { -1 };
                    }
                }
            }
        }
        w
    }
}

/// Largest `|dist − r|` over the samples of the outline on the boundary of its nonzero fill,
/// and the largest at the middles of the segments (where tiny-skia checks its tolerance), in
/// device px (user-space distances times the largest scale).
fn distance_error(outline: &[Contour], tube: &[Seg], r: f64, scale: f64) -> (f64, f64) {
    const M: usize = 16;
    /// Offset of the side probes, px (well above `FLAT`).
    const H: f64 = 1e-7;
    let mut wind = Winding::new(outline);
    let (mut worst, mut worst_mid) = (0.0f64, 0.0f64);
    for s in outline.iter().flatten() {
        let d = deriv(s);
        for k in 0..=M {
            let t = k as f64 / M as f64;
            let q = bez(s, t);
            let e = dist(q, tube) - r;
            let mid = 2 * k == M;
            if e.abs() <= worst && !(mid && e.abs() > worst_mid) {
                continue;
            }
            if e < 0.0 {
                // Inside the true stroke: an error only on the boundary of the fill.
                let v = bez(&d, t);
                let len = v[0].hypot(v[1]);
                if len > 0.0 {
                    let n = [-v[1] / len * H, v[0] / len * H];
                    let a = wind.at([q[0] + n[0], q[1] + n[1]]);
                    let b = wind.at([q[0] - n[0], q[1] - n[1]]);
                    if a != 0 && b != 0 {
                        continue;
                    }
                }
            }
            worst = worst.max(e.abs());
            if mid {
                worst_mid = worst_mid.max(e.abs());
            }
        }
    }
    (worst * scale, worst_mid * scale)
}

/// The area of the outline's nonzero fill: the outline's lines are split where they cross
/// other lines; each piece, and each curve, is on the boundary of the fill when the winding
/// number is zero on exactly one side of it (probed at its middle), and then adds its Green
/// integral, signed by the side the fill is on. Curves must not cross anything (checked at
/// seven points each: `None` otherwise); in the cases with areas only lines cross (inner
/// joins).
fn fill_area(outline: &[Contour]) -> Option<f64> {
    const H: f64 = 1e-7;
    let segs: Vec<&[P]> = outline.iter().flatten().map(|s| &s[..]).collect();
    let mut wind = Winding::new(outline);
    // +1: filled on the left only, −1: on the right only, 0: not on the boundary.
    let mut side = |q: P, v: P| -> i32 {
        let len = v[0].hypot(v[1]);
        let n = [-v[1] / len * H, v[0] / len * H];
        let l = wind.at([q[0] + n[0], q[1] + n[1]]) != 0;
        let r = wind.at([q[0] - n[0], q[1] - n[1]]) != 0;
        i32::from(l) - i32::from(r)
    };
    let green = |s: &[P]| -> f64 {
        let d = deriv(s);
        gauss4()
            .iter()
            .map(|&(t, w)| {
                let (p, v) = (bez(s, t), bez(&d, t));
                w * 0.5 * (p[0] * v[1] - p[1] * v[0])
            })
            .sum()
    };
    let mut sum = 0.0;
    for (i, s) in segs.iter().enumerate() {
        if s.len() > 2 {
            let d = deriv(s);
            let sides: Vec<i32> = (1..8)
                .map(|k| {
                    let t = k as f64 / 8.0;
                    side(bez(s, t), bez(&d, t))
                })
                .collect();
            if sides.iter().any(|&v| v != sides[0]) {
                return None;
            }
            sum += f64::from(sides[0]) * green(s);
            continue;
        }
        let (a, b) = (s[0], s[1]);
        let u = [b[0] - a[0], b[1] - a[1]];
        let mut cuts = vec![0.0, 1.0];
        for (j, o) in segs.iter().enumerate() {
            if j == i || o.len() != 2 {
                continue;
            }
            let (c, e) = (o[0], o[1]);
            let v = [e[0] - c[0], e[1] - c[1]];
            let den = u[0] * v[1] - u[1] * v[0];
            if den == 0.0 {
                continue;
            }
            let w = [c[0] - a[0], c[1] - a[1]];
            let (t, r) = (
                (w[0] * v[1] - w[1] * v[0]) / den,
                (w[0] * u[1] - w[1] * u[0]) / den,
            );
            if t > 1e-12 && t < 1.0 - 1e-12 && (0.0..=1.0).contains(&r) {
                cuts.push(t);
            }
        }
        cuts.sort_by(f64::total_cmp);
        for c in cuts.windows(2) {
            if c[1] - c[0] < 1e-12 {
                continue;
            }
            let at = |t: f64| [a[0] + t * u[0], a[1] + t * u[1]];
            let m = at((c[0] + c[1]) / 2.0);
            sum += f64::from(side(m, u)) * green(&[at(c[0]), at(c[1])]);
        }
    }
    Some(sum.abs())
}

/// Total length of the outline (for the area bound).
fn outline_length(outline: &[Contour]) -> f64 {
    outline.iter().flatten().map(|s| arc_length(s)).sum()
}

// ---------------------------------------------------------------------------------------------
// The two strokers.

/// The frame `polyraster::svg` strokes a case's path in ([`polyraster::svg::stroke_frame`]):
/// the centre the path is moved from and the scale `k` (`OVERSAMPLING × device scale` but for
/// outlines that would reach past [`polyraster::svg::STROKE_MAGNITUDE`]).
fn frame(case: &Case) -> (P, f64) {
    let device = case.scale[0].max(case.scale[1]);
    let mut bounds = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in case
        .path
        .iter()
        .flat_map(|s| s.segs.iter().flat_map(seg_points))
    {
        let p = pt(p[0], p[1]);
        bounds = [
            bounds[0].min(p[0]),
            bounds[1].min(p[1]),
            bounds[2].max(p[0]),
            bounds[3].max(p[1]),
        ];
    }
    let reach = case.width * case.miter_limit.max(1.5);
    let (centre, k) = polyraster::svg::stroke_frame(bounds, reach, device);
    assert!(
        k <= OVERSAMPLING * device,
        "{}: no finer than asked",
        case.name
    );
    (centre.map(f32r), k)
}

/// The tolerance tiny-skia is asked for on a case, in device pixels: its quarter unit at the
/// frame's scale, `TOL` unless the outline is too large for that ([`frame`]).
fn tol(case: &Case) -> f64 {
    let device = case.scale[0].max(case.scale[1]);
    device / (4.0 * frame(case).1)
}

/// tiny-skia's stroker as `polyraster::svg` sets it up: moved from its centre to the origin,
/// dashed at resolution scale `k`, scaled by `k`, stroked at resolution scale 1, scaled and
/// moved back.
fn tiny_skia(case: &Case) -> Vec<Contour> {
    let (centre, k) = frame(case);
    let k = k as f32;
    let mut b = tsp::PathBuilder::new();
    for sub in &case.path {
        let p0 = seg_points(&sub.segs[0])[0];
        b.move_to(p0[0] as f32, p0[1] as f32);
        for s in &sub.segs {
            match *s {
                Seg::Line(_, e) => b.line_to(e[0] as f32, e[1] as f32),
                Seg::Cubic(c) => b.cubic_to(
                    c[1][0] as f32,
                    c[1][1] as f32,
                    c[2][0] as f32,
                    c[2][1] as f32,
                    c[3][0] as f32,
                    c[3][1] as f32,
                ),
            }
        }
        if sub.closed {
            b.close();
        }
    }
    let mut path = b
        .finish()
        .expect("a path")
        .transform(tsp::Transform::from_translate(
            -centre[0] as f32,
            -centre[1] as f32,
        ))
        .expect("a moved path");
    if let Some((array, offset)) = &case.dash {
        let dash = tsp::StrokeDash::new(array.iter().map(|&v| v as f32).collect(), *offset as f32)
            .expect("a dash pattern");
        path = path.dash(&dash, k).expect("dashes");
    }
    let path = path.transform(tsp::Transform::from_scale(k, k)).unwrap();
    let pen = tsp::Stroke {
        width: case.width as f32 * k,
        miter_limit: case.miter_limit as f32,
        line_cap: match case.cap {
            Cap::Butt => tsp::LineCap::Butt,
            Cap::Square => tsp::LineCap::Square,
            Cap::Round => tsp::LineCap::Round,
        },
        line_join: match case.join {
            Join::Miter => tsp::LineJoin::Miter,
            Join::Bevel => tsp::LineJoin::Bevel,
            Join::Round => tsp::LineJoin::Round,
        },
        dash: None,
    };
    let outline = path.stroke(&pen, 1.0).expect("an outline");
    let back = |p: tsp::Point| {
        [
            f64::from(p.x) / f64::from(k) + centre[0],
            f64::from(p.y) / f64::from(k) + centre[1],
        ]
    };
    let mut out = Vec::new();
    let mut cur: Contour = Vec::new();
    let (mut start, mut last) = ([0.0; 2], [0.0; 2]);
    for s in outline.segments() {
        match s {
            tsp::PathSegment::MoveTo(a) => {
                close(&mut cur, &mut out, last, start);
                start = back(a);
                last = start;
            }
            tsp::PathSegment::LineTo(a) => {
                let a = back(a);
                cur.push(vec![last, a]);
                last = a;
            }
            tsp::PathSegment::QuadTo(a, e) => {
                let e = back(e);
                cur.push(vec![last, back(a), e]);
                last = e;
            }
            tsp::PathSegment::CubicTo(a, c, e) => {
                let e = back(e);
                cur.push(vec![last, back(a), back(c), e]);
                last = e;
            }
            tsp::PathSegment::Close => {
                close(&mut cur, &mut out, last, start);
                last = start;
            }
        }
    }
    close(&mut cur, &mut out, last, start);
    out
}

/// kurbo's stroker in f64, tolerance `TOL / device scale` in user space.
fn kurbo(case: &Case) -> Vec<Contour> {
    use kurbo::{BezPath, PathEl, Point};
    let device = case.scale[0].max(case.scale[1]);
    let kp = |p: P| Point::new(p[0], p[1]);
    let mut path = BezPath::new();
    for sub in &case.path {
        path.move_to(kp(seg_points(&sub.segs[0])[0]));
        for s in &sub.segs {
            match *s {
                Seg::Line(_, e) => path.line_to(kp(e)),
                Seg::Cubic(c) => path.curve_to(kp(c[1]), kp(c[2]), kp(c[3])),
            }
        }
        if sub.closed {
            path.close_path();
        }
    }
    let mut style = kurbo::Stroke::new(case.width)
        .with_miter_limit(case.miter_limit)
        .with_join(match case.join {
            Join::Miter => kurbo::Join::Miter,
            Join::Bevel => kurbo::Join::Bevel,
            Join::Round => kurbo::Join::Round,
        })
        .with_caps(match case.cap {
            Cap::Butt => kurbo::Cap::Butt,
            Cap::Square => kurbo::Cap::Square,
            Cap::Round => kurbo::Cap::Round,
        });
    if let Some((array, offset)) = &case.dash {
        style = style.with_dashes(*offset, array.iter().copied());
    }
    let outline = kurbo::stroke(path, &style, &kurbo::StrokeOpts::default(), TOL / device);
    let mut out = Vec::new();
    let mut cur: Contour = Vec::new();
    let (mut start, mut last) = ([0.0; 2], [0.0; 2]);
    let pp = |p: Point| [p.x, p.y];
    for el in outline.elements() {
        match *el {
            PathEl::MoveTo(a) => {
                close(&mut cur, &mut out, last, start);
                start = pp(a);
                last = start;
            }
            PathEl::LineTo(a) => {
                cur.push(vec![last, pp(a)]);
                last = pp(a);
            }
            PathEl::QuadTo(a, e) => {
                cur.push(vec![last, pp(a), pp(e)]);
                last = pp(e);
            }
            PathEl::CurveTo(a, c, e) => {
                cur.push(vec![last, pp(a), pp(c), pp(e)]);
                last = pp(e);
            }
            PathEl::ClosePath => {
                close(&mut cur, &mut out, last, start);
                last = start;
            }
        }
    }
    close(&mut cur, &mut out, last, start);
    out
}

// ---------------------------------------------------------------------------------------------
// Cases.

const WIDTHS: [f64; 4] = [0.5, 2.0, 8.0, 20.0];

fn base(name: String, path: Vec<Sub>, width: f64, join: Join, cap: Cap) -> Case {
    Case {
        name,
        path,
        width,
        join,
        cap,
        miter_limit: 4.0,
        dash: None,
        scale: [1.0, 1.0],
        tube: None,
        area: None,
    }
}

fn polyline(p: &[P], closed: bool) -> Sub {
    let mut segs: Vec<Seg> = p.windows(2).map(|w| Seg::Line(w[0], w[1])).collect();
    if closed {
        segs.push(Seg::Line(p[p.len() - 1], p[0]));
    }
    Sub { segs, closed }
}

/// Turning angle at each interior vertex of a polyline (all vertices when closed), in
/// `[0, π)`.
fn turns(p: &[P], closed: bool) -> Vec<f64> {
    let n = p.len();
    let idx: Vec<usize> = if closed {
        (0..n).collect()
    } else {
        (1..n - 1).collect()
    };
    idx.iter()
        .map(|&i| {
            let (a, b, c) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            (u[0] * v[1] - u[1] * v[0])
                .atan2(u[0] * v[0] + u[1] * v[1])
                .abs()
        })
        .collect()
}

/// The exact area of a stroked polyline whose turns are below 90° and whose segments are long
/// enough that only neighbouring segments meet: `w L`, minus the kite `r² tan(θ/2)` where the
/// two segments overlap at the inner side of each join, plus the join's outer wedge, plus caps.
fn polyline_area(p: &[P], closed: bool, w: f64, join: Join, cap: Cap) -> f64 {
    let r = w / 2.0;
    let mut len: f64 = p
        .windows(2)
        .map(|s| (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]))
        .sum();
    if closed {
        let (a, b) = (p[p.len() - 1], p[0]);
        len += (b[0] - a[0]).hypot(b[1] - a[1]);
    }
    let mut a = w * len;
    for t in turns(p, closed) {
        assert!(t < PI / 2.0 + 1e-6);
        a -= r * r * (t / 2.0).tan();
        a += match join {
            Join::Miter => r * r * (t / 2.0).tan(),
            Join::Bevel => r * r * t.sin() / 2.0,
            Join::Round => r * r * t / 2.0,
        };
    }
    if !closed {
        a += match cap {
            Cap::Butt => 0.0,
            Cap::Square => 2.0 * w * r,
            Cap::Round => PI * r * r,
        };
    }
    a
}

/// The four cubic arcs of a circle (as usvg draws one), f32-rounded.
fn circle(c: P, r: f64) -> Vec<Seg> {
    let k = 4.0 / 3.0 * (2f64.sqrt() - 1.0) * r;
    let q = |x: f64, y: f64| pt(c[0] + x, c[1] + y);
    vec![
        Seg::Cubic([q(r, 0.0), q(r, k), q(k, r), q(0.0, r)]),
        Seg::Cubic([q(0.0, r), q(-k, r), q(-r, k), q(-r, 0.0)]),
        Seg::Cubic([q(-r, 0.0), q(-r, -k), q(-k, -r), q(0.0, -r)]),
        Seg::Cubic([q(0.0, -r), q(k, -r), q(r, -k), q(r, 0.0)]),
    ]
}

/// Smallest radius of curvature of a cubic (dense sampling).
fn min_curvature_radius(c: &[P; 4]) -> f64 {
    let (d1, d2) = (deriv(c), deriv(&deriv(c)));
    (0..=4096)
        .map(|k| {
            let t = k as f64 / 4096.0;
            let (v, a) = (bez(&d1, t), bez(&d2, t));
            (v[0] * v[0] + v[1] * v[1]).powf(1.5) / (v[0] * a[1] - v[1] * a[0]).abs()
        })
        .fold(f64::INFINITY, f64::min)
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    // A segment, every cap (3-4-5: length 100).
    let (a, b) = (pt(10.0, 20.0), pt(70.0, 100.0));
    let seg = Sub {
        segs: vec![Seg::Line(a, b)],
        closed: false,
    };
    for cap in [Cap::Butt, Cap::Square, Cap::Round] {
        for w in WIDTHS {
            let mut c = base(
                format!("segment, {cap:?} caps"),
                vec![seg.clone()],
                w,
                Join::Miter,
                cap,
            );
            c.area = Some(polyline_area(&[a, b], false, w, Join::Miter, cap));
            if cap == Cap::Round {
                c.tube = Some(seg.segs.clone());
            }
            out.push(c);
        }
    }
    // A zigzag polyline: turns of 50°, 75° and 30°, alternating sides.
    let mut zig = vec![pt(10.0, 10.0)];
    let mut heading = 0.0f64;
    for (len, turn) in [(60.0, 50.0), (50.0, -75.0), (55.0, 30.0), (60.0, 0.0)] {
        let last = zig[zig.len() - 1];
        zig.push(pt(
            last[0] + len * heading.cos(),
            last[1] + len * heading.sin(),
        ));
        heading += f64::to_radians(turn);
    }
    for (join, cap) in [
        (Join::Miter, Cap::Butt),
        (Join::Bevel, Cap::Square),
        (Join::Round, Cap::Round),
    ] {
        for w in WIDTHS {
            let mut c = base(
                format!("polyline, {join:?} joins, {cap:?} caps"),
                vec![polyline(&zig, false)],
                w,
                join,
                cap,
            );
            c.area = Some(polyline_area(&zig, false, w, join, cap));
            if join == Join::Round {
                c.tube = Some(polyline(&zig, false).segs);
            }
            out.push(c);
        }
    }
    // Square frames: axis-aligned and turned by 30°.
    let sq = [[10.0, 10.0], [70.0, 10.0], [70.0, 70.0], [10.0, 70.0]];
    let (s30, c30) = (0.5, 3f64.sqrt() / 2.0);
    let turned: Vec<P> = sq
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - 40.0, p[1] - 40.0);
            pt(60.0 + c30 * x - s30 * y, 60.0 + s30 * x + c30 * y)
        })
        .collect();
    for (label, poly) in [
        ("square frame", sq.to_vec()),
        ("turned square frame", turned),
    ] {
        for join in [Join::Miter, Join::Bevel, Join::Round] {
            for w in WIDTHS {
                let mut c = base(
                    format!("{label}, {join:?} joins"),
                    vec![polyline(&poly, true)],
                    w,
                    join,
                    Cap::Butt,
                );
                c.area = Some(polyline_area(&poly, true, w, join, Cap::Butt));
                if join == Join::Round {
                    c.tube = Some(polyline(&poly, true).segs);
                }
                out.push(c);
            }
        }
    }
    // A circle of four cubics, radius 30: a closed curve whose radius of curvature exceeds
    // `r` everywhere has the stroke area `w L`.
    let circ = circle([50.0, 50.0], 30.0);
    let circ_len: f64 = circ.iter().map(|s| arc_length(&seg_points(s))).sum();
    for w in WIDTHS {
        let mut c = base(
            "circle r = 30 (4 cubics)".into(),
            vec![Sub {
                segs: circ.clone(),
                closed: true,
            }],
            w,
            Join::Round,
            Cap::Round,
        );
        c.area = Some(w * circ_len);
        c.tube = Some(circ.clone());
        out.push(c);
    }
    // The same circle in user space under scale(4, 1): the strokers work in user space.
    {
        let mut c = base(
            "circle r = 30, scale(4, 1)".into(),
            vec![Sub {
                segs: circ.clone(),
                closed: true,
            }],
            2.0,
            Join::Round,
            Cap::Round,
        );
        c.scale = [4.0, 1.0];
        c.area = Some(2.0 * circ_len);
        c.tube = Some(circ.clone());
        out.push(c);
    }
    // The same circle 3600 device pixels across, 3 px wide: at `OVERSAMPLING` × its scale its
    // outline would reach 4.9e6 units from the origin (1.9e6 from its centre), where `f32`'s
    // spacing (0.5, 0.125) is at or near the stroker's quarter unit; the frame bounds it to
    // `STROKE_MAGNITUDE` (a tolerance of 8.7e-4 px).
    {
        let mut c = base(
            "circle r = 30, scale(60, 60)".into(),
            vec![Sub {
                segs: circ.clone(),
                closed: true,
            }],
            0.05,
            Join::Round,
            Cap::Round,
        );
        c.scale = [60.0, 60.0];
        c.area = Some(0.05 * circ_len);
        c.tube = Some(circ.clone());
        assert!(tol(&c) > 3.0 * TOL, "the frame bounds the outline");
        out.push(c);
    }
    // An S of two tight cubics meeting at a corner (the S of tests/svg_reference.rs, doubled).
    let s_curve = vec![
        Seg::Cubic([pt(16.0, 60.0), pt(28.0, 8.0), pt(48.0, 8.0), pt(48.0, 48.0)]),
        Seg::Cubic([
            pt(48.0, 48.0),
            pt(60.0, 80.0),
            pt(76.0, 80.0),
            pt(80.0, 36.0),
        ]),
    ];
    // A single S-shaped cubic with tight turns.
    let s_cubic = vec![Seg::Cubic([
        pt(10.0, 60.0),
        pt(90.0, -20.0),
        pt(-10.0, -20.0),
        pt(70.0, 60.0),
    ])];
    for (label, segs) in [
        ("S of two cubics, corner", &s_curve),
        ("tight cubic S", &s_cubic),
    ] {
        for w in WIDTHS {
            let mut c = base(
                label.into(),
                vec![Sub {
                    segs: segs.clone(),
                    closed: false,
                }],
                w,
                Join::Round,
                Cap::Round,
            );
            c.tube = Some(segs.clone());
            out.push(c);
        }
    }
    // An arch whose smallest radius of curvature ρ is near r: w = 2ρ × 0.9, 1, 1.1.
    let arch = [
        pt(20.0, 70.0),
        pt(20.0, 20.0),
        pt(60.0, 20.0),
        pt(60.0, 70.0),
    ];
    let rho = min_curvature_radius(&arch);
    for f in [0.9, 1.0, 1.1] {
        let mut c = base(
            format!("arch, w = 2ρ × {f} (ρ = {rho:.2})"),
            vec![Sub {
                segs: vec![Seg::Cubic(arch)],
                closed: false,
            }],
            2.0 * rho * f,
            Join::Round,
            Cap::Round,
        );
        c.tube = Some(vec![Seg::Cubic(arch)]);
        out.push(c);
    }
    // Dashes: the segment dashed "7 5" from offset 3 with round caps (the dashes' tubes), and
    // the dashed square of tests/svg_reference.rs (butt caps: 12 dashes 4 × 2).
    for w in [1.0, 4.0] {
        let (dx, dy) = ((b[0] - a[0]) / 100.0, (b[1] - a[1]) / 100.0);
        let mut pieces = Vec::new();
        let mut s = -3.0;
        while s < 100.0 {
            let (lo, hi) = (f64::max(s, 0.0), f64::min(s + 7.0, 100.0));
            if hi > lo {
                pieces.push(Seg::Line(
                    [a[0] + lo * dx, a[1] + lo * dy],
                    [a[0] + hi * dx, a[1] + hi * dy],
                ));
            }
            s += 12.0;
        }
        let r = w / 2.0;
        let total: f64 = pieces
            .iter()
            .map(|p| match p {
                Seg::Line(u, v) => w * (v[0] - u[0]).hypot(v[1] - u[1]) + PI * r * r,
                Seg::Cubic(_) => unreachable!(),
            })
            .sum();
        let mut c = base(
            "segment dashed 7 5, round caps".into(),
            vec![seg.clone()],
            w,
            Join::Round,
            Cap::Round,
        );
        c.dash = Some((vec![7.0, 5.0], 3.0));
        c.tube = Some(pieces);
        c.area = Some(total);
        out.push(c);
    }
    {
        let sq = [[8.0, 8.0], [38.0, 8.0], [38.0, 38.0], [8.0, 38.0]];
        let mut c = base(
            "square dashed 4 6, butt caps".into(),
            vec![polyline(&sq, true)],
            2.0,
            Join::Miter,
            Cap::Butt,
        );
        c.dash = Some((vec![4.0, 6.0], 8.0));
        c.area = Some(12.0 * 8.0);
        out.push(c);
    }
    out
}

// ---------------------------------------------------------------------------------------------

struct Measure {
    /// Largest distance error, and the largest at segment middles.
    dist: Option<(f64, f64)>,
    area: Option<f64>,
    /// Lines, quadratics, cubics.
    counts: [usize; 3],
    /// Total length of the outline, device px.
    length: f64,
}

fn measure(case: &Case, outline: &[Contour]) -> Measure {
    let device = case.scale[0].max(case.scale[1]);
    let dist = case
        .tube
        .as_ref()
        .map(|t| distance_error(outline, t, case.width / 2.0, device));
    let jac = case.scale[0] * case.scale[1];
    let area = case
        .area
        .map(|a| (fill_area(outline).expect("curves cross nothing") - a).abs() * jac);
    let mut counts = [0; 3];
    for s in outline.iter().flatten() {
        counts[s.len() - 2] += 1;
    }
    Measure {
        dist,
        area,
        counts,
        length: outline_length(outline) * device,
    }
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.1e}")).unwrap_or_else(|| "—".into())
}

/// The rounding of tiny-skia's `f32` coordinates, in device px: a few half-ulps at the
/// largest coordinate of the oversampled path.
fn f32_slack(case: &Case) -> f64 {
    let device = case.scale[0].max(case.scale[1]);
    let (centre, k) = frame(case);
    let big = case
        .path
        .iter()
        .flat_map(|s| s.segs.iter().flat_map(seg_points))
        .map(|p| (p[0] - centre[0]).abs().max((p[1] - centre[1]).abs()))
        .fold(0.0, f64::max)
        + case.width;
    let ulp = 2f64.powi((big * k).log2().floor() as i32 - 23);
    4.0 * (ulp / 2.0) / k * device
}

/// tiny-skia accepts a quadratic of an offset curve when its middle is within a quarter unit
/// (`TOL` px here) of the true offset, and checks nothing elsewhere along it: at segment
/// middles the bound is `TOL` (plus `f32` rounding); over whole segments it is this multiple
/// of it, a margin measured here (at most 1.19, on the S of two cubics at w = 2), not derived.
const UNCHECKED: f64 = 1.25;

#[test]
fn compare_strokers() {
    let mut table = String::new();
    writeln!(
        table,
        "{:<34} {:>6} | {:>7} {:>7} {:>7} {:>9} | {:>7} {:>7} {:>9}",
        "case",
        "w px",
        "ts dist",
        "ts mid",
        "ts area",
        "ts L/Q/C",
        "kb dist",
        "kb area",
        "kb L/Q/C"
    )
    .unwrap();
    let (mut worst_ts, mut worst_kb) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut total_ts, mut total_kb) = (0usize, 0usize);
    let mut failures = Vec::new();
    for case in cases() {
        let ts = measure(&case, &tiny_skia(&case));
        let kb = measure(&case, &kurbo(&case));
        let cnt = |m: &Measure| format!("{}/{}/{}", m.counts[0], m.counts[1], m.counts[2]);
        writeln!(
            table,
            "{:<34} {:>6.2} | {:>7} {:>7} {:>7} {:>9} | {:>7} {:>7} {:>9}",
            case.name,
            case.width * case.scale[0].max(case.scale[1]),
            fmt_opt(ts.dist.map(|d| d.0)),
            fmt_opt(ts.dist.map(|d| d.1)),
            fmt_opt(ts.area),
            cnt(&ts),
            fmt_opt(kb.dist.map(|d| d.0)),
            fmt_opt(kb.area),
            cnt(&kb),
        )
        .unwrap();
        for (worst, total, m) in [
            (&mut worst_ts, &mut total_ts, &ts),
            (&mut worst_kb, &mut total_kb, &kb),
        ] {
            let (d, mid) = m.dist.unwrap_or((0.0, 0.0));
            worst[0] = worst[0].max(d);
            worst[1] = worst[1].max(mid);
            worst[2] = worst[2].max(m.area.unwrap_or(0.0));
            *total += m.counts.iter().sum::<usize>();
        }
        // The chosen stroker, tiny-skia's (see the module docs of `polyraster::svg`).
        let slack = f32_slack(&case);
        let tol = tol(&case);
        let (mid_bound, dist_bound) = (tol + slack, UNCHECKED * tol + slack);
        if let Some((d, mid)) = ts.dist {
            if mid > mid_bound {
                failures.push(format!(
                    "{} (w = {}): distance error at segment middles {mid:.2e} > {mid_bound:.2e}",
                    case.name, case.width
                ));
            }
            if d > dist_bound {
                failures.push(format!(
                    "{} (w = {}): distance error {d:.2e} > {dist_bound:.2e}",
                    case.name, case.width
                ));
            }
        }
        // The symmetric difference is at most the boundary's length times the largest
        // displacement of a boundary point: exact offsets of lines move only by rounding.
        let area_bound = ts.length * if curved(&case) { dist_bound } else { slack };
        if let Some(a) = ts.area
            && a > area_bound
        {
            failures.push(format!(
                "{} (w = {}): area error {a:.2e} > {area_bound:.2e}",
                case.name, case.width
            ));
        }
    }
    writeln!(
        table,
        "worst: tiny-skia dist {:.1e} (at segment middles {:.1e}), area {:.1e}, {} segments; \
         kurbo dist {:.1e}, area {:.1e}, {} segments",
        worst_ts[0], worst_ts[1], worst_ts[2], total_ts, worst_kb[0], worst_kb[2], total_kb
    )
    .unwrap();
    println!("{table}");
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Whether the path has curves, or round joins or caps (whose outlines are curves).
fn curved(case: &Case) -> bool {
    case.join == Join::Round
        || case.cap == Cap::Round
        || case
            .path
            .iter()
            .any(|s| s.segs.iter().any(|g| matches!(g, Seg::Cubic(_))))
}

/// The references see errors: an outline moved by 1e-3 px is 1e-3 px off, a frame without its
/// inner contour has the inner square's area too many.
#[test]
fn references_see_errors() {
    let (a, b) = (pt(10.0, 20.0), pt(70.0, 100.0));
    let seg = Sub {
        segs: vec![Seg::Line(a, b)],
        closed: false,
    };
    let case = base(
        "segment".into(),
        vec![seg.clone()],
        2.0,
        Join::Round,
        Cap::Round,
    );
    let moved: Vec<Contour> = tiny_skia(&case)
        .iter()
        .map(|c| {
            c.iter()
                .map(|s| s.iter().map(|p| [p[0], p[1] + 1e-3]).collect())
                .collect()
        })
        .collect();
    let (d, _) = distance_error(&moved, &seg.segs, 1.0, 1.0);
    assert!((d - 1e-3).abs() < 1e-4, "{d}");
    assert!((fill_area(&moved).unwrap() - (2.0 * 100.0 + PI)).abs() < 1e-3);
    let sq = [[10.0, 10.0], [70.0, 10.0], [70.0, 70.0], [10.0, 70.0]];
    let frame = base(
        "frame".into(),
        vec![polyline(&sq, true)],
        4.0,
        Join::Miter,
        Cap::Butt,
    );
    let outline = kurbo(&frame);
    assert_eq!(outline.len(), 2);
    let full = fill_area(&outline).unwrap();
    assert!((full - polyline_area(&sq, true, 4.0, Join::Miter, Cap::Butt)).abs() < 1e-9);
    let outer = fill_area(&outline[..1])
        .unwrap()
        .max(fill_area(&outline[1..]).unwrap());
    assert!((outer - full - 56.0 * 56.0).abs() < 1e-9, "{outer}");
}
