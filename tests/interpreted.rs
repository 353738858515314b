//! Run-time filters (interpreted plans) agree with the compiled kernels of the same filter
//! within 1e-12, for every standard filter, curve kind and variant.

use filter_compiler::spec::Library;
use polyraster::interp::Interpreted;
use polyraster::kernel::FilterKernels;
use polyraster_tests::Rng;

#[test]
fn interpreted_filters_agree_with_compiled_kernels() {
    let lib = Library::parse(polyraster::library::FILTERS_TOML).unwrap();
    let mut rng = Rng(77);
    for compiled in polyraster::filters::standard() {
        let f = lib.build(compiled.info().name).unwrap();
        let run = Interpreted::new(&f);
        assert_eq!(run.info().pieces, compiled.info().pieces);
        let np = f.pieces.len();
        let close = |a: &[f64], b: &[f64], what: &str| {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= 1e-12, "{} {what}: {x} vs {y}", f.name);
            }
        };
        for n in 1..=7 {
            for _ in 0..20 {
                let pts: Vec<[f64; 2]> = (0..=n)
                    .map(|_| [rng.unit() * 1.5 - 0.25, rng.unit() * 1.5 - 0.25])
                    .collect();
                let (mut a, mut b) = (vec![0.0; np], vec![0.0; np]);
                run.bezier_solid(&pts, &mut a);
                compiled.bezier_solid(&pts, &mut b);
                close(&a, &b, "bezier solid");
                let (mut a3, mut b3) = (vec![[0.0; 3]; np], vec![[0.0; 3]; np]);
                run.bezier_linear(&pts, &mut a3);
                compiled.bezier_linear(&pts, &mut b3);
                close(a3.as_flattened(), b3.as_flattened(), "bezier linear");
                run.propagate_linear(pts[0][1], pts[n][1], &mut a3);
                compiled.propagate_linear(pts[0][1], pts[n][1], &mut b3);
                close(a3.as_flattened(), b3.as_flattened(), "propagate linear");
                let (mut a6, mut b6) = (vec![[0.0; 6]; np], vec![[0.0; 6]; np]);
                run.bezier_quadratic(&pts, &mut a6);
                compiled.bezier_quadratic(&pts, &mut b6);
                close(a6.as_flattened(), b6.as_flattened(), "bezier quadratic");
                run.propagate_quadratic(pts[0][1], pts[n][1], &mut a6);
                compiled.propagate_quadratic(pts[0][1], pts[n][1], &mut b6);
                close(a6.as_flattened(), b6.as_flattened(), "propagate quadratic");
                run.propagate_solid(pts[0][1], pts[n][1], &mut a);
                compiled.propagate_solid(pts[0][1], pts[n][1], &mut b);
                close(&a, &b, "propagate solid");
            }
        }
        for w in [1e-3, 0.5, 1.0, 1.0 + 1e-9, 7.0, 1e3] {
            let p: [[f64; 2]; 3] = core::array::from_fn(|_| [rng.unit(), rng.unit()]);
            let (mut a3, mut b3) = (vec![[0.0; 3]; np], vec![[0.0; 3]; np]);
            run.conic_linear(&p, w, &mut a3);
            compiled.conic_linear(&p, w, &mut b3);
            close(a3.as_flattened(), b3.as_flattened(), "conic linear");
            let (mut a6, mut b6) = (vec![[0.0; 6]; np], vec![[0.0; 6]; np]);
            run.conic_quadratic(&p, w, &mut a6);
            compiled.conic_quadratic(&p, w, &mut b6);
            close(a6.as_flattened(), b6.as_flattened(), "conic quadratic");
            let (mut a, mut b) = (vec![0.0; np], vec![0.0; np]);
            run.conic_solid(&p, w, &mut a);
            compiled.conic_solid(&p, w, &mut b);
            close(&a, &b, "conic solid");
        }
    }
}
