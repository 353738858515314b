//! The geometry core on arbitrary closed contours — lines, Béziers of degrees 2–7 and conics
//! of weights 1e-3 to 1e3, with control points on grid lines, half-integers or anywhere —
//! cut to the grid and accumulated with the box filter: every value finite, and the image's
//! total equal to the exact signed area `∮ x dy` (exact rationals for Béziers, the closed form
//! of a conic segment's area) within 1e-9 of the integral's scale (at least one pixel).
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{ToPrimitive, Zero};
use polyraster::accumulate::Accumulator;
use polyraster::curve::{Curve, Point, Segment};
use polyraster::cut::{Cutter, Turns, Window};
use polyraster::filters;

const SIZE: usize = 64;

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Coord {
    /// On a grid line.
    Grid(u8),
    /// Half way between grid lines.
    Half(u8),
    /// Anywhere.
    Free(u32),
}

impl Coord {
    fn value(self) -> f64 {
        let span = (SIZE - 2) as f64;
        match self {
            Coord::Grid(k) => 1.0 + (k as f64) % span,
            Coord::Half(k) => 1.5 + (k as f64) % (span - 1.0),
            Coord::Free(v) => 1.0 + span * (v as f64 / u32::MAX as f64),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Kind {
    Line,
    Bezier(u8),
    Conic(u16),
}

#[derive(Arbitrary, Debug)]
struct Input {
    start: (Coord, Coord),
    segments: Vec<(Kind, Vec<(Coord, Coord)>)>,
}

fn exact(v: f64) -> BigRational {
    BigRational::from_float(v).expect("finite")
}

/// `∫ x dy` over a Bézier, exactly: power-basis coefficients of x and y in t.
fn bezier_x_dy(p: &[Point]) -> BigRational {
    let n = p.len() - 1;
    let binom = |n: usize, k: usize| -> BigInt {
        (0..k).fold(BigInt::from(1), |acc, i| {
            acc * BigInt::from(n - i) / BigInt::from(i + 1)
        })
    };
    let power = |axis: usize| -> Vec<BigRational> {
        let mut out = vec![BigRational::zero(); n + 1];
        for (i, q) in p.iter().enumerate() {
            for k in 0..=n - i {
                let c = BigRational::from_integer(binom(n, i) * binom(n - i, k));
                let term = exact(q[axis]) * c;
                if k % 2 == 0 {
                    out[i + k] += term;
                } else {
                    out[i + k] -= term;
                }
            }
        }
        out
    };
    let (x, y) = (power(0), power(1));
    let mut total = BigRational::zero();
    for (i, xi) in x.iter().enumerate() {
        for (j, yj) in y.iter().enumerate().skip(1) {
            total += xi * yj * BigRational::from_integer(BigInt::from(j))
                / BigRational::from_integer(BigInt::from(i + j));
        }
    }
    total
}

/// Area between a standard-form conic arc and its chord over its control triangle's area.
fn conic_ratio(w: f64) -> f64 {
    if (w - 1.0).abs() < 1e-6 {
        // Series about w = 1 (the parabola's 2/3), avoiding cancellation.
        return 2.0 / 3.0 + 4.0 / 15.0 * (w - 1.0);
    }
    if w < 1.0 {
        let a = w.acos();
        (a - a.sin() * a.cos()) * a.cos() / a.sin().powi(3)
    } else {
        let b = w.acosh();
        (b.sinh() * b.cosh() - b) * b.cosh() / b.sinh().powi(3)
    }
}

fuzz_target!(|input: Input| {
    let mut at = [input.start.0.value(), input.start.1.value()];
    let first = at;
    let mut contour = Vec::new();
    for (kind, pts) in input.segments.iter().take(16) {
        let next = |k: usize| -> Option<Point> { pts.get(k).map(|(x, y)| [x.value(), y.value()]) };
        let seg = match kind {
            Kind::Line => Segment::line(at, next(0).unwrap_or(first)),
            Kind::Bezier(d) => {
                let degree = 2 + (*d as usize) % 6;
                let mut p = vec![at];
                for k in 0..degree {
                    p.push(next(k).unwrap_or(first));
                }
                Segment::Bezier(p)
            }
            Kind::Conic(code) => {
                let w = 10f64.powf(*code as f64 / u16::MAX as f64 * 6.0 - 3.0);
                Segment::Conic([at, next(0).unwrap_or(first), next(1).unwrap_or(first)], w)
            }
        };
        at = seg.end();
        contour.push(seg);
    }
    contour.push(Segment::line(at, first));

    let mut acc = Accumulator::new(SIZE, SIZE);
    for seg in &contour {
        acc.add_segment(filters::BOX, seg, 1.0);
    }
    let image = acc.finish();
    assert!(image.iter().all(|v| v.is_finite()));
    let total: f64 = image.iter().sum();

    // The box filter's area paths as rendering takes them (the walks of quadratics, cubics,
    // conics and degrees 4 to 7; lines as above), to the same total.
    let kernels = filters::BOX;
    let mut area = Accumulator::new(SIZE, SIZE);
    let (offset, window) = (
        kernels.info().offset,
        Window::for_pixels((0, SIZE), (0, SIZE), kernels.info().pieces),
    );
    let antiderivative =
        |a: &[f64], b: &[f64], c: &mut [f64]| kernels.solid_antiderivative(a, b, c);
    for seg in &contour {
        let curve = Curve::of(seg);
        match seg {
            Segment::Bezier(p) if p.len() == 3 => {
                let sink = |cell, v, y0: f64, y1: f64| area.add_area(cell, v, y1 - y0, 1.0);
                Cutter::walk_area(&curve, offset, &window, antiderivative, sink)
            }
            Segment::Bezier(p) if p.len() == 4 => {
                let sink = |cell, v, y0: f64, y1: f64| area.add_area(cell, v, y1 - y0, 1.0);
                let turns = Turns::of(&curve);
                Cutter::walk_cubic(&curve, &turns, offset, &window, antiderivative, sink)
            }
            Segment::Bezier(p) if p.len() > 4 => {
                let sink = |cell, v, y0: f64, y1: f64| area.add_area(cell, v, y1 - y0, 1.0);
                let turns = Turns::of(&curve);
                Cutter::walk_high(&curve, &turns, offset, &window, antiderivative, sink)
            }
            Segment::Conic(..) => {
                let sink = |cell, v, y0: f64, y1: f64| area.add_area(cell, v, y1 - y0, 1.0);
                let value = |p: &[[f64; 2]; 3], w: f64| {
                    let mut v = [0.0];
                    kernels.conic_solid(p, w, &mut v);
                    v[0]
                };
                let turns = Turns::of(&curve);
                Cutter::walk_conic(&curve, &turns, offset, &window, value, sink)
            }
            _ => area.add_segment(kernels, seg, 1.0),
        }
    }
    let area = area.finish();
    assert!(area.iter().all(|v| v.is_finite()));
    let area_total: f64 = area.iter().sum();

    let mut want = BigRational::zero();
    let mut extra = 0.0;
    // The integral's scale: Σ max|x| · Σ|Δy| over the control points, at least one pixel.
    let mut scale = 1.0;
    for seg in &contour {
        let p = seg.points();
        let xmax = p.iter().fold(0.0f64, |m, q| m.max(q[0].abs()));
        let dy: f64 = p.windows(2).map(|w| (w[1][1] - w[0][1]).abs()).sum();
        scale += xmax * dy;
        match seg {
            Segment::Bezier(p) => want += bezier_x_dy(p),
            Segment::Conic(p, w) => {
                // ∮ over arc + chord back = ratio × signed triangle area.
                want += bezier_x_dy(&[p[0], p[2]]);
                let tri = 0.5
                    * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                        - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]));
                extra += conic_ratio(*w) * tri;
                scale += conic_ratio(*w) * tri.abs();
            }
        }
    }
    let want = want.to_f64().expect("finite") + extra;
    assert!(
        (total - want).abs() <= 1e-9 * scale,
        "total {total} vs exact {want} (scale {scale}) for {contour:?}"
    );
    assert!(
        (area_total - want).abs() <= 1e-9 * scale,
        "area paths' total {area_total} vs exact {want} (scale {scale}) for {contour:?}"
    );
});
