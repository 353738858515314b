//! The cut + scanline-accumulation core against independent references: exact polygon ∩ pixel
//! areas (Sutherland–Hodgman clipping) for the box filter, and invariants for wider filters.

use polyraster::accumulate::Accumulator;
use polyraster::curve::Segment;
use polyraster::filters;
use polyraster_tests::{Rng, clip_to_pixel, polygon_pixel_area};

type P = [f64; 2];

fn render(
    segs: &[Segment],
    kernels: &dyn polyraster::kernel::FilterKernels,
    w: usize,
    h: usize,
) -> Vec<f64> {
    let mut acc = Accumulator::new(w, h);
    for s in segs {
        acc.add_segment(kernels, s, 1.0);
    }
    acc.finish()
}

fn polygon_segments(poly: &[P]) -> Vec<Segment> {
    (0..poly.len())
        .map(|k| Segment::line(poly[k], poly[(k + 1) % poly.len()]))
        .collect()
}

/// A random star-shaped, counter-clockwise polygon: `n` vertices around `c` at angles jittered by
/// up to `jitter` of a step and radii in `[r0, r0 + dr]`.
fn star(rng: &mut Rng, c: P, n: usize, jitter: f64, r0: f64, dr: f64) -> Vec<P> {
    (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * (k as f64 + jitter * rng.unit()) / n as f64;
            let r = r0 + dr * rng.unit();
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

#[test]
fn box_filter_equals_exact_pixel_areas_of_random_polygons() {
    let mut rng = Rng(11);
    let (w, h) = (24, 20);
    for _ in 0..40 {
        // A star-shaped polygon (counter-clockwise), partly outside the image on every side.
        let c = [rng.unit() * 24.0, rng.unit() * 20.0];
        let n = rng.int(3, 12) as usize;
        let poly: Vec<P> = star(&mut rng, c, n, 0.8, 2.0, 12.0);
        let img = render(&polygon_segments(&poly), filters::BOX, w, h);
        for y in 0..h {
            for x in 0..w {
                let want = polygon_pixel_area(&poly, x as f64, y as f64);
                let got = img[y * w + x];
                assert!(
                    (got - want).abs() < 1e-12,
                    "pixel ({x}, {y}): {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn shapes_covering_the_whole_support_give_exactly_their_colour() {
    // A rectangle far larger than every filter's support, with its edges outside the image
    // on all sides (including far to the right, where only the propagated terms reach).
    let rect = [[-8.0, -8.0], [40.0, -8.0], [40.0, 30.0], [-8.0, 30.0]];
    let segs = polygon_segments(&rect);
    for k in filters::standard() {
        let img = render(&segs, *k, 16, 12);
        for (n, v) in img.iter().enumerate() {
            assert!(
                (v - 1.0).abs() < 1e-12,
                "{}: pixel {n} = {v}",
                k.info().name
            );
        }
    }
}

#[test]
fn a_shape_and_its_complement_sum_to_the_rectangle() {
    let mut rng = Rng(5);
    let outer = [[-6.0, -6.0], [26.0, -6.0], [26.0, 22.0], [-6.0, 22.0]];
    let c = [10.0, 8.0];
    let inner: Vec<P> = (0..9)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 9.0;
            let r = 3.0 + 4.0 * rng.unit();
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect();
    let mut hole: Vec<P> = inner.clone();
    hole.reverse();
    for k in filters::standard() {
        let shape = render(&polygon_segments(&inner), *k, 20, 16);
        let mut comp_segs = polygon_segments(&outer);
        comp_segs.extend(polygon_segments(&hole));
        let complement = render(&comp_segs, *k, 20, 16);
        for (a, b) in shape.iter().zip(&complement) {
            assert!((a + b - 1.0).abs() < 1e-12, "{}: {a} + {b}", k.info().name);
        }
    }
}

#[test]
fn box_filter_on_a_circle_of_conics_sums_to_its_area() {
    // Four quarter arcs of radius 6 centred at (8.3, 7.7): the pixel values sum to π r² for
    // filters whose integer translates sum to one (box, B-splines, Mitchell–Netravali), when
    // the filtered disc lies inside the image.
    let (cx, cy, r) = (8.3, 7.7, 6.0);
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let q = |a: P, b: P, c: P| {
        Segment::Conic(
            [
                [cx + r * a[0], cy + r * a[1]],
                [cx + r * b[0], cy + r * b[1]],
                [cx + r * c[0], cy + r * c[1]],
            ],
            w,
        )
    };
    let segs = vec![
        q([1.0, 0.0], [1.0, 1.0], [0.0, 1.0]),
        q([0.0, 1.0], [-1.0, 1.0], [-1.0, 0.0]),
        q([-1.0, 0.0], [-1.0, -1.0], [0.0, -1.0]),
        q([0.0, -1.0], [1.0, -1.0], [1.0, 0.0]),
    ];
    for k in [
        filters::BOX,
        filters::TENT,
        filters::QUADRATIC_BSPLINE,
        filters::MITCHELL,
        filters::CATMULL_ROM,
    ] {
        let img = render(&segs, k, 18, 16);
        let total: f64 = img.iter().sum();
        assert!(
            (total - std::f64::consts::PI * r * r).abs() < 1e-11,
            "{}: {total}",
            k.info().name
        );
    }
}

#[test]
fn a_linear_colour_over_a_large_rectangle_gives_the_colour_at_each_pixel_centre() {
    use polyraster::accumulate::ColourAccumulator;
    let rect = [[-9.0, -7.0], [41.0, -7.0], [41.0, 33.0], [-9.0, 33.0]];
    let segs = polygon_segments(&rect);
    // Two channels: 0.3 + 0.02 x − 0.01 y and −1 + 0.5 x + 0.25 y (unbounded values).
    let colour = [
        [0.3, 0.02, -0.01, 0.0, 0.0, 0.0],
        [-1.0, 0.5, 0.25, 0.0, 0.0, 0.0],
    ];
    let (w, h) = (14, 11);
    for k in filters::standard() {
        let mut acc = ColourAccumulator::new(w, h, 2);
        for s in &segs {
            acc.add_segment(*k, s, &colour, 1.0);
        }
        let img = acc.finish();
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                for (ch, c) in colour.iter().enumerate() {
                    let want = c[0] + c[1] * cx + c[2] * cy;
                    let got = img[(y * w + x) * 2 + ch];
                    assert!(
                        (got - want).abs() < 1e-11,
                        "{}: ({x}, {y}) channel {ch}: {got} vs {want}",
                        k.info().name
                    );
                }
            }
        }
    }
}

#[test]
fn a_quadratic_colour_over_a_large_rectangle_gives_the_colour_plus_the_filter_variance() {
    // For a symmetric filter, ∬ q(c + u) h(u) = q(c) + (C20 + C02) σ², with σ² the variance of
    // the 1-D kernel: 1/12 (box), 1/6 (tent), 1/4 (quadratic B-spline), 1/3 (cubic B-spline).
    use polyraster::accumulate::ColourAccumulator;
    let rect = [[-9.0, -7.0], [41.0, -7.0], [41.0, 33.0], [-9.0, 33.0]];
    let segs = polygon_segments(&rect);
    let q = [0.3, 0.02, -0.01, 0.004, -0.003, 0.002];
    let (w, h) = (14, 11);
    for (k, var) in [
        (filters::BOX, 1.0 / 12.0),
        (filters::TENT, 1.0 / 6.0),
        (filters::by_name("quadratic-bspline").unwrap(), 0.25),
        (filters::by_name("cubic-bspline").unwrap(), 1.0 / 3.0),
    ] {
        let mut acc = ColourAccumulator::new(w, h, 1);
        for s in &segs {
            acc.add_segment(k, s, &[q], 1.0);
        }
        let img = acc.finish();
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let at =
                    q[0] + q[1] * cx + q[2] * cy + q[3] * cx * cx + q[4] * cx * cy + q[5] * cy * cy;
                let want = at + (q[3] + q[5]) * var;
                let got = img[y * w + x];
                assert!(
                    (got - want).abs() < 1e-11,
                    "{}: ({x}, {y}): {got} vs {want}",
                    k.info().name
                );
            }
        }
    }
}

#[test]
fn box_filter_linear_colour_equals_the_exact_integral_over_each_pixel() {
    // ∬_{poly ∩ pixel} (C0 + C1 x + C2 y): by Green's theorem on the clipped polygon, exactly.
    use polyraster::accumulate::ColourAccumulator;
    let mut rng = Rng(21);
    let (w, h) = (12, 10);
    for n in 0..40 {
        let c = [rng.unit() * 12.0, rng.unit() * 10.0];
        let sides = rng.int(3, 9) as usize;
        let poly: Vec<P> = star(&mut rng, c, sides, 0.8, 1.0, 7.0);
        // Linear colours, then quadratic ones (a linear colour times a linear alpha).
        let colour = if n < 20 {
            [[0.7, -0.3, 0.2, 0.0, 0.0, 0.0]]
        } else {
            [[0.7, -0.3, 0.2, 0.05, -0.04, 0.03]]
        };
        let mut acc = ColourAccumulator::new(w, h, 1);
        for s in polygon_segments(&poly) {
            acc.add_segment(filters::BOX, &s, &colour, 1.0);
        }
        let img = acc.finish();
        for y in 0..h {
            for x in 0..w {
                let want = pixel_moment(&poly, x as f64, y as f64, colour[0]);
                assert!(
                    (img[y * w + x] - want).abs() < 1e-11,
                    "({x}, {y}): {} vs {want}",
                    img[y * w + x]
                );
            }
        }
    }
}

/// ∬ (c0 + c1 x + c2 y) over `poly ∩ pixel`, from the clipped polygon's area and first moments.
/// `∬_{poly ∩ pixel} Σ c_ab x^a y^b` for `c = [c00, c10, c01, c20, c11, c02]`, by the closed-form
/// polygon moments (Green's theorem) of the clipped polygon.
fn pixel_moment(poly: &[P], x0: f64, y0: f64, c: [f64; 6]) -> f64 {
    let p = clip_to_pixel(poly, x0, y0);
    let mut m = [0.0; 6];
    for k in 0..p.len() {
        let (u, v) = (p[k], p[(k + 1) % p.len()]);
        let cross = u[0] * v[1] - v[0] * u[1];
        m[0] += cross / 2.0;
        m[1] += (u[0] + v[0]) * cross / 6.0;
        m[2] += (u[1] + v[1]) * cross / 6.0;
        m[3] += (u[0] * u[0] + u[0] * v[0] + v[0] * v[0]) * cross / 12.0;
        m[4] += (u[0] * v[1] + 2.0 * u[0] * u[1] + 2.0 * v[0] * v[1] + v[0] * u[1]) * cross / 24.0;
        m[5] += (u[1] * u[1] + u[1] * v[1] + v[1] * v[1]) * cross / 12.0;
    }
    c.iter().zip(m).map(|(c, m)| c * m).sum()
}

#[test]
fn moving_a_scene_by_whole_pixels_moves_the_image_exactly() {
    let mut rng = Rng(33);
    let c = [9.0, 8.0];
    let poly: Vec<P> = star(&mut rng, c, 7, 0.5, 2.0, 4.0);
    let moved: Vec<P> = poly.iter().map(|p| [p[0] + 3.0, p[1] + 2.0]).collect();
    let (w, h) = (26, 22);
    for k in filters::standard() {
        let a = render(&polygon_segments(&poly), *k, w, h);
        let b = render(&polygon_segments(&moved), *k, w, h);
        for y in 0..h - 2 {
            for x in 0..w - 3 {
                let (u, v) = (a[y * w + x], b[(y + 2) * w + x + 3]);
                assert!(
                    (u - v).abs() < 1e-13,
                    "{}: ({x}, {y}) {u} vs {v}",
                    k.info().name
                );
            }
        }
    }
}

#[test]
fn scaling_a_scene_by_two_quadruples_the_box_filtered_total() {
    let text = r#"{"width": 20, "height": 16, "compose": "sum", "shapes": [
      {"fill": [1, 1, 1, 1], "contours": [[{"points": [[3, 2], [15, 4]]}, {"points": [[15, 4], [17, 12], [6, 13]], "weights": [1, 2, 1]},
                                            {"points": [[6, 13], [1, 9], [8, 7], [3, 2]]}]]}]}"#;
    let scene = polyraster::scene::parse(text, 7).unwrap();
    let one = polyraster::render::render(&scene, filters::BOX).unwrap();
    let two = polyraster::render::render(&scene.scaled(2.0), filters::BOX).unwrap();
    assert_eq!((two.width, two.height), (40, 32));
    let total = |img: &polyraster::render::Image| img.pixels.iter().map(|p| p[3]).sum::<f64>();
    assert!(
        (total(&two) - 4.0 * total(&one)).abs() < 1e-10,
        "{} vs {}",
        total(&two),
        total(&one)
    );
}

#[test]
fn output_is_bitwise_identical_for_every_thread_count() {
    let mut rng = Rng(44);
    let mut shapes = String::new();
    for k in 0..12 {
        let (cx, cy) = (rng.unit() * 60.0, rng.unit() * 50.0);
        let r = 3.0 + 10.0 * rng.unit();
        let p = |a: f64| format!("[{}, {}]", cx + r * a.cos(), cy + r * a.sin());
        let fill = if k % 2 == 0 {
            format!("[{}, 0.5, 0.25, 0.75]", rng.unit())
        } else {
            r#"{"linear": {"origin": [30, 25], "color": [0.5, 0.5, 0.5, 1], "dx": [0.01, 0, -0.01, 0], "dy": [0, 0.02, 0, 0]}}"#.to_string()
        };
        if !shapes.is_empty() {
            shapes.push(',');
        }
        shapes.push_str(&format!(
            r#"{{"fill": {fill}, "contours": [[{{"points": [{}, {}, {}]}}, {{"points": [{}, {}, {}, {}]}}]]}}"#,
            p(0.0), p(1.0), p(2.0), p(2.0), p(3.0), p(5.0), p(0.0)
        ));
    }
    let text = format!(r#"{{"width": 64, "height": 56, "compose": "over", "shapes": [{shapes}]}}"#);
    let scene = polyraster::scene::parse(&text, 7).unwrap();
    for k in [filters::BOX, filters::MITCHELL, filters::RADIAL3] {
        let one = polyraster::render::render_threads(&scene, k, 1).unwrap();
        for threads in [2, 3] {
            let many = polyraster::render::render_threads(&scene, k, threads).unwrap();
            let same = one
                .pixels
                .iter()
                .flatten()
                .zip(many.pixels.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{}: {threads} threads differ", k.info().name);
        }
        // And equal to the unbanded serial accumulator for the first shape's coverage, up to
        // the order of the floating-point additions (the banded path adds pieces row by row).
        let shape = &scene.shapes[0];
        let banded = polyraster::render::coverage(shape, k, 64, 56);
        let mut acc = Accumulator::new(64, 56);
        for (c, w) in shape
            .contours
            .iter()
            .zip(polyraster::render::contour_weights(shape))
        {
            for s in c {
                acc.add_segment(k, s, w);
            }
        }
        let serial = acc.finish();
        let diff = banded
            .iter()
            .zip(&serial)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(diff < 1e-13, "{}: {diff:e}", k.info().name);
    }
}

#[test]
fn polygons_leaving_the_image_on_the_right_keep_their_last_column_exact() {
    // Slanted quadrilaterals entering from inside and leaving through x = w at many slopes:
    // the last column gets the exact clipped area, every column left of it the full spans.
    let (w, h) = (10, 8);
    for k in 0..24 {
        let s = k as f64 * 0.37 - 4.0;
        let poly = [
            [6.3, 1.2],
            [15.0 + s, 1.9 + 0.1 * s],
            [14.0 - s, 6.7],
            [7.1, 6.1],
        ];
        for kernels in [filters::BOX] {
            let img = render(&polygon_segments(&poly), kernels, w, h);
            for y in 0..h {
                for x in 0..w {
                    let want = polygon_pixel_area(&poly, x as f64, y as f64);
                    let got = img[y * w + x];
                    assert!(
                        (got - want).abs() < 1e-12,
                        "slope {s}: ({x}, {y}): {got} vs {want}"
                    );
                }
            }
        }
    }
}
