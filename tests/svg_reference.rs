//! SVG fills and strokes against an independent reference: the same geometry, written out in
//! the test (stroke outlines as the polygons a stroke of a rectangle covers, a circle as the
//! four cubic arcs SVG renderers draw it with, self-intersecting paths as drawn), sampled
//! densely through its winding number; strokes with round caps and joins as the set of points
//! within half the width of the path.
//!
//! The reference shares no code with polyraster: for each of `ROWS` horizontal lines per pixel
//! row it finds where the geometry's contours cross the line (lines directly, cubics by
//! bisection on their y-monotone pieces), sweeps the winding number along the line and adds the
//! exact length where the fill rule holds to each pixel, divided by `ROWS`. Exact in `x` and a
//! midpoint rule in `y`: point sampling on a 64 × 64 grid would be off by up to 1/128 on a
//! pixel crossed by an axis-aligned edge, more than the tolerance; here the geometry's
//! horizontal edges lie on multiples of 1/4, where the rows are exact, and elsewhere the
//! covered length is continuous in `y` (error of order `ROWS⁻²`, `ROWS^-1.5` at the top of the
//! circle, below 1e-4). For strokes (a tube about the path) each line meets the discs of radius
//! `r` about dense samples of the path in exact intervals, merged ([`tube_reference`]).
//!
//! Overlapping geometry (issue 5, item 3): a pentagram and two overlapping circles under both
//! rules, a cubic with a loop, and strokes whose outlines overlap themselves (an S of two cubics
//! with a corner and round joins, a cubic crossing itself, a self-crossing polyline), through
//! SVG; and, as native scenes in f64 without usvg's f32 rounding, the pentagram and two
//! overlapping exact circles (rational quadratics) against their closed-form areas.
//!
//! Box filter: every channel within 1e-3 per pixel. Tent and Mitchell–Netravali: the total
//! filtered mass equals the box filter's (the same geometry's exact area) to 1e-9 relative and
//! the exact area of the geometry written here within the `f32` rounding of usvg and
//! tiny-skia's coordinates.

use polyraster::filters::{BOX, MITCHELL, TENT};
use polyraster::scene::{Compose, Fill, FillRule, Scene, Shape};
use polyraster::svg::{self, OutputSize};

type P = [f64; 2];

/// A boundary segment of the reference geometry.
#[derive(Clone, Copy)]
enum Seg {
    Line(P, P),
    Cubic([P; 4]),
}

const ROWS: usize = 512;
const SIZE: usize = 48;

fn cubic_at(c: &[f64; 4], t: f64) -> f64 {
    let s = 1.0 - t;
    s * s * s * c[0] + 3.0 * s * s * t * c[1] + 3.0 * s * t * t * c[2] + t * t * t * c[3]
}

/// Where `seg` crosses the line `y` (half-open in y, so that a vertex is counted once), with
/// the direction of the crossing (+1 downward in y).
fn crossings(seg: &Seg, y: f64, out: &mut Vec<(f64, i32)>) {
    let half_open = |y0: f64, y1: f64| (y0 <= y && y < y1) || (y1 <= y && y < y0);
    match *seg {
        Seg::Line(a, b) => {
            if half_open(a[1], b[1]) {
                let t = (y - a[1]) / (b[1] - a[1]);
                out.push((a[0] + t * (b[0] - a[0]), if b[1] > a[1] { 1 } else { -1 }));
            }
        }
        Seg::Cubic(p) => {
            let ys = [p[0][1], p[1][1], p[2][1], p[3][1]];
            let xs = [p[0][0], p[1][0], p[2][0], p[3][0]];
            // y'(t) / 3 = a t² + b t + c.
            let d = [ys[1] - ys[0], ys[2] - ys[1], ys[3] - ys[2]];
            let (a, b, c) = (d[0] - 2.0 * d[1] + d[2], 2.0 * (d[1] - d[0]), d[0]);
            let mut ts = vec![0.0];
            if a.abs() < 1e-14 {
                if b != 0.0 {
                    ts.push(-c / b);
                }
            } else {
                let disc = b * b - 4.0 * a * c;
                if disc >= 0.0 {
                    ts.push((-b - disc.sqrt()) / (2.0 * a));
                    ts.push((-b + disc.sqrt()) / (2.0 * a));
                }
            }
            ts.push(1.0);
            ts.retain(|t| (0.0..=1.0).contains(t));
            ts.sort_by(f64::total_cmp);
            for w in ts.windows(2) {
                let (t0, t1) = (w[0], w[1]);
                let (y0, y1) = (cubic_at(&ys, t0), cubic_at(&ys, t1));
                if !half_open(y0, y1) {
                    continue;
                }
                let (mut lo, mut hi) = (t0, t1);
                for _ in 0..100 {
                    let m = 0.5 * (lo + hi);
                    if (cubic_at(&ys, m) < y) == (y0 < y1) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                out.push((cubic_at(&xs, 0.5 * (lo + hi)), if y1 > y0 { 1 } else { -1 }));
            }
        }
    }
}

/// The coverage of the region where `filled(winding)` holds, per pixel of a `SIZE²` image.
fn winding_reference(contours: &[Vec<Seg>], filled: impl Fn(i32) -> bool) -> Vec<f64> {
    let mut out = vec![0.0; SIZE * SIZE];
    let mut xs = Vec::new();
    for row in 0..SIZE {
        for s in 0..ROWS {
            let y = row as f64 + (s as f64 + 0.5) / ROWS as f64;
            xs.clear();
            for seg in contours.iter().flatten() {
                crossings(seg, y, &mut xs);
            }
            xs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut winding = 0;
            for k in 0..xs.len() {
                winding += xs[k].1;
                if k + 1 < xs.len() && filled(winding) {
                    let (a, b) = (xs[k].0, xs[k + 1].0);
                    for px in (a.floor().max(0.0) as usize)..(b.ceil().min(SIZE as f64) as usize) {
                        let len = b.min(px as f64 + 1.0) - a.max(px as f64);
                        if len > 0.0 {
                            out[row * SIZE + px] += len / ROWS as f64;
                        }
                    }
                }
            }
        }
    }
    out
}

/// The coverage of the points within `r` of a curve given by dense samples `q` (spaced `h`):
/// the union of the discs of radius `r` about the samples, whose boundary lies within
/// `h² / (8 r)` of the true one. Each of `ROWS` lines per pixel row meets each disc in an exact
/// interval; the intervals are merged and their exact lengths added to the pixels.
fn tube_reference(q: &[P], r: f64) -> Vec<f64> {
    let mut out = vec![0.0; SIZE * SIZE];
    let mut by_y: Vec<P> = q.to_vec();
    by_y.sort_by(|a, b| a[1].total_cmp(&b[1]));
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for row in 0..SIZE {
        for s in 0..ROWS {
            let y = row as f64 + (s as f64 + 0.5) / ROWS as f64;
            let lo = by_y.partition_point(|p| p[1] < y - r);
            spans.clear();
            for p in &by_y[lo..] {
                if p[1] > y + r {
                    break;
                }
                let half = (r * r - (y - p[1]) * (y - p[1])).max(0.0).sqrt();
                spans.push((p[0] - half, p[0] + half));
            }
            spans.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut k = 0;
            while k < spans.len() {
                let (a, mut b) = spans[k];
                while k + 1 < spans.len() && spans[k + 1].0 <= b {
                    k += 1;
                    b = b.max(spans[k].1);
                }
                k += 1;
                for px in (a.floor().max(0.0) as usize)..(b.ceil().min(SIZE as f64) as usize) {
                    let len = b.min(px as f64 + 1.0) - a.max(px as f64);
                    if len > 0.0 {
                        out[row * SIZE + px] += len / ROWS as f64;
                    }
                }
            }
        }
    }
    out
}

/// Points along cubics spaced at most `h` apart (by a bound on the speed).
fn samples(cubics: &[[P; 4]], h: f64) -> Vec<P> {
    let mut out = Vec::new();
    for c in cubics {
        let hull: f64 = (0..3)
            .map(|k| (c[k + 1][0] - c[k][0]).hypot(c[k + 1][1] - c[k][1]))
            .sum();
        let n = (hull / h).ceil().max(1.0) as usize;
        let (xs, ys) = (c.map(|p| p[0]), c.map(|p| p[1]));
        for k in 0..=n {
            let t = k as f64 / n as f64;
            out.push([cubic_at(&xs, t), cubic_at(&ys, t)]);
        }
    }
    out
}

/// The region a test covers.
enum Region {
    /// Where the winding number of the contours is odd (`even_odd`) or non-zero.
    Winding(Vec<Vec<Seg>>, bool),
    /// The points within a distance of cubics (a stroke with round caps and joins): the cubics
    /// and the half width.
    Tube(Vec<[P; 4]>, f64),
}

/// Curve samples of a tube reference are at most this far apart (boundary error
/// `TUBE_STEP² / (8 r)`, below 1e-6 px for the half widths used).
const TUBE_STEP: f64 = 2e-3;

fn reference(region: &Region) -> Vec<f64> {
    match region {
        Region::Winding(contours, even_odd) => {
            let even_odd = *even_odd;
            winding_reference(contours, |w| if even_odd { w % 2 != 0 } else { w != 0 })
        }
        Region::Tube(cubics, r) => tube_reference(&samples(cubics, TUBE_STEP), *r),
    }
}

fn polygon(p: &[P]) -> Vec<Seg> {
    (0..p.len())
        .map(|k| Seg::Line(p[k], p[(k + 1) % p.len()]))
        .collect()
}

/// The rectangle `x, y, w, h` rotated by `deg` degrees about `(cx, cy)`, clockwise on screen.
fn rect(x: f64, y: f64, w: f64, h: f64, rot: (f64, P)) -> Vec<Seg> {
    let (deg, c) = rot;
    let (s, co) = deg.to_radians().sin_cos();
    let r = |p: P| -> P {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        [c[0] + co * dx - s * dy, c[1] + s * dx + co * dy]
    };
    polygon(&[r([x, y]), r([x + w, y]), r([x + w, y + h]), r([x, y + h])])
}

/// The circle as four cubic arcs with handles `4/3 · tan(π/8) · r` (how usvg, through kurbo,
/// draws `<circle>` below a radius of about 360).
fn circle(cx: f64, cy: f64, r: f64) -> Vec<Seg> {
    let k = 4.0 / 3.0 * (std::f64::consts::PI / 8.0).tan() * r;
    let pt = |a: f64| -> (P, P) {
        let (s, c) = a.sin_cos();
        ([cx + r * c, cy + r * s], [-s, c])
    };
    (0..4)
        .map(|q| {
            let a0 = q as f64 * std::f64::consts::FRAC_PI_2;
            let (p0, t0) = pt(a0);
            let (p3, t3) = pt(a0 + std::f64::consts::FRAC_PI_2);
            Seg::Cubic([
                p0,
                [p0[0] + k * t0[0], p0[1] + k * t0[1]],
                [p3[0] - k * t3[0], p3[1] - k * t3[1]],
                p3,
            ])
        })
        .collect()
}

/// `∮ x dy`, by 3-point Gauss–Legendre (exact for the degree-5 integrand of a cubic).
fn area(contours: &[Vec<Seg>]) -> f64 {
    let g = [
        (0.5 - 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
    ];
    let mut sum = 0.0;
    for seg in contours.iter().flatten() {
        match *seg {
            Seg::Line(a, b) => sum += 0.5 * (a[0] + b[0]) * (b[1] - a[1]),
            Seg::Cubic(p) => {
                let xs = [p[0][0], p[1][0], p[2][0], p[3][0]];
                let ys = [p[0][1], p[1][1], p[2][1], p[3][1]];
                for (t, w) in g {
                    let s = 1.0 - t;
                    let dy = 3.0
                        * (s * s * (ys[1] - ys[0])
                            + 2.0 * s * t * (ys[2] - ys[1])
                            + t * t * (ys[3] - ys[2]));
                    sum += w * cubic_at(&xs, t) * dy;
                }
            }
        }
    }
    sum
}

struct Case {
    name: &'static str,
    body: String,
    /// The covered region.
    region: Region,
    /// The exact covered area, where it has a closed form or an exact integral (else the
    /// reference's own total is the check).
    area: Option<f64>,
    /// Total length of the boundary (for the `f32` rounding bound of the mass).
    perimeter: f64,
    /// Whether every coordinate usvg and the stroker compute is exact in `f32` (no rotation,
    /// no arcs: multiples of 1/4 below 2¹⁶ even in the stroker's oversampled space).
    f32_exact: bool,
}

/// Straight RGB of every test's paint.
const COLOUR: [f64; 3] = [51.0 / 255.0, 102.0 / 255.0, 153.0 / 255.0];

fn cases() -> Vec<Case> {
    let none = (0.0, [0.0, 0.0]);
    let rot = (27.0, [24.0, 24.0]);
    let (x, y, w, h, sw) = (10.25, 8.5, 22.0, 26.75, 1.5);
    let stroked = |rot| {
        vec![
            rect(x - sw / 2.0, y - sw / 2.0, w + sw, h + sw, rot),
            rect(x + sw / 2.0, y + sw / 2.0, w - sw, h - sw, rot),
        ]
    };
    let ring_area = (w + sw) * (h + sw) - (w - sw) * (h - sw);
    let ring_perimeter = 2.0 * (w + sw + h + sw) + 2.0 * (w - sw + h - sw);
    // Dashes of length 4 every 10 along the rectangle 8, 8, 30 × 30 (perimeter 120), starting
    // 2 after each corner: three per side, none across a corner.
    let mut dashes = Vec::new();
    let (dx, dy, side, dw) = (8.0, 8.0, 30.0, 2.0);
    for k in 0..3 {
        let a = 2.0 + 10.0 * k as f64;
        dashes.push(rect(dx + a, dy - dw / 2.0, 4.0, dw, none)); // top, rightward
        dashes.push(rect(dx + side - dw / 2.0, dy + a, dw, 4.0, none)); // right, downward
        dashes.push(rect(
            dx + side - a - 4.0,
            dy + side - dw / 2.0,
            4.0,
            dw,
            none,
        )); // bottom
        dashes.push(rect(dx - dw / 2.0, dy + side - a - 4.0, dw, 4.0, none)); // left, upward
    }
    let disc = vec![circle(23.5, 24.25, 15.0)];
    let disc_area = area(&disc);
    let nested = vec![
        polygon(&[[6.0, 6.0], [42.0, 6.0], [42.0, 42.0], [6.0, 42.0]]),
        polygon(&[[14.0, 14.0], [34.0, 14.0], [34.0, 34.0], [14.0, 34.0]]),
    ];
    let mut cases = vec![
        Case {
            name: "stroked rectangle",
            body: r#"<rect x="10.25" y="8.5" width="22" height="26.75" fill="none" stroke="rgb(51,102,153)" stroke-width="1.5"/>"#.into(),
            region: Region::Winding(stroked(none), true),
            area: Some(ring_area),
            perimeter: ring_perimeter,
            f32_exact: true,
        },
        Case {
            name: "rotated stroked rectangle",
            body: r#"<rect x="10.25" y="8.5" width="22" height="26.75" fill="none" stroke="rgb(51,102,153)" stroke-width="1.5" transform="rotate(27 24 24)"/>"#.into(),
            region: Region::Winding(stroked(rot), true),
            area: Some(ring_area),
            perimeter: ring_perimeter,
            f32_exact: false,
        },
        Case {
            name: "dashed stroked square",
            body: r#"<rect x="8" y="8" width="30" height="30" fill="none" stroke="rgb(51,102,153)" stroke-width="2" stroke-dasharray="4 6" stroke-dashoffset="8"/>"#.into(),
            region: Region::Winding(dashes, false),
            area: Some(12.0 * 8.0),
            perimeter: 12.0 * 12.0,
            f32_exact: true,
        },
        Case {
            name: "circle",
            body: r#"<circle cx="23.5" cy="24.25" r="15" fill="rgb(51,102,153)"/>"#.into(),
            region: Region::Winding(disc, false),
            area: Some(disc_area),
            perimeter: 2.0 * std::f64::consts::PI * 15.0,
            f32_exact: false,
        },
        Case {
            name: "nested squares, even-odd",
            body: r#"<path fill-rule="evenodd" fill="rgb(51,102,153)" d="M 6 6 H 42 V 42 H 6 Z M 14 14 H 34 V 34 H 14 Z"/>"#.into(),
            region: Region::Winding(nested.clone(), true),
            area: Some(36.0 * 36.0 - 20.0 * 20.0),
            perimeter: 4.0 * 56.0,
            f32_exact: true,
        },
        Case {
            name: "nested squares, nonzero",
            body: r#"<path fill-rule="nonzero" fill="rgb(51,102,153)" d="M 6 6 H 42 V 42 H 6 Z M 14 14 H 34 V 34 H 14 Z"/>"#.into(),
            region: Region::Winding(nested, false),
            area: Some(36.0 * 36.0),
            perimeter: 4.0 * 36.0,
            f32_exact: true,
        },
    ];
    cases.extend(overlapping_cases());
    cases
}

/// The vertices of a pentagram (in drawing order) of circumradius `r` about `c`, turned by 7°
/// from upright so that no edge is horizontal (the reference's rows are exact only for
/// horizontal edges on multiples of 1/4).
fn pentagram(c: P, r: f64) -> Vec<P> {
    (0..5)
        .map(|k| {
            let a = (7f64 - 90.0).to_radians() + (2 * k) as f64 * std::f64::consts::TAU / 5.0;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

/// The pentagram's areas in closed form: filled star (nonzero) and star less its central
/// pentagon (even-odd). Inner radius `r cos 72° / cos 36°`; the star is ten triangles
/// `½ r rᵢ sin 36°`, the pentagon five `½ rᵢ² sin 72°`.
fn pentagram_areas(r: f64) -> (f64, f64) {
    let (c36, c72) = (36f64.to_radians(), 72f64.to_radians());
    let ri = r * c72.cos() / c36.cos();
    let star = 5.0 * r * ri * c36.sin();
    let pentagon = 2.5 * ri * ri * c72.sin();
    (star, star - pentagon)
}

/// SVG path data of cubics (each `[p0, p1, p2, p3]`, consecutive ones joined).
fn path_data(cubics: &[[P; 4]], close: bool) -> String {
    let mut d = format!("M {:?} {:?}", cubics[0][0][0], cubics[0][0][1]);
    for c in cubics {
        d += &format!(
            " C {:?} {:?} {:?} {:?} {:?} {:?}",
            c[1][0], c[1][1], c[2][0], c[2][1], c[3][0], c[3][1]
        );
    }
    if close {
        d += " Z";
    }
    d
}

/// A line as a cubic (for tubes of polylines).
fn line_cubic(a: P, b: P) -> [P; 4] {
    let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    [a, at(1.0 / 3.0), at(2.0 / 3.0), b]
}

/// Self-intersecting fills and self-overlapping strokes (issue 5, item 3).
fn overlapping_cases() -> Vec<Case> {
    let mut out = Vec::new();
    let star = pentagram([24.0, 24.0], 20.0);
    let (nonzero, even_odd) = pentagram_areas(20.0);
    let chord = 2.0 * 20.0 * 72f64.to_radians().sin();
    let d: String = star
        .iter()
        .enumerate()
        .map(|(k, p)| format!("{} {:?} {:?} ", if k == 0 { "M" } else { "L" }, p[0], p[1]))
        .collect();
    for (rule, eo, area) in [("nonzero", false, nonzero), ("evenodd", true, even_odd)] {
        out.push(Case {
            name: if eo {
                "pentagram, even-odd"
            } else {
                "pentagram, nonzero"
            },
            body: format!(r#"<path fill-rule="{rule}" fill="rgb(51,102,153)" d="{d}Z"/>"#),
            region: Region::Winding(vec![polygon(&star)], eo),
            area: Some(area),
            perimeter: 5.0 * chord,
            f32_exact: false,
        });
    }
    // Two overlapping cubic circles drawn the same way round in one path: winding 2 where
    // they overlap.
    let arcs = |cx: f64, cy: f64, r: f64| -> Vec<[P; 4]> {
        circle(cx, cy, r)
            .into_iter()
            .map(|s| match s {
                Seg::Cubic(c) => c,
                Seg::Line(..) => unreachable!(),
            })
            .collect()
    };
    let (a, b) = (arcs(18.0, 22.0, 12.0), arcs(29.0, 27.0, 13.0));
    let d = format!("{} {}", path_data(&a, true), path_data(&b, true));
    for (rule, eo) in [("nonzero", false), ("evenodd", true)] {
        out.push(Case {
            name: if eo {
                "two circles, even-odd"
            } else {
                "two circles, nonzero"
            },
            body: format!(r#"<path fill-rule="{rule}" fill="rgb(51,102,153)" d="{d}"/>"#),
            region: Region::Winding(vec![circle(18.0, 22.0, 12.0), circle(29.0, 27.0, 13.0)], eo),
            area: None,
            perimeter: 2.0 * std::f64::consts::PI * 25.0,
            f32_exact: false,
        });
    }
    // A cubic with a loop, closed by a line: lobes of winding +1 and −1.
    let lp = [[6.0, 40.0], [60.0, 2.0], [-12.0, 2.0], [42.0, 40.0]];
    out.push(Case {
        name: "cubic with a loop",
        body: format!(
            r#"<path fill="rgb(51,102,153)" d="{}"/>"#,
            path_data(&[lp], true)
        ),
        region: Region::Winding(vec![vec![Seg::Cubic(lp), Seg::Line(lp[3], lp[0])]], false),
        area: None,
        perimeter: 150.0,
        f32_exact: false,
    });
    // Strokes with round caps and joins cover exactly the points within half the width of the
    // path: an S of two cubics meeting at a corner (the inner join overlaps next to curves), a
    // cubic crossing itself, a self-crossing polyline.
    let s_curve = [
        [[8.0, 30.0], [14.0, 4.0], [24.0, 4.0], [24.0, 24.0]],
        [[24.0, 24.0], [30.0, 40.0], [38.0, 40.0], [40.0, 18.0]],
    ];
    let loop_cubic = [[[8.0, 40.0], [56.0, 0.0], [-8.0, 0.0], [40.0, 40.0]]];
    let bowtie = [
        line_cubic([8.0, 8.0], [40.0, 40.0]),
        line_cubic([40.0, 40.0], [40.0, 8.0]),
        line_cubic([40.0, 8.0], [8.0, 40.0]),
    ];
    let round =
        r#"fill="none" stroke="rgb(51,102,153)" stroke-linecap="round" stroke-linejoin="round""#;
    for (name, cubics, width) in [
        ("stroked S-curve, round joins", &s_curve[..], 6.0),
        ("stroked self-crossing cubic", &loop_cubic[..], 4.0),
        ("stroked self-crossing polyline", &bowtie[..], 5.0),
    ] {
        out.push(Case {
            name,
            body: format!(
                r#"<path {round} stroke-width="{width}" d="{}"/>"#,
                path_data(cubics, false)
            ),
            region: Region::Tube(cubics.to_vec(), width / 2.0),
            area: None,
            perimeter: 250.0,
            f32_exact: false,
        });
    }
    out
}

fn document(body: &str) -> svg::Document {
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{SIZE}" height="{SIZE}">{body}</svg>"#
    );
    svg::parse(text.as_bytes(), None, OutputSize::Original).expect("the test SVG converts")
}

#[test]
fn box_filter_matches_dense_sampling_of_the_winding_number() {
    for case in cases() {
        let doc = document(&case.body);
        assert_eq!((doc.width, doc.height), (SIZE, SIZE));
        let img = doc.render(BOX).unwrap();
        let want = reference(&case.region);
        let ref_area: f64 = want.iter().sum();
        if let Some(area) = case.area {
            assert!(
                (ref_area - area).abs() < 1e-3,
                "{}: the reference covers {ref_area}, not {area}",
                case.name,
            );
        }
        let mut worst = (0.0f64, 0);
        for (k, (px, &a)) in img.pixels.iter().zip(&want).enumerate() {
            let expect = [COLOUR[0] * a, COLOUR[1] * a, COLOUR[2] * a, a];
            for c in 0..4 {
                let d = (px[c] - expect[c]).abs();
                if d > worst.0 {
                    worst = (d, k);
                }
            }
        }
        let (d, k) = worst;
        let mass: f64 = img.pixels.iter().map(|p| p[3]).sum();
        println!(
            "{}: worst pixel difference {d:.2e}, box mass − reference area {:.2e}",
            case.name,
            mass - ref_area
        );
        assert!(
            d <= 1e-3,
            "{}: pixel ({}, {}) is {:?}, the reference alpha {}",
            case.name,
            k % SIZE,
            k / SIZE,
            img.pixels[k],
            want[k]
        );
    }
}

#[test]
fn filtered_mass_is_the_exact_area() {
    for case in cases() {
        let doc = document(&case.body);
        let mass = |k| -> f64 {
            doc.render(k)
                .unwrap()
                .pixels
                .iter()
                .map(|p| p[3])
                .sum::<f64>()
        };
        let exact = mass(BOX);
        // usvg and tiny-skia hold coordinates as f32. Where the geometry is not exact in f32,
        // each point is within 2⁻¹⁷ px of the written one (coordinates below 2¹⁶ in the
        // stroker's space oversampled 1024 times, so half an ulp is 2⁻⁹ / 1024 = 2⁻¹⁹ px; the f32
        // rotation matrix adds about 2⁻¹⁸ px at 48 px), and the area moves by at most the
        // perimeter times that. Regions without a closed-form area are checked against the
        // reference by the box filter test.
        if let Some(area) = case.area {
            let f32_bound = if case.f32_exact {
                1e-9 * area
            } else {
                case.perimeter * 2f64.powi(-17)
            };
            assert!(
                (exact - area).abs() <= f32_bound,
                "{}: box mass {exact}, area {area}",
                case.name,
            );
        }
        for (name, k) in [("tent", TENT), ("mitchell", MITCHELL)] {
            let m = mass(k);
            println!(
                "{}: {name} mass − box mass = {:.2e}{}",
                case.name,
                m - exact,
                case.area
                    .map(|a| format!(", − exact area = {:.2e}", m - a))
                    .unwrap_or_default()
            );
            assert!(
                (m - exact).abs() <= 1e-9 * exact,
                "{}: {name} mass {m}, box mass {exact}",
                case.name
            );
        }
    }
}

/// A native scene of one black shape on nothing, `SIZE²`.
fn native(rule: FillRule, contours: Vec<Vec<polyraster::curve::Segment>>) -> Scene {
    Scene {
        width: SIZE,
        height: SIZE,
        background: [0.0; 4],
        compose: Compose::Over,
        shapes: vec![Shape {
            fill: Fill::Solid([0.0, 0.0, 0.0, 1.0]),
            fill_rule: rule,
            contours,
        }],
    }
}

fn native_mass(scene: &Scene, k: &dyn polyraster::kernel::FilterKernels) -> f64 {
    polyraster::render::render(scene, k)
        .unwrap()
        .pixels
        .iter()
        .map(|p| p[3])
        .sum()
}

#[test]
fn native_scenes_with_crossing_contours_have_their_closed_form_areas() {
    use polyraster::curve::Segment;
    // The pentagram: box filter against the reference per pixel; box, tent and Mitchell mass
    // against the closed forms (f64 coordinates: only the sweep's intersection points, within
    // 1e-12 of the drawing's size, move the area).
    let star = pentagram([24.0, 24.0], 20.0);
    let contour: Vec<Segment> = (0..5)
        .map(|k| Segment::line(star[k], star[(k + 1) % 5]))
        .collect();
    let (nonzero, even_odd) = pentagram_areas(20.0);
    for (rule, area, eo) in [
        (FillRule::NonZero, nonzero, false),
        (FillRule::EvenOdd, even_odd, true),
    ] {
        let scene = native(rule, vec![contour.clone()]);
        let img = polyraster::render::render(&scene, BOX).unwrap();
        let want = reference(&Region::Winding(vec![polygon(&star)], eo));
        let worst = img
            .pixels
            .iter()
            .zip(&want)
            .map(|(p, w)| (p[3] - w).abs())
            .fold(0.0, f64::max);
        println!("native pentagram, {rule:?}: worst pixel difference {worst:.2e}");
        assert!(worst <= 1e-3, "{rule:?}: {worst}");
        for (name, k) in [("box", BOX), ("tent", TENT), ("mitchell", MITCHELL)] {
            let m = native_mass(&scene, k);
            println!(
                "native pentagram, {rule:?}: {name} mass − closed form = {:.2e}",
                m - area
            );
            assert!(
                (m - area).abs() <= 1e-9 * area,
                "{rule:?} {name}: {m} vs {area}"
            );
        }
    }
    // Two exact circles (four rational quadratics each) overlapping: the union and the
    // symmetric difference from the lens area. The conics of the crossing contours become
    // cubics within 1e-6 px, so the area may move by that times the perimeter.
    let (c1, r1, c2, r2): (P, f64, P, f64) = ([19.0, 23.0], 13.0, [30.0, 26.0], 12.0);
    let d = (c2[0] - c1[0]).hypot(c2[1] - c1[1]);
    let lens = r1 * r1 * ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).acos()
        + r2 * r2 * ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).acos()
        - 0.5 * ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)).sqrt();
    let pi = std::f64::consts::PI;
    let union = pi * (r1 * r1 + r2 * r2) - lens;
    let bound = polyraster::overlap::CURVE_TOLERANCE * 2.0 * pi * (r1 + r2);
    for (rule, area) in [
        (FillRule::NonZero, union),
        (FillRule::EvenOdd, union - lens),
    ] {
        let scene = native(
            rule,
            vec![
                polyraster::paper::circle(c1, r1),
                polyraster::paper::circle(c2, r2),
            ],
        );
        for (name, k) in [("box", BOX), ("tent", TENT), ("mitchell", MITCHELL)] {
            let m = native_mass(&scene, k);
            println!(
                "native circles, {rule:?}: {name} mass − closed form = {:.2e} (bound {bound:.1e})",
                m - area
            );
            assert!((m - area).abs() <= bound, "{rule:?} {name}: {m} vs {area}");
        }
    }
}
