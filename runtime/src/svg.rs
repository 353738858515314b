//! SVG input: a file loaded with [`usvg`] (the parser of resvg) and converted into native
//! [`Scene`]s that the exact renderer draws with any filter.
//!
//! usvg resolves the document for us: CSS, `use`, `display`/`visibility`, units, basic shapes
//! turned into paths, and gradients brought to user space (`objectBoundingBox` folded into the
//! gradient transform). What is left is a tree of groups and paths made of lines, quadratic and
//! cubic Béziers. This module maps it to pixels as resvg does (same output size rules, pixel
//! `(i, j)` covering `[i, i + 1] × [j, j + 1]`, sRGB colours, source-over composition on a
//! transparent background) and renders it exactly:
//!
//! * **Geometry.** Every control point is mapped by the path's absolute transform followed by
//!   the output scale. Affine maps send Béziers to Béziers, so no approximation is made here.
//!   (usvg itself turns circles, ellipses and arcs into cubics within 0.1 user units.)
//! * **Solid paint.** `fill`/`stroke` colour times `fill-opacity`/`stroke-opacity`, as one shape
//!   of an [`Compose::Over`] scene; consecutive solid shapes share one scene.
//! * **Linear gradients, exactly.** An SVG linear gradient is piecewise linear along its axis
//!   `u`, with the stops and the spread method (pad, reflect, repeat) deciding the pieces. The
//!   shape is cut along every stop line `u = const` that crosses it ([`split_loops`]) into
//!   pieces that each carry one unbounded linear colour (the paper's `C0 + C1 x + C2 y`, for
//!   colour and alpha, premultiplied exactly by the kernels as a quadratic). Cutting a closed
//!   chain at a line and closing each run of it by a chord along that line preserves the
//!   boundary integral exactly (the chords of the two sides cancel), so the pieces add up to the
//!   whole shape; each piece is a single closed loop rendered with the sign it needs
//!   ([`Compose::Sum`] of signed pieces), then the sum is composited source-over. Colour and
//!   alpha are interpolated straight and premultiplied after, as tiny-skia does. A hard stop
//!   (equal offsets) is an exact jump (usvg's `f32::EPSILON` separation of the offsets is
//!   undone); pieces narrower than [`THIN_PIECE`] pixels take their mean colour, since their
//!   slopes would cancel every digit in the kernels' moments.
//! * **Radial gradients, approximately.** Their colour is not polynomial in `x, y`: the shape's
//!   exact filtered coverage is multiplied by the gradient colour evaluated at the pixel centre.
//!   This is exact inside regions of constant colour and an approximation elsewhere (the
//!   filtered colour is replaced by the colour at the filter's centre).
//! * **Strokes.** A stroke becomes a fill outline through tiny-skia's stroker (re-exported by
//!   usvg): widths, joins (`miter-clip` included), caps, miter limits and dashes. The stroker
//!   works in the path's own coordinates (the pen is round in user space; a non-uniform
//!   transform maps the outline afterwards), on the path moved to its centre and scaled up by
//!   `STROKE_OVERSAMPLING` × the device scale so that its tolerances (offset curves and round
//!   joins are approximated by quadratics within a quarter of a unit) are
//!   `1 / (4 · STROKE_OVERSAMPLING)` = 1/4096 device pixels; for outlines more than about 1000
//!   pixels across, whose `f32` coordinates would then be too coarse for that tolerance, by
//!   less ([`stroke_frame`], [`STROKE_MAGNITUDE`]). The outline is filled with the nonzero
//!   rule. The stroker routes inner joins through the path's vertex, which makes a small
//!   self-overlapping loop at every corner;
//!   between two straight segments that loop is removed exactly by trimming both offset lines
//!   to their intersection ([`trim_inner_joins`]), so stroked polygons (every rectangle frame)
//!   stay exact lines and need no boolean operation. The overlaps that remain (inner joins next
//!   to curves, strokes wider than a segment or than a curve's radius of curvature,
//!   self-intersecting or overlapping dashes) are resolved like any other crossing (next
//!   point).
//!
//!   tiny-skia's stroker was kept over kurbo's (`kurbo::stroke`, f64, cubic offsets) on
//!   measurements (`tests/strokers.rs`: both at 1/4096 px, against the exact distance to the
//!   path for round joins and caps and against closed-form areas; widths 0.5 to 26 px; lines,
//!   polylines, frames, a circle, tight S-curves, curvature radius near the half-width,
//!   dashes). On offset curves both stay near the tolerance: tiny-skia at most 2.9e-4 px
//!   (2.4e-4 at the middles of its quadratics, where it checks the tolerance), kurbo 2.5e-4 px
//!   with 3 to 16 times fewer segments. But kurbo 0.13 draws round joins and caps with a fixed
//!   tolerance of 1e-3 of the half-width whatever the tolerance asked (quarter-circle cubics,
//!   2.7e-4 `w/2` off: 1.1e-3 px at `w` = 8, 2.7e-3 px at `w` = 20, 3.5e-3 px at 26), more
//!   than the 1e-3 per pixel the tests ask of strokes, where tiny-skia's stay within 5e-5 px;
//!   and it has no `miter-clip` join. kurbo's f64 would help only straight outlines, where
//!   tiny-skia's `f32` coordinates move the area by up to 5e-4 px² (kurbo: 1e-12).
//! * **Overlapping geometry.** The renderer's per-contour fill-rule weights are exact only for
//!   contours that do not cross. Every fill and stroke outline goes through
//!   [`crate::overlap::resolve`] before it is painted (and before a gradient cuts it): the
//!   contours involved in a crossing (self-intersecting paths, overlapping subpaths, stroke
//!   outlines that overlap themselves) are replaced by non-crossing contours with the same
//!   winding numbers (linesweeper's sweep-line topology; the curves stay quadratics and cubics,
//!   end points within 1e-12 of the drawing's size of the true intersections), under nonzero
//!   and even-odd alike; paths without crossings are left exactly as they are.
//! * **Group opacity** is a layer: the group's content is rendered into its own premultiplied
//!   image and composited with its opacity, source-over.
//!
//! Not supported, reported as an error naming the element: clip paths, masks, filters, blend
//! modes other than normal, patterns, images and text (no fonts are loaded). An SVG that usvg
//! rejects is an error too. Nothing here panics on bad input. `shape-rendering` is ignored:
//! every shape is filtered exactly.

use crate::curve::{Point, Segment};
use crate::kernel::FilterKernels;
use crate::output::Sample;
use crate::render::{self, Image, PreparedScene};
use crate::scene::{Compose, Fill, FillRule, Scene, Shape};
use std::borrow::Cow;
use std::path::Path;
use usvg::tiny_skia_path as tsp;

/// How large the output image is, as resvg's command line chooses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutputSize {
    /// The document's own size (rounded to whole pixels).
    Original,
    /// This width; the height keeps the aspect ratio (rounded up).
    Width(u32),
    /// This height; the width keeps the aspect ratio (rounded up).
    Height(u32),
    /// The largest size with the document's aspect ratio inside `width × height`.
    Fit(u32, u32),
    /// The document's size times this factor (rounded).
    Scale(f64),
}

/// The stroker runs on the path scaled by this factor times the device scale (see the module
/// docs): its quarter-unit tolerances become 1/4096 of a device pixel. (At 64 the stroker's
/// quadratic offsets of curves were measured up to 4e-3 px from the true offset, more than the
/// 1e-3 per pixel the tests ask of strokes; at 1024, at most 2.9e-4 px: tiny-skia checks its
/// tolerance only at the middle of each quadratic, `tests/strokers.rs`.)
pub const STROKE_OVERSAMPLING: f64 = 1024.0;

/// The largest coordinate, in the stroker's units, of a path handed to tiny-skia's stroker
/// ([`stroke_frame`]): 2¹⁹, where `f32`'s spacing is 1/16, a quarter of the stroker's
/// quarter-unit tolerance. Past about 2²¹ the spacing reaches the tolerance, which the stroker
/// then cannot meet: it subdivides without end and misses it. The tiger's strokes (its
/// coordinates scaled by [`STROKE_OVERSAMPLING`] from the origin, up to 7e6 units at 4096 pixels
/// wide) had 16 411, 27 327, 179 230 and 521 496 outline segments at 1024, 2048, 4096 and 8192
/// pixels wide, moved to their centres and so bounded 12 511, 13 174, 14 620 and 15 636; the
/// largest outline at 4096 took 108 MB to resolve. A circle 3600 pixels across stroked 3 px
/// wide had 7243 segments up to 7.8e-3 px from the true outline, 254 within 9.1e-4 px so
/// (`tests/strokers.rs`).
pub const STROKE_MAGNITUDE: f64 = 524_288.0;

/// How [`Document`]'s strokes set up tiny-skia's stroker for a path whose control points lie
/// in `bounds` (`[x0, y0, x1, y1]`, user space) and whose outline reaches at most `reach`
/// beyond them, at `device` pixels a user unit: the centre the path is moved from (to the
/// origin) and the scale `k` it is then stroked at, [`STROKE_OVERSAMPLING`] × `device` (the
/// stroker's tolerance 1/4096 of a device pixel) unless the outline would reach past
/// [`STROKE_MAGNITUDE`], where `k` is the largest that stays within it (the tolerance
/// `reach_px / 2²¹` pixels for an outline reaching `reach_px` device pixels from its centre: a
/// path more than 1000 pixels across).
pub fn stroke_frame(bounds: [f64; 4], reach: f64, device: f64) -> (Point, f64) {
    let centre = [0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3])];
    let half = 0.5 * (bounds[2] - bounds[0]).max(bounds[3] - bounds[1]) + reach;
    let k = (STROKE_OVERSAMPLING * device).min(STROKE_MAGNITUDE / half);
    (centre, k)
}

/// The largest number of pixels of an output image.
const MAX_PIXELS: u64 = 1 << 26;

/// The largest number of colour pieces one gradient may be cut into (a repeated gradient over
/// a large shape can ask for many).
const MAX_GRADIENT_PIECES: usize = 1 << 14;

/// An SVG document converted for rendering: the output size and the paint operations.
#[derive(Clone, Debug)]
pub struct Document {
    /// Output width in pixels.
    pub width: usize,
    /// Output height in pixels.
    pub height: usize,
    items: Vec<Item>,
}

/// One paint operation, composited source-over onto what is below.
#[derive(Clone, Debug)]
enum Item {
    /// Solid shapes, source-over in order (one native scene in `over` mode).
    Over(Part),
    /// One painted element as a sum of signed pieces (a linear gradient cut along its stops).
    Sum(Part),
    /// One shape painted with a radial gradient: exact coverage × colour at pixel centres.
    Radial(Shape, Box<RadialPaint>),
    /// A group with opacity: its content rendered alone, then composited with `opacity`.
    Layer(f64, Vec<Item>),
}

/// A scene of the document (of its size, in its pixels) and its preparation for the window
/// it was last rendered in ([`render::PreparedScene`]: its curves, fill-rule weights and colour
/// polynomials, found once): a document rendered again (`render --repeat`, another filter of
/// the same reach) renders without preparing again. The tiger 1024 pixels wide, coverage on
/// one thread (`polyraster render ghostscript-tiger.svg --width 1024 --coverage --threads 1
/// --repeat 20`): 21.7–23.1 ms a render preparing each time, 9.2–9.6 ms so (its strokes'
/// outlines have hundreds of contours whose weights take winding tests).
struct Part {
    scene: Scene,
    prepared: std::sync::Mutex<Option<([usize; 4], std::sync::Arc<PreparedScene>)>>,
}

impl Part {
    fn new(scene: Scene) -> Part {
        Part {
            scene,
            prepared: Default::default(),
        }
    }

    /// The shapes, to add to (the preparation forgotten).
    fn shapes_mut(&mut self) -> &mut Vec<Shape> {
        *self.prepared.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
        &mut self.scene.shapes
    }

    /// The scene in the window `win` of the document ([`local`]) prepared; once for each
    /// window in a row. The lock is not held while preparing (which runs on the rayon pool,
    /// whose workers may take up another render of the same document meanwhile).
    fn prepared(&self, win: [usize; 4]) -> std::sync::Arc<PreparedScene> {
        let cached = || self.prepared.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cached().as_ref().filter(|(w, _)| *w == win) {
            return p.clone();
        }
        let p = std::sync::Arc::new(PreparedScene::resolved(&local(&self.scene, win)));
        *cached() = Some((win, p.clone()));
        p
    }
}

impl Clone for Part {
    fn clone(&self) -> Part {
        Part::new(self.scene.clone())
    }
}

impl std::fmt::Debug for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.scene.fmt(f)
    }
}

/// A radial gradient in pixel coordinates.
#[derive(Clone, Debug)]
struct RadialPaint {
    /// Pixel coordinates to gradient space.
    inverse: Affine,
    /// `cx, cy, r, fx, fy, fr` in gradient space.
    geometry: [f64; 6],
    ramp: Ramp,
}

/// An affine map `p ↦ (a x + c y + e, b x + d y + f)`, stored as `[a, b, c, d, e, f]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Affine([f64; 6]);

impl Affine {
    fn of(t: tsp::Transform) -> Affine {
        Affine([t.sx, t.ky, t.kx, t.sy, t.tx, t.ty].map(f64::from))
    }

    fn scale(sx: f64, sy: f64) -> Affine {
        Affine([sx, 0.0, 0.0, sy, 0.0, 0.0])
    }

    fn apply(&self, p: Point) -> Point {
        let m = &self.0;
        [
            m[0] * p[0] + m[2] * p[1] + m[4],
            m[1] * p[0] + m[3] * p[1] + m[5],
        ]
    }

    /// `self ∘ other` (apply `other` first).
    fn then_after(&self, other: &Affine) -> Affine {
        let (a, b) = (&self.0, &other.0);
        Affine([
            a[0] * b[0] + a[2] * b[1],
            a[1] * b[0] + a[3] * b[1],
            a[0] * b[2] + a[2] * b[3],
            a[1] * b[2] + a[3] * b[3],
            a[0] * b[4] + a[2] * b[5] + a[4],
            a[1] * b[4] + a[3] * b[5] + a[5],
        ])
    }

    fn determinant(&self) -> f64 {
        self.0[0] * self.0[3] - self.0[1] * self.0[2]
    }

    fn invert(&self) -> Option<Affine> {
        let m = &self.0;
        let det = self.determinant();
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        let (a, b, c, d) = (m[3] / det, -m[1] / det, -m[2] / det, m[0] / det);
        let inv = Affine([a, b, c, d, -(a * m[4] + c * m[5]), -(b * m[4] + d * m[5])]);
        inv.0.iter().all(|v| v.is_finite()).then_some(inv)
    }

    /// The larger of the lengths of the images of the unit axes (tiny-skia's resolution
    /// scale).
    fn max_scale(&self) -> f64 {
        let m = &self.0;
        m[0].hypot(m[2]).max(m[1].hypot(m[3]))
    }
}

/// An affine function `u(x, y) = a x + b y + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear1 {
    /// Coefficient of `x`.
    pub a: f64,
    /// Coefficient of `y`.
    pub b: f64,
    /// Constant.
    pub c: f64,
}

impl Linear1 {
    fn at(&self, p: Point) -> f64 {
        self.a * p[0] + self.b * p[1] + self.c
    }
}

/// A colour ramp along a gradient parameter: straight RGBA `c0 + c1 · u` on each interval.
#[derive(Clone, Debug, PartialEq)]
struct Ramp {
    /// Stop offsets, non-decreasing in `[0, 1]` (at least one).
    offsets: Vec<f64>,
    /// Straight RGBA of each stop, opacities applied.
    colours: Vec<[f64; 4]>,
    spread: usvg::SpreadMethod,
}

/// One interval of a ramp: `[lo, hi]` with straight RGBA `c0 + c1 · u`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Interval {
    lo: f64,
    hi: f64,
    c0: [f64; 4],
    c1: [f64; 4],
}

impl Ramp {
    /// The pattern on `[0, 1]` (before spreading): constant up to the first stop, linear
    /// between stops, constant after the last; zero-length intervals (hard stops) left out.
    fn base(&self) -> Vec<Interval> {
        let (o, c) = (&self.offsets, &self.colours);
        let n = o.len();
        let mut out = Vec::new();
        let constant = |lo: f64, hi: f64, col: [f64; 4]| Interval {
            lo,
            hi,
            c0: col,
            c1: [0.0; 4],
        };
        if o[0] > 0.0 {
            out.push(constant(0.0, o[0], c[0]));
        }
        for k in 0..n - 1 {
            let (lo, hi) = (o[k], o[k + 1]);
            if hi > lo {
                let c1: [f64; 4] = std::array::from_fn(|ch| (c[k + 1][ch] - c[k][ch]) / (hi - lo));
                let c0: [f64; 4] = std::array::from_fn(|ch| c[k][ch] - c1[ch] * lo);
                out.push(Interval { lo, hi, c0, c1 });
            }
        }
        if o[n - 1] < 1.0 {
            out.push(constant(o[n - 1], 1.0, c[n - 1]));
        }
        out
    }

    /// The intervals covering `[umin, umax]`, in increasing order, the spread method applied
    /// (pad extends the end colours to ±∞).
    fn intervals(&self, umin: f64, umax: f64) -> Result<Vec<Interval>, String> {
        let base = self.base();
        let mut out: Vec<Interval> = Vec::new();
        match self.spread {
            usvg::SpreadMethod::Pad => {
                let (first, last) = (self.colours[0], self.colours[self.colours.len() - 1]);
                let lo = self.offsets[0];
                let hi = self.offsets[self.offsets.len() - 1];
                out.push(Interval {
                    lo: f64::NEG_INFINITY,
                    hi: lo,
                    c0: first,
                    c1: [0.0; 4],
                });
                out.extend(base.iter().filter(|i| i.lo >= lo && i.hi <= hi).copied());
                out.push(Interval {
                    lo: hi,
                    hi: f64::INFINITY,
                    c0: last,
                    c1: [0.0; 4],
                });
            }
            spread => {
                let (p0, p1) = (umin.floor(), umax.floor());
                if !(p0.is_finite() && p1.is_finite()) || (p1 - p0) * base.len() as f64 > 1e6 {
                    return Err(format!(
                        "the gradient repeats {} times across the shape, too many to cut",
                        p1 - p0
                    ));
                }
                let mut p = p0;
                while p <= p1 {
                    let mirrored =
                        spread == usvg::SpreadMethod::Reflect && (p as i64).rem_euclid(2) == 1;
                    if mirrored {
                        // c(u) = base(p + 1 − u).
                        for i in base.iter().rev() {
                            out.push(Interval {
                                lo: p + 1.0 - i.hi,
                                hi: p + 1.0 - i.lo,
                                c0: std::array::from_fn(|ch| i.c0[ch] + i.c1[ch] * (p + 1.0)),
                                c1: i.c1.map(|v| -v),
                            });
                        }
                    } else {
                        // c(u) = base(u − p).
                        for i in &base {
                            out.push(Interval {
                                lo: p + i.lo,
                                hi: p + i.hi,
                                c0: std::array::from_fn(|ch| i.c0[ch] - i.c1[ch] * p),
                                c1: i.c1,
                            });
                        }
                    }
                    p += 1.0;
                }
            }
        }
        out.retain(|i| i.hi > umin && i.lo < umax && i.hi > i.lo);
        if out.len() > MAX_GRADIENT_PIECES {
            return Err(format!(
                "the gradient has {} colour pieces across the shape, more than {MAX_GRADIENT_PIECES}",
                out.len()
            ));
        }
        Ok(out)
    }

    /// The straight colour at gradient parameter `t` (spread applied).
    fn colour(&self, t: f64) -> [f64; 4] {
        let t = match self.spread {
            usvg::SpreadMethod::Pad => t,
            usvg::SpreadMethod::Repeat => t - t.floor(),
            usvg::SpreadMethod::Reflect => {
                let m = t.rem_euclid(2.0);
                if m > 1.0 { 2.0 - m } else { m }
            }
        };
        let (o, c) = (&self.offsets, &self.colours);
        if t <= o[0] {
            return c[0];
        }
        for k in 0..o.len() - 1 {
            if t <= o[k + 1] {
                let s = if o[k + 1] > o[k] {
                    (t - o[k]) / (o[k + 1] - o[k])
                } else {
                    1.0
                };
                return std::array::from_fn(|ch| c[k][ch] + s * (c[k + 1][ch] - c[k][ch]));
            }
        }
        c[o.len() - 1]
    }
}

/// Splits closed loops at the line `u = t` into the loops of the part with `u ≤ t` and those
/// of the part with `u ≥ t`.
///
/// Each segment is cut where it crosses the line and each piece is assigned to the side of its
/// midpoint; every maximal run of consecutive pieces on one side is closed by the chord from
/// its end back to its start, which lies on the line. As 1-chains the chords of the two sides
/// cancel (each side's chords join the same crossing points along one line), so the boundary
/// integral of a loop equals the sum over its parts, for any loop, simple or not, whatever its
/// orientation. The loops returned are closed exactly (shared end points).
pub fn split_loops(
    loops: &[Vec<Segment>],
    u: Linear1,
    t: f64,
) -> (Vec<Vec<Segment>>, Vec<Vec<Segment>>) {
    let (mut below, mut above) = (Vec::new(), Vec::new());
    for lp in loops {
        split_loop(lp, u, t, &mut below, &mut above);
    }
    (below, above)
}

fn split_loop(
    lp: &[Segment],
    u: Linear1,
    t: f64,
    below: &mut Vec<Vec<Segment>>,
    above: &mut Vec<Vec<Segment>>,
) {
    // Pieces and their side (true: u ≥ t).
    let mut pieces: Vec<(Segment, bool)> = Vec::with_capacity(lp.len());
    for seg in lp {
        let vals: Vec<f64> = seg.points().iter().map(|&p| u.at(p)).collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo >= t {
            pieces.push((seg.clone(), true));
            continue;
        }
        if hi <= t {
            pieces.push((seg.clone(), false));
            continue;
        }
        // u along the segment is a 1-D curve of the same kind with control values `vals`.
        let useg = match seg {
            Segment::Bezier(_) => Segment::Bezier(vals.iter().map(|&v| [v, 0.0]).collect()),
            Segment::Conic(_, w) => {
                Segment::Conic([[vals[0], 0.0], [vals[1], 0.0], [vals[2], 0.0]], *w)
            }
        };
        let mut ts: Vec<f64> = crate::cut::crossings(&useg, 0, t)
            .into_iter()
            .filter(|&s| s > 0.0 && s < 1.0)
            .collect();
        ts.dedup_by(|b, a| *b <= *a);
        let mut prev = 0.0;
        let first = pieces.len();
        for &s in ts.iter().chain([1.0].iter()) {
            if s <= prev {
                continue;
            }
            let mut sub = if prev == 0.0 && s == 1.0 {
                seg.clone()
            } else {
                seg.subsegment(prev, s)
            };
            // Pieces of one segment share their end points exactly.
            if pieces.len() > first {
                let end = pieces[pieces.len() - 1].0.end();
                sub.set_start(end);
            }
            if s == 1.0 {
                sub.set_end(seg.end());
            }
            let side = u.at(sub.eval(0.5)) >= t;
            pieces.push((sub, side));
            prev = s;
        }
        if pieces.len() > first {
            pieces[first].0.set_start(seg.start());
        }
    }
    if pieces.is_empty() {
        return;
    }
    let n = pieces.len();
    let Some(start) = (0..n).find(|&k| pieces[k].1 != pieces[(k + n - 1) % n].1) else {
        // The whole loop on one side.
        let out = if pieces[0].1 { above } else { below };
        out.push(lp.to_vec());
        return;
    };
    let mut run: Vec<Segment> = Vec::new();
    let mut side = pieces[start].1;
    let close = |run: &mut Vec<Segment>, side: bool, below: &mut Vec<_>, above: &mut Vec<_>| {
        let (a, b) = (run[run.len() - 1].end(), run[0].start());
        if a != b {
            run.push(Segment::line(a, b));
        }
        let out: &mut Vec<Vec<Segment>> = if side { above } else { below };
        out.push(std::mem::take(run));
    };
    for k in 0..n {
        let (seg, s) = &pieces[(start + k) % n];
        if *s != side && !run.is_empty() {
            close(&mut run, side, below, above);
        }
        side = *s;
        run.push(seg.clone());
    }
    if !run.is_empty() {
        close(&mut run, side, below, above);
    }
}

/// Colour pieces narrower than this (in pixels) are painted with their mean colour: their
/// linear colour's slopes would be so steep that the kernels' polynomial moments, taken about
/// the image origin, lose every digit to cancellation. The error per pixel is below the
/// piece's width (a fraction of 1e-4 of the colour step).
pub const THIN_PIECE: f64 = 1e-4;

/// The straight colour whose premultiplied value is the mean premultiplied colour across an
/// interval (colour and alpha linear across it, so their product's mean has a `Δc Δa / 12`
/// term).
fn thin_mean(iv: &Interval) -> [f64; 4] {
    let at = |u: f64| -> [f64; 4] { std::array::from_fn(|ch| iv.c0[ch] + iv.c1[ch] * u) };
    let (l, h) = (at(iv.lo), at(iv.hi));
    let alpha = 0.5 * (l[3] + h[3]);
    let mut out = [0.0, 0.0, 0.0, alpha];
    if alpha > 0.0 {
        for ch in 0..3 {
            let (dc, da) = (h[ch] - l[ch], h[3] - l[3]);
            let mean = l[ch] * l[3] + 0.5 * (l[ch] * da + l[3] * dc) + dc * da / 3.0;
            out[ch] = mean / alpha;
        }
    }
    out
}

/// Cuts a shape along the lines `u = lo, hi` of every interval of a colour ramp and returns
/// the signed single-loop shapes whose [`Compose::Sum`] is the shape painted with the ramp's
/// colour `c0 + c1 · u(x, y)` (straight RGBA), exactly.
///
/// The renderer integrates contour `C` of a shape with its fill-rule weight `w_C`
/// ([`render::contour_weights`]); a shape made of one loop `L` alone is integrated with weight
/// `sign(area L)`. So each loop cut from `C` becomes one shape whose alpha is multiplied by
/// `w_C · sign(area L)`, and the sum of the loops is the weighted sum over the contours the
/// renderer would compute for the uncut shape, restricted to each interval.
fn gradient_pieces(shape: &Shape, u: Linear1, ramp: &Ramp) -> Result<Vec<Shape>, String> {
    let weights = render::contour_weights(shape);
    let vals = shape
        .contours
        .iter()
        .flatten()
        .flat_map(Segment::points)
        .map(|&p| u.at(p));
    let (umin, umax) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if umin > umax {
        return Ok(Vec::new());
    }
    if !(umin.is_finite() && umax.is_finite()) {
        return Err("the gradient is not finite over the shape".into());
    }
    let intervals = ramp.intervals(umin, umax)?;
    let mut out = Vec::new();
    for (contour, &w) in shape.contours.iter().zip(&weights) {
        if w == 0.0 {
            continue;
        }
        let mut rest = vec![contour.clone()];
        for (k, iv) in intervals.iter().enumerate() {
            let mine = if k + 1 < intervals.len() {
                let (b, a) = split_loops(&rest, u, iv.hi);
                rest = a;
                b
            } else {
                std::mem::take(&mut rest)
            };
            let width = (iv.hi - iv.lo) / u.a.hypot(u.b);
            let (c0, c1) = if width < THIN_PIECE {
                (thin_mean(iv), [0.0; 4])
            } else {
                (iv.c0, iv.c1)
            };
            let iv = Interval { c0, c1, ..*iv };
            let constant = iv.c1.iter().all(|&v| v == 0.0);
            for lp in mine {
                let area = render::signed_area(&lp);
                if area == 0.0 || !area.is_finite() {
                    continue;
                }
                let sign = w * area.signum();
                let fill = if constant {
                    let c = iv.c0;
                    Fill::Solid([c[0], c[1], c[2], sign * c[3]])
                } else {
                    // Straight colour c0 + c1 (a x + b y + c) at the origin, with its slopes.
                    let colour: [f64; 4] = std::array::from_fn(|ch| iv.c0[ch] + iv.c1[ch] * u.c);
                    let dx: [f64; 4] = std::array::from_fn(|ch| iv.c1[ch] * u.a);
                    let dy: [f64; 4] = std::array::from_fn(|ch| iv.c1[ch] * u.b);
                    Fill::Linear {
                        origin: [0.0, 0.0],
                        color: [colour[0], colour[1], colour[2], sign * colour[3]],
                        dx: [dx[0], dx[1], dx[2], sign * dx[3]],
                        dy: [dy[0], dy[1], dy[2], sign * dy[3]],
                    }
                };
                out.push(Shape {
                    fill,
                    fill_rule: FillRule::NonZero,
                    contours: vec![lp],
                });
            }
        }
    }
    Ok(out)
}

/// The closed contours of a tiny-skia path, every point mapped by `m`; open subpaths are
/// closed by a line (as a fill closes them), zero-length lines dropped.
fn contours(path: &tsp::Path, m: &Affine) -> Vec<Vec<Segment>> {
    let mut out: Vec<Vec<Segment>> = Vec::new();
    let mut current: Vec<Segment> = Vec::new();
    let (mut start, mut last) = ([0.0; 2], [0.0; 2]);
    let map = |q: tsp::Point| m.apply([f64::from(q.x), f64::from(q.y)]);
    let close = |current: &mut Vec<Segment>, out: &mut Vec<Vec<Segment>>, last: Point, start| {
        if current.is_empty() {
            return;
        }
        if last != start {
            current.push(Segment::line(last, start));
        }
        out.push(std::mem::take(current));
    };
    for seg in path.segments() {
        match seg {
            tsp::PathSegment::MoveTo(a) => {
                close(&mut current, &mut out, last, start);
                start = map(a);
                last = start;
            }
            tsp::PathSegment::LineTo(a) => {
                let a = map(a);
                if a != last {
                    current.push(Segment::line(last, a));
                }
                last = a;
            }
            tsp::PathSegment::QuadTo(a, b) => {
                let (a, b) = (map(a), map(b));
                current.push(Segment::Bezier(vec![last, a, b]));
                last = b;
            }
            tsp::PathSegment::CubicTo(a, b, c) => {
                let (a, b, c) = (map(a), map(b), map(c));
                current.push(Segment::Bezier(vec![last, a, b, c]));
                last = c;
            }
            tsp::PathSegment::Close => {
                close(&mut current, &mut out, last, start);
                last = start;
            }
        }
    }
    close(&mut current, &mut out, last, start);
    out
}

/// Removes the detours through the vertex that the stroker makes at inner joins between two
/// straight segments: the pattern `A → X`, `X → P`, `P → Y`, `Y → B` of lines with
/// `|X − P| = |P − Y| = radius` (the two offset lines overshooting the inner corner, joined
/// through the pivot `P`) becomes `A → C`, `C → B` where `C` is the intersection of the two
/// offset lines, when it lies on both. The detour encloses a small loop that overlaps the rest
/// of the outline; trimmed, the outline of a stroked polygon has no self-overlap.
pub fn trim_inner_joins(contour: &mut Vec<Segment>, radius: f64) {
    let is_line = |s: &Segment| matches!(s, Segment::Bezier(p) if p.len() == 2);
    let near = |a: Point, b: Point| {
        let d = (a[0] - b[0]).hypot(a[1] - b[1]);
        (d - radius).abs() <= 1e-3 * radius
    };
    let mut k = 0;
    while contour.len() >= 5 && k < contour.len() {
        let n = contour.len();
        let idx = [k, (k + 1) % n, (k + 2) % n, (k + 3) % n];
        let [prev, d1, d2, next] = idx.map(|i| &contour[i]);
        let detour = is_line(prev)
            && is_line(d1)
            && is_line(d2)
            && is_line(next)
            && near(d1.start(), d1.end())
            && near(d2.start(), d2.end());
        if detour {
            let (a, x) = (prev.start(), prev.end());
            let (y, b) = (next.start(), next.end());
            // a + s (x − a) = y + r (b − y).
            let (ux, uy) = (x[0] - a[0], x[1] - a[1]);
            let (vx, vy) = (b[0] - y[0], b[1] - y[1]);
            let den = ux * vy - uy * vx;
            let (wx, wy) = (y[0] - a[0], y[1] - a[1]);
            let s = (wx * vy - wy * vx) / den;
            let r = (wx * uy - wy * ux) / den;
            if den.abs() > 1e-12 * (ux.hypot(uy) * vx.hypot(vy))
                && (0.0..=1.0).contains(&s)
                && (0.0..=1.0).contains(&r)
                && s > 0.0
                && r < 1.0
            {
                let c = [a[0] + s * ux, a[1] + s * uy];
                contour[idx[0]] = Segment::line(a, c);
                contour[idx[3]] = Segment::line(c, b);
                // Remove the two detour lines (higher index first).
                let (i1, i2) = (idx[1], idx[2]);
                contour.remove(i1.max(i2));
                contour.remove(i1.min(i2));
                if i1.min(i2) < k {
                    k = k.saturating_sub(1);
                }
                continue;
            }
        }
        k += 1;
    }
}

/// The outline of a stroke as closed contours in pixel coordinates (see the module docs).
fn stroke_outline(data: &tsp::Path, stroke: &usvg::Stroke, m: &Affine) -> Vec<Vec<Segment>> {
    let device = m.max_scale();
    if !(device.is_finite() && device > 0.0) {
        return Vec::new();
    }
    let b = data.bounds();
    let bounds = [b.left(), b.top(), b.right(), b.bottom()].map(f64::from);
    let reach = f64::from(stroke.width().get()) * f64::from(stroke.miterlimit().get()).max(1.5);
    let (centre, k) = stroke_frame(bounds, reach, device);
    let centre = centre.map(|c| c as f32);
    let k = k as f32;
    // Moved first (the translation exact or nearly: the moved path is no larger), then scaled.
    let Some(mut path) = data
        .clone()
        .transform(tsp::Transform::from_translate(-centre[0], -centre[1]))
    else {
        return Vec::new();
    };
    if let Some(array) = stroke.dasharray()
        && let Some(dash) = tsp::StrokeDash::new(array.to_vec(), stroke.dashoffset())
    {
        match path.dash(&dash, k) {
            Some(p) => path = p,
            None => return Vec::new(),
        }
    }
    let Some(path) = path.transform(tsp::Transform::from_scale(k, k)) else {
        return Vec::new();
    };
    let mut pen = stroke.to_tiny_skia();
    pen.dash = None;
    pen.width *= k;
    let Some(outline) = path.stroke(&pen, 1.0) else {
        return Vec::new();
    };
    let mut cs = contours(&outline, &Affine::scale(1.0, 1.0));
    let radius = f64::from(pen.width) / 2.0;
    for c in &mut cs {
        trim_inner_joins(c, radius);
    }
    let [cx, cy] = centre.map(f64::from);
    let back = m
        .then_after(&Affine([1.0, 0.0, 0.0, 1.0, cx, cy]))
        .then_after(&Affine::scale(1.0 / f64::from(k), 1.0 / f64::from(k)));
    cs.iter()
        .map(|c| c.iter().map(|s| s.map(|p| back.apply(p))).collect())
        .collect()
}

/// The contours with their crossings resolved ([`crate::overlap::resolve`]), the same winding
/// numbers everywhere; unchanged when none cross.
fn resolved(contours: Vec<Vec<Segment>>, fill_rule: FillRule) -> Result<Vec<Vec<Segment>>, String> {
    let shape = Shape {
        fill: Fill::Solid([0.0; 4]),
        fill_rule,
        contours,
    };
    Ok(match crate::overlap::resolve(&shape)? {
        Some(s) => s.contours,
        None => shape.contours,
    })
}

/// A fill's rule.
fn fill_rule(f: &usvg::Fill) -> FillRule {
    match f.rule() {
        usvg::FillRule::NonZero => FillRule::NonZero,
        usvg::FillRule::EvenOdd => FillRule::EvenOdd,
    }
}

fn colour(c: usvg::Color, opacity: f64) -> [f64; 4] {
    [
        f64::from(c.red) / 255.0,
        f64::from(c.green) / 255.0,
        f64::from(c.blue) / 255.0,
        opacity,
    ]
}

fn ramp(g: &usvg::BaseGradient, opacity: f64) -> Result<Ramp, String> {
    let stops = g.stops();
    if stops.is_empty() {
        return Err(format!("gradient '{}' has no stops", g.id()));
    }
    let mut offsets: Vec<f64> = Vec::with_capacity(stops.len());
    for s in stops {
        let o = f64::from(s.offset().get()).clamp(0.0, 1.0);
        offsets.push(o.max(offsets.last().copied().unwrap_or(0.0)));
    }
    // usvg separates equal offsets (a hard stop) by `f32::EPSILON`, for renderers that cannot
    // draw a jump; a jump is exact here, so the separation is undone.
    for k in (0..offsets.len() - 1).rev() {
        if offsets[k + 1] - offsets[k] <= 2.0 * f64::from(f32::EPSILON) {
            offsets[k] = offsets[k + 1];
        }
    }
    Ok(Ramp {
        offsets,
        colours: stops
            .iter()
            .map(|s| colour(s.color(), f64::from(s.opacity().get()) * opacity))
            .collect(),
        spread: g.spread_method(),
    })
}

/// Converts the usvg tree into paint operations in pixel coordinates.
struct Converter {
    /// Root coordinates (the document's size) to pixels.
    output: Affine,
    width: usize,
    height: usize,
    /// Every path's outlines, found before the conversion ([`Converter::outlines`]), each
    /// taken out as its path is converted.
    outlines: std::sync::Mutex<std::collections::HashMap<OutlineKey, Outline>>,
}

/// A path (by its address in the tree) and which of its outlines: fill or stroke (`true`).
type OutlineKey = (usize, bool);

/// A path's fill or stroke outline in pixels, its crossings resolved for its fill rule
/// ([`resolved`]); `None` where nothing is painted (no such paint, no opacity, no contours).
type Outline = Option<Result<Vec<Vec<Segment>>, String>>;

/// Why the group `g` cannot be converted, if it cannot (the error [`Converter::group`] stops at).
fn unsupported(g: &usvg::Group) -> Option<String> {
    let what = || describe("group", g.id(), "");
    if g.clip_path().is_some() {
        Some(format!("{}: clip paths are not supported yet", what()))
    } else if g.mask().is_some() {
        Some(format!("{}: masks are not supported yet", what()))
    } else if !g.filters().is_empty() {
        Some(format!("{}: filters are not supported", what()))
    } else if g.blend_mode() != usvg::BlendMode::Normal {
        Some(format!(
            "{}: blend mode {} is not supported",
            what(),
            g.blend_mode()
        ))
    } else {
        None
    }
}

/// How errors name an element: by its id, else by the id of the group holding it (usvg moves
/// the id of an `<image>` or a `<use>` to a group it creates).
fn describe(kind: &str, id: &str, parent: &str) -> String {
    match (id.is_empty(), parent.is_empty()) {
        (false, _) => format!("{kind} '{id}'"),
        (true, false) => format!("{kind} in group '{parent}'"),
        (true, true) => format!("an unnamed {kind}"),
    }
}

impl Converter {
    fn group(&self, g: &usvg::Group, out: &mut Vec<Item>) -> Result<(), String> {
        for node in g.children() {
            match node {
                usvg::Node::Group(g) => {
                    if let Some(e) = unsupported(g) {
                        return Err(e);
                    }
                    let opacity = f64::from(g.opacity().get());
                    if opacity == 1.0 {
                        self.group(g, out)?;
                    } else {
                        let mut inner = Vec::new();
                        self.group(g, &mut inner)?;
                        if !inner.is_empty() && opacity > 0.0 {
                            out.push(Item::Layer(opacity, inner));
                        }
                    }
                }
                usvg::Node::Path(p) => self.path(p, g.id(), out)?,
                usvg::Node::Image(i) => {
                    return Err(format!(
                        "{}: images are not supported",
                        describe("image", i.id(), g.id())
                    ));
                }
                usvg::Node::Text(t) => {
                    return Err(format!(
                        "{}: text is not supported (no fonts are loaded)",
                        describe("text", t.id(), g.id())
                    ));
                }
            }
        }
        Ok(())
    }

    fn path(&self, p: &usvg::Path, parent: &str, out: &mut Vec<Item>) -> Result<(), String> {
        let Some(m) = self.pixels(p) else {
            return Ok(());
        };
        let what = || describe("path", p.id(), parent);
        let fill = |out: &mut Vec<Item>| -> Result<(), String> {
            let (Some(f), Some(cs)) = (p.fill(), self.take_outline(p, false)) else {
                return Ok(());
            };
            let opacity = f64::from(f.opacity().get());
            cs.and_then(|cs| self.paint(f.paint(), opacity, fill_rule(f), cs, &m, out))
                .map_err(|e| format!("{}: fill: {e}", what()))
        };
        let stroke = |out: &mut Vec<Item>| -> Result<(), String> {
            let (Some(s), Some(cs)) = (p.stroke(), self.take_outline(p, true)) else {
                return Ok(());
            };
            let opacity = f64::from(s.opacity().get());
            cs.and_then(|cs| self.paint(s.paint(), opacity, FillRule::NonZero, cs, &m, out))
                .map_err(|e| format!("{}: stroke: {e}", what()))
        };
        match p.paint_order() {
            usvg::PaintOrder::FillAndStroke => {
                fill(out)?;
                stroke(out)
            }
            usvg::PaintOrder::StrokeAndFill => {
                stroke(out)?;
                fill(out)
            }
        }
    }

    /// A path's map from its user space to pixels; `None` if it is hidden or the map is not
    /// invertible (nothing is painted).
    fn pixels(&self, p: &usvg::Path) -> Option<Affine> {
        let m = self.output.then_after(&Affine::of(p.abs_transform()));
        (p.is_visible() && m.invert().is_some()).then_some(m)
    }

    /// [`Outline`]: the fill (`stroke` false) or stroke outline of `p`.
    fn outline(&self, p: &usvg::Path, stroke: bool) -> Outline {
        let m = self.pixels(p)?;
        let (contours, rule) = if stroke {
            let s = p.stroke().filter(|s| s.opacity().get() > 0.0)?;
            (stroke_outline(p.data(), s, &m), FillRule::NonZero)
        } else {
            let f = p.fill().filter(|f| f.opacity().get() > 0.0)?;
            (contours(p.data(), &m), fill_rule(f))
        };
        (!contours.is_empty()).then(|| resolved(contours, rule))
    }

    /// [`Converter::outline`] as found beforehand ([`Converter::outlines`]), or now.
    fn take_outline(&self, p: &usvg::Path, stroke: bool) -> Outline {
        let key = (std::ptr::from_ref(p) as usize, stroke);
        let found = self.outlines.lock().map(|mut all| all.remove(&key));
        match found.ok().flatten() {
            Some(found) => found,
            None => self.outline(p, stroke),
        }
    }

    /// Every outline of the paths under `root` ([`Converter::outline`]), found in parallel
    /// (rayon): outlining the strokes and resolving the outlines' crossings
    /// ([`crate::overlap::resolve`]) are most of a conversion's work (the tiger: 72 % of a
    /// `polyraster render` of it 1024 pixels wide, all but 10 ms of its 0.67 s), each path's
    /// on its own. Converted in the document's order after, as each path is reached. Only
    /// the paths before the first element the conversion stops at ([`unsupported`], images,
    /// text) are outlined: no path after it is reached.
    fn outlines(&self, root: &usvg::Group) -> std::collections::HashMap<OutlineKey, Outline> {
        use rayon::prelude::*;
        /// The paths under `g` in the conversion's order into `all`; false at an element the
        /// conversion stops at.
        fn paths<'t>(g: &'t usvg::Group, all: &mut Vec<&'t usvg::Path>) -> bool {
            g.children().iter().all(|node| match node {
                usvg::Node::Group(g) => unsupported(g).is_none() && paths(g, all),
                usvg::Node::Path(p) => {
                    all.push(p);
                    true
                }
                usvg::Node::Image(_) | usvg::Node::Text(_) => false,
            })
        }
        let mut all = Vec::new();
        paths(root, &mut all);
        all.par_iter()
            .flat_map_iter(|&p| [false, true].map(|stroke| (p, stroke)))
            .map(|(p, stroke)| {
                let key = (std::ptr::from_ref(p) as usize, stroke);
                (key, self.outline(p, stroke))
            })
            .collect()
    }

    /// Adds the paint operation for `contours` (pixel coordinates, resolved for `fill_rule`)
    /// painted with `paint`; `m` maps the path's user space to pixels.
    fn paint(
        &self,
        paint: &usvg::Paint,
        opacity: f64,
        fill_rule: FillRule,
        contours: Vec<Vec<Segment>>,
        m: &Affine,
        out: &mut Vec<Item>,
    ) -> Result<(), String> {
        let shape = |fill| Shape {
            fill,
            fill_rule,
            contours,
        };
        match paint {
            usvg::Paint::Color(c) => {
                self.push_solid(shape(Fill::Solid(colour(*c, opacity))), out);
            }
            usvg::Paint::LinearGradient(g) => {
                let ramp = ramp(g, opacity)?;
                // Gradient space → pixels, then pixels → gradient space.
                let to_pixels = m.then_after(&Affine::of(g.transform()));
                let Some(inv) = to_pixels.invert() else {
                    return Err(format!(
                        "linear gradient '{}': its transform is not invertible",
                        g.id()
                    ));
                };
                let [x1, y1, x2, y2] = [g.x1(), g.y1(), g.x2(), g.y2()].map(f64::from);
                let (dx, dy) = (x2 - x1, y2 - y1);
                let len2 = dx * dx + dy * dy;
                let s = shape(Fill::Solid([0.0; 4]));
                if !(len2 > 0.0 && len2.is_finite()) {
                    // A zero-length gradient vector paints the last stop's colour.
                    let c = ramp.colours[ramp.colours.len() - 1];
                    let s = Shape {
                        fill: Fill::Solid(c),
                        ..s
                    };
                    self.push_solid(s, out);
                    return Ok(());
                }
                // u(q) = ((q − p1) · d) / |d|² in gradient space, q = inv(p).
                let i = &inv.0;
                let u = Linear1 {
                    a: (i[0] * dx + i[1] * dy) / len2,
                    b: (i[2] * dx + i[3] * dy) / len2,
                    c: ((i[4] - x1) * dx + (i[5] - y1) * dy) / len2,
                };
                let pieces = gradient_pieces(&s, u, &ramp)
                    .map_err(|e| format!("linear gradient '{}': {e}", g.id()))?;
                if !pieces.is_empty() {
                    out.push(Item::Sum(Part::new(self.scene(Compose::Sum, pieces))));
                }
            }
            usvg::Paint::RadialGradient(g) => {
                let ramp = ramp(g, opacity)?;
                let to_pixels = m.then_after(&Affine::of(g.transform()));
                let Some(inverse) = to_pixels.invert() else {
                    return Err(format!(
                        "radial gradient '{}': its transform is not invertible",
                        g.id()
                    ));
                };
                let geometry =
                    [g.cx(), g.cy(), g.r().get(), g.fx(), g.fy(), g.fr().get()].map(f64::from);
                out.push(Item::Radial(
                    shape(Fill::Solid([1.0; 4])),
                    Box::new(RadialPaint {
                        inverse,
                        geometry,
                        ramp,
                    }),
                ));
            }
            usvg::Paint::Pattern(pt) => {
                return Err(format!("pattern '{}' is not supported", pt.id()));
            }
        }
        Ok(())
    }

    /// A shape of solid paint source-over onto what `out` paints: into the source-over scene
    /// just before it, or a new one.
    fn push_solid(&self, s: Shape, out: &mut Vec<Item>) {
        if let Some(Item::Over(part)) = out.last_mut() {
            part.shapes_mut().push(s);
        } else {
            out.push(Item::Over(Part::new(self.scene(Compose::Over, vec![s]))));
        }
    }

    fn scene(&self, compose: Compose, shapes: Vec<Shape>) -> Scene {
        Scene {
            width: self.width,
            height: self.height,
            background: [0.0; 4],
            compose,
            shapes,
        }
    }
}

/// The output size in pixels for a document of size `w × h`, as resvg's command line computes
/// it (tiny-skia's `IntSize` rules, in `f32` like resvg).
pub fn output_size(w: f32, h: f32, size: OutputSize) -> Result<(u32, u32), String> {
    let (iw, ih) = ((w.round() as u32).max(1), (h.round() as u32).max(1));
    let (out_w, out_h) = match size {
        OutputSize::Original => (iw, ih),
        OutputSize::Width(nw) => (nw, (nw as f32 * ih as f32 / iw as f32).ceil() as u32),
        OutputSize::Height(nh) => ((nh as f32 * iw as f32 / ih as f32).ceil() as u32, nh),
        OutputSize::Fit(fw, fh) => {
            let rw = (fh as f32 * iw as f32 / ih as f32).ceil() as u32;
            if rw >= fw {
                (fw, (fw as f32 * ih as f32 / iw as f32).ceil() as u32)
            } else {
                (rw, fh)
            }
        }
        OutputSize::Scale(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("the scale must be a positive number, not {s}"));
            }
            (
                (iw as f64 * s).round() as u32,
                (ih as f64 * s).round() as u32,
            )
        }
    };
    if out_w == 0 || out_h == 0 {
        return Err(format!("the output size {out_w}×{out_h} is empty"));
    }
    if u64::from(out_w) * u64::from(out_h) > MAX_PIXELS {
        return Err(format!(
            "the output size {out_w}×{out_h} is above the limit of {MAX_PIXELS} pixels"
        ));
    }
    Ok((out_w, out_h))
}

/// Parses SVG data (plain or gzip-compressed) and converts it for an output of `size`.
/// `resources` is the directory relative references resolve against. Errors name the element
/// and the problem, not the file (see [`load`]).
pub fn parse(data: &[u8], resources: Option<&Path>, size: OutputSize) -> Result<Document, String> {
    let opt = usvg::Options {
        resources_dir: resources.map(Path::to_path_buf),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_data(data, &opt).map_err(|e| format!("not a valid SVG: {e}"))?;
    let ts = tree.size();
    let (w, h) = output_size(ts.width(), ts.height(), size)?;
    let mut converter = Converter {
        output: Affine::scale(
            f64::from(w as f32 / ts.width()),
            f64::from(h as f32 / ts.height()),
        ),
        width: w as usize,
        height: h as usize,
        outlines: Default::default(),
    };
    let outlines = converter.outlines(tree.root());
    converter.outlines = std::sync::Mutex::new(outlines);
    let mut items = Vec::new();
    converter.group(tree.root(), &mut items)?;
    debug_assert!(
        converter
            .outlines
            .lock()
            .is_ok_and(|left| left.values().all(Option::is_none)),
        "an outline found beforehand was not used"
    );
    Ok(Document {
        width: w as usize,
        height: h as usize,
        items,
    })
}

/// How [`Document::samples_into`] makes samples: a prepared scene rendered into them, and
/// `f64` values (a canvas) converted into them.
type Samples<T> = (
    fn(&PreparedScene, &dyn FilterKernels, &mut Vec<T>),
    fn(&mut [T], &[f64]),
);

/// Loads an SVG file; every error starts with the file's name.
pub fn load(path: &Path, size: OutputSize) -> Result<Document, String> {
    let named = |e: String| format!("{}: {e}", path.display());
    let data = std::fs::read(path).map_err(|e| named(e.to_string()))?;
    parse(&data, path.parent(), size).map_err(named)
}

/// A canvas pixel of [`Document::render_items`]: premultiplied RGBA, or the alpha alone (a
/// coverage mask, [`Document::render_mask`]), which source-over composites by the same
/// formula as RGBA's alpha channel.
trait Pixel: Copy + Send {
    const ZERO: Self;
    /// `opacity · s + (1 − opacity · s_alpha) · self` (premultiplied).
    fn over(&mut self, s: &Self, opacity: f64);
    /// A prepared scene rendered in these pixels.
    fn scene(scene: &PreparedScene, kernels: &dyn FilterKernels) -> Vec<Self>;
    /// The premultiplied pixel of the straight colour `c` with the coverage `v`.
    fn painted(c: [f64; 4], v: f64) -> Self;
}

impl Pixel for [f64; 4] {
    const ZERO: Self = [0.0; 4];

    fn over(&mut self, s: &Self, opacity: f64) {
        let keep = 1.0 - opacity * s[3];
        for k in 0..4 {
            self[k] = opacity * s[k] + keep * self[k];
        }
    }

    fn scene(scene: &PreparedScene, kernels: &dyn FilterKernels) -> Vec<Self> {
        let mut image = Image::default();
        render::render_prepared_into(scene, kernels, &mut image);
        image.pixels
    }

    fn painted(c: [f64; 4], v: f64) -> Self {
        let a = c[3] * v;
        [c[0] * a, c[1] * a, c[2] * a, a]
    }
}

impl Pixel for f64 {
    const ZERO: Self = 0.0;

    fn over(&mut self, s: &Self, opacity: f64) {
        *self = opacity * s + (1.0 - opacity * s) * *self;
    }

    fn scene(scene: &PreparedScene, kernels: &dyn FilterKernels) -> Vec<Self> {
        let mut mask = Vec::new();
        render::render_mask_prepared_into(scene, kernels, &mut mask);
        mask
    }

    fn painted(c: [f64; 4], v: f64) -> Self {
        c[3] * v
    }
}

/// `dst = opacity · src + (1 − opacity · src.alpha) · dst` per pixel (premultiplied), `src`
/// covering the window `[x0, y0, x1, y1)` of `dst`, whose rows are `width` long.
fn composite<P: Pixel>(dst: &mut [P], width: usize, src: &[P], win: [usize; 4], opacity: f64) {
    let ww = win[2] - win[0];
    for (y, row) in src.chunks(ww).enumerate() {
        let at = (win[1] + y) * width + win[0];
        for (d, s) in dst[at..at + ww].iter_mut().zip(row) {
            d.over(s, opacity);
        }
    }
}

impl Document {
    /// The document as one native scene of its size, if it is one: solid paint alone (fills,
    /// and strokes as their outlines; crossing contours resolved), source-over, as the tiger
    /// is. `None` for a document with gradients or groups with opacity (several items
    /// composited) and for an empty one. Rendering it ([`render::render`]) gives what
    /// [`Document::render`] does.
    pub fn scene(&self) -> Option<&Scene> {
        match &self.items[..] {
            [Item::Over(part)] => Some(&part.scene),
            _ => None,
        }
    }

    /// Renders the document with a filter on the current rayon pool: premultiplied RGBA on a
    /// transparent background.
    pub fn render(&self, kernels: &dyn FilterKernels) -> Result<Image, String> {
        let pixels = self.render_items(&self.items, kernels)?;
        Ok(Image {
            width: self.width,
            height: self.height,
            pixels,
        })
    }

    /// The alpha channel of [`Document::render`] alone, row-major, rendered as coverage masks
    /// (one `f64` a pixel rather than four, [`render::render_mask_prepared_into`]) and composited
    /// as the alpha channel is. Equal to that alpha channel but for rounding (a mask's exact
    /// 1s, see `render::unsettled_rows`). [`Document::render_mask_into`] stores it in other
    /// sample types, for most documents with less memory.
    pub fn render_mask(&self, kernels: &dyn FilterKernels) -> Result<Vec<f64>, String> {
        self.render_items(&self.items, kernels)
    }

    /// [`Document::render_mask`] stored as `T` in `out` (resized to `width × height`, every
    /// value overwritten): each value rounded once from the `f64` mask. A document of solid
    /// shapes alone (one source-over scene, as the tiger is) renders straight into `out` band
    /// by band as a native scene does ([`render::render_mask_prepared_into`]), with no
    /// image-sized `f64` canvas: `polyraster render --coverage` of the tiger 4096 pixels wide
    /// into OpenEXR (`f32`, 64 MiB) peaked at 1.24 GB resident as RGBA, 0.33 GB as an `f64`
    /// mask, 95 MB so (with its strokes' outlines bounded, [`STROKE_MAGNITUDE`]). Other
    /// documents composite their items on the canvas, converted at the end.
    pub fn render_mask_into<T: Sample>(
        &self,
        kernels: &dyn FilterKernels,
        out: &mut Vec<T>,
    ) -> Result<(), String> {
        let canvas = || self.render_mask(kernels);
        let scene = render::render_mask_prepared_into;
        self.samples_into(kernels, out, (scene, T::from_f64s), canvas)
    }

    /// [`Document::render`]'s premultiplied RGBA stored as `T` in `out` (resized to `4 ×
    /// width × height` values, `r, g, b, a` a pixel; every value overwritten): each value
    /// rounded once from the `f64` image (each pixel, for [`crate::output::Straight8`]). A document of solid shapes alone (one source-over
    /// scene, as the tiger is) renders straight into `out` band by band as a native scene
    /// does ([`render::render_prepared_rgba_into`]), with no image-sized `f64` canvas: the
    /// tiger 4096 pixels wide into OpenEXR (`f32`, 256 MiB) peaked at 806 MB resident through
    /// [`Document::render`], 305 MB so. Other documents composite their items on the canvas,
    /// converted at the end.
    pub fn render_rgba_into<T: Sample>(
        &self,
        kernels: &dyn FilterKernels,
        out: &mut Vec<T>,
    ) -> Result<(), String> {
        let canvas = || Ok(self.render(kernels)?.pixels.into_flattened());
        let scene = render::render_prepared_rgba_into;
        self.samples_into(kernels, out, (scene, T::from_rgba_f64s), canvas)
    }

    /// [`Document::render_mask_into`] and [`Document::render_rgba_into`]: a document of one
    /// source-over scene by `scene` (the render of its prepared scene into samples), any
    /// other through `canvas` (its `f64` values), converted by `convert`.
    fn samples_into<T: Sample>(
        &self,
        kernels: &dyn FilterKernels,
        out: &mut Vec<T>,
        (scene, convert): Samples<T>,
        canvas: impl FnOnce() -> Result<Vec<f64>, String>,
    ) -> Result<(), String> {
        if let [Item::Over(one)] = &self.items[..] {
            supports_cubics(kernels)?;
            let scene_px = [0, 0, self.width, self.height];
            scene(&one.prepared(scene_px), kernels, out);
            return Ok(());
        }
        let values = canvas()?;
        out.clear();
        out.resize(values.len(), T::default());
        convert(out, &values);
        Ok(())
    }

    /// [`Document::render`] on `threads` threads (0: one per core).
    pub fn render_threads(
        &self,
        kernels: &dyn FilterKernels,
        threads: usize,
    ) -> Result<Image, String> {
        render::thread_pool(threads)?.install(|| self.render(kernels))
    }

    /// The number of native shapes the document was converted to (gradient pieces counted).
    pub fn shape_count(&self) -> usize {
        fn count(items: &[Item]) -> usize {
            items
                .iter()
                .map(|i| match i {
                    Item::Over(s) | Item::Sum(s) => s.scene.shapes.len(),
                    Item::Radial(..) => 1,
                    Item::Layer(_, inner) => count(inner),
                })
                .sum()
        }
        count(&self.items)
    }

    /// The whole document's canvas ([`Document::render`], [`Document::render_mask`]).
    fn render_items<P: Pixel>(
        &self,
        items: &[Item],
        kernels: &dyn FilterKernels,
    ) -> Result<Vec<P>, String> {
        supports_cubics(kernels)?;
        self.render_frame(items, kernels, [0, 0, self.width, self.height])
    }

    /// The pixels `frame` (`[x0, y0, x1, y1)` of the document) of `items` composited in
    /// order onto a blank canvas of the frame's size. Each item is rendered only in the
    /// pixels it can change ([`window`]: its shapes' hull widened by the filter's reach) as a
    /// scene of that window's size, its shapes moved by the window's whole pixels
    /// ([`shifted`]), and composited there; a group's items into a canvas of their window's
    /// size (the first source-over scene of a frame is rendered at the frame's size: it is the
    /// canvas itself). The pixels outside are what the item leaves unchanged (`s = 0`), so a document
    /// of many small items costs their areas, not their number times the document's:
    /// `bench/data/layers.svg` (60 small items, gradients and groups with opacity, over a
    /// 2048² background) renders to RGBA in 0.27 s and 211 MB, 3.96 s and 278 MB when each
    /// item was rendered at the document's size, the values bit for bit the same.
    fn render_frame<P: Pixel>(
        &self,
        items: &[Item],
        kernels: &dyn FilterKernels,
        frame: [usize; 4],
    ) -> Result<Vec<P>, String> {
        let (fw, fh) = (frame[2] - frame[0], frame[3] - frame[1]);
        let mut canvas = vec![P::ZERO; fw * fh];
        let radius = kernels.info().radius;
        for (k, item) in items.iter().enumerate() {
            let Some(mut win) = item_window(item, radius, frame) else {
                continue;
            };
            if k == 0 && matches!(item, Item::Over(_)) {
                // The first scene is the canvas itself, rendered at the frame's size: a
                // document of one scene is then that scene's render, bit for bit.
                win = frame;
            }
            let (ww, wh) = (win[2] - win[0], win[3] - win[1]);
            #[cfg(test)]
            if !matches!(item, Item::Layer(..)) {
                tests::RENDERED.with(|n| n.set(n.get() + ww * wh));
            }
            let (img, opacity) = match item {
                Item::Over(part) | Item::Sum(part) => (P::scene(&part.prepared(win), kernels), 1.0),
                Item::Radial(shape, paint) => {
                    let cov = render::coverage(&shifted(shape, win), kernels, ww, wh);
                    let img = cov
                        .iter()
                        .enumerate()
                        .map(|(k, &v)| {
                            if v == 0.0 {
                                return P::ZERO;
                            }
                            let centre = [
                                (win[0] + k % ww) as f64 + 0.5,
                                (win[1] + k / ww) as f64 + 0.5,
                            ];
                            P::painted(paint.colour_at(centre), v)
                        })
                        .collect();
                    (img, 1.0)
                }
                Item::Layer(opacity, inner) => (self.render_frame(inner, kernels, win)?, *opacity),
            };
            if k == 0 && win == frame && opacity == 1.0 {
                // Over the blank canvas: the image itself (`s + (1 − s_a)·0 = s`), not a
                // second buffer of the frame's size.
                canvas = img;
                continue;
            }
            let at = [
                win[0] - frame[0],
                win[1] - frame[1],
                win[2] - frame[0],
                win[3] - frame[1],
            ];
            composite(&mut canvas, fw, &img, at, opacity);
        }
        Ok(canvas)
    }
}

/// The scene `scene` (of the document's size) in the window `win` of the document: its
/// shapes moved by the window's whole pixels ([`shifted`]) into a scene of the window's size;
/// the scene itself if the window is the whole document.
fn local(scene: &Scene, win: [usize; 4]) -> Cow<'_, Scene> {
    if win == [0, 0, scene.width, scene.height] {
        return Cow::Borrowed(scene);
    }
    Cow::Owned(Scene {
        width: win[2] - win[0],
        height: win[3] - win[1],
        shapes: scene.shapes.iter().map(|s| shifted(s, win)).collect(),
        background: scene.background,
        compose: scene.compose,
    })
}

/// The pixels of `frame` that `item` can change through a filter of radius `radius`
/// ([`window`]; a group's: its items' together), `None` if none.
fn item_window(item: &Item, radius: f64, frame: [usize; 4]) -> Option<[usize; 4]> {
    match item {
        Item::Over(part) | Item::Sum(part) => window(&part.scene.shapes, radius, frame),
        Item::Radial(shape, _) => window(std::slice::from_ref(shape), radius, frame),
        Item::Layer(_, inner) => inner
            .iter()
            .filter_map(|i| item_window(i, radius, frame))
            .reduce(|a, b| {
                [
                    a[0].min(b[0]),
                    a[1].min(b[1]),
                    a[2].max(b[2]),
                    a[3].max(b[3]),
                ]
            }),
    }
}

/// An error unless `kernels` take cubic Béziers (as SVG paths are).
fn supports_cubics(kernels: &dyn FilterKernels) -> Result<(), String> {
    let info = kernels.info();
    if info.max_curve_degree < 3 {
        return Err(format!(
            "filter '{}' supports Béziers up to degree {}, SVG needs cubics",
            info.name, info.max_curve_degree
        ));
    }
    Ok(())
}

/// The pixels `[x0, y0, x1, y1)` that `shapes` can change through a filter of radius `radius`
/// (their control points' hull widened by the radius and a pixel), within the pixels `frame`.
fn window(shapes: &[Shape], radius: f64, frame: [usize; 4]) -> Option<[usize; 4]> {
    let mut hull = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in shapes
        .iter()
        .flat_map(|s| s.contours.iter().flatten())
        .flat_map(Segment::points)
    {
        hull = [
            hull[0].min(p[0]),
            hull[1].min(p[1]),
            hull[2].max(p[0]),
            hull[3].max(p[1]),
        ];
    }
    if !(hull[0] <= hull[2] && hull[1] <= hull[3]) {
        return None;
    }
    let clamp = |v: f64, axis: usize| v.clamp(frame[axis] as f64, frame[axis + 2] as f64) as usize;
    let lo = |v: f64, axis: usize| clamp((v - radius - 1.0).floor(), axis);
    let hi = |v: f64, axis: usize| clamp((v + radius + 1.0).ceil(), axis);
    let win = [
        lo(hull[0], 0),
        lo(hull[1], 1),
        hi(hull[2], 0),
        hi(hull[3], 1),
    ];
    (win[0] < win[2] && win[1] < win[3]).then_some(win)
}

/// A shape moved by the whole pixels `(−x0, −y0)` of a window, its colour kept at every point.
fn shifted(shape: &Shape, win: [usize; 4]) -> Shape {
    let (dx, dy) = (win[0] as f64, win[1] as f64);
    let fill = match &shape.fill {
        Fill::Solid(c) => Fill::Solid(*c),
        Fill::Linear {
            origin,
            color,
            dx: gx,
            dy: gy,
        } => Fill::Linear {
            origin: [origin[0] - dx, origin[1] - dy],
            color: *color,
            dx: *gx,
            dy: *gy,
        },
    };
    Shape {
        fill,
        fill_rule: shape.fill_rule,
        contours: shape
            .contours
            .iter()
            .map(|c| {
                c.iter()
                    .map(|s| s.map(|p| [p[0] - dx, p[1] - dy]))
                    .collect()
            })
            .collect(),
    }
}

impl RadialPaint {
    /// The straight colour at pixel point `p`: the two-point conical gradient of SVG 2 (circles
    /// from the focal circle `(f, fr)` at `t = 0` to `(c, r)` at `t = 1`; the largest `t` whose
    /// circle passes through the point with a non-negative radius), transparent where no
    /// circle does.
    fn colour_at(&self, p: Point) -> [f64; 4] {
        let q = self.inverse.apply(p);
        let [cx, cy, r, fx, fy, fr] = self.geometry;
        let (dx, dy, dr) = (cx - fx, cy - fy, r - fr);
        let (ex, ey) = (q[0] - fx, q[1] - fy);
        // |e − t d|² = (fr + t dr)²  ⇔  A t² − 2 B t + C = 0.
        let a = dx * dx + dy * dy - dr * dr;
        let b = ex * dx + ey * dy + fr * dr;
        let c = ex * ex + ey * ey - fr * fr;
        let ok = |t: f64| t.is_finite() && fr + t * dr >= 0.0;
        let t = if a.abs() < 1e-12 * (dx * dx + dy * dy + dr * dr).max(1e-300) {
            let t = c / (2.0 * b);
            ok(t).then_some(t)
        } else {
            let disc = b * b - a * c;
            if disc < 0.0 {
                None
            } else {
                let s = disc.sqrt();
                let (t1, t2) = ((b + s) / a, (b - s) / a);
                let (hi, lo) = if t1 >= t2 { (t1, t2) } else { (t2, t1) };
                if ok(hi) {
                    Some(hi)
                } else if ok(lo) {
                    Some(lo)
                } else {
                    None
                }
            }
        };
        match t {
            Some(t) => self.ramp.colour(t),
            None => [0.0; 4],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filters::BOX;

    thread_local! {
        /// The pixels [`Document::render_frame`] has rendered items in, on this thread.
        pub(super) static RENDERED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Segment> {
        let p = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        (0..4)
            .map(|k| Segment::line(p[k], p[(k + 1) % 4]))
            .collect()
    }

    #[test]
    fn splitting_preserves_the_area_of_every_side() {
        // A disc of conics and a cubic blob, cut by a slanted line.
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let disc: Vec<Segment> = [[10.0, 5.0], [5.0, 10.0], [0.0, 5.0], [5.0, 0.0]]
            .iter()
            .zip([[10.0, 10.0], [0.0, 10.0], [0.0, 0.0], [10.0, 0.0]])
            .zip([[5.0, 10.0], [0.0, 5.0], [5.0, 0.0], [10.0, 5.0]])
            .map(|((&a, b), c)| Segment::Conic([a, b, c], w))
            .collect();
        let u = Linear1 {
            a: 0.6,
            b: 0.8,
            c: -3.0,
        };
        for t in [-10.0, 0.5, 3.0, 7.3, 100.0] {
            let (lo, hi) = split_loops(std::slice::from_ref(&disc), u, t);
            let area = |ls: &[Vec<Segment>]| ls.iter().map(|l| render::signed_area(l)).sum::<f64>();
            let total = render::signed_area(&disc);
            assert!((area(&lo) + area(&hi) - total).abs() < 1e-12, "t = {t}");
            for l in lo.iter().chain(&hi) {
                for k in 0..l.len() {
                    assert_eq!(l[k].end(), l[(k + 1) % l.len()].start(), "closed");
                }
            }
            // Every point of each side is on its side.
            for l in &lo {
                for s in l {
                    assert!(u.at(s.eval(0.5)) <= t + 1e-9);
                }
            }
        }
    }

    #[test]
    fn trimming_inner_joins_of_a_stroked_square() {
        let path = {
            let mut b = tsp::PathBuilder::new();
            b.move_to(0.0, 0.0);
            b.line_to(10.0, 0.0);
            b.line_to(10.0, 10.0);
            b.line_to(0.0, 10.0);
            b.close();
            b.finish().unwrap()
        };
        let pen = tsp::Stroke {
            width: 2.0,
            ..tsp::Stroke::default()
        };
        let outline = path.stroke(&pen, 1.0).unwrap();
        let mut cs = contours(&outline, &Affine::scale(1.0, 1.0));
        assert_eq!(cs.len(), 2);
        for c in &mut cs {
            trim_inner_joins(c, 1.0);
            // No point of the outline is a vertex of the square (a pivot of the stroker).
            for seg in c.iter() {
                let p = seg.start();
                assert!(!(p[0] % 10.0 == 0.0 && p[1] % 10.0 == 0.0), "{c:?}");
            }
        }
        let areas: Vec<f64> = cs.iter().map(|c| render::signed_area(c).abs()).collect();
        assert!(
            (areas[0] - 144.0).abs() < 1e-9 && (areas[1] - 64.0).abs() < 1e-9,
            "{areas:?}"
        );
        let shape = Shape {
            fill: Fill::Solid([0.0, 0.0, 0.0, 1.0]),
            fill_rule: FillRule::NonZero,
            contours: cs
                .iter()
                .map(|c| {
                    c.iter()
                        .map(|s| s.map(|p| [p[0] + 2.0, p[1] + 2.0]))
                        .collect()
                })
                .collect(),
        };
        let cov = render::coverage(&shape, BOX, 16, 16);
        let total: f64 = cov.iter().sum();
        assert!((total - 80.0).abs() < 1e-9, "{total}");
        assert!(cov.iter().all(|&v| v <= 1.0 + 1e-12));
    }

    #[test]
    fn gradient_pieces_sum_to_the_shape() {
        // A square with a hole, a repeated two-stop gradient: the alpha pieces add up to the
        // area, the coverage of each pixel to one.
        let shape = Shape {
            fill: Fill::Solid([0.0; 4]),
            fill_rule: FillRule::EvenOdd,
            contours: vec![square(1.0, 1.0, 9.0, 9.0), square(3.0, 3.0, 6.0, 6.0)],
        };
        let ramp = Ramp {
            offsets: vec![0.2, 0.7],
            colours: vec![[1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]],
            spread: usvg::SpreadMethod::Repeat,
        };
        let u = Linear1 {
            a: 0.21,
            b: 0.13,
            c: 0.05,
        };
        let pieces = gradient_pieces(&shape, u, &ramp).unwrap();
        assert!(pieces.len() > 6);
        let scene = Scene {
            width: 10,
            height: 10,
            background: [0.0; 4],
            compose: Compose::Sum,
            shapes: pieces,
        };
        let img = render::render(&scene, BOX).unwrap();
        let alpha: f64 = img.pixels.iter().map(|p| p[3]).sum();
        assert!((alpha - 55.0).abs() < 1e-9, "{alpha}");
        assert!((img.pixels[15][3] - 1.0).abs() < 1e-12);
        assert!(img.pixels[44][3].abs() < 1e-12, "hole");
    }

    #[test]
    fn output_sizes_follow_resvg() {
        assert_eq!(
            output_size(200.0, 100.0, OutputSize::Original),
            Ok((200, 100))
        );
        assert_eq!(
            output_size(200.0, 100.0, OutputSize::Width(300)),
            Ok((300, 150))
        );
        assert_eq!(
            output_size(200.0, 100.0, OutputSize::Height(25)),
            Ok((50, 25))
        );
        assert_eq!(
            output_size(200.0, 100.0, OutputSize::Fit(100, 100)),
            Ok((100, 50))
        );
        assert_eq!(
            output_size(200.0, 100.0, OutputSize::Scale(1.5)),
            Ok((300, 150))
        );
        assert!(output_size(200.0, 100.0, OutputSize::Scale(-1.0)).is_err());
        assert!(output_size(200.0, 100.0, OutputSize::Width(1 << 20)).is_err());
    }

    #[test]
    fn unsupported_features_are_errors_naming_the_element() {
        let svg = |body: &str| {
            format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20">{body}</svg>"#
            )
        };
        let cases = [
            (
                r#"<filter id="f"><feGaussianBlur stdDeviation="2"/></filter><g id="g1" filter="url(#f)"><rect width="5" height="5"/></g>"#,
                "group 'g1': filters are not supported",
            ),
            (
                r#"<mask id="m"><rect width="5" height="5" fill="white"/></mask><g id="g2" mask="url(#m)"><rect width="5" height="5"/></g>"#,
                "group 'g2': masks are not supported",
            ),
            (
                r#"<clipPath id="c"><rect width="5" height="5"/></clipPath><rect id="r1" clip-path="url(#c)" width="9" height="9"/>"#,
                "clip paths are not supported",
            ),
            (
                r#"<pattern id="p" width="4" height="4" patternUnits="userSpaceOnUse"><rect width="2" height="2"/></pattern><rect id="r2" width="9" height="9" fill="url(#p)"/>"#,
                "path 'r2': fill: pattern 'p' is not supported",
            ),
        ];
        for (body, want) in cases {
            let e = parse(svg(body).as_bytes(), None, OutputSize::Original).unwrap_err();
            assert!(e.contains(want), "{e}");
        }
        let e = parse(b"<svg", None, OutputSize::Original).unwrap_err();
        assert!(e.starts_with("not a valid SVG"), "{e}");
    }

    fn render_svg(body: &str, size: u32) -> Image {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}">{body}</svg>"#
        );
        parse(text.as_bytes(), None, OutputSize::Original)
            .unwrap()
            .render(BOX)
            .unwrap()
    }

    /// A linear gradient `l` whose alpha varies and a radial one `r`.
    const DEFS: &str = r##"<defs>
            <linearGradient id="l" x1="0" x2="1"><stop offset="0" stop-color="red" stop-opacity="0.2"/><stop offset="1" stop-color="blue"/></linearGradient>
            <radialGradient id="r"><stop offset="0" stop-color="green"/><stop offset="1" stop-color="white" stop-opacity="0.4"/></radialGradient>
            </defs>"##;

    /// The mask of a document is the alpha channel of its RGBA render: paths over one another
    /// (translucent and opaque, and with curves), a linear gradient whose alpha varies (a sum
    /// of pieces), a radial gradient, and a group with opacity; with the box filter and
    /// Mitchell's (values outside [0, 1]). Independently, the alpha of the half-opaque group
    /// over nothing is exactly ½ where its squares cover whole pixels.
    #[test]
    fn a_document_mask_is_its_alpha_channel() {
        let body = format!(
            r##"{DEFS}
            <rect x="1.5" y="2.25" width="20" height="14" fill="url(#l)"/>
            <circle cx="14.3" cy="12.1" r="7.7" fill="url(#r)"/>
            <path d="M 3 20 C 10 5, 20 30, 28 9 L 30 28 Z" fill="orange" fill-opacity="0.7"/>
            <rect x="4" y="4" width="5" height="5" fill="black"/>
            <g opacity="0.5"><rect x="22" y="1" width="6" height="6" fill="red"/><rect x="24" y="3" width="6" height="6" fill="blue"/></g>"##
        );
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="32" height="32">{body}</svg>"#
        );
        let doc = parse(text.as_bytes(), None, OutputSize::Original).unwrap();
        for k in [BOX, crate::filters::by_name("mitchell").unwrap()] {
            let img = doc.render(k).unwrap();
            let mask = doc.render_mask(k).unwrap();
            assert_eq!(mask.len(), 32 * 32);
            for (n, (p, m)) in img.pixels.iter().zip(&mask).enumerate() {
                assert!(
                    (p[3] - m).abs() <= 1e-14,
                    "pixel {n}: alpha {} vs mask {m}",
                    p[3]
                );
            }
            if k.info().name == "box" {
                assert_eq!((mask[2 * 32 + 23], mask[5 * 32 + 27]), (0.5, 0.5));
                assert_eq!(mask[5 * 32 + 5], 1.0);
            }
        }
    }

    /// Solid paint of a 32-pixel document: a filled Bézier path, a square, a stroked circle.
    const SOLID: &str = r##"<path d="M 3 20 C 10 5, 20 30, 28 9 L 30 28 Z" fill="orange" fill-opacity="0.7"/>
            <rect x="4" y="4" width="5" height="5" fill="black"/>
            <circle cx="16" cy="15" r="9.3" fill="none" stroke="navy" stroke-width="2.5" stroke-opacity="0.6"/>"##;

    /// A rectangle painted with a linear gradient (one item of its own).
    const GRADIENT: &str = r##"<defs><linearGradient id="l" x1="0" x2="1"><stop offset="0" stop-color="red" stop-opacity="0.2"/><stop offset="1" stop-color="blue"/></linearGradient></defs>
            <rect x="1.5" y="2.25" width="20" height="14" fill="url(#l)"/>"##;

    /// The gradient, the solid paint and a half-opaque group above them: three items.
    fn layered() -> String {
        format!(
            r#"{GRADIENT}{SOLID}<g opacity="0.5"><rect x="10" y="12" width="15" height="9" fill="green"/></g>"#
        )
    }

    /// A 32 × 24 document of `body`.
    fn document(body: &str) -> Document {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="32" height="24">{body}</svg>"#
        );
        parse(text.as_bytes(), None, OutputSize::Original).unwrap()
    }

    /// The values' bits, to compare renders bit for bit.
    fn bits(values: &[f64]) -> Vec<u64> {
        values.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn a_document_mask_in_samples_is_its_mask_rounded_once() {
        // Solid paint alone (one source-over scene: rendered straight into the samples), and
        // with a linear gradient (several items: through the canvas).
        let solid = SOLID;
        let gradient = format!("{GRADIENT}{solid}");
        for body in [solid, &gradient] {
            let text = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="32" height="32">{body}</svg>"#
            );
            let doc = parse(text.as_bytes(), None, OutputSize::Original).unwrap();
            assert_eq!(doc.items.len(), if body == solid { 1 } else { 2 });
            for k in [BOX, crate::filters::by_name("mitchell").unwrap()] {
                let mask = doc.render_mask(k).unwrap();
                let img = doc.render(k).unwrap();
                // Targets holding other values, longer than the image: resized, all overwritten.
                let (mut f64s, mut f32s) = (vec![f64::NAN; 5000], vec![f32::NAN; 5000]);
                doc.render_mask_into(k, &mut f64s).unwrap();
                doc.render_mask_into(k, &mut f32s).unwrap();
                assert_eq!((f64s.len(), f32s.len()), (32 * 32, 32 * 32));
                for (n, ((&m, &v), &f)) in mask.iter().zip(&f64s).zip(&f32s).enumerate() {
                    assert_eq!(v.to_bits(), m.to_bits(), "pixel {n}: {v} vs the mask's {m}");
                    assert_eq!(f, m as f32, "pixel {n}: {f} vs the mask's {m}");
                    // And the alpha of the RGBA render, within the rounding to f32.
                    let a = img.pixels[n][3];
                    assert!(
                        (f64::from(f) - a).abs() <= 1e-14 + a.abs() * f64::from(f32::EPSILON),
                        "pixel {n}: {f} vs alpha {a}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_document_rgba_in_samples_is_its_image_rounded_once() {
        // One source-over scene (rendered straight into the samples, band by band), and a
        // gradient and a group's opacity below and above it (several items: the canvas).
        let solid = SOLID;
        let layered = layered();
        for body in [solid, &layered] {
            let doc = document(body);
            assert_eq!(doc.items.len(), if body == solid { 1 } else { 3 });
            for k in [BOX, crate::filters::by_name("mitchell").unwrap()] {
                let img = doc.render(k).unwrap();
                let values = img.pixels.as_flattened();
                assert!(values.iter().any(|&v| v > 0.1) && values.contains(&0.0));
                // Targets holding other values, longer than the image: resized, all overwritten.
                let (mut f64s, mut f32s) = (vec![f64::NAN; 5000], vec![f32::NAN; 5000]);
                doc.render_rgba_into(k, &mut f64s).unwrap();
                doc.render_rgba_into(k, &mut f32s).unwrap();
                assert_eq!((f64s.len(), f32s.len()), (32 * 24 * 4, 32 * 24 * 4));
                for (n, ((&c, &v), &f)) in values.iter().zip(&f64s).zip(&f32s).enumerate() {
                    let at = (n / 4 % 32, n / 128, n % 4);
                    assert_eq!(v.to_bits(), c.to_bits(), "{at:?}: {v} vs the image's {c}");
                    assert_eq!(f.to_bits(), (c as f32).to_bits(), "{at:?}: {f} vs {c}");
                }
            }
        }
    }

    /// Every item at the document's size, composited source-over: the reference the
    /// windowed route ([`Document::render_frame`]) must equal, written without windows.
    fn full_size(items: &[Item], kernels: &dyn FilterKernels, w: usize, h: usize) -> Vec<[f64; 4]> {
        let mut canvas = vec![[0.0; 4]; w * h];
        for item in items {
            let (img, opacity): (Vec<[f64; 4]>, f64) = match item {
                Item::Over(s) | Item::Sum(s) => (
                    render::render_resolved(&s.scene, kernels).unwrap().pixels,
                    1.0,
                ),
                Item::Radial(shape, paint) => {
                    let cov = render::coverage(shape, kernels, w, h);
                    let img = cov
                        .iter()
                        .enumerate()
                        .map(|(k, &v)| {
                            let c = paint.colour_at([(k % w) as f64 + 0.5, (k / w) as f64 + 0.5]);
                            [c[0] * c[3] * v, c[1] * c[3] * v, c[2] * c[3] * v, c[3] * v]
                        })
                        .collect();
                    (img, 1.0)
                }
                Item::Layer(o, inner) => (full_size(inner, kernels, w, h), *o),
            };
            for (d, s) in canvas.iter_mut().zip(&img) {
                let keep = 1.0 - opacity * s[3];
                *d = std::array::from_fn(|c| opacity * s[c] + keep * d[c]);
            }
        }
        canvas
    }

    #[test]
    fn items_rendered_in_their_windows_equal_items_rendered_at_full_size() {
        // Small items (solid, fill-opacity, linear and radial gradients) over a background,
        // groups with opacity, one nested in another and reaching past its sibling and past
        // the document's edge; filters reaching ½, 2 and 3 pixels.
        let body = format!(
            r##"{DEFS}
            <rect width="48" height="36" fill="khaki" fill-opacity="0.9"/>
            <circle cx="9.3" cy="8.2" r="4.1" fill="url(#l)"/>
            <rect x="30.5" y="3.25" width="9" height="7" fill="url(#r)"/>
            <g opacity="0.6"><rect x="5" y="20" width="6" height="5" fill="navy"/>
              <g opacity="0.5"><circle cx="20" cy="24" r="5.5" fill="red"/><rect x="13.5" y="29" width="7" height="5" fill="url(#r)"/><circle cx="45.5" cy="33" r="6" fill="url(#l)"/></g></g>
            <path d="M 26 14 C 30 10, 36 22, 40 15 L 38 26 Z" fill="orange" fill-opacity="0.7"/>
            <circle cx="-1" cy="18" r="3.2" fill="teal" fill-opacity="0.5"/>"##
        );
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="48" height="36">{body}</svg>"#
        );
        let doc = parse(text.as_bytes(), None, OutputSize::Original).unwrap();
        assert!(doc.items.len() >= 5, "{:?}", doc.items.len());
        for name in ["box", "mitchell", "lanczos3"] {
            let k = crate::filters::by_name(name).unwrap();
            let want = full_size(&doc.items, k, 48, 36);
            let got = doc.render(k).unwrap();
            let mask = doc.render_mask(k).unwrap();
            for (n, (g, w)) in got.pixels.iter().zip(&want).enumerate() {
                let at = (name, n % 48, n / 48);
                for c in 0..4 {
                    assert!((g[c] - w[c]).abs() <= 1e-13, "{at:?}: {g:?} vs {w:?}");
                }
                assert!(
                    (mask[n] - w[3]).abs() <= 1e-13,
                    "{at:?}: mask {} vs {w:?}",
                    mask[n]
                );
            }
            // Not the background alone: the items change hundreds of pixels.
            let changed = want
                .iter()
                .filter(|p| (0..4).any(|c| (p[c] - want[0][c]).abs() > 0.05));
            assert!(changed.count() > 300);
        }
        // Rendered in their windows: the small circle's is its hull widened by the box's reach
        // and a pixel; all items together render fewer than half the pixels they would at the
        // document's size (each group's first scene is rendered in the group's window).
        let box_radius = BOX.info().radius;
        let win = item_window(&doc.items[1], box_radius, [0, 0, 48, 36]).unwrap();
        assert!(win[2] - win[0] <= 12 && win[3] - win[1] <= 12, "{win:?}");
        RENDERED.with(|n| n.set(0));
        doc.render(BOX).unwrap();
        let rendered = RENDERED.with(|n| n.get());
        fn scenes(items: &[Item]) -> usize {
            let inner = |i: &Item| {
                if let Item::Layer(_, v) = i {
                    scenes(v)
                } else {
                    1
                }
            };
            items.iter().map(inner).sum()
        }
        assert_eq!(scenes(&doc.items), 8);
        assert!(rendered < 8 * 48 * 36 / 2, "{rendered} pixels rendered");
    }

    #[test]
    fn a_document_rendered_again_renders_the_same() {
        // Its scenes' preparations are kept for the window they were rendered in: rendered
        // again, with filters of other reaches in between (other windows), and as a clone,
        // bit for bit what a freshly parsed document renders. The layered body (several
        // items) and the solid one (one scene: straight into the samples).
        let layered = layered();
        for body in [SOLID, &layered] {
            let fresh = || document(body);
            let doc = fresh();
            let rgba = |d: &Document, k| bits(d.render(k).unwrap().pixels.as_flattened());
            for name in ["box", "lanczos3", "box", "mitchell", "mitchell", "box"] {
                let k = crate::filters::by_name(name).unwrap();
                let want = rgba(&fresh(), k);
                assert_eq!(rgba(&doc, k), want, "{name}");
                assert_eq!(rgba(&doc.clone(), k), want, "{name}");
                let mut mask: Vec<f64> = Vec::new();
                doc.render_mask_into(k, &mut mask).unwrap();
                let want = fresh().render_mask(k).unwrap();
                assert_eq!(bits(&mask), bits(&want), "{name}");
            }
        }
    }

    #[test]
    fn a_document_of_solid_paint_is_one_scene() {
        let doc = document(SOLID);
        let scene = doc.scene().expect("solid paint alone");
        assert_eq!((scene.width, scene.height, scene.shapes.len()), (32, 24, 3));
        for name in ["box", "mitchell"] {
            let k = crate::filters::by_name(name).unwrap();
            let direct = render::render(scene, k).unwrap().pixels;
            let via_doc = doc.render(k).unwrap().pixels;
            assert_eq!(
                bits(direct.as_flattened()),
                bits(via_doc.as_flattened()),
                "{name}"
            );
        }
        // A zero-length gradient vector paints the last stop's colour: solid paint too.
        let zero = r##"<defs><linearGradient id="z" gradientUnits="userSpaceOnUse" x1="3" x2="3" y1="4" y2="4"><stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue"/></linearGradient></defs><rect x="1" y="1" width="9" height="7" fill="url(#z)"/>"##;
        let doc = document(&format!("{SOLID}{zero}"));
        assert_eq!(doc.scene().map(|s| s.shapes.len()), Some(4));
        let layered = format!("{GRADIENT}{SOLID}");
        let group = format!(r#"<g opacity="0.5">{SOLID}</g>"#);
        for body in [&layered[..], &group, ""] {
            assert!(document(body).scene().is_none(), "{body}");
        }
    }

    #[test]
    fn a_document_rendered_on_two_threads_at_once_renders_the_same() {
        // Two renders of one document at the same time under filters of other reaches (other
        // windows for its scenes' preparations), each bit for bit a fresh document's.
        let body = layered();
        let fresh = || document(&body);
        let doc = fresh();
        let (a, b) = (BOX, crate::filters::by_name("lanczos3").unwrap());
        let rgba = |i: Image| bits(i.pixels.as_flattened());
        let pool = render::thread_pool(2).unwrap();
        for _ in 0..4 {
            let (x, y) =
                pool.install(|| rayon::join(|| doc.render(a).unwrap(), || doc.render(b).unwrap()));
            assert_eq!(rgba(x), rgba(fresh().render(a).unwrap()));
            assert_eq!(rgba(y), rgba(fresh().render(b).unwrap()));
        }
    }

    #[test]
    fn group_opacity_is_a_layer() {
        // Inside the group the blue square covers the red one; the group is then composited at
        // half opacity, so the overlap shows half blue, not blue over half red.
        let img = render_svg(
            r#"<g opacity="0.5"><rect width="6" height="6" fill="red"/><rect x="2" y="2" width="6" height="6" fill="blue"/></g>"#,
            8,
        );
        let px = |x: usize, y: usize| img.pixels[y * 8 + x];
        assert_eq!(px(0, 0), [0.5, 0.0, 0.0, 0.5]);
        assert_eq!(px(3, 3), [0.0, 0.0, 0.5, 0.5]);
        assert_eq!(px(7, 7), [0.0, 0.0, 0.5, 0.5]);
        assert_eq!(px(7, 0), [0.0; 4]);
    }

    #[test]
    fn radial_gradients_are_the_colour_at_pixel_centres_times_coverage() {
        let img = render_svg(
            r#"<radialGradient id="g" gradientUnits="userSpaceOnUse" cx="8" cy="8" r="8"><stop offset="0" stop-color="black"/><stop offset="1" stop-color="white"/></radialGradient><rect x="0.5" width="15.5" height="16" fill="url(#g)"/>"#,
            16,
        );
        for (x, y) in [(8, 8), (12, 8), (3, 14), (0, 0)] {
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            let t = ((cx - 8.0).hypot(cy - 8.0) / 8.0).min(1.0);
            let cover = if x == 0 { 0.5 } else { 1.0 };
            let p = img.pixels[y * 16 + x];
            for (ch, want) in [t * cover, t * cover, t * cover, cover].iter().enumerate() {
                assert!((p[ch] - want).abs() < 1e-6, "({x}, {y}): {p:?}, t = {t}");
            }
        }
    }
}
