//! SVG fills and strokes against an independent reference: the same geometry, written out in
//! the test (stroke outlines as the polygons a stroke of a rectangle covers, a circle as the
//! four cubic arcs SVG renderers draw it with), sampled densely through its winding number.
//!
//! The reference shares no code with polyraster: for each of `ROWS` horizontal lines per pixel
//! row it finds where the geometry's contours cross the line (lines directly, cubics by
//! bisection on their y-monotone pieces), sweeps the winding number along the line and adds the
//! exact length where the fill rule holds to each pixel, divided by `ROWS`. Exact in `x` and a
//! midpoint rule in `y`: point sampling on a 64 × 64 grid would be off by up to 1/128 on a
//! pixel crossed by an axis-aligned edge, more than the tolerance; here the geometry's
//! horizontal edges lie on multiples of 1/4, where the rows are exact, and elsewhere the
//! covered length is continuous in `y` (error of order `ROWS⁻²`, `ROWS^-1.5` at the top of the
//! circle, below 1e-4).
//!
//! Box filter: every channel within 1e-3 per pixel. Tent and Mitchell–Netravali: the total
//! filtered mass equals the box filter's (the same geometry's exact area) to 1e-9 relative and
//! the exact area of the geometry written here within the `f32` rounding of usvg and
//! tiny-skia's coordinates.

use polyraster::filters::{BOX, MITCHELL, TENT};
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
fn reference(contours: &[Vec<Seg>], filled: impl Fn(i32) -> bool) -> Vec<f64> {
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
    body: &'static str,
    /// The covered region: contours and fill rule.
    geometry: Vec<Vec<Seg>>,
    even_odd: bool,
    /// The exact covered area.
    area: f64,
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
    vec![
        Case {
            name: "stroked rectangle",
            body: r#"<rect x="10.25" y="8.5" width="22" height="26.75" fill="none" stroke="rgb(51,102,153)" stroke-width="1.5"/>"#,
            geometry: stroked(none),
            even_odd: true,
            area: ring_area,
            perimeter: ring_perimeter,
            f32_exact: true,
        },
        Case {
            name: "rotated stroked rectangle",
            body: r#"<rect x="10.25" y="8.5" width="22" height="26.75" fill="none" stroke="rgb(51,102,153)" stroke-width="1.5" transform="rotate(27 24 24)"/>"#,
            geometry: stroked(rot),
            even_odd: true,
            area: ring_area,
            perimeter: ring_perimeter,
            f32_exact: false,
        },
        Case {
            name: "dashed stroked square",
            body: r#"<rect x="8" y="8" width="30" height="30" fill="none" stroke="rgb(51,102,153)" stroke-width="2" stroke-dasharray="4 6" stroke-dashoffset="8"/>"#,
            geometry: dashes,
            even_odd: false,
            area: 12.0 * 8.0,
            perimeter: 12.0 * 12.0,
            f32_exact: true,
        },
        Case {
            name: "circle",
            body: r#"<circle cx="23.5" cy="24.25" r="15" fill="rgb(51,102,153)"/>"#,
            geometry: disc,
            even_odd: false,
            area: disc_area,
            perimeter: 2.0 * std::f64::consts::PI * 15.0,
            f32_exact: false,
        },
        Case {
            name: "nested squares, even-odd",
            body: r#"<path fill-rule="evenodd" fill="rgb(51,102,153)" d="M 6 6 H 42 V 42 H 6 Z M 14 14 H 34 V 34 H 14 Z"/>"#,
            geometry: nested.clone(),
            even_odd: true,
            area: 36.0 * 36.0 - 20.0 * 20.0,
            perimeter: 4.0 * 56.0,
            f32_exact: true,
        },
        Case {
            name: "nested squares, nonzero",
            body: r#"<path fill-rule="nonzero" fill="rgb(51,102,153)" d="M 6 6 H 42 V 42 H 6 Z M 14 14 H 34 V 34 H 14 Z"/>"#,
            geometry: nested,
            even_odd: false,
            area: 36.0 * 36.0,
            perimeter: 4.0 * 36.0,
            f32_exact: true,
        },
    ]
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
        let doc = document(case.body);
        assert_eq!((doc.width, doc.height), (SIZE, SIZE));
        let img = doc.render(BOX).unwrap();
        let even_odd = case.even_odd;
        let want = reference(
            &case.geometry,
            |w| {
                if even_odd { w % 2 != 0 } else { w != 0 }
            },
        );
        let ref_area: f64 = want.iter().sum();
        assert!(
            (ref_area - case.area).abs() < 1e-3,
            "{}: the reference covers {ref_area}, not {}",
            case.name,
            case.area
        );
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
        println!("{}: worst pixel difference {d:.2e}", case.name);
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
        let doc = document(case.body);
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
        // each point is within 2⁻¹⁷ px of the written one (coordinates below 2¹² in the
        // stroker's space oversampled 64 times, so half an ulp is 2⁻¹³ / 64 = 2⁻¹⁹ px; the f32
        // rotation matrix adds about 2⁻¹⁸ px at 48 px), and the area moves by at most the
        // perimeter times that.
        let f32_bound = if case.f32_exact {
            1e-9 * case.area
        } else {
            case.perimeter * 2f64.powi(-17)
        };
        assert!(
            (exact - case.area).abs() <= f32_bound,
            "{}: box mass {exact}, area {}",
            case.name,
            case.area
        );
        for (name, k) in [("tent", TENT), ("mitchell", MITCHELL)] {
            let m = mass(k);
            println!("{}: {name} mass − area = {:.2e}", case.name, m - case.area);
            assert!(
                (m - exact).abs() <= 1e-9 * exact,
                "{}: {name} mass {m}, box mass {exact}",
                case.name
            );
        }
    }
}
