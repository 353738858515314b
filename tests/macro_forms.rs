//! The three forms of `filter!()`: by name, from a TOML file, inline.

use polyraster::filter;
use polyraster::kernel::FilterKernels;
use polyraster_tests::Rng;

static HAND_TENT: &dyn FilterKernels = &filter!(hand_tent {
    description = "tent written out by hand",
    separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" },
                             { from = 0, to = 1, poly = "1 - x" } ] },
});

static PYRAMID: &dyn FilterKernels = &filter!(pyramid from "data/pyramid.toml");

fn random_segments(n: usize) -> Vec<Vec<[f64; 2]>> {
    let mut rng = Rng(7);
    (0..200)
        .map(|_| {
            (0..=n)
                .map(|_| [rng.unit() * 1.5 - 0.25, rng.unit() * 1.5 - 0.25])
                .collect()
        })
        .collect()
}

#[test]
fn inline_tent_is_bitwise_the_builtin_tent() {
    let tent = polyraster::filters::TENT;
    assert_eq!(HAND_TENT.info().pieces, tent.info().pieces);
    assert_eq!(HAND_TENT.info().description, "tent written out by hand");
    for n in 1..=7 {
        for seg in random_segments(n) {
            let (mut a, mut b) = ([[0.0; 3]; 4], [[0.0; 3]; 4]);
            HAND_TENT.bezier_linear(&seg, &mut a);
            tent.bezier_linear(&seg, &mut b);
            assert_eq!(a, b);
            HAND_TENT.propagate_linear(seg[0][1], seg[n][1], &mut a);
            tent.propagate_linear(seg[0][1], seg[n][1], &mut b);
            assert_eq!(a, b);
            let (mut a, mut b) = ([[0.0; 6]; 4], [[0.0; 6]; 4]);
            HAND_TENT.bezier_quadratic(&seg, &mut a);
            tent.bezier_quadratic(&seg, &mut b);
            assert_eq!(a, b);
        }
    }
}

#[test]
fn tent_as_general_cells_from_a_file_agrees_with_the_separable_tent() {
    let tent = polyraster::filters::TENT;
    assert_eq!(PYRAMID.info().kind, polyraster::kernel::FilterKind::General);
    assert_eq!(PYRAMID.info().pieces, tent.info().pieces);
    for n in 1..=7 {
        for seg in random_segments(n) {
            let (mut a, mut b) = ([[0.0; 3]; 4], [[0.0; 3]; 4]);
            PYRAMID.bezier_linear(&seg, &mut a);
            tent.bezier_linear(&seg, &mut b);
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                assert!((x - y).abs() < 1e-14, "{x} vs {y}");
            }
        }
    }
    let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    PYRAMID.conic_solid(&[[0.1, 0.2], [0.9, 0.1], [0.5, 0.8]], 0.8, &mut a);
    tent.conic_solid(&[[0.1, 0.2], [0.9, 0.1], [0.5, 0.8]], 0.8, &mut b);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-14, "{x} vs {y}");
    }
}
