//! Known values of the standard library: exact integrals, Mitchell's piece integrals, the fits'
//! errors against independently computed target functions, and readable inspection output.

use filter_compiler::codegen::CurveKind;
use filter_compiler::filter::{Filter, Structure};
use filter_compiler::poly::{Poly, Q, q, qi};
use filter_compiler::spec::Library;
use std::f64::consts::PI;

fn library() -> Library {
    Library::parse(include_str!("../filters.toml")).expect("standard library parses")
}

#[test]
fn every_standard_filter_integrates_to_exactly_one() {
    let lib = library();
    let names: Vec<&str> = lib.names().collect();
    assert!(names.len() >= 13, "{names:?}");
    for f in lib.build_all().unwrap() {
        // Integrate every piece over its cell independently of Filter::integral.
        let mut total = Q::from_integer(0.into());
        for p in &f.pieces {
            for (e, c) in p.poly.terms() {
                total += c / qi(((e[0] + 1) * (e[1] + 1)) as i64);
            }
        }
        assert_eq!(total, qi(1), "{}", f.name);
    }
    // And the compiled ones are the same set.
    let compiled: Vec<&str> = polyraster::filters::standard()
        .iter()
        .map(|k| k.info().name)
        .collect();
    let mut sorted = compiled.clone();
    sorted.sort();
    assert_eq!(sorted, names);
}

#[test]
fn mitchell_piece_integrals_are_37_72_and_minus_1_72() {
    let f = library().build("mitchell").unwrap();
    let Structure::Separable { kernel } = &f.structure else {
        panic!("separable")
    };
    let integral = |k: &Poly| -> Q {
        k.terms()
            .map(|(e, c)| c / qi(e[0] as i64 + 1))
            .fold(qi(0), |a, b| a + b)
    };
    let by_cell: Vec<(i64, Q)> = kernel.iter().map(|(i, k)| (*i, integral(k))).collect();
    // Cells [-2,-1], [-1,0], [0,1], [1,2] of the centred coordinate.
    assert_eq!(
        by_cell,
        vec![
            (-2, q(-1, 72)),
            (-1, q(37, 72)),
            (0, q(37, 72)),
            (1, q(-1, 72))
        ]
    );
}

fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// J1 by its power series (accurate to ~1e-15 for the arguments used here, |x| < 12).
fn bessel_j1(x: f64) -> f64 {
    let mut term = x / 2.0;
    let mut sum = term;
    for k in 1..60 {
        term *= -(x * x / 4.0) / (k as f64 * (k + 1) as f64);
        sum += term;
    }
    sum
}

fn jinc(r: f64) -> f64 {
    if r == 0.0 {
        1.0
    } else {
        2.0 * bessel_j1(PI * r) / (PI * r)
    }
}

/// max |h − g/∫g| / max(g/∫g) over a grid, with ∫g by the trapezoid rule on a fine grid.
fn fit_error(f: &Filter, g: &dyn Fn(f64, f64) -> f64, radius: f64) -> f64 {
    let n = 600;
    let step = 2.0 * radius / n as f64;
    let mut integral = 0.0;
    for i in 0..=n {
        for j in 0..=n {
            let w =
                if i == 0 || i == n { 0.5 } else { 1.0 } * if j == 0 || j == n { 0.5 } else { 1.0 };
            integral += w * g(-radius + i as f64 * step, -radius + j as f64 * step);
        }
    }
    integral *= step * step;
    let mut worst: f64 = 0.0;
    let m = 240;
    for i in 0..=m {
        for j in 0..=m {
            let (u, v) = (
                -radius + 2.0 * radius * i as f64 / m as f64,
                -radius + 2.0 * radius * j as f64 / m as f64,
            );
            worst = worst.max((f.value_f64(u, v) - g(u, v) / integral).abs());
        }
    }
    worst / (g(0.0, 0.0) / integral)
}

#[test]
fn fitted_filters_are_within_one_percent_of_their_targets() {
    let lib = library();
    let lanczos = |a: f64| {
        move |x: f64| {
            if x.abs() < a {
                sinc(x) * sinc(x / a)
            } else {
                0.0
            }
        }
    };
    let jj = |r0: f64| {
        move |x: f64, y: f64| {
            let r = (x * x + y * y).sqrt();
            if r < r0 {
                jinc(r) * jinc(r * 1.219_669_891_266_504_5 / r0)
            } else {
                0.0
            }
        }
    };
    let gauss = |x: f64| (-x * x / (2.0 * 0.25)).exp();
    // (name, target h(x, y), radius, bound)
    type Case = (&'static str, Box<dyn Fn(f64, f64) -> f64>, f64, f64);
    let cases: Vec<Case> = vec![
        (
            "lanczos2",
            Box::new(move |x, y| lanczos(2.0)(x) * lanczos(2.0)(y)),
            2.0,
            1e-2,
        ),
        (
            "lanczos3",
            Box::new(move |x, y| lanczos(3.0)(x) * lanczos(3.0)(y)),
            3.0,
            1e-2,
        ),
        (
            "gaussian",
            Box::new(move |x, y| gauss(x) * gauss(y)),
            2.0,
            1e-2,
        ),
        ("radial2", Box::new(jj(2.0)), 2.0, 1e-2),
        ("radial3", Box::new(jj(3.0)), 3.0, 1e-2),
        // The paper's total-degree-3 fits cannot reach 1e-2 (see filters.toml).
        ("radial2-cubic", Box::new(jj(2.0)), 2.0, 6e-2),
        ("radial3-cubic", Box::new(jj(3.0)), 3.0, 6e-2),
    ];
    for (name, g, radius, bound) in cases {
        let f = lib.build(name).unwrap();
        let reported = f
            .fit
            .as_ref()
            .expect("fitted filters report their error")
            .max_error;
        let measured = fit_error(&f, &*g, radius);
        eprintln!(
            "{name:>14}: reported fit error {reported:.3e}, measured independently {measured:.3e}"
        );
        assert!(
            reported < bound && measured < bound,
            "{name}: {reported} / {measured}"
        );
        // The report is the true figure, not an underestimate.
        assert!(
            (reported - measured).abs() < 0.15 * measured + 2e-4,
            "{name}: {reported} vs {measured}"
        );
    }
}

#[test]
fn inspection_output_is_valid_rust_and_exact_json() {
    let lib = library();
    for name in ["box", "mitchell", "radial3"] {
        let f = lib.build(name).unwrap();
        for curve in [
            CurveKind::Bezier(1),
            CurveKind::Bezier(3),
            CurveKind::Bezier(7),
            CurveKind::Conic,
        ] {
            let src = filter_compiler::inspect::kernel_source(&f, curve);
            let file: syn::File = syn::parse_str(&src).expect("generated source parses");
            assert!(file.items.len() >= 9, "{name}");
            assert!(
                src.contains("pub fn solid_combine")
                    && src.contains("pub fn linear_propagate")
                    && src.contains("pub fn quadratic_combine")
            );
            let stats = filter_compiler::inspect::kernel_stats(&f, curve);
            assert_eq!(stats.len(), 3);
            // Lines, and the box filter's constant-colour moment of any Bézier, may take
            // their moments in closed form (no quadrature nodes).
            assert!(stats.iter().all(|s| s.moment_flops > 0
                && (s.nodes > 0
                    || curve == CurveKind::Bezier(1)
                    || (name == "box" && s.variant == "solid"))));
        }
        let json = filter_compiler::inspect::pieces_json(&f);
        assert_eq!(json["integral"], "1");
        let pieces = json["pieces"].as_array().unwrap();
        assert_eq!(pieces.len(), f.pieces.len());
        // Coefficients round-trip exactly through their string form.
        for (p, jp) in f.pieces.iter().zip(pieces) {
            for (t, jt) in p.poly.terms().zip(jt_terms(jp)) {
                let c: Q = jt["c"].as_str().unwrap().parse().unwrap();
                assert_eq!(&c, t.1);
            }
        }
    }
}

fn jt_terms(p: &serde_json::Value) -> Vec<serde_json::Value> {
    p["terms"].as_array().unwrap().clone()
}
