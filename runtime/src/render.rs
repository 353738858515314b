//! Rendering a [`Scene`]: fill rules settled per contour, shapes filtered through the scanline
//! accumulator, then summed or composited.
//!
//! **Fill rules.** The boundary integral of a contour is `orientation × ∬_inside h`. For paths
//! whose contours do not cross each other, each contour `C` is given the weight
//! `s_C = filled(w_in) − filled(w_out)`, where `w_out` is the winding number just outside `C`
//! (the sum of the other contours' windings at a point of `C`) and `w_in = w_out ± 1` just
//! inside; then `Σ_C s_C [inside C]` is exactly the filled region under nonzero or even-odd,
//! for nesting of any depth and any orientation. Contours that cross each other (or
//! themselves) are resolved first by [`crate::overlap::resolve`], which replaces only the
//! contours involved in a crossing by non-crossing contours with the same winding numbers;
//! [`render`] and [`render_mask`] do this for every shape of the scene (the one change this
//! module needs: see `prepare_scene`; [`render_resolved`] skips it for shapes already resolved). The lower-level [`coverage`] and [`colour_fill`] take
//! the shape as given: callers with crossing contours resolve them first.

use crate::accumulate::{
    Accumulator, ColourAccumulator, ColourPoly, PieceRef, Run, Target, in_cell_solid,
};
use crate::curve::{Curve, Point, Segment};
use crate::cut::{AreaSink, ConicArea, Cutter, LinePieces, Turns, Window, crossings, floor_i64};
use crate::filters::BOX;
use crate::kernel::FilterKernels;
use crate::output::Sample;
use crate::overlap::bbox;
use crate::scene::{Compose, Fill, FillRule, Scene, Shape};
use rayon::prelude::*;
use std::cell::Cell;

/// A premultiplied RGBA float image.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major premultiplied RGBA.
    pub pixels: Vec<[f64; 4]>,
}

/// `∮ x dy` of a contour: its signed area (positive when the winding inside is +1).
pub fn signed_area(contour: &[Segment]) -> f64 {
    let mut out = [0.0];
    contour
        .iter()
        .map(|s| {
            in_cell_solid(BOX, s, &mut out);
            out[0]
        })
        .sum()
}

/// Winding number of a closed contour around `p` (rightward ray; upward crossings count +1).
///
/// Interior crossings count ±1; a segment end point lying on the ray counts ±½ by the side the
/// segment lies on, so that a contour passing through a vertex on the ray counts once and one
/// touching it counts zero.
pub fn winding(contour: &[Segment], p: Point) -> i32 {
    winding_of(contour.iter().map(|seg| (seg, bbox(seg.points()))), p)
}

/// [`winding`] of the contour whose segments are given each with its control points' hull
/// (found once for the many points [`contour_weights`] tests).
fn winding_of<'a>(contour: impl Iterator<Item = (&'a Segment, [f64; 4])>, p: Point) -> i32 {
    let mut twice = 0;
    let side = |seg: &Segment, t: f64| -> i32 {
        // Which side of the ray the segment is on just inside its end at t ∈ {0, 1}.
        let q = seg.eval(if t == 0.0 { 1e-6 } else { 1.0 - 1e-6 });
        if q[1] > p[1] {
            1
        } else if q[1] < p[1] {
            -1
        } else {
            0
        }
    };
    for (seg, hull) in contour {
        if !may_wind(hull, p) {
            // Nothing of it on the ray (as `may_wind` finds for contours).
            continue;
        }
        for t in crossings(seg, 1, p[1]) {
            let q = seg.eval(t);
            if q[0] > p[0] {
                let (lo, hi) = (seg.eval((t - 1e-7).max(0.0)), seg.eval((t + 1e-7).min(1.0)));
                twice += if hi[1] > lo[1] { 2 } else { -2 };
            }
        }
        let (a, b) = (seg.start(), seg.end());
        if a[1] == p[1] && a[0] > p[0] {
            // Leaving upward is the second half of an upward crossing.
            twice += side(seg, 0.0);
        }
        if b[1] == p[1] && b[0] > p[0] {
            // Arriving from below is the first half of an upward crossing.
            twice -= side(seg, 1.0);
        }
    }
    twice / 2
}

/// Whether a contour whose control points lie in `hull` (`[x0, y0, x1, y1]`) can wind around
/// `p` ([`winding`] not 0): only if the ray from `p` towards `+x` can meet the hull. Above or
/// below it every segment's crossing coefficients have one sign (no roots) and no end lies on
/// the ray; left of it (by more than the rounding of a point of a segment, far below the
/// margin) every crossing lies behind `p`. Tested for contours ([`contour_weights`]) and for
/// each segment ([`winding`]): with 740 contours in one stroke of the tiger (its outline's
/// crossings resolved), testing each contour's point against every other contour took most of
/// the SVG's preparation at 1024 pixels wide (`render --repeat`, one thread: 37 ms a render
/// with contours skipped, 22 ms with segments skipped too; 140 ms before, on two threads).
fn may_wind(hull: [f64; 4], p: Point) -> bool {
    let margin = 1e-9 * (1.0 + p[0].abs());
    p[1] >= hull[1] && p[1] <= hull[3] && p[0] < hull[2] + margin
}

/// The weight of every contour of a shape under its fill rule (see the module docs).
pub fn contour_weights(shape: &Shape) -> Vec<f64> {
    let filled = |w: i32| -> i32 {
        match shape.fill_rule {
            FillRule::NonZero => i32::from(w != 0),
            FillRule::EvenOdd => w.rem_euclid(2),
        }
    };
    let orient: Vec<i32> = shape
        .contours
        .iter()
        .map(|c| {
            let a = signed_area(c);
            if a > 0.0 {
                1
            } else if a < 0.0 {
                -1
            } else {
                0
            }
        })
        .collect();
    // Each segment's control points' hull, and each contour's, their union: a point whose ray
    // misses one is wound 0 times by it. Found once: the hulls of its segments found for each
    // point tested took 90 % of `winding`'s time, and `winding` 32 % of the tiger SVG's
    // preparation and render at 1024 pixels wide (24.2 ms a render).
    let segment_hulls: Vec<Vec<[f64; 4]>> = shape
        .contours
        .iter()
        .map(|c| c.iter().map(|seg| bbox(seg.points())).collect())
        .collect();
    let hulls: Vec<[f64; 4]> = shape
        .contours
        .iter()
        .map(|c| bbox(c.iter().flat_map(Segment::points)))
        .collect();
    shape
        .contours
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if orient[k] == 0 || c.is_empty() {
                return 0.0;
            }
            let p = c[0].eval(0.5);
            let w_out: i32 = shape
                .contours
                .iter()
                .enumerate()
                .filter(|&(m, _)| m != k && may_wind(hulls[m], p))
                .map(|(m, d)| winding_of(d.iter().zip(segment_hulls[m].iter().copied()), p))
                .sum();
            let s = filled(w_out + orient[k]) - filled(w_out);
            (s * orient[k]) as f64
        })
        .collect()
}

/// Rows per band of the parallel accumulation (§2.2: scanlines are independent once the
/// curves are cut), for an image `height` rows tall: 16 to 64, about 16 bands, and two equal
/// bands for images up to 128 rows. Every band cuts again each segment that reaches it (and
/// starts its root chains afresh), so taller bands cut less; more bands balance threads
/// better. Measured on this project's 2-core machine (box, coverage, scale 8): 16 bands
/// against 32 took 10 % less time on one thread for Fig. 7, 6 % for the high-degree scene,
/// 3 % for the gradient icon and the 1024² tiger, and on two threads less too (Fig. 5 −9 %,
/// the tiger −5 %) but for Fig. 6 bottom (+4 %); two threads stay 1.77–2.03× faster than one.
/// At scale 1, one thread, one band is 0–10 % faster than two, but then a second thread has
/// nothing to do. The banding must not depend on the thread count: a band's cuts start their
/// root chains at its own first grid line, so other bands would give other last bits.
fn band_rows(height: usize) -> usize {
    if height <= 128 {
        height.div_ceil(2).max(1)
    } else {
        (height / 16).clamp(16, 64)
    }
}

/// One shape ready for the bands: per contour its fill-rule weight and its segments as
/// [`Curve`]s with their turning points (each band cuts them again), and the hull of its
/// control points.
struct Prepared {
    contours: Vec<(f64, Vec<(Curve, Turns)>)>,
    /// `[x_min, y_min, x_max, y_max]` of the control points.
    hull: [f64; 4],
}

impl Prepared {
    fn new(shape: &Shape) -> Prepared {
        let mut hull = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let contours = shape
            .contours
            .iter()
            .zip(contour_weights(shape))
            .filter(|(_, w)| *w != 0.0)
            .map(|(c, w)| {
                for p in c.iter().flat_map(Segment::points) {
                    hull = [
                        hull[0].min(p[0]),
                        hull[1].min(p[1]),
                        hull[2].max(p[0]),
                        hull[3].max(p[1]),
                    ];
                }
                let curves = c.iter().map(Curve::of);
                (w, curves.map(|c| (c, Turns::of(&c))).collect())
            })
            .collect();
        Prepared { contours, hull }
    }

    /// The cell column of the hull's left end.
    fn left_cell(&self, offset: f64) -> i64 {
        floor_i64((self.hull[0] - offset).clamp(-1e15, 1e15))
    }

    /// The pixels this shape can change within the rows `band` (half-open), through a filter
    /// with cell offset `offset` and piece offsets spanning `i` and `j`: the cells its hull
    /// covers, widened by the filter, within the image. (Left of its leftmost cell a closed
    /// contour contributes nothing: its propagated terms telescope to zero there.)
    fn pixels(
        &self,
        offset: f64,
        (i, j): ((i64, i64), (i64, i64)),
        width: usize,
        band: (usize, usize),
    ) -> Option<((usize, usize), (usize, usize))> {
        if self.hull[0] > self.hull[2] {
            return None;
        }
        let cell = |v: f64| floor_i64((v - offset).clamp(-1e15, 1e15));
        let x0 = (cell(self.hull[0]) - i.1).max(0);
        let x1 = (cell(self.hull[2]) - i.0 + 1).min(width as i64);
        let y0 = (cell(self.hull[1]) - j.1).max(band.0 as i64);
        let y1 = (cell(self.hull[3]) - j.0 + 1).min(band.1 as i64);
        (x0 < x1 && y0 < y1).then_some(((x0 as usize, x1 as usize), (y0 as usize, y1 as usize)))
    }

    /// Whether [`Prepared::pixels`] is `Some`, by comparisons alone (`⌊v⌋ ≥ n ⟺ v ≥ n` for an
    /// integer `n`): most shapes of a scene miss most bands, and four floors per shape and
    /// band cost more than the test.
    #[inline]
    fn reaches(
        &self,
        offset: f64,
        (i, j): ((i64, i64), (i64, i64)),
        width: usize,
        band: (usize, usize),
    ) -> bool {
        let [x0, y0, x1, y1] = self.hull.map(|v| v - offset);
        // Cells `⌊x0⌋ − i.1 < width`, `⌊x1⌋ − i.0 ≥ 0`, and likewise for the rows.
        x0 <= x1
            && width > 0
            && x0 < (width as i64 + i.1) as f64
            && x1 >= i.0 as f64
            && y0 < (band.1 as i64 + j.1) as f64
            && y1 >= (band.0 as i64 + j.0) as f64
    }

    /// Cuts every contour within the cells that affect `pixels` into a colour accumulator,
    /// each piece with its contour's weight ([`ColourAccumulator::add_piece`]): lines' pieces
    /// unbuilt ([`Cutter::cut_line_ends`]), their whole rows right of the window at once
    /// ([`ColourAccumulator::add_rows_right_of`]).
    fn cut_into<K: FilterKernels + ?Sized>(
        &self,
        cutter: &mut Cutter,
        kernels: &K,
        (cols, rows): ((i64, usize), (i64, usize)),
        acc: &mut ColourAccumulator,
    ) {
        let info = kernels.info();
        let window = Window::for_pixels(cols, rows, info.pieces);
        for (w, curves) in &self.contours {
            for (c, turns) in curves {
                if c.is_line() {
                    let sink = LineTo(kernels, &mut *acc, *w);
                    Cutter::cut_line_ends(c, info.offset, &window, sink);
                    continue;
                }
                cut_curve(cutter, (c, turns), info.offset, &window, |cell, piece| {
                    acc.add_piece(kernels, cell, piece, *w)
                });
            }
        }
    }

    /// Cuts every contour as [`Prepared::cut_into`] in a constant colour, into a coverage
    /// accumulator or a colour accumulator whose colours are set constant ([`Target`]), each
    /// piece weighted by its contour's weight times `alpha`. With the box filter's kernels
    /// (`area[3]`, see [`area_degrees`]: one filter piece, in-cell value `∫ (x − x_c) dy`,
    /// propagated value `Δy`) each piece is added as its value ([`Target::area`]): quadratic
    /// Béziers, cubics and those of degree 4 to 7 are walked cell by cell
    /// ([`Cutter::walk_area`], [`Cutter::walk_cubic`], [`Cutter::walk_high`]), all with their
    /// pieces' values from the antiderivative (those of degree `n` where `area[n]`), lines
    /// theirs from the line kernel without building the pieces ([`Cutter::cut_line_ends`]),
    /// conics walked with the conic kernel's values ([`Cutter::walk_conic`]). Other filters'
    /// pieces go through [`Accumulator::add_curve`]'s way (lines' unbuilt, [`cut_curve`]).
    fn cut_solid<K: FilterKernels + ?Sized, A: Target>(
        &self,
        (cutter, kernels, area): (&mut Cutter, &K, &[bool; 8]),
        (cols, rows): ((i64, usize), (i64, usize)),
        coverage: &mut A,
        alpha: f64,
    ) {
        let info = kernels.info();
        let window = Window::for_pixels(cols, rows, info.pieces);
        let antiderivative =
            |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
        for (w, curves) in &self.contours {
            let w = w * alpha;
            for (c, turns) in curves {
                let offset = info.offset;
                if !area[3] && c.is_line() {
                    let sink = LineTo(kernels, &mut *coverage, w);
                    Cutter::cut_line_ends(c, offset, &window, sink);
                    continue;
                } else if !area[3] {
                    cut_curve(cutter, (c, turns), offset, &window, |cell, piece| {
                        coverage.piece(kernels, cell, piece, w)
                    });
                    continue;
                }
                // The box filter's kernels: each piece's value added as it is.
                let mut sink = Weighted(&mut *coverage, w);
                if c.is_line() {
                    Cutter::cut_line_ends(c, offset, &window, LineArea(kernels, sink));
                } else if c.points().len() == 3 && c.weight().is_none() && area[3] {
                    // Quadratics take the cubic's kernel (`Expansion`).
                    Cutter::walk_area(c, offset, &window, antiderivative, sink);
                } else if c.weight().is_some() {
                    // Conics take their kernel, piece by piece.
                    Cutter::walk_conic(c, turns, offset, &window, ConicSolid(kernels), sink);
                } else if c.points().len() == 4 {
                    Cutter::walk_cubic(c, turns, offset, &window, antiderivative, sink);
                } else if Cutter::area_path(c) && area[c.points().len() - 1] {
                    // Degrees 4 to 7.
                    Cutter::walk_high(c, turns, offset, &window, antiderivative, sink);
                } else {
                    // Béziers above degree 7 (or without the area form): each piece's value
                    // from its kernel.
                    cut_curve(cutter, (c, turns), offset, &window, |cell, piece| {
                        let (mut v, (y0, y1)) = ([0.0], piece.ys());
                        piece.solid(kernels, &mut v);
                        sink.piece(cell, v[0], y0, y1)
                    });
                }
            }
        }
    }
}

/// Cuts one curve (with its turning points) within `window` and hands each piece to
/// `add(cell, piece)`: a line's pieces unbuilt ([`Cutter::cut_line_ends`]), other curves'
/// built ([`Cutter::cut_turning`]).
#[inline(always)]
fn cut_curve(
    cutter: &mut Cutter,
    (c, turns): (&Curve, &Turns),
    offset: f64,
    window: &Window,
    mut add: impl FnMut((i64, i64), PieceRef),
) {
    if c.is_line() {
        Cutter::cut_line_ends(c, offset, window, |cell, a, b| {
            add(cell, PieceRef::Line(&[a, b]))
        })
    } else {
        cutter.cut_turning(c, Some(turns), offset, window, |cell, piece| {
            add(cell, PieceRef::Curve(piece))
        })
    }
}

/// Per Bézier degree `n` (index), whether `kernels` have the area form for it
/// ([`FilterKernels::solid_antiderivative`]).
fn area_degrees(kernels: &dyn FilterKernels) -> [bool; 8] {
    std::array::from_fn(|n| {
        let z = [0.0; 7];
        n >= 2 && kernels.solid_antiderivative(&z[..n], &z[..n], &mut [0.0; 13][..2 * n - 1])
    })
}

/// The area path's pieces into an accumulator ([`Target::area`]), times a weight.
struct Weighted<'a, A>(&'a mut A, f64);

impl<A: Target> AreaSink for Weighted<'_, A> {
    #[inline(always)]
    fn piece(&mut self, cell: (i64, i64), value: f64, y0: f64, y1: f64) {
        self.0.area(cell, value, y1 - y0, self.1)
    }
}

/// A line's pieces valued by the box filter's line kernel into a [`Weighted`] accumulator;
/// right of the window only their `Δy`, which is all the accumulator keeps of them there
/// ([`Accumulator::add_area`]).
struct LineArea<'a, 'b, K: ?Sized, A>(&'a K, Weighted<'b, A>);

/// The conic kernel's values for [`Cutter::walk_conic`], inlined into its walk.
struct ConicSolid<'a, K: ?Sized>(&'a K);

impl<K: FilterKernels + ?Sized> ConicArea for ConicSolid<'_, K> {
    #[inline(always)]
    fn area(&mut self, p: &[Point; 3], w: f64) -> f64 {
        let mut v = [0.0];
        self.0.conic_solid(p, w, &mut v);
        v[0]
    }
}

impl<K: FilterKernels + ?Sized, A: Target> LinePieces for LineArea<'_, '_, K, A> {
    const INLINE: bool = true;

    #[inline(always)]
    fn piece(&mut self, cell: (i64, i64), a: Point, b: Point) {
        let mut v = [0.0];
        self.0.line_solid(&[a, b], &mut v);
        self.1.piece(cell, v[0], a[1], b[1])
    }

    #[inline(always)]
    fn right(&mut self, cell: (i64, i64), y0: f64, y1: f64) {
        self.1.piece(cell, 0.0, y0, y1)
    }

    #[inline(always)]
    fn rows(&mut self, cell: (i64, i64), n: usize, step: i64, offset: f64) {
        let Weighted(acc, w) = &mut self.1;
        acc.rows(self.0, cell, (n, step), offset, *w)
    }
}

/// A line's pieces into a coverage or a colour accumulator ([`Target`]: `add_curve`'s way),
/// times a weight; whole rows right of the window at once (`add_rows_right_of`).
struct LineTo<'a, 'b, K: ?Sized, A>(&'a K, &'b mut A, f64);

impl<K: FilterKernels + ?Sized, A: Target> LinePieces for LineTo<'_, '_, K, A> {
    #[inline(always)]
    fn piece(&mut self, cell: (i64, i64), a: Point, b: Point) {
        self.1.piece(self.0, cell, PieceRef::Line(&[a, b]), self.2)
    }

    #[inline(always)]
    fn rows(&mut self, cell: (i64, i64), n: usize, step: i64, offset: f64) {
        self.1.rows(self.0, cell, (n, step), offset, self.2)
    }
}

/// The span of the filter's piece offsets: `((i_min, i_max), (j_min, j_max))`.
fn piece_span<K: FilterKernels + ?Sized>(kernels: &K) -> ((i64, i64), (i64, i64)) {
    let p = kernels.info().pieces;
    let i = p.iter().map(|q| q.0 as i64);
    let j = p.iter().map(|q| q.1 as i64);
    (
        (i.clone().min().unwrap_or(0), i.max().unwrap_or(0)),
        (j.clone().min().unwrap_or(0), j.max().unwrap_or(0)),
    )
}

/// Runs `band(scratch, row0, rows, out)` over bands of rows of `out` in parallel (each
/// `rows × row_len` values) with the thread's [`Scratch`]: with one thread in image order on
/// the calling thread, on more than one those of the highest `cost` first (an estimate per
/// band, [`band_costs`]; none: in image order). Every pixel sees the same additions in the
/// same order whatever the banding and the bands' order, so the output is bitwise identical
/// for every thread count.
fn banded<T: Sample>(
    out: &mut [T],
    row_len: usize,
    cost: &[f64],
    band: impl Fn(&mut Scratch, usize, usize, &mut [T]) + Sync,
) {
    if let Some(height) = out.len().checked_div(row_len) {
        let band_rows = band_rows(height);
        let bands = out.chunks_mut(band_rows * row_len).enumerate();
        let run = |scratch: &mut Scratch, (b, rows): (usize, &mut [T])| {
            band(scratch, b * band_rows, rows.len() / row_len, rows)
        };
        if rayon::current_num_threads() == 1 {
            // One thread: the bands in image order on the calling thread, with no rayon job
            // (called from outside a pool of one thread, a render of the gradient icon took
            // 14.3 µs through `par_bridge`, 5.1 µs so; within the pool 2 % less).
            // The same bands, so the same values.
            SCRATCH.with_borrow_mut(|scratch| bands.for_each(|b| run(scratch, b)));
            return;
        }
        let mut bands: Vec<(usize, &mut [T])> = bands.collect();
        if cost.len() == bands.len() {
            // The costliest first: the bands are independent, so the order changes no value.
            bands.sort_by(|a, b| cost[b.0].total_cmp(&cost[a.0]));
        }
        // Pulled one at a time by whichever thread is free ([`band_costs`]).
        bands
            .into_iter()
            .par_bridge()
            .for_each(|b| SCRATCH.with_borrow_mut(|scratch| run(scratch, b)));
    }
}

/// An estimate of the work of each band of [`band_rows`] rows of an image `width × height`,
/// for [`banded`] to start the costliest bands first: the band's pixels (the accumulators'
/// sweeps) plus the grid lines that the shapes' control polygons cross in the band's part of
/// the image, `|Δx| + |Δy|` of each leg clipped to the band's rows and the image's columns
/// (the cutting and the kernels), a crossing counted as 64 pixels (the legs right of the
/// image as their `|Δy|`: pieces in the column after it). Left in image order, the parallel
/// split gave one thread the bottom half of Fig. 5 at scale 8, where the fan's lines are dense
/// (with Mitchell's filter the bottom band took 7.5 ms, the top one 1.7 ms, 44 ms in all), and
/// its last bands ran on while the other thread had nothing left. Each thread now takes the
/// costliest band left whenever it is free (greedy, the longest first): on two threads, Fig. 5
/// at scale 8 with Mitchell's filter 24.6 → 22.8 ms, with the box filter 3.39 → 3.25 ms, the
/// 1024² tiger's box mask 2.61 → 2.30 ms (medians of 5 or 6 alternated runs of 10 renders).
/// The sorted bands split in halves as rayon splits a list instead ran Fig. 7 (whose costs are
/// symmetric about its middle, which image order halves evenly) 16 % slower.
fn band_costs(shapes: &[Prepared], (width, height): (usize, usize)) -> Vec<f64> {
    let band_rows = band_rows(height);
    let bands = height.div_ceil(band_rows);
    let mut cost: Vec<f64> = (0..bands)
        .map(|b| (band_rows.min(height - b * band_rows) * width) as f64 / 64.0)
        .collect();
    let (w, rows) = (width as f64, band_rows as f64);
    let legs = shapes
        .iter()
        .flat_map(|s| &s.contours)
        .flat_map(|(_, curves)| curves)
        .flat_map(|(c, _)| c.points().windows(2));
    for leg in legs {
        let ([x0, y0], [x1, y1]) = (leg[0], leg[1]);
        let (lo, hi) = (y0.min(y1), y0.max(y1).min(height as f64));
        if lo >= hi || x0.max(x1) < 0.0 {
            continue;
        }
        let first = (lo.max(0.0) / rows) as usize;
        for (b, cost) in cost.iter_mut().enumerate().skip(first) {
            let (top, bottom) = (b as f64 * rows, (b + 1) as f64 * rows);
            if top >= hi {
                break;
            }
            // The leg's part in the band's rows, then its columns inside the image.
            let (ta, tb) = ((top - y0) / (y1 - y0), (bottom - y0) / (y1 - y0));
            let (ta, tb) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
            let (xa, xb) = (x0 + (x1 - x0) * ta, x0 + (x1 - x0) * tb);
            let (xl, xr) = (xa.min(xb).max(0.0), xa.max(xb).min(w));
            *cost += (y1 - y0).abs() * (tb - ta) + (xr - xl).max(0.0);
        }
    }
    cost
}

thread_local! {
    /// Each thread's scratch space, kept from band to band and from render to render: a fresh
    /// one per rayon job would allocate band-sized buffers each render and free them, which
    /// for large buffers unmaps memory and interrupts the other cores (TLB shootdowns: the
    /// gradient icon at 512² took 0.59 ms on one thread and 0.47 on two). A band's work makes
    /// no rayon calls, so no other band runs on the thread while it holds the borrow.
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// What a band's work reuses from one band to the next on the same thread: nothing of a
/// band's size is allocated per band.
#[doc(hidden)]
pub struct Scratch {
    cutter: Cutter,
    coverage: Accumulator,
    colour: ColourAccumulator,
    /// The band's `f64` values when the output stores another [`Sample`] type.
    band: Vec<f64>,
    /// Whether every value of `band` is zero (so that a source-over mask's band need not be
    /// cleared, [`Written`]).
    band_zero: bool,
    /// A coverage band's runs of pixels known to be all 1 ([`unsettled_rows`]).
    settled: Settled,
    /// The blocks of a source-over coverage band that may hold values other than zero.
    written: Written,
}

impl Default for Scratch {
    fn default() -> Scratch {
        Scratch {
            cutter: Cutter::new(),
            coverage: Accumulator::window(0, 0, 0, 0),
            colour: ColourAccumulator::window(0, 0, 0, 0, 1),
            band: Vec::new(),
            band_zero: true,
            settled: Settled::default(),
            written: Written::default(),
        }
    }
}

/// Source-over of a constant premultiplied colour `c` (`N` channels, alpha last) with the
/// coverage `v` onto the pixel `d`.
#[inline(always)]
fn composite_pixel<const N: usize>(d: &mut [f64; N], c: &[f64; N], v: f64) {
    let keep = 1.0 - c[N - 1] * v;
    for (d, c) in d.iter_mut().zip(c) {
        *d = c * v + keep * *d;
    }
}

/// [`composite_pixel`] for a run of pixels of one coverage `v`.
#[inline(always)]
fn composite_constant<const N: usize>(run: &mut [[f64; N]], c: &[f64; N], v: f64) {
    let keep = 1.0 - c[N - 1] * v;
    let cv: [f64; N] = std::array::from_fn(|k| c[k] * v);
    if keep == 0.0 {
        // Opaque: the source alone (`c × v + 0 × d`, `d` finite).
        run.fill(cv);
        return;
    }
    for d in run {
        for (d, cv) in d.iter_mut().zip(&cv) {
            *d = cv + keep * *d;
        }
    }
}

/// Drains `coverage` (the window at `(x0, y0)` of a band starting at row `r0`, `width` pixels
/// wide) onto `out` (`N` channels per pixel), source-over in colour `c`. A coverage band's
/// runs made exactly 1 (an opaque source over them) are added to `settled`, and not written
/// where it takes them as lazy runs ([`Settled::add_lazy`]); the blocks of a coverage band
/// (`N` = 1) it writes are marked in `written`.
fn composite_coverage<const N: usize>(
    coverage: &mut Accumulator,
    left_open: bool,
    out: &mut [f64],
    ((x0, y0), r0, width): ((usize, usize), usize, usize),
    c: &[f64],
    (settled, written): (&mut Settled, &mut Written),
) {
    let c: [f64; N] = std::array::from_fn(|k| c[k]);
    let (pixels, _) = out.as_chunks_mut::<N>();
    // The blocks a row's writes meet (in a coverage band), gathered in `bits` and marked in
    // `written` at the row's end: a mark in memory per pixel made the 1024² tiger 1 % slower.
    let shift = written.shift;
    let bits = Cell::new(0);
    let write = |(x0, x1): (usize, usize)| {
        if N == 1 {
            bits.set(bits.get() | Written::blocks(shift, (x0, x1)));
        }
    };
    coverage.drain_onto(
        left_open,
        (&mut pixels[(y0 - r0) * width + x0..], width),
        |x, d, v| {
            composite_pixel(d, &c, v);
            if N == 1 {
                bits.set(bits.get() | 1 << ((x0 + x) >> shift));
            }
        },
        |(y, x), run, v| {
            let (row, span) = (y0 - r0 + y, (x0 + x, x0 + x + run.len()));
            if N == 1 && c[0] * v == 1.0 {
                // Exactly 1: known settled without reading it back, and written later if
                // it can be (`Settled::add_lazy`).
                if !settled.add_lazy(row, span) {
                    composite_constant(run, &c, v);
                    write(span);
                    settled.add(row, span);
                }
            } else {
                composite_constant(run, &c, v);
                write(span);
            }
        },
        |y| {
            if N == 1 {
                written.rows[y0 - r0 + y] |= bits.replace(0);
            }
        },
    );
}

/// Source-over of a run of premultiplied values (`N` channels per pixel, alpha last) onto
/// `dst` (from its start).
#[inline(always)]
fn composite_run<const N: usize>(dst: &mut [f64], run: Run) {
    match run {
        Run::Values(src) => {
            for (d, s) in dst.chunks_exact_mut(N).zip(src.chunks_exact(N)) {
                let keep = 1.0 - s[N - 1];
                for (d, s) in d.iter_mut().zip(s) {
                    *d = s + keep * *d;
                }
            }
        }
        Run::Constant(n, s) => {
            let s: [f64; N] = std::array::from_fn(|k| s[k]);
            let keep = 1.0 - s[N - 1];
            if keep == 0.0 {
                // Opaque: the source alone, as in `composite_span`.
                for d in dst[..n * N].chunks_exact_mut(N) {
                    d.copy_from_slice(&s);
                }
                return;
            }
            for d in dst[..n * N].chunks_exact_mut(N) {
                for (d, s) in d.iter_mut().zip(&s) {
                    *d = s + keep * *d;
                }
            }
        }
    }
}

/// Accumulates shapes band by band ([`render_band`], in parallel) into `channels`
/// premultiplied channels.
///
/// `out` holds `height × width × channels` values, all overwritten; everything is composited
/// source-over onto the premultiplied background `under` when there is one (for a mask, its
/// alpha `under[3]`; [`composite_under`]). Values are summed in `f64`: other [`Sample`] types
/// are written once from them, a coverage sum's straight from its accumulator's sweep
/// ([`Accumulator::drain_into`], over the background [`Accumulator::drain_under`]), and
/// otherwise from an `f64` band kept in the thread's scratch (a source-over mask's lazy runs
/// of 1s, [`Settled::add_lazy`], straight into the output when there is no background).
fn accumulate_scene<T: Sample>(
    (shapes, cost): (&[Prepared], &[f64]),
    colours: &[Vec<ColourPoly>],
    compose: Compose,
    kernels: &dyn FilterKernels,
    (width, channels): (usize, usize),
    out: &mut [T],
    under: Option<[f64; 4]>,
) {
    let job = BandJob {
        shapes,
        colours,
        compose,
        width,
        channels,
        span: piece_span(kernels),
        offset: kernels.info().offset,
        constant: colours.iter().all(|c| constant_colour(c)),
        area: area_degrees(kernels),
    };
    // A coverage sum writes every value of its band itself (`Accumulator::drain_into`): its
    // band is not cleared.
    let sum = job.coverage_sum();
    // A coverage mask composited source-over: its bands may leave runs of 1s unwritten
    // (`Settled::add_lazy`).
    let lazy = compose == Compose::Over && channels == 1;
    banded(out, width * channels, cost, |scratch, r0, rows, out| {
        // A band no shape reaches holds zeros alone, or the background (what `render_band`
        // and the background's composite would leave there): written as such, with no `f64`
        // band cleared and converted (the gradient icon's top and bottom bands at scale 8:
        // medians 0.190 → 0.177 ms a render, one thread, pinned, ten alternated runs of 20).
        let reached = |s: &Prepared| s.reaches(job.offset, job.span, width, (r0, r0 + rows));
        if !shapes.iter().any(reached) {
            // Zeros, or the background alone, `0 + (1 − 0) b` (`0 + b`: `+0` for `−0`).
            let b = under.map(|b| b.map(|v| 0.0 + v));
            match (b, channels) {
                (None, _) => out.fill(T::from_f64(0.0)),
                (Some(b), 1) => out.fill(T::from_f64(b[3])),
                (Some(b), _) => {
                    debug_assert_eq!(channels, 4, "a background under a mask or RGBA");
                    let px = T::from_pixel(b);
                    for o in out.as_chunks_mut::<4>().0 {
                        *o = px;
                    }
                }
            }
            return;
        }
        // Through the trait: the band's work is compiled once per filter, its kernels called
        // statically. A coverage sum leaves its band in `scratch.coverage`. `keep_lazy`: a
        // source-over mask's lazy runs left out of `values`, for `Settled::convert`, and
        // `values` zero already (`Written`).
        let f64s = |scratch: &mut Scratch, values: &mut [f64], keep_lazy: bool| {
            // A sum writes every value of its band itself (`Accumulator::drain_into`,
            // `ColourAccumulator::drain_band`).
            if compose != Compose::Sum && !keep_lazy {
                values.fill(0.0);
            }
            kernels.render_band(&job, scratch, r0, rows, values);
            if sum {
                job.drain_sum(&mut scratch.coverage, values, under);
                return;
            }
            if lazy && !keep_lazy {
                scratch.settled.materialize_all(values, width);
            }
            if let Some(under) = under {
                composite_under(values, channels, under);
            }
        };
        match T::as_f64s(out) {
            Some(values) => f64s(scratch, values, false),
            None if sum => {
                kernels.render_band(&job, scratch, r0, rows, &mut []);
                job.drain_sum(&mut scratch.coverage, out, under);
            }
            None => {
                let mut values = std::mem::take(&mut scratch.band);
                // With no background, the lazy runs' 1s go straight into the output, and the
                // band is left zero.
                let direct = lazy && under.is_none();
                if direct && !scratch.band_zero {
                    values.fill(0.0);
                }
                values.resize(out.len(), 0.0);
                f64s(scratch, &mut values, direct);
                if direct {
                    let Scratch {
                        settled, written, ..
                    } = &*scratch;
                    settled.convert(out, &mut values, width, written);
                } else if channels == 4 {
                    T::from_rgba_f64s(out, &values);
                } else {
                    T::from_f64s(out, &values);
                }
                scratch.band = values;
                scratch.band_zero = direct;
            }
        }
    })
}

/// The premultiplied values `band` (`channels` a pixel, the last the alpha) composited
/// source-over onto the premultiplied background `under` (for a mask, its alpha `under[3]`):
/// `v_k + (1 − v_α) b_k` in each channel.
fn composite_under(band: &mut [f64], channels: usize, under: [f64; 4]) {
    match channels {
        1 => {
            let b = under[3];
            for o in band {
                *o += (1.0 - *o) * b;
            }
        }
        4 => {
            for px in band.as_chunks_mut::<4>().0 {
                let a = px[3];
                for k in 0..4 {
                    px[k] += (1.0 - a) * under[k];
                }
            }
        }
        _ => unreachable!("a background under a mask or RGBA"),
    }
}

/// Whether a shape's colour polynomials are all constant (their terms in `x` and `y` zero).
fn constant_colour(colour: &[ColourPoly]) -> bool {
    colour.iter().all(|c| c[1..].iter().all(|&v| v == 0.0))
}

/// What every band of one render shares (see [`render_band`]).
#[doc(hidden)]
pub struct BandJob<'a> {
    shapes: &'a [Prepared],
    colours: &'a [Vec<ColourPoly>],
    compose: Compose,
    width: usize,
    channels: usize,
    span: ((i64, i64), (i64, i64)),
    offset: f64,
    /// Whether every colour is constant.
    constant: bool,
    /// [`area_degrees`] of the kernels.
    area: [bool; 8],
}

impl BandJob<'_> {
    /// Whether the job is a coverage mask summing constant alphas, or an RGBA sum of shapes of
    /// one constant colour: one accumulator for all shapes (each weighted by its alpha in a
    /// mask), drained into every value of the band ([`BandJob::drain_sum`], which is then
    /// not cleared first).
    fn coverage_sum(&self) -> bool {
        let one_colour = self.channels == 1 || self.colours.iter().all(|c| c == &self.colours[0]);
        matches!(self.compose, Compose::Sum) && self.constant && one_colour
    }

    /// A [`BandJob::coverage_sum`]'s accumulator drained into every value of its band `out`,
    /// times the one colour of every shape for RGBA ([`Accumulator::drain_scaled`]; with no
    /// shape the coverage is zero whatever the colour), over the background `under` if there
    /// is one ([`Accumulator::drain_under`]).
    fn drain_sum<T: Sample>(
        &self,
        coverage: &mut Accumulator,
        out: &mut [T],
        under: Option<[f64; 4]>,
    ) {
        match (self.channels, under) {
            (1, None) => coverage.drain_into(out),
            (1, Some(b)) => coverage.drain_under(out.as_chunks_mut::<1>().0, [1.0], [b[3]]),
            (4, under) => {
                let c =
                    (self.colours.first()).map_or([0.0; 4], |c| std::array::from_fn(|k| c[k][0]));
                let out = out.as_chunks_mut::<4>().0;
                match under {
                    None => coverage.drain_scaled(out, c),
                    Some(b) => coverage.drain_under(out, c, b),
                }
            }
            _ => unreachable!("coverage or RGBA"),
        }
    }
}

/// Renders the rows `r0 .. r0 + rows` of a job into `out` (zeroed), or for a coverage sum of
/// constant alphas into `scratch`'s coverage accumulator, which the caller drains: each band
/// cuts the segments that reach it within its own cells (§2.2), in `sum` mode into one
/// accumulator, in `over` mode one shape at a time into an accumulator covering only the
/// pixels the shape can change, composited source-over (`channels − 1` is the alpha
/// channel). Generic over the kernels so
/// that [`FilterKernels::render_band`] instantiates it for each filter.
#[doc(hidden)]
pub fn render_band<K: FilterKernels + ?Sized>(
    kernels: &K,
    job: &BandJob,
    scratch: &mut Scratch,
    r0: usize,
    rows: usize,
    out: &mut [f64],
) {
    let &BandJob {
        shapes,
        colours,
        compose,
        width,
        channels,
        span,
        offset,
        constant: _,
        ref area,
    } = job;
    let Scratch {
        cutter,
        coverage,
        colour: acc,
        band: _,
        band_zero: _,
        settled,
        written,
    } = scratch;
    match compose {
        Compose::Sum if job.coverage_sum() => {
            // A coverage mask of constant alphas: one target for every shape, each piece
            // weighted by its shape's alpha, drained once into every value of the band.
            coverage.reset(0, width, r0, rows);
            for (shape, colour) in shapes.iter().zip(colours) {
                if !shape.reaches(offset, span, width, (r0, r0 + rows)) {
                    continue;
                }
                // A mask's pieces times the alpha; an RGBA sum's drained times the colour.
                let a = if channels == 1 { colour[0][0] } else { 1.0 };
                let window = ((0, width), (r0 as i64, rows));
                shape.cut_solid((cutter, kernels, area), window, coverage, a);
            }
            // Drained by the caller into every value of the band (`accumulate_scene`).
        }
        Compose::Sum => {
            acc.reset(0, width, r0, rows, channels);
            for (shape, colour) in shapes.iter().zip(colours) {
                if !shape.reaches(offset, span, width, (r0, r0 + rows)) {
                    continue;
                }
                acc.set_colour(colour);
                let window = ((0, width), (r0 as i64, rows));
                if constant_colour(colour) {
                    // A constant colour: the coverage's cutting (the box filter's walks),
                    // each piece times the colour.
                    shape.cut_solid((cutter, kernels, area), window, acc, 1.0);
                } else {
                    shape.cut_into(cutter, kernels, window, acc);
                }
            }
            // Every value of the band (which is then not cleared first).
            acc.drain_band(out);
        }
        Compose::Over => {
            if channels == 1 {
                settled.reset(rows);
                written.reset(rows, width);
            }
            // Constant colours: one coverage channel, then colour × coverage.
            for (shape, colour) in shapes.iter().zip(colours) {
                if !shape.reaches(offset, span, width, (r0, r0 + rows)) {
                    continue;
                }
                let Some(((x0, x1), (y0, y1))) = shape.pixels(offset, span, width, (r0, r0 + rows))
                else {
                    continue;
                };
                // A coverage of exactly 1 stays 1 (`unsettled_rows`): only the rows holding a
                // value below it are rendered, none when there are none.
                let (y0, y1) = match channels {
                    1 => match unsettled_rows(out, settled, (width, r0), (x0, x1), (y0, y1)) {
                        Some(rows) => rows,
                        None => continue,
                    },
                    _ => (y0, y1),
                };
                if channels == 1 {
                    // The lazy 1s this shape is composited over, into the band first.
                    for y in y0..y1 {
                        let values = &mut out[(y - r0) * width..][..width];
                        if let Some(span) = settled.materialize(y - r0, values, (x0, x1)) {
                            written.write(y - r0, span);
                        }
                    }
                }
                let window = ((x0 as i64, x1 - x0), (y0 as i64, y1 - y0));
                // Drains skip the run left of a row's pieces, valid when no piece of the shape
                // was dropped left of the window (the hull starts inside the image).
                let left_open = shape.left_cell(offset) - span.0.1 < 0;
                if constant_colour(colour) {
                    coverage.reset(x0, x1 - x0, y0, y1 - y0);
                    shape.cut_solid((cutter, kernels, area), window, coverage, 1.0);
                    let mut c = [0.0; 4];
                    for (c, k) in c.iter_mut().zip(colour.iter()) {
                        *c = k[0];
                    }
                    let (place, books) = (((x0, y0), r0, width), (&mut *settled, &mut *written));
                    match channels {
                        1 => composite_coverage::<1>(coverage, left_open, out, place, &c, books),
                        4 => composite_coverage::<4>(coverage, left_open, out, place, &c, books),
                        _ => unreachable!("coverage or RGBA"),
                    }
                    continue;
                }
                acc.reset(x0, x1 - x0, y0, y1 - y0, channels);
                acc.set_colour(colour);
                shape.cut_into(cutter, kernels, window, acc);
                // Only the runs of rows the shape may reach are swept and composited (as for
                // solid colours above).
                acc.drain_rows(left_open, |y, lo, run| {
                    let at = ((y0 - r0 + y) * width + x0 + lo) * channels;
                    match channels {
                        1 => {
                            let n = match run {
                                Run::Values(v) => v.len(),
                                Run::Constant(n, _) => n,
                            };
                            written.write(y0 - r0 + y, (x0 + lo, x0 + lo + n));
                            composite_run::<1>(&mut out[at..], run)
                        }
                        4 => composite_run::<4>(&mut out[at..], run),
                        _ => unreachable!("coverage or RGBA"),
                    }
                });
            }
        }
    }
}

/// Per row of a coverage band, a run of pixels known to be all 1 (empty at first): a pixel
/// of 1 stays 1 under source-over (see [`unsettled_rows`]), so a run once found holds for the
/// rest of the band, and the shapes stacked over a covered area test it once, not once each.
///
/// A run an opaque shape fills with 1s is not written to the band where it can be kept
/// *lazy* (`lazy[row]`: the first run of its row, or one touching its lazy run): it is
/// written into the band only when a later shape is composited over the row across it
/// ([`Settled::materialize`], called for every row a shape composites), and otherwise the
/// band's conversion writes its 1s straight into the output ([`Settled::convert`]; an `f64`
/// mask, the band itself, gets them at the band's end). A lazy run is never replaced by a
/// disjoint one ([`Settled::add`]), so every lazy 1 is written once. The gradient icon's
/// rounded square at scale 8, 88 % of the mask: its 1s were stored to the `f64` band, read
/// back and converted; now they are stored to the `f32` output alone (medians 0.179 → 0.127
/// ms a render, one thread, pinned, ten alternated runs of 20; the 1024² tiger 4.60 →
/// 4.57 ms). Renders are bitwise the same.
#[derive(Default)]
struct Settled {
    runs: Vec<(usize, usize)>,
    /// Per row, whether its run's 1s are not all in the band yet (see [`Settled::add_lazy`]).
    lazy: Vec<bool>,
}

impl Settled {
    /// No pixel known, for a band of `rows` rows.
    fn reset(&mut self, rows: usize) {
        self.runs.clear();
        self.runs.resize(rows, (0, 0));
        self.lazy.clear();
        self.lazy.resize(rows, false);
    }

    /// Row `row`'s pixels `x0 .. x1` are all 1: the run known becomes their union with it
    /// where the two touch, else the longer of the two (the known one if it is lazy).
    fn add(&mut self, row: usize, (x0, x1): (usize, usize)) {
        let run = &mut self.runs[row];
        let (a, b) = *run;
        *run = if a <= x1 && b >= x0 {
            (a.min(x0), b.max(x1))
        } else if x1 - x0 > b - a && !self.lazy[row] {
            (x0, x1)
        } else {
            (a, b)
        };
    }

    /// Row `row`'s pixels `x0 .. x1` are 1 but not written to the band: `true` when they join
    /// the run known (none yet, or a lazy one they touch), which then becomes lazy; `false`
    /// when the caller is to write them and [`Settled::add`] them.
    fn add_lazy(&mut self, row: usize, (x0, x1): (usize, usize)) -> bool {
        let (a, b) = self.runs[row];
        let run = if a == b {
            (x0, x1)
        } else if self.lazy[row] && a <= x1 && b >= x0 {
            (a.min(x0), b.max(x1))
        } else {
            return false;
        };
        (self.runs[row], self.lazy[row]) = (run, true);
        true
    }

    /// Writes row `row`'s lazy run into the band row `values` if it meets `x0 .. x1`; returns
    /// the columns written.
    fn materialize(
        &mut self,
        row: usize,
        values: &mut [f64],
        (x0, x1): (usize, usize),
    ) -> Option<(usize, usize)> {
        let (a, b) = self.runs[row];
        if self.lazy[row] && a < x1 && b > x0 {
            values[a..b].fill(1.0);
            self.lazy[row] = false;
            return Some((a, b));
        }
        None
    }

    /// Every lazy run written into the band `values` (`width` values a row).
    fn materialize_all(&mut self, values: &mut [f64], width: usize) {
        for (row, values) in values
            .chunks_exact_mut(width)
            .enumerate()
            .take(self.runs.len())
        {
            self.materialize(row, values, (0, width));
        }
    }

    /// The band `values` (`width` values a row) converted into `out`, each lazy run as 1s and
    /// a row no write reached (`written`) as zeros (not read); the blocks written are zeroed
    /// after, which leaves the whole band zero.
    fn convert<T: Sample>(
        &self,
        out: &mut [T],
        values: &mut [f64],
        width: usize,
        written: &Written,
    ) {
        let rows = out
            .chunks_exact_mut(width)
            .zip(values.chunks_exact_mut(width));
        for (row, (o, v)) in rows.enumerate() {
            let (a, b) = match self.runs.get(row) {
                Some(&run) if self.lazy[row] => run,
                _ => (width, width),
            };
            let mut bits = written.rows[row];
            if bits == 0 {
                o[..a].fill(T::from_f64(0.0));
                o[b..].fill(T::from_f64(0.0));
            } else {
                // The unwritten blocks read as the zeros they are: one conversion each side
                // of the lazy run (as fast as one per run of blocks, and simpler).
                T::from_f64s(&mut o[..a], &v[..a]);
                T::from_f64s(&mut o[b..], &v[b..]);
            }
            o[a..b].fill(T::from_f64(1.0));
            // The runs of written blocks zeroed, under the lazy run too.
            while bits != 0 {
                let k = bits.trailing_zeros();
                let n = (bits >> k).trailing_ones();
                let (lo, hi) = (
                    (k as usize) << written.shift,
                    ((k + n) as usize) << written.shift,
                );
                v[lo..hi.min(width)].fill(0.0);
                bits &= !((u64::MAX >> (64 - n)) << k);
            }
        }
    }
}

/// Per row of a source-over coverage band, which blocks of its columns may hold a value other
/// than zero: bit `k` of a row's word stands for the columns `k << shift .. (k + 1) << shift`,
/// `shift` at least 3 and enough for 64 blocks to span the row. Everything that writes into
/// the band marks the blocks it writes ([`composite_coverage`], the colour runs, and
/// [`render_band`] the lazy runs [`Settled::materialize`] writes; [`Settled::materialize_all`]
/// does not, and serves only bands cleared whole, `Scratch::band_zero` false), so the unmarked
/// blocks of a band that was all zero are zero still: [`Settled::convert`] writes them into the
/// output as zeros without reading them, and zeroes the marked ones after, so the next band
/// needs no clearing. The gradient icon's
/// 512² `f32` mask (a rounded square over 88 % of it, written at its edges alone, its 1s
/// lazy) cleared and converted 2 MiB of `f64` band a render for 1 MiB of output: 0.052 →
/// 0.043 ms a render (one thread, pinned, medians of 7 alternated runs of 20); the 1024²
/// tiger, whose bands are mostly written, level (2.48 → 2.49 ms). Renders bitwise the same.
/// The output's cache lines were asked for (`prefetch`) before the work of bands of up to 64
/// KiB, which had made the icon 4.5 % faster when the conversion read and wrote the whole
/// band; with the band so left zero the prefetches cost more than they saved (the icon at
/// 512² 0.0435 → 0.0420 ms without them, a small harness, pinned, four alternated runs of
/// 5000), and are gone.
#[derive(Default)]
struct Written {
    rows: Vec<u64>,
    shift: u32,
}

impl Written {
    /// Nothing written, in a band of `rows` rows of `width` pixels.
    fn reset(&mut self, rows: usize, width: usize) {
        self.shift = width
            .div_ceil(64)
            .next_power_of_two()
            .trailing_zeros()
            .max(3);
        self.rows.clear();
        self.rows.resize(rows, 0);
    }

    /// The bits of the blocks that the columns `x0 .. x1` (not empty) meet.
    #[inline(always)]
    fn blocks(shift: u32, (x0, x1): (usize, usize)) -> u64 {
        debug_assert!(x0 < x1 && (x1 - 1) >> shift < 64);
        let (a, b) = (x0 >> shift, (x1 - 1) >> shift);
        (!0 >> (63 - (b - a))) << a
    }

    /// Marks the columns `x0 .. x1` of row `row` written.
    fn write(&mut self, row: usize, (x0, x1): (usize, usize)) {
        if x0 < x1 {
            self.rows[row] |= Self::blocks(self.shift, (x0, x1));
        }
    }
}

/// The rows of the window `x0 .. x1` × `y0 .. y1` of a coverage band `out` (`width` values a
/// row, from row `r0`) from the first to the last holding a value other than 1; `None` when
/// all are 1. `settled` remembers the runs found all 1.
///
/// Source-over leaves a coverage of exactly 1 at 1 whatever the source's coverage `v` and
/// alpha `c`: `c v + (1 − c v) · 1 = 1` exactly, and in floating point too while `x = c v` lies
/// in `[0, 1]` (`1 − x` is exact above ½; below it is rounded by at most 2⁻⁵⁴, and `x +
/// fl(1 − x)` rounds back to 1), so a shape's pieces in rows where its window is all 1 would
/// change nothing: they are not cut. The painter's order makes this common in a coverage
/// render: on the tiger, 219 of its shapes' band windows are wholly covered already and more
/// are in part (78 → 48 M instructions a render, with the test vectorised and the runs
/// [`Settled`] remembers). (A rounding error can put a filtered `x` just below 0, or a
/// negative lobe a whole lot; floating-point compositing would then give 1 only within an
/// ulp, skipping gives the exact 1.)
fn unsettled_rows(
    out: &[f64],
    settled: &mut Settled,
    (width, r0): (usize, usize),
    (x0, x1): (usize, usize),
    (y0, y1): (usize, usize),
) -> Option<(usize, usize)> {
    // Eight values a test, without an exit between them (vectorised).
    let all_one = |values: &[f64]| {
        let (blocks, rest) = values.as_chunks::<8>();
        blocks
            .iter()
            .all(|b| b.iter().fold(true, |all, &v| all & (v == 1.0)))
            && rest.iter().all(|&v| v == 1.0)
    };
    let mut unsettled = |y: &usize| {
        let row = &out[(y - r0) * width..][..width];
        let (a, b) = settled.runs[y - r0];
        // Only the window's pixels outside the known run are read.
        let ok = if a < x1 && b > x0 {
            all_one(&row[x0..a.max(x0)]) && all_one(&row[b.min(x1)..x1])
        } else {
            all_one(&row[x0..x1])
        };
        if ok {
            settled.add(y - r0, (x0, x1));
        }
        !ok
    };
    let first = (y0..y1).find(&mut unsettled)?;
    let last = (first..y1).rfind(&mut unsettled)?;
    Some((first, last + 1))
}

/// Prepares every shape of a scene, in parallel (fill-rule settlement is per shape), crossing
/// contours resolved first when `resolve` ([`crate::overlap::resolve`]; shapes without
/// crossings as they are).
fn prepare_scene(scene: &Scene, resolve: bool) -> Result<Vec<Prepared>, String> {
    scene
        .shapes
        .par_iter()
        .enumerate()
        .map(|(k, shape)| match resolve {
            false => Ok(Prepared::new(shape)),
            true => Ok(Prepared::new(resolved(k, shape)?.as_ref().unwrap_or(shape))),
        })
        .collect()
}

/// The filtered fill indicator of one shape, taken as given (contours that cross are not
/// resolved here: see [`crate::overlap::resolve`]).
pub fn coverage(
    shape: &Shape,
    kernels: &dyn FilterKernels,
    width: usize,
    height: usize,
) -> Vec<f64> {
    let one = [vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]]];
    let shapes = [Prepared::new(shape)];
    let mut out = vec![0.0; width * height];
    accumulate_scene(
        (&shapes, &[]),
        &one,
        Compose::Sum,
        kernels,
        (width, 1),
        &mut out,
        None,
    );
    out
}

/// The filtered colour polynomials `colour` (one per channel, degree ≤ 2) over one shape, taken
/// as given (see [`coverage`]).
pub fn colour_fill(
    shape: &Shape,
    kernels: &dyn FilterKernels,
    colour: &[ColourPoly],
    width: usize,
    height: usize,
) -> Vec<f64> {
    let c = [colour.to_vec()];
    let shapes = [Prepared::new(shape)];
    let mut out = vec![0.0; width * height * colour.len()];
    accumulate_scene(
        (&shapes, &[]),
        &c,
        Compose::Sum,
        kernels,
        (width, colour.len()),
        &mut out,
        None,
    );
    out
}

/// A pool of `threads` worker threads (0: one per core), for [`rayon::ThreadPool::install`]
/// around [`render`] or [`render_mask`].
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))
}

/// Runs `f` on a pool of `threads` threads (0: one per core).
fn on_threads<T: Send>(
    threads: usize,
    f: impl FnOnce() -> Result<T, String> + Send,
) -> Result<T, String> {
    thread_pool(threads)?.install(f)
}

/// [`render_mask`] on `threads` threads (0: one per core).
pub fn render_coverage(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    threads: usize,
) -> Result<Vec<f64>, String> {
    on_threads(threads, || render_mask(scene, kernels))
}

/// The coverage mask of a scene: each shape's filtered coverage times its fill's alpha,
/// summed or composited like the alpha channel of [`render`] (one channel, no colour work).
pub fn render_mask(scene: &Scene, kernels: &dyn FilterKernels) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    mask_shapes(scene, kernels, true, &mut out)?;
    Ok(out)
}

/// [`render_mask`] for a scene already resolved by [`resolve_scene`]: the crossing test is not
/// repeated.
pub fn render_mask_resolved(
    scene: &Scene,
    kernels: &dyn FilterKernels,
) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    mask_shapes(scene, kernels, false, &mut out)?;
    Ok(out)
}

/// [`render_mask_resolved`] into `out` (resized to `width × height`, every value overwritten),
/// stored as `T` (each value rounded once): rendering repeatedly into one target allocates
/// nothing of its size again.
pub fn render_mask_resolved_into<T: Sample>(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    out: &mut Vec<T>,
) -> Result<(), String> {
    mask_shapes(scene, kernels, false, out)
}

/// The scene with every shape's crossing contours resolved ([`crate::overlap::resolve`]; other
/// shapes as they are): a one-time preparation, after which [`render_resolved`] and
/// [`render_mask_resolved`] render it repeatedly without testing for crossings again.
pub fn resolve_scene(scene: &Scene) -> Result<Scene, String> {
    let shapes = scene
        .shapes
        .par_iter()
        .enumerate()
        .map(|(k, shape)| Ok(resolved(k, shape)?.unwrap_or_else(|| shape.clone())))
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Scene {
        width: scene.width,
        height: scene.height,
        background: scene.background,
        compose: scene.compose,
        shapes,
    })
}

/// Shape `k` with its crossing contours resolved, `None` when none cross.
fn resolved(k: usize, shape: &Shape) -> Result<Option<Shape>, String> {
    crate::overlap::resolve(shape).map_err(|e| format!("shape {k}: {e}"))
}

fn mask_shapes<T: Sample>(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    resolve: bool,
    out: &mut Vec<T>,
) -> Result<(), String> {
    render_mask_prepared_into(&PreparedScene::with(scene, resolve)?, kernels, out);
    Ok(())
}

/// A scene prepared once for any number of renders (frames of unchanged geometry, one scene
/// under several filters): each shape's crossing contours resolved
/// ([`crate::overlap::resolve`]), its segments as [`Curve`]s, its contours' fill-rule weights
/// settled (winding tests between them) and its fill's premultiplied colour polynomials. The
/// renders from it ([`render_prepared_into`], [`render_mask_prepared_into`]) do the filtering
/// alone, bitwise as [`render`] and [`render_mask`] do.
pub struct PreparedScene {
    width: usize,
    height: usize,
    background: [f64; 4],
    compose: Compose,
    shapes: Vec<Prepared>,
    /// Per band, an estimate of its work ([`band_costs`]).
    band_cost: Vec<f64>,
    /// Per shape, its four premultiplied channels.
    colours: Vec<Vec<ColourPoly>>,
    /// Per shape, its alpha alone (for masks).
    alphas: Vec<Vec<ColourPoly>>,
}

impl PreparedScene {
    /// Prepares `scene`, resolving crossing contours (an error names the shape that cannot
    /// be resolved).
    pub fn new(scene: &Scene) -> Result<PreparedScene, String> {
        PreparedScene::with(scene, true)
    }

    /// Prepares a scene already resolved by [`resolve_scene`] (or known to have no crossing
    /// contours): the crossing test is not repeated.
    pub fn resolved(scene: &Scene) -> PreparedScene {
        PreparedScene::with(scene, false).expect("nothing to resolve")
    }

    fn with(scene: &Scene, resolve: bool) -> Result<PreparedScene, String> {
        let colours: Vec<Vec<ColourPoly>> = scene
            .shapes
            .iter()
            .map(|s| premultiplied(&s.fill).to_vec())
            .collect();
        let shapes = prepare_scene(scene, resolve)?;
        Ok(PreparedScene {
            width: scene.width,
            height: scene.height,
            background: scene.background,
            compose: scene.compose,
            band_cost: band_costs(&shapes, (scene.width, scene.height)),
            shapes,
            alphas: colours.iter().map(|c| vec![c[3]]).collect(),
            colours,
        })
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
}

/// [`render_mask`] of a prepared scene into `out` (resized to `width × height`, every value
/// overwritten), stored as `T`: `f64` as computed, or converted once from it ([`Sample`]:
/// `f32`, or 8- or 16-bit alpha quantized as for PNG), bitwise what converting the `f64` mask
/// gives.
pub fn render_mask_prepared_into<T: Sample>(
    scene: &PreparedScene,
    kernels: &dyn FilterKernels,
    out: &mut Vec<T>,
) {
    out.resize(scene.width * scene.height, T::default());
    let bg = scene.background[3];
    accumulate_scene(
        (&scene.shapes, &scene.band_cost),
        &scene.alphas,
        scene.compose,
        kernels,
        (scene.width, 1),
        out,
        (bg != 0.0).then_some([0.0, 0.0, 0.0, bg]),
    );
}

/// The premultiplied channels of a fill as colour polynomials in scene coordinates:
/// `c_k · a` for the colour channels (a linear colour times a linear alpha: quadratic when the
/// alpha varies) and `a` for alpha, as `scene-format.md` defines the values written.
pub fn premultiplied(fill: &Fill) -> [ColourPoly; 4] {
    // Each channel as `[l0, l1, l2]`: l0 + l1 x + l2 y.
    let lin: [[f64; 3]; 4] = match fill {
        Fill::Solid(c) => c.map(|v| [v, 0.0, 0.0]),
        Fill::Linear {
            origin,
            color,
            dx,
            dy,
        } => std::array::from_fn(|k| {
            [
                color[k] - dx[k] * origin[0] - dy[k] * origin[1],
                dx[k],
                dy[k],
            ]
        }),
    };
    let a = lin[3];
    std::array::from_fn(|k| {
        if k == 3 {
            return [a[0], a[1], a[2], 0.0, 0.0, 0.0];
        }
        let l = lin[k];
        [
            l[0] * a[0],
            l[0] * a[1] + l[1] * a[0],
            l[0] * a[2] + l[2] * a[0],
            l[1] * a[1],
            l[1] * a[2] + l[2] * a[1],
            l[2] * a[2],
        ]
    })
}

/// Renders a scene with a filter on `threads` threads (0: rayon's default).
pub fn render_threads(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    threads: usize,
) -> Result<Image, String> {
    on_threads(threads, || render(scene, kernels))
}

/// Renders a scene with a filter: premultiplied RGBA, over the background.
pub fn render(scene: &Scene, kernels: &dyn FilterKernels) -> Result<Image, String> {
    let mut image = Image::default();
    render_shapes(scene, kernels, true, &mut image)?;
    Ok(image)
}

/// [`render`] for a scene whose shapes have no crossing contours (already resolved by
/// [`crate::overlap::resolve`], as the SVG converter does): the crossing test is not repeated.
pub fn render_resolved(scene: &Scene, kernels: &dyn FilterKernels) -> Result<Image, String> {
    let mut image = Image::default();
    render_shapes(scene, kernels, false, &mut image)?;
    Ok(image)
}

/// [`render_resolved`] into `image` (resized to the scene, every pixel overwritten): rendering
/// repeatedly into one target allocates nothing of its size again.
pub fn render_resolved_into(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    image: &mut Image,
) -> Result<(), String> {
    render_shapes(scene, kernels, false, image)
}

fn render_shapes(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    resolve: bool,
    image: &mut Image,
) -> Result<(), String> {
    render_prepared_into(&PreparedScene::with(scene, resolve)?, kernels, image);
    Ok(())
}

/// [`render`] of a prepared scene into `image` (resized to the scene, every pixel
/// overwritten).
pub fn render_prepared_into(scene: &PreparedScene, kernels: &dyn FilterKernels, image: &mut Image) {
    let (w, h) = (scene.width, scene.height);
    (image.width, image.height) = (w, h);
    image.pixels.resize(w * h, [0.0; 4]);
    rgba_into(scene, kernels, image.pixels.as_flattened_mut());
}

/// [`render_prepared_into`]'s premultiplied RGBA stored as `T` in `out` (resized to `4 ×
/// width × height` values, row-major, `r, g, b, a` a pixel; every value overwritten): `f64` as
/// computed, or converted once from it ([`Sample`]), bitwise what converting the `f64` image
/// gives (for [`crate::output::Straight8`], PNG's straight 8-bit RGBA, what
/// [`crate::output::to_rgba8`] makes of it: the 4096² tiger's `polyraster render` into PNG
/// peaked at 610 MB resident through the `f64` image, 113 MB so, in 0.31 s rather than 0.76). No image of `f64` is made: each band is accumulated in `f64` in the thread's scratch
/// and converted into `out` (as [`render_mask_prepared_into`] does), so a render into `f32`
/// for OpenEXR takes the output's memory and a few bands': the 4096² tiger's `polyraster
/// render` into OpenEXR peaked at 808 MB resident through the `f64` image (512 MiB) and its
/// `f32` copy, 298 MB so (its 256 MiB output), in 1.12 s rather than 1.77 (the whole
/// command).
pub fn render_prepared_rgba_into<T: Sample>(
    scene: &PreparedScene,
    kernels: &dyn FilterKernels,
    out: &mut Vec<T>,
) {
    out.resize(scene.width * scene.height * 4, T::default());
    rgba_into(scene, kernels, out);
}

/// [`render_prepared_rgba_into`] of a scene whose shapes have no crossing contours (as
/// [`render_resolved`] takes them), prepared for this render alone.
pub fn render_resolved_rgba_into<T: Sample>(
    scene: &Scene,
    kernels: &dyn FilterKernels,
    out: &mut Vec<T>,
) -> Result<(), String> {
    render_prepared_rgba_into(&PreparedScene::with(scene, false)?, kernels, out);
    Ok(())
}

/// The premultiplied RGBA of a prepared scene over its background into `out` (`4 × width ×
/// height` values, all overwritten).
fn rgba_into<T: Sample>(scene: &PreparedScene, kernels: &dyn FilterKernels, out: &mut [T]) {
    debug_assert_eq!(out.len(), scene.width * scene.height * 4);
    // Everything over the background.
    let b = scene.background;
    let bg = [b[0] * b[3], b[1] * b[3], b[2] * b[3], b[3]];
    accumulate_scene(
        (&scene.shapes, &scene.band_cost),
        &scene.colours,
        scene.compose,
        kernels,
        (scene.width, 4),
        out,
        (bg[3] != 0.0).then_some(bg),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contour_winds_only_around_points_its_hull_may() {
        // Every contour of the paper's scenes against points on a quarter-pixel grid around it
        // and at its own control points (ends on the ray, hull edges): `may_wind` false means
        // 0 turns.
        let (mut tested, mut winding_some) = (0, 0);
        for (_, scene) in crate::paper::all() {
            let contours: Vec<_> = scene.shapes.iter().flat_map(|s| &s.contours).collect();
            // At most a dozen contours a scene, spread over it.
            for c in contours.iter().step_by(contours.len().div_ceil(12)) {
                let hull = bbox(c.iter().flat_map(Segment::points));
                // Around the hull, a pixel either side.
                let (x0, y0) = ((hull[0] - 1.0).floor(), (hull[1] - 1.0).floor());
                let (nx, ny) = (
                    (hull[2] + 1.0 - x0) as usize * 4,
                    (hull[3] + 1.0 - y0) as usize * 4,
                );
                let grid = (0..=ny).flat_map(move |j| {
                    (0..=nx).map(move |i| [x0 + i as f64 / 4.0, y0 + j as f64 / 4.0])
                });
                for p in grid.chain(c.iter().flat_map(Segment::points).copied()) {
                    let w = winding(c, p);
                    assert!(w == 0 || may_wind(hull, p), "{p:?}: {w} turns");
                    tested += 1;
                    winding_some += usize::from(w != 0);
                }
            }
        }
        assert!(
            winding_some > tested / 100,
            "{winding_some} of {tested} points wound"
        );
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64, ccw: bool) -> Vec<Segment> {
        let mut p = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        if !ccw {
            p.reverse();
        }
        (0..4)
            .map(|k| Segment::line(p[k], p[(k + 1) % 4]))
            .collect()
    }

    /// A shape of the solid colour `c` (premultiplied), non-zero rule.
    fn solid(contours: Vec<Vec<Segment>>, c: [f64; 4]) -> Shape {
        Shape {
            fill: Fill::Solid(c),
            fill_rule: FillRule::NonZero,
            contours,
        }
    }

    #[test]
    fn winding_numbers_including_vertices_on_the_ray() {
        let r = rect(0.0, 0.0, 4.0, 4.0, true);
        assert_eq!(winding(&r, [2.0, 2.0]), 1);
        assert_eq!(winding(&r, [2.0, 0.0 - 1.0]), 0);
        assert_eq!(winding(&r, [-1.0, 4.0]), 0, "ray along the top edge");
        assert_eq!(winding(&r, [-1.0, 0.0]), 0, "ray along the bottom edge");
        assert_eq!(winding(&rect(0.0, 0.0, 4.0, 4.0, false), [1.0, 1.0]), -1);
        // A diamond with a vertex on the ray.
        let d: Vec<Segment> = [[2.0, 0.0], [4.0, 2.0], [2.0, 4.0], [0.0, 2.0]]
            .windows(2)
            .map(|w| Segment::line(w[0], w[1]))
            .chain([Segment::line([0.0, 2.0], [2.0, 0.0])])
            .collect();
        assert_eq!(winding(&d, [1.0, 2.0]), 1);
        assert_eq!(winding(&d, [-1.0, 2.0]), 0);
    }

    #[test]
    fn nested_contours_under_both_rules_any_orientation() {
        // Outer 0..10, hole 2..8, island 4..6: nonzero and even-odd both give ring + island,
        // whatever the orientations, when the orientations alternate; with all contours the
        // same way, nonzero fills everything.
        for (o1, o2, o3) in [
            (true, false, true),
            (false, true, false),
            (true, true, true),
        ] {
            for rule in [FillRule::NonZero, FillRule::EvenOdd] {
                let shape = Shape {
                    fill: Fill::Solid([0.0, 0.0, 0.0, 1.0]),
                    fill_rule: rule,
                    contours: vec![
                        rect(0.0, 0.0, 10.0, 10.0, o1),
                        rect(2.0, 2.0, 8.0, 8.0, o2),
                        rect(4.0, 4.0, 6.0, 6.0, o3),
                    ],
                };
                let cov = coverage(&shape, BOX, 10, 10);
                let same_way = o1 == o2 && o2 == o3;
                let at = |x: usize, y: usize| cov[y * 10 + x];
                assert!((at(1, 1) - 1.0).abs() < 1e-12);
                assert!((at(5, 5) - 1.0).abs() < 1e-12);
                let hole = at(3, 3);
                let want = if rule == FillRule::NonZero && same_way {
                    1.0
                } else {
                    0.0
                };
                assert!(
                    (hole - want).abs() < 1e-12,
                    "{rule:?} {o1} {o2} {o3}: {hole}"
                );
            }
        }
    }

    /// Rendering into a target that holds another render (other size, other values) gives
    /// bitwise the fresh render: every value is overwritten, background included.
    #[test]
    fn the_band_test_agrees_with_the_pixels_it_would_give() {
        // Hulls on and off cell boundaries (quarter steps) against every small band, filter
        // span and width: `reaches` is exactly `pixels(..).is_some()`.
        let coords: Vec<f64> = (-12..=44).map(|k| k as f64 * 0.25).collect();
        let spans = [((0, 0), (0, 0)), ((-1, 1), (-2, 1)), ((-3, 0), (0, 2))];
        for (k, &x0) in coords.iter().enumerate().step_by(3) {
            for &x1 in &coords[k..] {
                for &offset in &[0.0, -0.5] {
                    let shape = Prepared {
                        contours: Vec::new(),
                        hull: [x0, x0 * 0.5 - 1.0, x1, x1 * 0.5 + 0.75],
                    };
                    for span in spans {
                        for width in [0, 1, 4, 8] {
                            for band in [(0, 1), (0, 4), (2, 3), (3, 8), (5, 9)] {
                                assert_eq!(
                                    shape.reaches(offset, span, width, band),
                                    shape.pixels(offset, span, width, band).is_some(),
                                    "{:?} {offset} {span:?} {width} {band:?}",
                                    shape.hull
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn covered_rows_are_skipped_exactly() {
        // Shapes over an opaque tile, wholly (the icon's sun and wave at scale 3; a disc) or
        // in part (a square across the tile's edge): the mask, which skips the rows its
        // shapes find already covered (`unsettled_rows`), against each shape's own mask
        // composited source-over here, none skipped. Negative lobes (Mitchell) too.
        let solid = |contours: Vec<Vec<Segment>>, a: f64| solid(contours, [0.5, 0.5, 0.5, a]);
        let stack = Scene {
            width: 40,
            height: 40,
            background: [0.0; 4],
            compose: Compose::Over,
            shapes: vec![
                solid(vec![rect(2.0, 2.0, 30.5, 30.5, true)], 1.0),
                solid(vec![crate::paper::circle([15.0, 14.0], 6.3)], 0.7),
                solid(vec![rect(24.2, 20.0, 37.0, 35.5, false)], 1.0),
                solid(vec![rect(6.0, 26.0, 35.0, 33.0, true)], 0.4),
            ],
        };
        for scene in [crate::paper::gradient_icon().scaled(3.0), stack] {
            for k in [
                crate::filters::BOX,
                crate::filters::by_name("mitchell").unwrap(),
            ] {
                let mask = render_mask(&scene, k).unwrap();
                let mut want = vec![0.0; mask.len()];
                for shape in &scene.shapes {
                    let alone = Scene {
                        compose: Compose::Sum,
                        shapes: vec![shape.clone()],
                        ..scene.clone()
                    };
                    for (d, v) in want.iter_mut().zip(render_mask(&alone, k).unwrap()) {
                        *d = v + (1.0 - v) * *d;
                    }
                }
                let worst = mask
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(worst <= 2e-15, "{} off by {worst:e}", k.info().name);
                // Stored as f32, the runs of 1s left out of the bands (`Settled::add_lazy`)
                // are written to the mask directly: the same values converted.
                let mut narrow = Vec::<f32>::new();
                render_mask_prepared_into(&PreparedScene::new(&scene).unwrap(), k, &mut narrow);
                for (p, (&n, &m)) in narrow.iter().zip(&mask).enumerate() {
                    assert_eq!(n.to_bits(), (m as f32).to_bits(), "pixel {p}");
                }
            }
        }
    }

    /// A target holding NaNs gives the same bits as a fresh one: every value of an `over`
    /// render, and of a `sum`, written, none read before. Scenes: a first shape across the
    /// image's left edge (the run left of its pieces open) and not reaching the right, shapes
    /// stacked over it, bands no shape reaches (the lower rows of a tall image), and the icon
    /// (a gradient first in RGBA, constant alphas in the mask), with and without a background.
    #[test]
    fn a_band_writes_every_value_whatever_the_target_held() {
        let tall = Scene {
            width: 48,
            height: 300,
            background: [0.0; 4],
            compose: Compose::Over,
            shapes: vec![
                solid(
                    vec![rect(-5.5, 3.25, 30.5, 90.0, true)],
                    [0.2, 0.3, 0.4, 1.0],
                ),
                solid(
                    vec![crate::paper::circle([20.0, 40.0], 9.3)],
                    [0.5, 0.1, 0.1, 0.6],
                ),
                solid(
                    vec![rect(25.0, 60.5, 47.0, 120.0, false)],
                    [0.1, 0.6, 0.2, 0.8],
                ),
            ],
        };
        let mut with_bg = crate::paper::gradient_icon().scaled(3.0);
        with_bg.background = [0.2, 0.4, 0.6, 0.5];
        let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        // The same summed: constant colours into the colour accumulator, drained into every
        // value (`ColourAccumulator::drain_band`), gradients in x too (its sloped drain).
        let mut sloped = crate::paper::gradient_icon().scaled(3.0);
        for shape in &mut sloped.shapes {
            if let Fill::Linear { dx, .. } = &mut shape.fill {
                *dx = [0.01, -0.005, 0.002, -0.003];
            }
        }
        let scenes = [
            tall,
            crate::paper::gradient_icon().scaled(3.0),
            with_bg,
            sloped,
        ];
        let summed = scenes.clone().map(|s| Scene {
            compose: Compose::Sum,
            ..s
        });
        for scene in scenes.into_iter().chain(summed) {
            let prepared = PreparedScene::new(&scene).unwrap();
            let n = scene.width * scene.height;
            for k in [
                crate::filters::BOX,
                crate::filters::by_name("mitchell").unwrap(),
            ] {
                let mut mask = vec![f64::NAN; n];
                render_mask_prepared_into(&prepared, k, &mut mask);
                assert_eq!(bits(&mask), bits(&render_mask(&scene, k).unwrap()));
                let mut image = Image {
                    width: scene.width,
                    height: scene.height,
                    pixels: vec![[f64::NAN; 4]; n],
                };
                render_prepared_into(&prepared, k, &mut image);
                let fresh = render(&scene, k).unwrap();
                assert_eq!(
                    bits(image.pixels.as_flattened()),
                    bits(fresh.pixels.as_flattened())
                );
            }
        }
    }

    /// A band no shape reaches is written as zeros, or as the background, without being
    /// rendered ([`accumulate_scene`]): here every band below the first, over a target that
    /// held other values, as every sample type and RGBA. The box filter's coverage of a square
    /// on pixel edges is exactly 1 on its pixels and 0 elsewhere; an opaque square over the
    /// background is the square's colour on its pixels and the background elsewhere (a
    /// background of alpha ½, colour ¼: premultiplied ⅛, values exact in every type).
    #[test]
    fn bands_no_shape_reaches_are_zeros_or_the_background() {
        let (w, h) = (8, 200);
        assert!(band_rows(h) < h - 8, "more than one band");
        let inside = |k: usize| (1..5).contains(&(k % w)) && (1..5).contains(&(k / w));
        let k = crate::filters::BOX;
        for compose in [Compose::Over, Compose::Sum] {
            for background in [[0.0; 4], [0.25, 0.25, 0.25, 0.5]] {
                let square = solid(vec![rect(1.0, 1.0, 5.0, 5.0, true)], [0.5, 0.5, 0.5, 1.0]);
                let scene = Scene {
                    width: w,
                    height: h,
                    background,
                    compose,
                    shapes: vec![square],
                };
                let prepared = PreparedScene::new(&scene).unwrap();
                let (mut m64, mut m32, mut m8) =
                    (vec![7.0; w * h], vec![7.0f32; w * h], vec![7u8; w * h]);
                render_mask_prepared_into(&prepared, k, &mut m64);
                render_mask_prepared_into(&prepared, k, &mut m32);
                render_mask_prepared_into(&prepared, k, &mut m8);
                let mut image = Image {
                    width: w,
                    height: h,
                    pixels: vec![[7.0; 4]; w * h],
                };
                render_prepared_into(&prepared, k, &mut image);
                let mut straight = vec![crate::output::Straight8(7); w * h * 4];
                render_prepared_rgba_into(&prepared, k, &mut straight);
                for p in 0..w * h {
                    // Premultiplied colour and alpha, the mask's byte, straight RGBA (⅛ / ½ =
                    // ¼ of 255 is 63.75; ½ of 255 rounds away from zero).
                    let (c, a, byte, rgba) = match (inside(p), background[3] > 0.0) {
                        (true, _) => (0.5, 1.0, 255, [128, 128, 128, 255]),
                        (false, false) => (0.0, 0.0, 0, [0; 4]),
                        (false, true) => (0.125, 0.5, 128, [64, 64, 64, 128]),
                    };
                    assert_eq!((m64[p], m32[p], m8[p]), (a, a as f32, byte), "pixel {p}");
                    assert_eq!(image.pixels[p], [c, c, c, a], "pixel {p}");
                    let s: Vec<u8> = straight[p * 4..][..4].iter().map(|s| s.0).collect();
                    assert_eq!(s, rgba, "pixel {p}");
                }
            }
        }
    }

    /// A mask over a background, as every sample type (`f64` straight into its target; `f32`
    /// and `u8` drained from the accumulator over the background in one pass, a coverage sum's
    /// [`Accumulator::drain_under`], or composited in an `f64` band and converted), and the
    /// RGBA of a sum of one colour (drained over the background too): bit for bit the same
    /// scene rendered with no background, composited over it here (`v + (1 − v_α) b`) and
    /// converted once. The sums, source-over scenes and a gradient (not drained over the
    /// background), in bands no shape reaches too (the shapes moved down by 150 px).
    #[test]
    fn a_background_is_composited_as_the_formula_says() {
        let mut scenes = Vec::new();
        for compose in [Compose::Sum, Compose::Over] {
            for name in ["fig6_star", "fig7_gasket", "gradient_icon"] {
                let scene = crate::paper::all()
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .unwrap()
                    .1
                    .scaled(1.5);
                let mut tall = scene.clone();
                tall.height += 150;
                for shape in &mut tall.shapes {
                    for contour in &mut shape.contours {
                        for seg in contour.iter_mut() {
                            *seg = seg.map(|p| [p[0], p[1] + 150.0]);
                        }
                    }
                    if let Fill::Linear { origin, .. } = &mut shape.fill {
                        origin[1] += 150.0;
                    }
                }
                // And in one colour (an RGBA sum of one colour drains over the background).
                let mut coloured = tall.clone();
                for shape in &mut coloured.shapes {
                    shape.fill = Fill::Solid([0.3, 0.55, 0.125, 0.75]);
                }
                for mut scene in [scene, tall, coloured] {
                    scene.compose = compose;
                    scenes.push(scene);
                }
            }
        }
        // A `−0` colour channel too: `0 + (1 − 0)(−0)` is `+0`, in the bands no shape reaches.
        for background in [[0.3, 0.6, 0.9, 0.7], [-0.0, 0.6, 0.9, 0.7]] {
            let b = background.map(|v| v * 0.7);
            let b = [b[0], b[1], b[2], 0.7];
            for k in [
                crate::filters::BOX,
                crate::filters::by_name("mitchell").unwrap(),
            ] {
                for scene in &scenes {
                    let bare = PreparedScene::new(&Scene {
                        background: [0.0; 4],
                        ..scene.clone()
                    })
                    .unwrap();
                    let over = PreparedScene::new(&Scene {
                        background,
                        ..scene.clone()
                    })
                    .unwrap();
                    let mut mask = Vec::<f64>::new();
                    render_mask_prepared_into(&bare, k, &mut mask);
                    let want: Vec<f64> = mask.iter().map(|v| v + (1.0 - v) * b[3]).collect();
                    let (mut m64, mut m32, mut m8) =
                        (Vec::new(), Vec::<f32>::new(), Vec::<u8>::new());
                    render_mask_prepared_into(&over, k, &mut m64);
                    render_mask_prepared_into(&over, k, &mut m32);
                    render_mask_prepared_into(&over, k, &mut m8);
                    let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&m64), bits(&want));
                    let w32: Vec<f32> = want.iter().map(|&v| f32::from_f64(v)).collect();
                    assert_eq!(
                        m32.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                        w32.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                    );
                    let w8: Vec<u8> = want.iter().map(|&v| u8::from_f64(v)).collect();
                    assert_eq!(m8, w8);
                    // A straight-alpha mask is an alpha mask: the same bytes.
                    let mut straight = Vec::<crate::output::Straight8>::new();
                    render_mask_prepared_into(&over, k, &mut straight);
                    assert!(straight.iter().map(|s| s.0).eq(w8.iter().copied()));
                    let mut image = Image::default();
                    render_prepared_into(&bare, k, &mut image);
                    let want: Vec<f64> = image
                        .pixels
                        .iter()
                        .flat_map(|p| (0..4).map(move |c| p[c] + (1.0 - p[3]) * b[c]))
                        .collect();
                    let mut rgba = Vec::<f64>::new();
                    render_prepared_rgba_into(&over, k, &mut rgba);
                    assert_eq!(bits(&rgba), bits(&want));
                    let mut rgba = Vec::<f32>::new();
                    render_prepared_rgba_into(&over, k, &mut rgba);
                    assert!(
                        rgba.iter()
                            .zip(&want)
                            .all(|(a, &w)| a.to_bits() == f32::from_f64(w).to_bits())
                    );
                }
            }
        }
    }

    /// A source-over mask's `f64` band is cleared only where it was written, and left zero
    /// ([`Written`]): masks rendered one after another on one thread, after renders that left
    /// that band holding values (a gradient's alphas summed, a background, a translucent
    /// square's values under an opaque square's run of 1s kept lazy) or sized for another
    /// image, hold what converting the `f64` mask gives (rendered straight into its target,
    /// which is cleared first).
    #[test]
    fn an_over_mask_band_is_left_zero() {
        let scene = |shapes| Scene {
            width: 70,
            height: 40,
            background: [0.0; 4],
            compose: Compose::Over,
            shapes,
        };
        let grey = |a| [0.5, 0.5, 0.5, a];
        let covered = scene(vec![
            solid(vec![rect(10.3, 5.2, 30.7, 20.6, true)], grey(0.4)),
            solid(vec![rect(8.0, 4.0, 32.0, 22.0, false)], grey(1.0)),
        ]);
        let elsewhere = scene(vec![solid(
            vec![rect(50.5, 30.5, 60.2, 38.1, true)],
            grey(0.8),
        )]);
        let mut summed = crate::paper::gradient_icon();
        summed.compose = Compose::Sum;
        let mut lit = crate::paper::gradient_icon();
        lit.background = [0.2, 0.4, 0.6, 0.5];
        let wide = crate::paper::gradient_icon().scaled(2.0);
        let k = crate::filters::BOX;
        // The opaque square's 1s, which the sequence relies on.
        let mask = render_mask(&covered, k).unwrap();
        assert!((4..22).all(|y| (8..32).all(|x| mask[y * 70 + x] == 1.0)));
        let order = [
            &covered, &elsewhere, &summed, &covered, &lit, &elsewhere, &wide, &covered, &elsewhere,
        ];
        thread_pool(1).unwrap().install(|| {
            let (mut m32, mut m8) = (Vec::<f32>::new(), Vec::<u8>::new());
            for (n, scene) in order.into_iter().enumerate() {
                let prepared = PreparedScene::new(scene).unwrap();
                let wide = render_mask(scene, k).unwrap();
                render_mask_prepared_into(&prepared, k, &mut m32);
                let want: Vec<f32> = wide.iter().map(|&v| v as f32).collect();
                assert!(m32 == want, "f32 mask of render {n} differs");
                render_mask_prepared_into(&prepared, k, &mut m8);
                let want: Vec<u8> = wide.iter().map(|&v| u8::from_f64(v)).collect();
                assert!(m8 == want, "u8 mask of render {n} differs");
            }
        });
    }

    #[test]
    fn rendering_into_a_used_target_is_a_fresh_render() {
        let a = crate::paper::fig6_star();
        let mut b = crate::paper::gradient_icon();
        b.background = [0.2, 0.4, 0.6, 0.5];
        let k = crate::filters::BOX;
        let (mut mask, mut image) = (Vec::<f64>::new(), Image::default());
        for scene in [&a, &b, &a] {
            let scene = resolve_scene(scene).unwrap();
            render_mask_resolved_into(&scene, k, &mut mask).unwrap();
            assert_eq!(mask, render_mask(&scene, k).unwrap());
            render_resolved_into(&scene, k, &mut image).unwrap();
            assert_eq!(image, render(&scene, k).unwrap());
        }
        // One preparation serves renders with any filter, in any order, into used targets.
        let prepared = PreparedScene::new(&b).unwrap();
        assert_eq!(prepared.size(), (b.width, b.height));
        let m = crate::filters::by_name("mitchell").unwrap();
        for k in [k, m, k] {
            render_mask_prepared_into(&prepared, k, &mut mask);
            assert_eq!(mask, render_mask(&b, k).unwrap());
            render_prepared_into(&prepared, k, &mut image);
            assert_eq!(image, render(&b, k).unwrap());
        }
    }

    /// The scenes rendered into other sample types: the paper's at scale 1.5, the gradient icon
    /// over a translucent background, and the paper's at scale 2.5 without their backgrounds
    /// (the coverage sums then drain straight into the samples).
    fn sample_scenes() -> Vec<Scene> {
        let mut scenes: Vec<Scene> = crate::paper::all()
            .into_iter()
            .map(|(_, s)| s.scaled(1.5))
            .collect();
        let mut lit = crate::paper::gradient_icon();
        lit.background = [0.2, 0.4, 0.6, 0.5];
        scenes.push(lit);
        for (_, mut scene) in crate::paper::all() {
            scene.background = [0.0; 4];
            scenes.push(scene.scaled(2.5));
        }
        scenes
    }

    /// A mask stored as `f32`, `u16` or `u8` holds exactly what converting the `f64` mask
    /// gives (`Sample::from_f64` of each value), bitwise: for coverage sums (drained straight
    /// into the narrower type) and `over` scenes, gradients (through an `f64` band), with and
    /// without a background, a filter with negative lobes (values outside [0, 1] clamped),
    /// rendered again into used targets of another size.
    #[test]
    fn narrower_masks_are_the_f64_mask_converted() {
        fn check<T: Sample + PartialEq + std::fmt::Debug>(
            prepared: &PreparedScene,
            k: &dyn FilterKernels,
            wide: &[f64],
            mask: &mut Vec<T>,
        ) {
            render_mask_prepared_into(prepared, k, mask);
            let expected: Vec<T> = wide.iter().map(|&v| T::from_f64(v)).collect();
            assert!(mask == &expected, "{} differs", std::any::type_name::<T>());
        }
        let (mut m32, mut m16, mut m8) = (Vec::<f32>::new(), Vec::<u16>::new(), Vec::<u8>::new());
        let mut straight = Vec::<crate::output::Straight8>::new();
        let mut outside = 0;
        for scene in &sample_scenes() {
            let prepared = PreparedScene::new(scene).unwrap();
            for name in ["box", "mitchell"] {
                let k = crate::filters::by_name(name).unwrap();
                let wide = render_mask(scene, k).unwrap();
                outside += wide.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
                check(&prepared, k, &wide, &mut m32);
                check(&prepared, k, &wide, &mut m16);
                check(&prepared, k, &wide, &mut m8);
                check(&prepared, k, &wide, &mut straight);
            }
        }
        // The clamping was exercised.
        assert!(outside > 0);
    }

    /// RGBA stored as `f32` or `u8` holds exactly what converting the `f64` image gives, and
    /// as `f64` the image itself, bitwise: coverage sums of one colour (drained straight into
    /// the samples), sums of several colours and `over` scenes, gradients, backgrounds (each
    /// band's `f64` values converted), a filter with negative lobes; each render into a target
    /// of another size holding other values, between masks rendered on the same threads (whose
    /// bands are left zero for the next, `Scratch::band_zero`).
    #[test]
    fn rgba_in_samples_is_the_f64_image_converted() {
        fn check<T: Sample + PartialEq + std::fmt::Debug>(
            prepared: &PreparedScene,
            k: &dyn FilterKernels,
            image: &Image,
            out: &mut Vec<T>,
        ) {
            out.fill(T::from_f64(0.5));
            render_prepared_rgba_into(prepared, k, out);
            let values = image.pixels.as_flattened();
            let expected: Vec<T> = values.iter().map(|&v| T::from_f64(v)).collect();
            assert!(out == &expected, "{} differs", std::any::type_name::<T>());
        }
        let (mut f64s, mut f32s, mut u8s) =
            (vec![f64::NAN; 7], Vec::<f32>::new(), Vec::<u8>::new());
        let mut mask = Vec::<f32>::new();
        let mut straight = vec![crate::output::Straight8(7); 5];
        let mut kinds = std::collections::BTreeSet::new();
        for scene in &sample_scenes() {
            let one_colour = scene.shapes.iter().all(|s| s.fill == scene.shapes[0].fill);
            kinds.insert((
                scene.compose == Compose::Sum,
                one_colour,
                scene.background[3] > 0.0,
            ));
            let prepared = PreparedScene::new(scene).unwrap();
            for name in ["box", "mitchell"] {
                let k = crate::filters::by_name(name).unwrap();
                let image = render(scene, k).unwrap();
                check(&prepared, k, &image, &mut f64s);
                render_mask_prepared_into(&prepared, k, &mut mask);
                check(&prepared, k, &image, &mut f32s);
                check(&prepared, k, &image, &mut u8s);
                // Straight 8-bit RGBA for PNG: byte for byte `to_rgba8` of the `f64` image.
                render_prepared_rgba_into(&prepared, k, &mut straight);
                let bytes: Vec<u8> = straight.iter().map(|s| s.0).collect();
                assert!(bytes == crate::output::to_rgba8(&image).into_raw());
            }
        }
        // Sums of one colour and of several, source-over, with and without a background.
        for kind in [
            (true, true, false),
            (true, false, false),
            (false, false, false),
        ] {
            assert!(kinds.contains(&kind), "{kind:?} not rendered");
        }
        assert!(kinds.iter().any(|k| k.2));
    }
}
