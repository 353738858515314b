//! Hostile geometry (issue 6, item 2): each case is a named test that checks a value computed
//! independently of the rasterizer — an exact area (shoelace, exact rational integrals, closed
//! forms), exact polygon ∩ pixel areas, or the independent per-pixel reference of
//! `boundary.rs` — not merely that rendering did not panic.

use num_rational::BigRational;
use num_traits::{ToPrimitive, Zero};
use polyraster::accumulate::Accumulator;
use polyraster::curve::{Point, Segment};
use polyraster::kernel::FilterKernels;
use polyraster::scene::{Compose, Fill, FillRule, Scene, Shape};
use polyraster::{filters, library, render};
use polyraster_tests::boundary::{self, RefFilter};
use polyraster_tests::{bezier_power, polygon_area, polygon_pixel_area};

fn line(a: Point, b: Point) -> Segment {
    Segment::line(a, b)
}

fn polygon(p: &[Point]) -> Vec<Segment> {
    (0..p.len())
        .map(|k| line(p[k], p[(k + 1) % p.len()]))
        .collect()
}

fn scene(w: usize, h: usize, contours: Vec<Vec<Segment>>, rule: FillRule) -> Scene {
    Scene {
        width: w,
        height: h,
        background: [0.0; 4],
        compose: Compose::Sum,
        shapes: vec![Shape {
            fill: Fill::Solid([1.0; 4]),
            fill_rule: rule,
            contours,
        }],
    }
}

fn coverage(scene: &Scene, kernels: &dyn FilterKernels) -> Vec<f64> {
    render::render_mask(scene, kernels).expect("renders")
}

/// The box-filtered image of a polygon must be its exact pixel areas.
fn assert_box_is_polygon_area(poly: &[Point], w: usize, h: usize, tol: f64) {
    let img = coverage(
        &scene(w, h, vec![polygon(poly)], FillRule::NonZero),
        filters::BOX,
    );
    let sign = if polygon_area(poly) < 0.0 { -1.0 } else { 1.0 };
    for y in 0..h {
        for x in 0..w {
            let want = sign * polygon_pixel_area(poly, x as f64, y as f64);
            let got = img[y * w + x];
            assert!(
                (got - want).abs() <= tol,
                "pixel ({x}, {y}): {got} vs exact {want}"
            );
        }
    }
}

/// Every standard filter against the independent reference, within `tol` per pixel.
fn assert_matches_reference(scene: &Scene, tol: f64) {
    for kernels in filters::standard() {
        let name = kernels.info().name;
        let filter = RefFilter::new(&library::standard_filter(name).expect("filter"));
        let want = boundary::render(scene, &filter);
        let got = render::render(scene, *kernels).expect("renders");
        for (n, (a, b)) in got.pixels.iter().zip(&want).enumerate() {
            for k in 0..4 {
                assert!(
                    (a[k] - b[k]).abs() <= tol,
                    "{name}: pixel ({}, {}) channel {k}: {} vs reference {}",
                    n % scene.width,
                    n / scene.width,
                    a[k],
                    b[k]
                );
            }
        }
    }
}

/// Sum of the box-filtered values of every segment accumulated with weight 1 over a window
/// holding the whole shape: `∮ x dy`, the signed area counted with winding multiplicity.
fn box_total(contour: &[Segment], w: usize, h: usize) -> f64 {
    let mut acc = Accumulator::new(w, h);
    for s in contour {
        acc.add_segment(filters::BOX, s, 1.0);
    }
    acc.finish().iter().sum()
}

/// `∮ x dy` of a closed contour of Béziers with integer control points, exactly.
fn exact_signed_area(contour: &[Vec<[i64; 2]>]) -> f64 {
    let mut total = BigRational::zero();
    for ctrl in contour {
        let x = bezier_power(&ctrl.iter().map(|p| p[0]).collect::<Vec<_>>());
        let y = bezier_power(&ctrl.iter().map(|p| p[1]).collect::<Vec<_>>());
        // ∫_0^1 x(t) y'(t) dt with x = Σ x_i t^i, y' = Σ j y_j t^(j−1).
        for (i, xi) in x.iter().enumerate() {
            for (j, yj) in y.iter().enumerate().skip(1) {
                let num = xi * yj * num_bigint::BigInt::from(j);
                total += BigRational::new(num, num_bigint::BigInt::from(i + j));
            }
        }
    }
    total.to_f64().expect("finite")
}

fn bezier(p: &[[i64; 2]]) -> Segment {
    Segment::Bezier(p.iter().map(|q| [q[0] as f64, q[1] as f64]).collect())
}

#[test]
fn edges_on_integer_grid_lines() {
    // Axis-aligned edges exactly on pixel edges (the box filter's cell lines) and on pixel
    // centres' lines (the tent's cell lines, offset ½): horizontal and vertical.
    assert_box_is_polygon_area(
        &[[2.0, 1.0], [5.0, 1.0], [5.0, 4.0], [2.0, 4.0]],
        8,
        6,
        1e-15,
    );
    let s = scene(
        8,
        6,
        vec![polygon(&[[2.0, 1.0], [5.0, 1.0], [5.0, 4.0], [2.0, 4.0]])],
        FillRule::NonZero,
    );
    assert_matches_reference(&s, 1e-12);
}

#[test]
fn edges_on_half_integer_grid_lines() {
    let poly = [[2.5, 1.5], [5.5, 1.5], [5.5, 3.5], [2.5, 3.5]];
    assert_box_is_polygon_area(&poly, 8, 6, 1e-15);
    // The exact values by hand: half pixels along the edges, quarters at the corners.
    let img = coverage(
        &scene(8, 6, vec![polygon(&poly)], FillRule::NonZero),
        filters::BOX,
    );
    assert_eq!(img[8 + 2], 0.25);
    assert_eq!(img[2 * 8 + 2], 0.5);
    assert_eq!(img[2 * 8 + 3], 1.0);
    assert_matches_reference(&scene(8, 6, vec![polygon(&poly)], FillRule::NonZero), 1e-12);
}

#[test]
fn vertices_on_grid_corners() {
    // A diamond through pixel corners: every diagonal pixel is cut exactly in half.
    let poly = [[4.0, 1.0], [7.0, 4.0], [4.0, 7.0], [1.0, 4.0]];
    assert_box_is_polygon_area(&poly, 8, 8, 1e-15);
    let img = coverage(
        &scene(8, 8, vec![polygon(&poly)], FillRule::NonZero),
        filters::BOX,
    );
    assert_eq!(img[8 + 4], 0.5);
    assert_eq!(img[8 + 3], 0.5);
    assert_eq!(img[3 * 8 + 3], 1.0);
    assert_eq!(img[8 + 2], 0.0);
    // Also through the tent's corners (half-integers).
    let half: Vec<Point> = poly.iter().map(|p| [p[0] + 0.5, p[1] + 0.5]).collect();
    assert_matches_reference(&scene(9, 9, vec![polygon(&half)], FillRule::NonZero), 1e-12);
}

#[test]
fn curves_tangent_to_grid_lines() {
    // A circle of radius 2 at (4, 4): tangent to x = 2, x = 6, y = 2, y = 6 (box cell lines).
    let (c, r, w) = ([4.0, 4.0], 2.0, std::f64::consts::FRAC_1_SQRT_2);
    let q = |dx: f64, dy: f64| [c[0] + dx * r, c[1] + dy * r];
    let circle = vec![
        Segment::Conic([q(1.0, 0.0), q(1.0, 1.0), q(0.0, 1.0)], w),
        Segment::Conic([q(0.0, 1.0), q(-1.0, 1.0), q(-1.0, 0.0)], w),
        Segment::Conic([q(-1.0, 0.0), q(-1.0, -1.0), q(0.0, -1.0)], w),
        Segment::Conic([q(0.0, -1.0), q(1.0, -1.0), q(1.0, 0.0)], w),
    ];
    let total = box_total(&circle, 8, 8);
    assert!(
        (total - std::f64::consts::PI * r * r).abs() < 1e-12,
        "{total}"
    );
    // A parabola whose apex touches y = 2 (t = ½): the segment is ⅔ of its control triangle
    // (base 6, height 6), 12 exactly.
    let parabola = vec![
        bezier(&[[1, 5], [4, -1], [7, 5]]),
        bezier(&[[7, 5], [1, 5]]),
    ];
    assert!((box_total(&parabola, 8, 8).abs() - 12.0).abs() < 1e-12);
    assert_matches_reference(&scene(8, 8, vec![circle], FillRule::NonZero), 1e-10);
    assert_matches_reference(&scene(8, 8, vec![parabola], FillRule::NonZero), 1e-10);
}

#[test]
fn cubics_with_a_cusp_and_a_loop() {
    // (0,0) (1,1) (0,1) (1,0) has a cusp at t = ½ (x' = 3(1 − 2t)², y' = 3(1 − 2t)); scaled
    // by 6 and moved. Pulling the inner control points apart gives a loop (x goes back).
    let cusp = vec![vec![[1, 1], [7, 7], [1, 7], [7, 1]], vec![[7, 1], [1, 1]]];
    let looped = vec![
        vec![[4, 2], [16, 10], [0, 10], [12, 2]],
        vec![[12, 2], [4, 2]],
    ];
    for contour in [cusp, looped] {
        let segs: Vec<Segment> = contour.iter().map(|c| bezier(c)).collect();
        let want = exact_signed_area(&contour);
        let got = box_total(&segs, 20, 16);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{got} vs exact {want}"
        );
    }
    // The cusp contour does not cross itself: every filter against the reference.
    let cusp = vec![
        bezier(&[[1, 1], [7, 7], [1, 7], [7, 1]]),
        bezier(&[[7, 1], [1, 1]]),
    ];
    assert_matches_reference(&scene(9, 9, vec![cusp], FillRule::NonZero), 1e-10);
}

#[test]
fn all_control_points_equal() {
    let square = polygon(&[[1.0, 1.0], [5.0, 1.0], [5.0, 5.0], [1.0, 5.0]]);
    let mut with_points = square.clone();
    with_points.insert(1, Segment::Bezier(vec![[5.0, 1.0]; 4]));
    with_points.insert(3, Segment::Bezier(vec![[5.0, 5.0]; 2]));
    with_points.push(Segment::Conic([[1.0, 1.0]; 3], 0.5));
    let a = coverage(
        &scene(6, 6, vec![square], FillRule::NonZero),
        filters::MITCHELL,
    );
    let b = coverage(
        &scene(6, 6, vec![with_points], FillRule::NonZero),
        filters::MITCHELL,
    );
    // The points' integrals vanish exactly; the kernels' polynomials of their coordinates
    // cancel to rounding.
    for (a, b) in a.iter().zip(&b) {
        assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
    }
    // A contour of nothing but a point covers nothing.
    let point = vec![Segment::Bezier(vec![[2.5, 2.5]; 4])];
    let img = coverage(
        &scene(6, 6, vec![point], FillRule::NonZero),
        filters::MITCHELL,
    );
    assert!(img.iter().all(|&v| v == 0.0));
}

#[test]
fn collinear_control_points() {
    // A triangle whose hypotenuse is a cubic with collinear control points overshooting both
    // ends (the curve runs back and forth along the line): still the triangle, exactly.
    let tri = [[1.0, 1.0], [7.0, 7.0], [1.0, 7.0]];
    let segs = vec![
        Segment::Bezier(vec![[1.0, 1.0], [9.0, 9.0], [-1.0, -1.0], [7.0, 7.0]]),
        line([7.0, 7.0], [1.0, 7.0]),
        line([1.0, 7.0], [1.0, 1.0]),
    ];
    let img = coverage(
        &scene(8, 8, vec![segs.clone()], FillRule::NonZero),
        filters::BOX,
    );
    for y in 0..8 {
        for x in 0..8 {
            let want = polygon_pixel_area(&tri, x as f64, y as f64);
            assert!((img[y * 8 + x] - want).abs() < 1e-13, "({x}, {y})");
        }
    }
    // The same back-and-forth curve under every filter is the straight line's image per the
    // reference (which splits the curve its own way).
    assert_matches_reference(&scene(8, 8, vec![segs], FillRule::NonZero), 1e-10);
}

/// Area between a standard-form conic arc of weight `w` and its chord, over the area of its
/// control triangle: for `w = cos α` a circular arc of half-angle `α` (affinely),
/// `(α − sin α cos α) cos α / sin³ α`; for `w = cosh β` the hyperbolic continuation.
fn conic_segment_ratio(w: f64) -> f64 {
    if w < 1.0 {
        let a = w.acos();
        (a - a.sin() * a.cos()) * a.cos() / a.sin().powi(3)
    } else {
        let b = w.acosh();
        (b.sinh() * b.cosh() - b) * b.cosh() / b.sinh().powi(3)
    }
}

#[test]
fn conic_weights_from_one_millionth_to_a_million() {
    // Control triangle (2, 8) (5, 2) (8, 8): area 18.
    let (p0, p1, p2) = ([2.0, 8.0], [5.0, 2.0], [8.0, 8.0]);
    assert!((conic_segment_ratio(1.0 - 1e-9) - 2.0 / 3.0).abs() < 1e-6);
    for w in [1e-6, 1e-3, 0.5, 2.0, 1e3, 1e6] {
        let segs = vec![Segment::Conic([p0, p1, p2], w), line(p2, p0)];
        let want = 18.0 * conic_segment_ratio(w);
        let got = box_total(&segs, 10, 10).abs();
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "w = {w}: {got} vs closed form {want}"
        );
    }
}

#[test]
fn coordinates_from_a_trillionth_to_a_quadrillion() {
    // A square of side ~1e-12 inside pixel (2, 2): that pixel holds its area, ~1e-24. The
    // side lengths of the f64 square are exact differences (Sterbenz); a boundary integral
    // has absolute accuracy ~ ε × cell size × extent (1e-16 × 1 × 1e-12), so 1e-27 here.
    let (x0, y0, e) = (2.3, 2.7, 1e-12);
    let (x1, y1) = (x0 + e, y0 + e);
    let tiny = polygon(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
    let img = coverage(&scene(4, 4, vec![tiny], FillRule::NonZero), filters::BOX);
    let area = (x1 - x0) * (y1 - y0);
    assert!(
        (img[2 * 4 + 2] - area).abs() <= 1e-27,
        "{} vs {area}",
        img[10]
    );
    assert!(img.iter().enumerate().all(|(n, &v)| n == 10 || v == 0.0));
    // A square reaching 1e15 in every direction covers every pixel fully, for every filter.
    let big = 1e15;
    let huge = polygon(&[[-big, -big], [big, -big], [big, big], [-big, big]]);
    for kernels in filters::standard() {
        let img = coverage(
            &scene(16, 16, vec![huge.clone()], FillRule::NonZero),
            *kernels,
        );
        for v in img {
            assert!((v - 1.0).abs() < 1e-9, "{}: {v}", kernels.info().name);
        }
    }
    // Negative and huge: the half-plane below the diagonal y = x through (±1e15, ±1e15).
    let half = polygon(&[[-big, -big], [big, big], [big, -big]]);
    let img = coverage(&scene(8, 8, vec![half], FillRule::NonZero), filters::BOX);
    for y in 0..8 {
        for x in 0..8 {
            let want = match (x as i64 - y as i64).signum() {
                1 => 1.0,
                0 => 0.5,
                _ => 0.0,
            };
            assert!((img[y * 8 + x].abs() - want).abs() < 1e-9, "({x}, {y})");
        }
    }
    // A strip from x = −1e15 to x = 3.25 on row 1: columns 0–2 full, column 3 a quarter.
    let strip = polygon(&[[-big, 1.0], [3.25, 1.0], [3.25, 2.0], [-big, 2.0]]);
    let img = coverage(&scene(6, 3, vec![strip], FillRule::NonZero), filters::BOX);
    assert_eq!(&img[6..12], &[1.0, 1.0, 1.0, 0.25, 0.0, 0.0]);
    assert!(img[..6].iter().chain(&img[12..]).all(|&v| v == 0.0));
}

#[test]
fn shapes_entirely_outside_the_image() {
    // Left and right matter differently to the scanline accumulator: geometry left of the image
    // is dropped, geometry right of it propagates and must telescope to zero.
    let square =
        |x: f64, y: f64| polygon(&[[x, y], [x + 3.0, y], [x + 3.0, y + 3.0], [x, y + 3.0]]);
    let circle_right: Vec<Segment> = {
        let (c, r, w) = ([30.0, 4.0], 3.0, std::f64::consts::FRAC_1_SQRT_2);
        let q = |dx: f64, dy: f64| [c[0] + dx * r, c[1] + dy * r];
        vec![
            Segment::Conic([q(1.0, 0.0), q(1.0, 1.0), q(0.0, 1.0)], w),
            Segment::Conic([q(0.0, 1.0), q(-1.0, 1.0), q(-1.0, 0.0)], w),
            Segment::Conic([q(-1.0, 0.0), q(-1.0, -1.0), q(0.0, -1.0)], w),
            Segment::Conic([q(0.0, -1.0), q(1.0, -1.0), q(1.0, 0.0)], w),
        ]
    };
    let cases = [
        ("left", square(-20.0, 2.0)),
        ("right", square(20.0, 2.0)),
        ("above", square(2.0, -20.0)),
        ("below", square(2.0, 20.0)),
        ("right, curved", circle_right),
    ];
    for (label, contour) in cases {
        for kernels in filters::standard() {
            let img = coverage(
                &scene(8, 8, vec![contour.clone()], FillRule::NonZero),
                *kernels,
            );
            let worst = img.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // Right of the image the deposits cancel up to rounding of the kernels' values.
            assert!(
                worst <= 1e-14,
                "{label}, {}: {worst:e}",
                kernels.info().name
            );
        }
    }
}

#[test]
fn a_million_tiny_segments() {
    // A regular million-gon of radius 20: its area is ½ n r² sin(2π / n).
    let (n, r, c) = (1_000_000usize, 20.0, [24.0, 24.0]);
    let pts: Vec<Point> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect();
    let img = coverage(
        &scene(48, 48, vec![polygon(&pts)], FillRule::NonZero),
        filters::BOX,
    );
    let want = 0.5 * n as f64 * r * r * (2.0 * std::f64::consts::PI / n as f64).sin();
    let got: f64 = img.iter().sum();
    assert!((got - want).abs() <= 1e-9 * want, "{got} vs {want}");
    // And the centre pixel is fully covered, a pixel on the rim (corner at distance 14√2 <
    // 20, centre at 14.5√2 > 20) partly.
    assert!((img[24 * 48 + 24] - 1.0).abs() < 1e-14);
    let rim = img[38 * 48 + 38];
    assert!(rim > 0.0 && rim < 1.0, "{rim}");
}

#[test]
fn contours_with_one_point_cover_nothing() {
    // In the native format: a contour with a single one-point segment, one with a single line
    // (closed by the line back), and a real square.
    let text = r#"{"width": 6, "height": 6, "compose": "sum", "shapes": [{"fill": [1, 1, 1, 1],
        "contours": [[{"points": [[2.5, 2.5], [2.5, 2.5]]}],
                     [{"points": [[1, 1], [4, 3]]}],
                     [{"points": [[1, 1], [5, 1]]}, {"points": [[5, 1], [5, 5]]},
                      {"points": [[5, 5], [1, 5]]}, {"points": [[1, 5], [1, 1]]}]]}]}"#;
    let parsed = polyraster::scene::parse(text, 7).expect("parses");
    let img = coverage(&parsed, filters::BOX);
    let square = [[1.0, 1.0], [5.0, 1.0], [5.0, 5.0], [1.0, 5.0]];
    for y in 0..6 {
        for x in 0..6 {
            let want = polygon_pixel_area(&square, x as f64, y as f64);
            assert!((img[y * 6 + x] - want).abs() < 1e-15, "({x}, {y})");
        }
    }
}

#[test]
fn fuzz_regressions() {
    // fuzz/geometry, first finding: a conic with all three points equal (weight 1e-3), closed
    // by a zero-length line. Its integral is 0; the kernels give rounding (-3.7e-17), which the
    // harness's tolerance (then relative to a zero scale) flagged. The value must stay at
    // rounding level.
    let p = [37.5, 12.5];
    let contour = vec![Segment::Conic([p, p, p], 1e-3), line(p, p)];
    assert!(box_total(&contour, 64, 64).abs() <= 1e-15);
}
