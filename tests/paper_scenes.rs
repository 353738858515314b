//! The paper's test scenes, rendered with every standard filter, against the independent
//! per-pixel boundary-quadrature reference of `boundary.rs`: max abs error ≤ 1e-9 per channel.
//! Both the scenes the project generates (`polyraster::paper`) and the independently made
//! renditions copied into `data/shared-scenes` are checked, and the two are cross-checked
//! against each other and against the paper's counts.

use polyraster::curve::Segment;
use polyraster::scene::Scene;
use polyraster::{filters, library, paper, render};
use polyraster_tests::boundary::{self, RefFilter};

const TOLERANCE: f64 = 1e-9;

fn shared(name: &str) -> Scene {
    let path = format!(
        "{}/data/shared-scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).expect("shared scene copy");
    polyraster::scene::parse(&text, 7).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Renders `scene` with every standard filter both ways and returns the worst difference.
fn check(label: &str, scene: &Scene) {
    let mut worst: f64 = 0.0;
    for kernels in filters::standard() {
        let name = kernels.info().name;
        let filter = library::standard_filter(name).expect("standard filter");
        let reference = boundary::render(scene, &RefFilter::new(&filter));
        let image = render::render(scene, *kernels).expect("renders");
        let (mut err, mut at, mut peak) = (0.0f64, 0, 0.0f64);
        for (n, (a, b)) in image.pixels.iter().zip(&reference).enumerate() {
            for k in 0..4 {
                peak = peak.max(b[k].abs());
                let d = (a[k] - b[k]).abs();
                if d > err || d.is_nan() {
                    (err, at) = (d, n);
                }
            }
        }
        println!("{label:<22} {name:<18} max |error| {err:.1e} (peak {peak:.2})");
        assert!(
            err <= TOLERANCE,
            "{label} with {name}: pixel ({}, {}) differs by {err:e}: {:?} vs reference {:?}",
            at % scene.width,
            at / scene.width,
            image.pixels[at],
            reference[at]
        );
        assert!(
            peak > 0.1,
            "{label} with {name}: the reference image is blank"
        );
        worst = worst.max(err);
    }
    println!("{label:<22} worst over all filters {worst:.1e}");
}

fn generated(name: &str) -> Scene {
    paper::all()
        .into_iter()
        .find(|(n, _)| *n == name)
        .expect("paper scene")
        .1
}

#[test]
fn fig5_fan() {
    check("fig5_fan", &generated("fig5_fan"));
    check("shared fig5_fan", &shared("fig5_fan"));
}

#[test]
fn fig6_star() {
    check("fig6_star", &generated("fig6_star"));
    check("shared fig6_star", &shared("fig6_star"));
}

#[test]
fn fig6_rings() {
    check("fig6_rings", &generated("fig6_rings"));
    check("shared fig6_rings", &shared("fig6_rings"));
}

#[test]
fn fig7_gasket() {
    check("fig7_gasket", &generated("fig7_gasket"));
    check("shared fig7_gasket", &shared("fig7_gasket"));
}

#[test]
fn gradient_icon() {
    check("gradient_icon", &generated("gradient_icon"));
    check("shared gradient", &shared("gradient"));
}

#[test]
fn high_degree() {
    check("high_degree", &generated("high_degree"));
    check("shared high_degree", &shared("high_degree"));
    check("shared cubic_flowers", &shared("cubic_flowers"));
}

/// `(lines, Bézier degrees above 1, conics)` of a scene.
fn census(s: &Scene) -> (usize, Vec<usize>, usize) {
    let (mut lines, mut degrees, mut conics) = (0, Vec::new(), 0);
    for seg in s.shapes.iter().flat_map(|sh| sh.contours.iter().flatten()) {
        match seg {
            Segment::Bezier(p) if p.len() == 2 => lines += 1,
            Segment::Bezier(p) => degrees.push(p.len() - 1),
            Segment::Conic(..) => conics += 1,
        }
    }
    degrees.sort();
    degrees.dedup();
    (lines, degrees, conics)
}

#[test]
fn generated_scenes_match_the_independent_renditions() {
    // Same canvas, composition and make-up as the independently made files, and as the paper
    // says (Table 1: 1024 lines in 256 quads; 96 lines in 32 triangles; 32 rings of 128
    // quadratics and 64 lines; Fig. 7 all rational quadratics, 128 × 64).
    for (mine, theirs) in [
        ("fig5_fan", "fig5_fan"),
        ("fig6_star", "fig6_star"),
        ("fig6_rings", "fig6_rings"),
        ("fig7_gasket", "fig7_gasket"),
        ("high_degree", "high_degree"),
    ] {
        let (a, b) = (generated(mine), shared(theirs));
        assert_eq!((a.width, a.height), (b.width, b.height), "{mine}");
        let (ca, cb) = (census(&a), census(&b));
        if mine == "fig7_gasket" {
            assert_eq!((ca.0, &ca.1), (0, &vec![]), "{mine}");
            assert_eq!((cb.0, &cb.1), (0, &vec![]), "{theirs}");
            assert!(
                ca.2 > 1000 && cb.2 > 1000,
                "{mine}: {} / {} conics",
                ca.2,
                cb.2
            );
        } else {
            assert_eq!(ca, cb, "{mine}");
            assert_eq!(a.shapes.len(), b.shapes.len(), "{mine}");
        }
    }
    // Fig. 5's quads cover half of every row in both: the box filter's total is half the
    // image (the fans are built differently, so compare totals, not pixels).
    for s in [generated("fig5_fan"), shared("fig5_fan")] {
        let s = Scene {
            background: [0.0; 4],
            ..s
        };
        let img = render::render(&s, filters::BOX).expect("renders");
        let total: f64 = img.pixels.iter().map(|p| p[3]).sum();
        let half = (s.width * s.height) as f64 / 2.0;
        assert!(
            (total - half).abs() < 0.02 * half,
            "covered {total} of {half}"
        );
    }
}

/// The reference itself against closed forms, and its power to tell filters apart (so the
/// comparisons above are not vacuous).
#[test]
fn reference_against_closed_forms() {
    use polyraster::scene::{Compose, Fill, FillRule, Shape};
    let disc = |c: [f64; 2], r: f64| Shape {
        fill: Fill::Solid([1.0, 1.0, 1.0, 1.0]),
        fill_rule: FillRule::NonZero,
        contours: vec![paper::circle(c, r)],
    };
    let scene = Scene {
        width: 24,
        height: 24,
        background: [0.0; 4],
        compose: Compose::Sum,
        shapes: vec![disc([12.3, 11.8], 7.25)],
    };
    // A partition-of-unity filter's total over a shape well inside the canvas is its area.
    for name in [
        "box",
        "tent",
        "quadratic-bspline",
        "cubic-bspline",
        "mitchell",
        "catmull-rom",
    ] {
        let f = RefFilter::new(&library::standard_filter(name).expect("filter"));
        let total: f64 = boundary::render(&scene, &f).iter().map(|p| p[3]).sum();
        let area = std::f64::consts::PI * 7.25 * 7.25;
        assert!(
            (total - area).abs() < 1e-10 * area,
            "{name}: {total} vs {area}"
        );
    }
    // Box filter on an axis-aligned rectangle: every pixel is its exact covered area.
    let rect = Shape {
        fill: Fill::Solid([1.0, 1.0, 1.0, 1.0]),
        fill_rule: FillRule::EvenOdd,
        contours: vec![
            [[2.25, 3.5], [9.75, 3.5], [9.75, 8.125], [2.25, 8.125]]
                .iter()
                .zip([[9.75, 3.5], [9.75, 8.125], [2.25, 8.125], [2.25, 3.5]])
                .map(|(a, b)| Segment::line(*a, b))
                .collect(),
        ],
    };
    let scene = Scene {
        width: 12,
        height: 12,
        shapes: vec![rect],
        ..scene
    };
    let f = RefFilter::new(&library::standard_filter("box").expect("box"));
    let img = boundary::render(&scene, &f);
    let overlap = |a0: f64, a1: f64, p: f64| (a1.min(p + 1.0) - a0.max(p)).max(0.0);
    for y in 0..12 {
        for x in 0..12 {
            let want = overlap(2.25, 9.75, x as f64) * overlap(3.5, 8.125, y as f64);
            let got = img[y * 12 + x][3];
            assert!((got - want).abs() < 1e-14, "({x}, {y}): {got} vs {want}");
        }
    }
    // Different filters give clearly different references on Fig. 6 (top).
    let star = Scene {
        background: [0.0; 4],
        ..generated("fig6_star")
    };
    let a = boundary::render(&star, &f);
    let tent = RefFilter::new(&library::standard_filter("tent").expect("tent"));
    let b = boundary::render(&star, &tent);
    let diff = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p[3] - q[3]).abs())
        .fold(0.0, f64::max);
    assert!(diff > 0.05, "box and tent references differ by only {diff}");
}

#[test]
fn overlapping_solid_shapes_composited_over() {
    // The icon with its gradients replaced by solid colours: overlapping shapes in `over` mode,
    // on the solid (one coverage channel per shape) path.
    use polyraster::scene::Fill;
    let mut icon = generated("gradient_icon");
    for (k, shape) in icon.shapes.iter_mut().enumerate() {
        let a = [1.0, 0.8, 0.6][k % 3];
        shape.fill = Fill::Solid([0.2 + 0.3 * k as f64, 0.5, 0.9 - 0.3 * k as f64, a]);
    }
    icon.background = [0.1, 0.1, 0.1, 1.0];
    check("solid icon (over)", &icon);
    // Half outside the image on the left and on the top.
    for sh in &mut icon.shapes {
        for c in &mut sh.contours {
            for seg in c.iter_mut() {
                *seg = seg.map(|p| [p[0] - 30.5, p[1] - 20.25]);
            }
        }
    }
    check("solid icon, cut off (over)", &icon);
}

/// The coverage masks (`polyraster render --coverage`, the benchmark's renders) against the
/// reference, every shape made opaque so that coverage is the reference's alpha: the box
/// filter's area paths (`Cutter::walk_area`, `Cutter::walk_cubic` and `Cutter::walk_high` for
/// quadratics, cubics and degrees 4 to 7, `Cutter::cut_line_ends` for lines, `Cutter::walk_conic`
/// for conics) and the tent's part-and-kernel path, at scale 1 and, for the scenes of lines,
/// quadratics and cubics, 3.
#[test]
fn coverage_masks_match_the_reference() {
    const COVERAGE_TOLERANCE: f64 = 1e-11;
    let scenes = [
        ("fig5_fan", generated("fig5_fan"), 1.0),
        ("fig6_star", generated("fig6_star"), 3.0),
        ("fig6_rings", generated("fig6_rings"), 3.0),
        ("gradient_icon", generated("gradient_icon"), 3.0),
        ("shared cubic_flowers", shared("cubic_flowers"), 3.0),
        ("high_degree", generated("high_degree"), 3.0),
        ("fig7_gasket", generated("fig7_gasket"), 1.0),
    ];
    for name in ["box", "tent"] {
        let kernels = filters::by_name(name).expect("standard filter");
        let reference_filter = RefFilter::new(&library::standard_filter(name).expect("standard"));
        for (label, scene, top) in &scenes {
            let scales: &[f64] = match name {
                "box" if *top > 1.0 => &[1.0, *top],
                _ => &[1.0],
            };
            for &scale in scales {
                let mut scene = scene.scaled(scale);
                scene.background = [0.0; 4];
                for shape in &mut scene.shapes {
                    shape.fill = polyraster::scene::Fill::Solid([1.0; 4]);
                }
                let reference = boundary::render(&scene, &reference_filter);
                let mask = render::render_mask(&scene, kernels).expect("renders");
                let err = mask
                    .iter()
                    .zip(&reference)
                    .map(|(m, r)| (m - r[3]).abs())
                    .fold(0.0, f64::max);
                println!("coverage {label:<22} ×{scale} {name:<5} max |error| {err:.1e}");
                assert!(
                    err <= COVERAGE_TOLERANCE,
                    "coverage of {label} ×{scale} with {name}: {err:e}"
                );
            }
        }
    }
}

/// Solid colours summed in RGBA against the reference, the box filter at scale 1 and (but for the conics of Fig. 7, whose
/// reference is slow) 3: one
/// colour for every shape (rendered as one coverage drained times the colour,
/// `Accumulator::drain_scaled`) and a colour per shape (each shape's box-filter area path times
/// its colour into the colour accumulator, `ColourAccumulator::add_area`), both with a
/// background; and the one-colour image is the colour times the coverage mask.
#[test]
fn solid_colours_summed_match_the_reference() {
    use polyraster::scene::{Compose, Fill};
    const TOLERANCE: f64 = 1e-11;
    let kernels = filters::BOX;
    let reference_filter = RefFilter::new(&library::standard_filter("box").expect("box"));
    let colour = [0.3, 0.55, 0.125, 0.75];
    let both: &[f64] = &[1.0, 3.0];
    for (name, scales) in [
        ("fig6_star", both),
        ("fig6_rings", both),
        ("high_degree", both),
        ("fig7_gasket", &[1.0]),
    ] {
        for &scale in scales {
            for one_colour in [true, false] {
                let mut scene = generated(name).scaled(scale);
                scene.compose = Compose::Sum;
                scene.background = [0.05, 0.1, 0.2, 0.25];
                let n = scene.shapes.len() as f64;
                for (k, shape) in scene.shapes.iter_mut().enumerate() {
                    let t = k as f64 / n;
                    shape.fill = Fill::Solid(if one_colour {
                        colour
                    } else {
                        [0.9 * t, 0.5 - 0.4 * t, 0.25, 0.5 + 0.5 * t]
                    });
                }
                let reference = boundary::render(&scene, &reference_filter);
                let image = render::render(&scene, kernels).expect("renders");
                let err = image
                    .pixels
                    .iter()
                    .zip(&reference)
                    .flat_map(|(a, b)| (0..4).map(move |k| (a[k] - b[k]).abs()))
                    .fold(0.0, f64::max);
                println!(
                    "summed {name:<12} ×{scale} one colour {one_colour:<5} max |error| {err:.1e}"
                );
                assert!(
                    err <= TOLERANCE,
                    "{name} ×{scale}, one colour {one_colour}: {err:e}"
                );
                if one_colour {
                    // Independently of the reference: the coverage mask of the same shapes
                    // (opaque, no background) times the colour, over the background.
                    scene.background = [0.0; 4];
                    let b = [0.05, 0.1, 0.2, 0.25];
                    for shape in &mut scene.shapes {
                        shape.fill = Fill::Solid([1.0; 4]);
                    }
                    // Fills are straight RGBA, the background too; both premultiplied,
                    // the sum composited over the background.
                    let mask = render::render_mask(&scene, kernels).expect("renders");
                    let c = colour;
                    let c = [c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]];
                    let b = [b[0] * b[3], b[1] * b[3], b[2] * b[3], b[3]];
                    for (p, m) in image.pixels.iter().zip(&mask) {
                        for k in 0..4 {
                            let want = c[k] * m + (1.0 - c[3] * m) * b[k];
                            assert!(
                                (p[k] - want).abs() <= 1e-14,
                                "{name} ×{scale}: {p:?} vs {want} from coverage {m}"
                            );
                        }
                    }
                }
            }
        }
    }
}
