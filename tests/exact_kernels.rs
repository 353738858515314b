//! Every generated kernel of every standard filter against an exact rational evaluation of the
//! same integrals by an independent route (see `polyraster_tests`): several hundred random
//! Bézier segments of each degree, and conics of weights from 1e-3 to 1e3 against adaptive
//! Gauss–Kronrod quadrature and closed forms.

// Pieces × parts are compared by index against parallel arrays.
#![allow(clippy::needless_range_loop)]

use filter_compiler::filter::Filter;
use filter_compiler::spec::Library;
use polyraster::kernel::FilterKernels;
use polyraster_tests::{
    ExactMoments, PARTS, Prepared, PreparedPropagation, R, Rng, Term, antiderivative_terms, f,
    gauss_kronrod, prepare, prepare_propagation,
};

const FILTERS_TOML: &str = include_str!("../filters.toml");

/// Control points are integers over this scale (exact in f64).
const SCALE: i64 = 64;

/// Exact definition of a compiled filter, with its pieces as term lists, in the kernel's piece
/// order.
struct Reference {
    kernels: &'static dyn FilterKernels,
    pieces: Vec<Vec<Term>>,
    /// `F_part` of every piece, prepared for exact combination with scale-64 moments.
    prepared: Vec<[Prepared; PARTS]>,
    /// The propagated polynomial of `F_part` of every piece.
    propagation: Vec<[PreparedPropagation; PARTS]>,
    /// max |h| (sampled), the scale of the tolerance.
    peak: f64,
}

fn references() -> Vec<Reference> {
    let lib = Library::parse(FILTERS_TOML).expect("standard library parses");
    polyraster::filters::standard()
        .iter()
        .map(|k| {
            let info = k.info();
            let filter: Filter = lib.build(info.name).expect("standard filter builds");
            let order: Vec<(i32, i32)> = filter
                .pieces
                .iter()
                .map(|p| (p.i as i32, p.j as i32))
                .collect();
            assert_eq!(order, info.pieces, "{}: piece order", info.name);
            let pieces: Vec<Vec<Term>> = filter
                .pieces
                .iter()
                .map(|p| {
                    p.poly
                        .terms()
                        .map(|(e, c)| (e[0], e[1], c.clone()))
                        .collect()
                })
                .collect();
            let r = filter.radius();
            let r = f(&r);
            let mut peak: f64 = 0.0;
            for i in 0..=100 {
                for j in 0..=100 {
                    let u = -r + 2.0 * r * i as f64 / 100.0;
                    let v = -r + 2.0 * r * j as f64 / 100.0;
                    peak = peak.max(filter.value_f64(u, v).abs());
                }
            }
            let prepared = pieces
                .iter()
                .map(|h| {
                    core::array::from_fn(|part| prepare(&antiderivative_terms(h, part), SCALE))
                })
                .collect();
            let propagation = pieces
                .iter()
                .map(|h| {
                    core::array::from_fn(|part| {
                        prepare_propagation(&antiderivative_terms(h, part), SCALE)
                    })
                })
                .collect();
            Reference {
                kernels: *k,
                pieces,
                prepared,
                propagation,
                peak,
            }
        })
        .collect()
}

fn max_powers(refs: &[Reference]) -> (u32, u32) {
    let mut amax = 0;
    let mut bmax = 0;
    for r in refs {
        for p in &r.pieces {
            for part in 0..PARTS {
                for (a, b, _) in antiderivative_terms(p, part) {
                    amax = amax.max(a);
                    bmax = bmax.max(b);
                }
            }
        }
    }
    (amax, bmax)
}

fn check(name: &str, what: &str, got: f64, want: &R, tol: f64, worst: &mut f64) {
    let w = f(want);
    let err = (got - w).abs();
    *worst = worst.max(err / tol * 1e-12);
    assert!(
        err <= tol,
        "{name} {what}: kernel {got:e}, exact {w:e}, error {err:e} > {tol:e}"
    );
}

#[test]
fn bezier_kernels_match_exact_rational_integrals() {
    let refs = references();
    let (amax, bmax) = max_powers(&refs);
    let scale = SCALE;
    let mut rng = Rng(0x5eed_0001);
    let max_degree = refs
        .iter()
        .map(|r| r.kernels.info().max_curve_degree)
        .min()
        .unwrap();
    assert!(max_degree >= 7, "kernels up to degree 7 at least");
    let mut worst = vec![0.0f64; refs.len()];
    for n in 1..=max_degree {
        let count = if n <= 3 { 300 } else { 200 };
        for _ in 0..count {
            // Control points k/64 in [-1/2, 3/2]²: exact in f64, spilling out of the cell.
            let xs: Vec<i64> = (0..=n).map(|_| rng.int(-32, 96)).collect();
            let ys: Vec<i64> = (0..=n).map(|_| rng.int(-32, 96)).collect();
            let pts: Vec<[f64; 2]> = xs
                .iter()
                .zip(&ys)
                .map(|(&x, &y)| [x as f64 / scale as f64, y as f64 / scale as f64])
                .collect();
            let moments = ExactMoments::bezier(&xs, &ys, scale, amax, bmax);
            for (ri, r) in refs.iter().enumerate() {
                let np = r.pieces.len();
                let name = r.kernels.info().name;
                let tol = 1e-12 * r.peak;
                let mut solid = vec![0.0; np];
                let mut linear = vec![[0.0; 3]; np];
                let mut psolid = vec![0.0; np];
                let mut plinear = vec![[0.0; 3]; np];
                let mut quadratic = vec![[0.0; 6]; np];
                let mut pquadratic = vec![[0.0; 6]; np];
                let (y0, y1) = (pts[0][1], pts[n][1]);
                r.kernels.bezier_solid(&pts, &mut solid);
                r.kernels.bezier_linear(&pts, &mut linear);
                r.kernels.bezier_quadratic(&pts, &mut quadratic);
                r.kernels.propagate_solid(y0, y1, &mut psolid);
                r.kernels.propagate_linear(y0, y1, &mut plinear);
                r.kernels.propagate_quadratic(y0, y1, &mut pquadratic);
                for p in 0..np {
                    for part in 0..PARTS {
                        let exact = moments.combine(&r.prepared[p][part]);
                        let what = format!("degree {n} piece {p} part {part}");
                        check(name, &what, quadratic[p][part], &exact, tol, &mut worst[ri]);
                        if part < 3 {
                            check(name, &what, linear[p][part], &exact, tol, &mut worst[ri]);
                        }
                        if part == 0 {
                            check(name, &what, solid[p], &exact, tol, &mut worst[ri]);
                        }
                        let prop = r.propagation[p][part].eval(ys[0], ys[n]);
                        let pwhat = format!("{what} propagated");
                        check(
                            name,
                            &pwhat,
                            pquadratic[p][part],
                            &prop,
                            tol,
                            &mut worst[ri],
                        );
                        if part >= 3 {
                            continue;
                        }
                        check(name, &pwhat, plinear[p][part], &prop, tol, &mut worst[ri]);
                        if part == 0 {
                            check(
                                name,
                                &format!("{what} propagated"),
                                psolid[p],
                                &prop,
                                tol,
                                &mut worst[ri],
                            );
                        }
                    }
                }
            }
        }
    }
    for (r, w) in refs.iter().zip(&worst) {
        eprintln!(
            "{:>18}: worst Bézier error {:.2e} of the peak",
            r.kernels.info().name,
            w
        );
    }
}

/// A conic in standard form evaluated directly (the reference's own formulas).
fn conic_point(p: &[[f64; 2]; 3], w: f64, t: f64) -> ([f64; 2], f64) {
    let (b0, b1, b2) = ((1.0 - t) * (1.0 - t), 2.0 * w * t * (1.0 - t), t * t);
    let (d0, d1, d2) = (-2.0 * (1.0 - t), 2.0 * w * (1.0 - 2.0 * t), 2.0 * t);
    let den = b0 + b1 + b2;
    let dden = d0 + d1 + d2;
    let x = (b0 * p[0][0] + b1 * p[1][0] + b2 * p[2][0]) / den;
    let ny = b0 * p[0][1] + b1 * p[1][1] + b2 * p[2][1];
    let dny = d0 * p[0][1] + d1 * p[1][1] + d2 * p[2][1];
    let y = ny / den;
    let dy = (dny * den - ny * dden) / (den * den);
    ([x, y], dy)
}

/// All moments `∫ x^a y^b dy`, `a ≤ amax`, `b ≤ bmax`, of a conic by adaptive quadrature.
fn conic_moments(p: &[[f64; 2]; 3], w: f64, amax: u32, bmax: u32) -> Vec<Vec<f64>> {
    let (na, nb) = (amax as usize + 1, bmax as usize + 1);
    let integrand = |t: f64, out: &mut [f64]| {
        let ([x, y], dy) = conic_point(p, w, t);
        let mut xa = 1.0;
        for a in 0..na {
            let mut yb = xa * dy;
            for b in 0..nb {
                out[a * nb + b] = yb;
                yb *= y;
            }
            xa *= x;
        }
    };
    let flat = gauss_kronrod(&integrand, na * nb, 0.0, 1.0, 1e-15);
    flat.chunks(nb).map(<[f64]>::to_vec).collect()
}

fn combine_f64(m: &[Vec<f64>], terms: &[Term]) -> f64 {
    terms
        .iter()
        .map(|(a, b, c)| f(c) * m[*a as usize][*b as usize])
        .sum()
}

#[test]
fn conic_kernels_match_high_accuracy_quadrature_for_all_weights() {
    let refs = references();
    let (amax, bmax) = max_powers(&refs);
    let mut rng = Rng(0x5eed_0002);
    let mut weights = vec![
        1e-3,
        1e-2,
        0.1,
        0.5,
        std::f64::consts::FRAC_1_SQRT_2,
        1.0 - 1e-9,
        1.0,
        1.0 + 1e-9,
        1.5,
        3.0,
        10.0,
        100.0,
        1e3,
    ];
    for _ in 0..40 {
        weights.push(10f64.powf(-3.0 + 6.0 * rng.unit()));
    }
    let mut worst = vec![0.0f64; refs.len()];
    let mut cases = 0;
    for &w in &weights {
        for _ in 0..6 {
            let p: [[f64; 2]; 3] = core::array::from_fn(|_| {
                [
                    rng.int(-32, 96) as f64 / 64.0,
                    rng.int(-32, 96) as f64 / 64.0,
                ]
            });
            let m = conic_moments(&p, w, amax, bmax);
            cases += 1;
            for (ri, r) in refs.iter().enumerate() {
                let np = r.pieces.len();
                let name = r.kernels.info().name;
                let tol = 1e-12 * r.peak;
                let mut solid = vec![0.0; np];
                let mut linear = vec![[0.0; 3]; np];
                let mut quadratic = vec![[0.0; 6]; np];
                r.kernels.conic_solid(&p, w, &mut solid);
                r.kernels.conic_linear(&p, w, &mut linear);
                r.kernels.conic_quadratic(&p, w, &mut quadratic);
                for (pi, h) in r.pieces.iter().enumerate() {
                    for part in 0..PARTS {
                        let want = combine_f64(&m, &antiderivative_terms(h, part));
                        let err = (quadratic[pi][part] - want).abs();
                        worst[ri] = worst[ri].max(err / r.peak);
                        assert!(
                            err <= tol,
                            "{name} conic w={w} piece {pi} part {part}: kernel {:e}, reference {want:e}, error {err:e}",
                            quadratic[pi][part]
                        );
                        if part >= 3 {
                            continue;
                        }
                        assert!(
                            (linear[pi][part] - want).abs() <= tol,
                            "{name} conic linear w={w} piece {pi} part {part}"
                        );
                        if part == 0 {
                            assert!((solid[pi] - want).abs() <= tol, "{name} conic solid w={w}");
                        }
                    }
                }
            }
        }
    }
    assert!(cases >= 300);
    for (r, w) in refs.iter().zip(&worst) {
        eprintln!(
            "{:>18}: worst conic error {:.2e} of the peak",
            r.kernels.info().name,
            w
        );
    }
}

#[test]
fn conic_with_unit_weight_is_the_quadratic_bezier_exactly() {
    let refs = references();
    let (amax, bmax) = max_powers(&refs);
    let mut rng = Rng(0x5eed_0003);
    for _ in 0..50 {
        let xs: Vec<i64> = (0..3).map(|_| rng.int(-32, 96)).collect();
        let ys: Vec<i64> = (0..3).map(|_| rng.int(-32, 96)).collect();
        let p: [[f64; 2]; 3] = core::array::from_fn(|k| [xs[k] as f64 / 64.0, ys[k] as f64 / 64.0]);
        let moments = ExactMoments::bezier(&xs, &ys, SCALE, amax, bmax);
        for r in &refs {
            let mut linear = vec![[0.0; 3]; r.pieces.len()];
            r.kernels.conic_linear(&p, 1.0, &mut linear);
            for pi in 0..r.pieces.len() {
                for part in 0..3 {
                    let exact = f(&moments.combine(&r.prepared[pi][part]));
                    assert!(
                        (linear[pi][part] - exact).abs() <= 1e-13 * r.peak,
                        "{} piece {pi}",
                        r.kernels.info().name
                    );
                }
            }
        }
    }
}

#[test]
fn box_filter_on_circle_arcs_gives_the_closed_form_areas() {
    // ∫ x dy over the unit circle's arc from angle 0 to θ is θ/2 + sin(2θ)/4. The arc's
    // standard-form conic has end points on the circle, middle control point (1, tan(θ/2)) where
    // the end tangents meet, and w = cos(θ/2).
    let b = polyraster::filters::BOX;
    let mut out = [0.0];
    for k in 1..=60 {
        let theta = k as f64 * 0.05;
        let half = theta / 2.0;
        let pts = [[1.0, 0.0], [1.0, half.tan()], [theta.cos(), theta.sin()]];
        b.conic_solid(&pts, half.cos(), &mut out);
        let want = theta / 2.0 + (2.0 * theta).sin() / 4.0;
        assert!(
            (out[0] - want).abs() < 4e-15,
            "θ = {theta}: {} vs {want}",
            out[0]
        );
    }
}
