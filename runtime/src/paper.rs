//! The test scenes of the paper, generated: Table 1 and Figs. 5–7 of Manson & Schaefer (2013),
//! a linear-gradient icon in the manner of its Fig. 10, and Béziers of degrees 4–7.
//!
//! Each scene is built from its description in the paper's §4 ("Figure 5 contains 1024 lines
//! in 256 quads, Figure 6 (top) contains 96 lines in 32 triangles, and Figure 6 (bottom) contains
//! 32 concentric rings made out of a total of 128 non-rational quadratic curves and 64 radial
//! lines"; Fig. 7 is "an Apollonian gasket composed of rational quadratic Bézier curves" in a
//! 128 × 64 image). Shapes are summed (the paper's model) over an opaque background, black on
//! white (the gasket: colours on black). `polyraster scenes -o DIR` writes them as native scene
//! files.
//!
//! ```
//! let star = polyraster::paper::fig6_star();
//! assert_eq!((star.width, star.height, star.shapes.len()), (64, 64, 32));
//! ```

use crate::curve::{Point, Segment};
use crate::scene::{Compose, Fill, FillRule, Scene, Shape};
use std::f64::consts::{FRAC_1_SQRT_2, PI, TAU};

const BLACK: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

/// Every scene with its file stem, in the paper's order.
pub fn all() -> Vec<(&'static str, Scene)> {
    vec![
        ("fig5_fan", fig5_fan()),
        ("fig6_star", fig6_star()),
        ("fig6_rings", fig6_rings()),
        ("fig7_gasket", fig7_gasket()),
        ("gradient_icon", gradient_icon()),
        ("high_degree", high_degree()),
    ]
}

fn polygon(points: &[Point]) -> Vec<Segment> {
    (0..points.len())
        .map(|k| Segment::line(points[k], points[(k + 1) % points.len()]))
        .collect()
}

fn solid(color: [f64; 4], contours: Vec<Vec<Segment>>) -> Shape {
    Shape {
        fill: Fill::Solid(color),
        fill_rule: FillRule::NonZero,
        contours,
    }
}

const WHITE: [f64; 4] = [1.0; 4];

fn summed(width: usize, height: usize, background: [f64; 4], shapes: Vec<Shape>) -> Scene {
    Scene {
        width,
        height,
        background,
        compose: Compose::Sum,
        shapes,
    }
}

/// Fig. 5: 128², 256 quads (1024 lines) in a fan whose frequency goes from ¼ line per pixel at
/// the top to 2 lines per pixel at the bottom. Quad `k` is centred on the line from
/// `x = 64 + 4(k − 127.5)` at `y = 0` to `x = 64 + (k − 127.5)/2` at `y = 128`, and is half its
/// spacing wide, so the image is half covered on every row.
pub fn fig5_fan() -> Scene {
    let shapes = (0..256)
        .map(|k| {
            let c = k as f64 - 127.5;
            let (top, bottom) = (64.0 + 4.0 * c, 64.0 + 0.5 * c);
            solid(
                BLACK,
                vec![polygon(&[
                    [top - 1.0, 0.0],
                    [top + 1.0, 0.0],
                    [bottom + 0.125, 128.0],
                    [bottom - 0.125, 128.0],
                ])],
            )
        })
        .collect();
    summed(128, 128, WHITE, shapes)
}

/// Fig. 6 (top): 64², 32 triangles (96 lines) radiating from the centre, each half of its
/// 2π/32 sector, reaching radius 48 (past the corners).
pub fn fig6_star() -> Scene {
    let c = [32.0, 32.0];
    let at = |a: f64| [c[0] + 48.0 * a.cos(), c[1] + 48.0 * a.sin()];
    let shapes = (0..32)
        .map(|k| {
            let a = TAU * k as f64 / 32.0;
            solid(BLACK, vec![polygon(&[c, at(a), at(a + PI / 32.0)])])
        })
        .collect();
    summed(64, 64, WHITE, shapes)
}

/// Appends `quarters` quadratic Béziers approximating the circle of centre `c` and radius `r`,
/// a quarter turn each, from the axis direction `from` (0: +x, 1: −y, i.e. up on screen, 2: −x,
/// 3: +y) turning by `step` (±1) quarters each. Non-rational: the control point lies on the
/// bisector at distance `(2 − 1/√2) r`, which puts the curve's midpoint on the circle. End points
/// are exact (no trigonometry), so consecutive arcs and lines join exactly.
fn quadratic_arc(out: &mut Vec<Segment>, c: Point, r: f64, from: i32, step: i32, quarters: i32) {
    const AXES: [Point; 4] = [[1.0, 0.0], [0.0, -1.0], [-1.0, 0.0], [0.0, 1.0]];
    let axis = |m: i32| AXES[m.rem_euclid(4) as usize];
    let k = (2.0 - FRAC_1_SQRT_2) * r * FRAC_1_SQRT_2;
    for q in 0..quarters {
        let (a, b) = (axis(from + step * q), axis(from + step * (q + 1)));
        out.push(Segment::Bezier(vec![
            [c[0] + r * a[0], c[1] + r * a[1]],
            [c[0] + k * (a[0] + b[0]), c[1] + k * (a[1] + b[1])],
            [c[0] + r * b[0], c[1] + r * b[1]],
        ]));
    }
}

/// Fig. 6 (bottom): 64², 32 concentric half rings (128 non-rational quadratics and 64 radial
/// lines). Ring edges lie at radii `31.5 √(m/64)`, so ring width shrinks outwards as in a zone
/// plate, from about ¼ ring per pixel in the middle to 2 at the rim; ring `k` spans edges
/// `2k + 1` to `2k + 2`, above the horizontal diameter.
pub fn fig6_rings() -> Scene {
    let c = [32.0, 32.0];
    let edge = |m: usize| 31.5 * (m as f64 / 64.0).sqrt();
    let shapes = (0..32)
        .map(|k| {
            let (ri, ro) = (edge(2 * k + 1), edge(2 * k + 2));
            let mut contour = Vec::new();
            // Outer arc from +x over the top (−y on screen) to −x, inner arc back.
            quadratic_arc(&mut contour, c, ro, 0, 1, 2);
            contour.push(Segment::line([c[0] - ro, c[1]], [c[0] - ri, c[1]]));
            quadratic_arc(&mut contour, c, ri, 2, -1, 2);
            contour.push(Segment::line([c[0] + ri, c[1]], [c[0] + ro, c[1]]));
            solid(BLACK, vec![contour])
        })
        .collect();
    summed(64, 64, WHITE, shapes)
}

/// A circle as four rational quadratic quarter arcs (`w = √½`, control points at the corners
/// of the tangents), counter-clockwise on screen.
pub fn circle(c: Point, r: f64) -> Vec<Segment> {
    let p = |x: f64, y: f64| [c[0] + x * r, c[1] + y * r];
    let pts = [p(1.0, 0.0), p(0.0, -1.0), p(-1.0, 0.0), p(0.0, 1.0)];
    let corners = [p(1.0, -1.0), p(-1.0, -1.0), p(-1.0, 1.0), p(1.0, 1.0)];
    (0..4)
        .map(|k| Segment::Conic([pts[k], corners[k], pts[(k + 1) % 4]], FRAC_1_SQRT_2))
        .collect()
}

/// A generalised circle for Descartes' theorem: curvature `k` and `k·z` (for a line, `k = 0`
/// and `kz` is its unit normal).
#[derive(Clone, Copy)]
struct Disc {
    k: f64,
    kz: [f64; 2],
}

impl Disc {
    fn centre(&self) -> Point {
        [self.kz[0] / self.k, self.kz[1] / self.k]
    }
}

/// Fig. 7: 128 × 64, an Apollonian gasket of circles drawn as rational quadratics. The packing
/// fills the strip between the lines `y = 0` and `y = 64` starting from the two tangent discs of
/// radius 32 centred at `(32, 32)` and `(96, 32)`; new discs come from the complex Descartes
/// theorem (Lagarias, Mallows & Wilks 2002): replacing disc `d` of a Descartes quadruple gives
/// `d' = 2(a + b + c) − d`, linearly in both curvature and curvature × centre. Every disc of
/// radius ≥ ¼ pixel that meets the image is drawn, coloured by size.
pub fn fig7_gasket() -> Scene {
    const MIN_RADIUS: f64 = 0.25;
    let start = [
        Disc {
            k: 1.0 / 32.0,
            kz: [1.0, 1.0],
        },
        Disc {
            k: 1.0 / 32.0,
            kz: [3.0, 1.0],
        },
        Disc {
            k: 0.0,
            kz: [0.0, -1.0],
        },
        Disc {
            k: 0.0,
            kz: [0.0, 1.0],
        },
    ];
    let mut discs: Vec<Disc> = start[..2].to_vec();
    // Depth-first over (quadruple, index of its newest member); a member is never replaced by
    // the disc it came from, so each disc of the packing is produced once.
    let mut stack: Vec<([Disc; 4], usize)> = vec![(start, 4)];
    while let Some((quad, newest)) = stack.pop() {
        for m in 0..4 {
            if m == newest {
                continue;
            }
            let others = (0..4).filter(|&i| i != m).map(|i| quad[i]);
            let (sk, sx, sy) = others.fold((0.0, 0.0, 0.0), |(k, x, y), d| {
                (k + d.k, x + d.kz[0], y + d.kz[1])
            });
            let d = Disc {
                k: 2.0 * sk - quad[m].k,
                kz: [2.0 * sx - quad[m].kz[0], 2.0 * sy - quad[m].kz[1]],
            };
            let (c, r) = (d.centre(), 1.0 / d.k);
            // The strip packing repeats every 64 pixels: one period either side of the image
            // holds every gap that reaches into it.
            if r < MIN_RADIUS || c[0] < -64.0 || c[0] > 192.0 {
                continue;
            }
            discs.push(d);
            let mut next = quad;
            next[m] = d;
            stack.push((next, m));
        }
    }
    let shapes = discs
        .iter()
        .filter_map(|d| {
            let (c, r) = (d.centre(), 1.0 / d.k);
            let meets = c[0] + r > 0.0 && c[0] - r < 128.0 && c[1] + r > 0.0 && c[1] - r < 64.0;
            meets.then(|| {
                // Large discs warm, small discs cool.
                let s = (r / 32.0).log2().clamp(-6.0, 0.0) / -6.0;
                let color = [1.0 - 0.8 * s, 0.35 + 0.4 * s, 0.2 + 0.8 * s, 1.0];
                solid(color, vec![circle(c, r)])
            })
        })
        .collect();
    summed(128, 64, BLACK, shapes)
}

/// A rectangle with corners rounded by cubic quarter arcs (`κ = 0.5523`), counter-clockwise on
/// screen.
fn rounded_rect(x0: f64, y0: f64, x1: f64, y1: f64, r: f64) -> Vec<Segment> {
    let k = r * 0.552_284_749_830_793_4;
    let line = |a: Point, b: Point| Segment::line(a, b);
    let cubic = |a: Point, b: Point, c: Point, d: Point| Segment::Bezier(vec![a, b, c, d]);
    vec![
        line([x1, y1 - r], [x1, y0 + r]),
        cubic(
            [x1, y0 + r],
            [x1, y0 + r - k],
            [x1 - r + k, y0],
            [x1 - r, y0],
        ),
        line([x1 - r, y0], [x0 + r, y0]),
        cubic(
            [x0 + r, y0],
            [x0 + r - k, y0],
            [x0, y0 + r - k],
            [x0, y0 + r],
        ),
        line([x0, y0 + r], [x0, y1 - r]),
        cubic(
            [x0, y1 - r],
            [x0, y1 - r + k],
            [x0 + r - k, y1],
            [x0 + r, y1],
        ),
        line([x0 + r, y1], [x1 - r, y1]),
        cubic(
            [x1 - r, y1],
            [x1 - r + k, y1],
            [x1, y1 - r + k],
            [x1, y1 - r],
        ),
    ]
}

/// The linear colour function through `from` at `a` and `to` at `b`, constant across the
/// direction `b − a` (an SVG-style linear gradient without stops).
fn gradient(a: Point, b: Point, from: [f64; 4], to: [f64; 4]) -> Fill {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let slope = |k: usize| (to[k] - from[k]) / len2;
    Fill::Linear {
        origin: a,
        color: from,
        dx: [0, 1, 2, 3].map(|k| slope(k) * d[0]),
        dy: [0, 1, 2, 3].map(|k| slope(k) * d[1]),
    }
}

/// An icon in the manner of the paper's Fig. 10: 64², linear gradients over cubic and conic
/// outlines, composited source-over — a rounded tile, a sun (a circle of four rational
/// quadratics) and a wave (cubics) in front of it, the wave's alpha fading from 1 to 0.6 upwards
/// (its premultiplied colour is then quadratic).
pub fn gradient_icon() -> Scene {
    let tile = Shape {
        fill: gradient(
            [0.0, 4.0],
            [0.0, 60.0],
            [0.15, 0.35, 0.85, 1.0],
            [0.55, 0.15, 0.6, 1.0],
        ),
        fill_rule: FillRule::NonZero,
        contours: vec![rounded_rect(4.0, 4.0, 60.0, 60.0, 12.0)],
    };
    let sun = Shape {
        fill: gradient(
            [22.0, 14.0],
            [42.0, 34.0],
            [1.0, 0.9, 0.3, 1.0],
            [1.0, 0.45, 0.1, 1.0],
        ),
        fill_rule: FillRule::NonZero,
        contours: vec![circle([32.0, 25.0], 11.5)],
    };
    let cubic = |a: Point, b: Point, c: Point, d: Point| Segment::Bezier(vec![a, b, c, d]);
    let wave = vec![
        cubic([8.0, 44.0], [18.0, 34.0], [28.0, 50.0], [38.0, 42.0]),
        cubic([38.0, 42.0], [46.0, 36.0], [52.0, 38.0], [56.0, 42.0]),
        Segment::line([56.0, 42.0], [56.0, 52.0]),
        cubic([56.0, 52.0], [56.0, 54.2], [54.2, 56.0], [52.0, 56.0]),
        Segment::line([52.0, 56.0], [12.0, 56.0]),
        cubic([12.0, 56.0], [9.8, 56.0], [8.0, 54.2], [8.0, 52.0]),
        Segment::line([8.0, 52.0], [8.0, 44.0]),
    ];
    let sea = Shape {
        fill: gradient(
            [0.0, 38.0],
            [0.0, 56.0],
            [0.3, 0.85, 0.75, 0.6],
            [0.05, 0.45, 0.55, 1.0],
        ),
        fill_rule: FillRule::NonZero,
        contours: vec![wave],
    };
    Scene {
        width: 64,
        height: 64,
        background: [0.0; 4],
        compose: Compose::Over,
        shapes: vec![tile, sun, sea],
    }
}

/// Béziers of degrees 4 to 7: 128 × 48, one closed shape per degree `n`, bounded by two
/// degree-`n` curves (a lens whose control points follow a sine with a ripple, so each curve
/// uses its full degree).
pub fn high_degree() -> Scene {
    let colors = [
        [0.9, 0.3, 0.2, 1.0],
        [0.95, 0.7, 0.1, 1.0],
        [0.2, 0.7, 0.4, 1.0],
        [0.2, 0.45, 0.95, 1.0],
    ];
    let shapes = (4..=7)
        .map(|n: usize| {
            let x0 = 6.0 + 30.0 * (n - 4) as f64;
            let width = 24.0;
            let profile = |k: usize, amp: f64, ripple: f64| {
                let s = k as f64 / n as f64;
                // End points exactly on the axis, so the two curves meet exactly.
                let bump = if k == 0 || k == n {
                    0.0
                } else {
                    (PI * s).sin() * (1.0 + ripple * (3.0 * PI * s).cos())
                };
                [x0 + width * s, 24.0 + amp * bump]
            };
            let upper: Vec<Point> = (0..=n).map(|k| profile(k, -22.0, 0.35)).collect();
            let mut lower: Vec<Point> = (0..=n).map(|k| profile(k, 18.0, -0.25)).collect();
            lower.reverse();
            solid(
                colors[n - 4],
                vec![vec![Segment::Bezier(upper), Segment::Bezier(lower)]],
            )
        })
        .collect();
    summed(128, 48, WHITE, shapes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    fn kinds(s: &Scene) -> (usize, usize, usize) {
        let (mut lines, mut beziers, mut conics) = (0, 0, 0);
        for seg in s.shapes.iter().flat_map(|sh| sh.contours.iter().flatten()) {
            match seg {
                Segment::Bezier(p) if p.len() == 2 => lines += 1,
                Segment::Bezier(_) => beziers += 1,
                Segment::Conic(..) => conics += 1,
            }
        }
        (lines, beziers, conics)
    }

    #[test]
    fn counts_as_the_paper_states() {
        assert_eq!(fig5_fan().shapes.len(), 256);
        assert_eq!(kinds(&fig5_fan()), (1024, 0, 0));
        assert_eq!(kinds(&fig6_star()), (96, 0, 0));
        assert_eq!(fig6_rings().shapes.len(), 32);
        assert_eq!(kinds(&fig6_rings()), (64, 128, 0));
        let g = fig7_gasket();
        assert_eq!((g.width, g.height), (128, 64));
        let (l, b, c) = kinds(&g);
        assert_eq!((l, b), (0, 0));
        assert!(c >= 4 * 100, "{c} conics");
    }

    #[test]
    fn contours_are_closed_exactly_and_round_trip() {
        for (name, s) in all() {
            for sh in &s.shapes {
                for c in &sh.contours {
                    for (a, b) in c.iter().zip(c.iter().cycle().skip(1)) {
                        assert_eq!(a.end(), b.start(), "{name}");
                    }
                }
            }
            let back = scene::parse(&scene::to_json(&s), 7).expect(name);
            for (a, b) in back.shapes.iter().zip(&s.shapes) {
                assert_eq!(a, b, "{name}");
            }
            assert_eq!(back, s, "{name}");
        }
    }

    #[test]
    fn gasket_discs_are_tangent_or_apart() {
        // Descartes' theorem yields tangent, non-overlapping discs: the distance of centres is
        // never less than the sum of radii (up to rounding), and the big discs touch.
        let discs: Vec<(Point, f64)> = fig7_gasket()
            .shapes
            .iter()
            .map(|sh| {
                let Segment::Conic(p, _) = &sh.contours[0][0] else {
                    unreachable!()
                };
                let r = (p[0][0] - p[2][0]).abs();
                ([p[0][0] - r, p[0][1]], r)
            })
            .collect();
        let mut tangencies = 0;
        for (i, (a, ra)) in discs.iter().enumerate() {
            for (b, rb) in &discs[i + 1..] {
                let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert!(d >= ra + rb - 1e-9 * (ra + rb), "overlap {a:?} {b:?}");
                if d < ra + rb + 1e-9 * (ra + rb) {
                    tangencies += 1;
                }
            }
        }
        assert!(tangencies >= 2 * discs.len() - 4, "{tangencies} tangencies");
    }
}
