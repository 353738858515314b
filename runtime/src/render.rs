//! Rendering a [`Scene`]: fill rules settled per contour, shapes filtered through the scanline
//! accumulator, then summed or composited.
//!
//! **Fill rules.** The boundary integral of a contour is `orientation × ∬_inside h`. For paths
//! whose contours do not cross each other, each contour `C` is given the weight
//! `s_C = filled(w_in) − filled(w_out)`, where `w_out` is the winding number just outside `C`
//! (the sum of the other contours' windings at a point of `C`) and `w_in = w_out ± 1` just
//! inside; then `Σ_C s_C [inside C]` is exactly the filled region under nonzero or even-odd,
//! for nesting of any depth and any orientation. Contours that cross each other are not
//! resolved here: such paths are integrated with the same per-contour weights, which is exact
//! only away from the crossings (the SVG work resolves overlaps first).

use crate::accumulate::{Accumulator, ColourAccumulator, ColourPoly, in_cell_solid};
use crate::curve::{Point, Segment};
use crate::cut::{CutPiece, crossings, cut};
use crate::filters::BOX;
use crate::kernel::FilterKernels;
use crate::scene::{Compose, Fill, FillRule, Scene, Shape};
use rayon::prelude::*;

/// A premultiplied RGBA float image.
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
    for seg in contour {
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
                .filter(|(m, _)| *m != k)
                .map(|(_, d)| winding(d, p))
                .sum();
            let s = filled(w_out + orient[k]) - filled(w_out);
            (s * orient[k]) as f64
        })
        .collect()
}

/// Rows per band of the parallel accumulation (§2.2: scanlines are independent once the
/// curves are cut).
const BAND: usize = 16;

/// The shape's contours cut to the filter grid, with their fill-rule weights.
fn cut_shape(shape: &Shape, kernels: &dyn FilterKernels) -> Vec<(Vec<CutPiece>, f64)> {
    let offset = kernels.info().offset;
    shape
        .contours
        .iter()
        .zip(contour_weights(shape))
        .filter(|(_, w)| *w != 0.0)
        .map(|(contour, w)| {
            let mut pieces = Vec::new();
            for seg in contour {
                cut(seg, offset, &mut pieces);
            }
            (pieces, w)
        })
        .collect()
}

/// Runs `band(row0, rows)` over bands of rows in parallel and concatenates the results (each
/// `rows × width × channels` values). Every pixel sees the same additions in the same order
/// whatever the banding, so the output is bitwise identical for every thread count.
fn banded(height: usize, band: impl Fn(usize, usize) -> Vec<f64> + Sync) -> Vec<f64> {
    let starts: Vec<usize> = (0..height).step_by(BAND).collect();
    let parts: Vec<Vec<f64>> = starts
        .par_iter()
        .map(|&r0| band(r0, BAND.min(height - r0)))
        .collect();
    parts.concat()
}

/// The filtered fill indicator of one shape.
pub fn coverage(
    shape: &Shape,
    kernels: &dyn FilterKernels,
    width: usize,
    height: usize,
) -> Vec<f64> {
    let cut = cut_shape(shape, kernels);
    banded(height, |r0, rows| {
        let mut acc = Accumulator::band(width, r0, rows);
        for (pieces, w) in &cut {
            acc.add_pieces(kernels, pieces, *w);
        }
        acc.finish()
    })
}

/// The filtered colour polynomials `colour` (one per channel, degree ≤ 2) over one shape.
pub fn colour_fill(
    shape: &Shape,
    kernels: &dyn FilterKernels,
    colour: &[ColourPoly],
    width: usize,
    height: usize,
) -> Vec<f64> {
    let cut = cut_shape(shape, kernels);
    banded(height, |r0, rows| {
        let mut acc = ColourAccumulator::band(width, r0, rows, colour.len());
        for (pieces, w) in &cut {
            acc.add_pieces(kernels, pieces, colour, *w);
        }
        acc.finish()
    })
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
    {
        let (w, h) = (scene.width, scene.height);
        let mut out = vec![0.0f64; w * h];
        for shape in &scene.shapes {
            let alpha: Vec<f64> = match &shape.fill {
                Fill::Solid(c) => coverage(shape, kernels, w, h)
                    .iter()
                    .map(|v| v * c[3])
                    .collect(),
                Fill::Linear { .. } => {
                    let alpha = premultiplied(&shape.fill)[3];
                    colour_fill(shape, kernels, &[alpha], w, h)
                }
            };
            for (o, a) in out.iter_mut().zip(alpha) {
                *o = match scene.compose {
                    Compose::Sum => *o + a,
                    Compose::Over => a + (1.0 - a) * *o,
                };
            }
        }
        let bg = scene.background[3];
        if bg != 0.0 {
            for o in &mut out {
                *o += (1.0 - *o) * bg;
            }
        }
        Ok(out)
    }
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

/// Renders a scene with a filter.
pub fn render(scene: &Scene, kernels: &dyn FilterKernels) -> Result<Image, String> {
    let (w, h) = (scene.width, scene.height);
    let mut pixels = vec![[0.0f64; 4]; w * h];
    for shape in &scene.shapes {
        // The shape's filtered premultiplied colour, per pixel.
        let src: Vec<[f64; 4]> = match &shape.fill {
            Fill::Solid(c) => {
                let premul = [c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]];
                coverage(shape, kernels, w, h)
                    .iter()
                    .map(|a| premul.map(|p| a * p))
                    .collect()
            }
            Fill::Linear { .. } => colour_fill(shape, kernels, &premultiplied(&shape.fill), w, h)
                .chunks(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect(),
        };
        for (px, s) in pixels.iter_mut().zip(&src) {
            match scene.compose {
                Compose::Sum => {
                    for k in 0..4 {
                        px[k] += s[k];
                    }
                }
                Compose::Over => {
                    for k in 0..4 {
                        px[k] = s[k] + (1.0 - s[3]) * px[k];
                    }
                }
            }
        }
    }
    // Everything over the background.
    let b = scene.background;
    let bg = [b[0] * b[3], b[1] * b[3], b[2] * b[3], b[3]];
    if bg[3] != 0.0 {
        for px in &mut pixels {
            let a = px[3];
            for k in 0..4 {
                px[k] += (1.0 - a) * bg[k];
            }
        }
    }
    Ok(Image {
        width: w,
        height: h,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64, ccw: bool) -> Vec<Segment> {
        let mut p = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        if !ccw {
            p.reverse();
        }
        (0..4)
            .map(|k| Segment::line(p[k], p[(k + 1) % 4]))
            .collect()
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
}
