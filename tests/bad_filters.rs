//! Malformed filter definitions: a clear error naming the place, never a panic.

use filter_compiler::spec::Library;
use polyraster_tests::Rng;

fn build(text: &str) -> Result<usize, String> {
    let lib = Library::parse(text).map_err(|e| e.to_string())?;
    lib.build_all().map(|v| v.len()).map_err(|e| e.to_string())
}

#[test]
fn malformed_definitions_have_clear_errors() {
    let cases: &[(&str, &str)] = &[
        (
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 0, poly = \"1 +\" } ] }",
            "filters.f.separable.pieces[0].poly: in \"1 +\": unexpected end of expression",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = \"a\", to = 0, poly = \"1\" } ] }",
            "filters.f.separable.pieces[0].from: \"a\" is not a rational",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = 0, to = -1, poly = \"1\" } ] }",
            "empty or reversed",
        ),
        (
            // fuzz/filters_toml, a timeout: a cell 11 million pixels tall.
            "[filters.f]\ncells = [ { x = [-8, 0], y = [-11111111, 0], poly = \"1\" } ]",
            "filters.f.cells[0].y[0]: -11111111 is outside the largest support, ±8 pixels",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = -9, to = 0, poly = \"1\" } ] }",
            "filters.f.separable.pieces[0].from: -9 is outside the largest support",
        ),
        (
            "[filters.f]\nseparable = { pieces = [] }",
            "filters.f.separable.pieces: a filter needs at least one piece",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"1\" }, { from = 0, to = 2, poly = \"1\" } ] }",
            "overlaps the previous piece",
        ),
        (
            "[filters.f]\nseparable = { family = \"bspline\" }",
            "needs `degree`",
        ),
        (
            "[filters.f]\nseparable = { family = \"bspline\", degree = 99 }",
            "filters.f.separable.degree: the B-spline degree must be an integer from 0 to 8",
        ),
        (
            "[filters.f]\nseparable = { fit = \"lanczos\" }",
            "needs `a`",
        ),
        (
            "[filters.f]\nseparable = { fit = \"gaussian\", sigma = \"-1\" }",
            "sigma must be positive",
        ),
        (
            "[filters.f]\nseparable = { fit = \"spline\" }",
            "unknown separable fit \"spline\"",
        ),
        (
            "[filters.f]\nradial = { fit = \"jinc-jinc\", radius = 0 }",
            "filters.f.radial.radius: the radius must be an integer from 1 to 8",
        ),
        (
            "[filters.f]\nradial = { fit = \"bessel\", radius = 2 }",
            "unknown radial fit",
        ),
        (
            "[filters.f]\nradial = { fit = \"jinc-jinc\", radius = 2, total_degree = 1 }",
            "filters.f.radial",
        ),
        (
            "[filters.f]\ncells = [ { x = [0, 1, 2], y = [0, 1], poly = \"1\" } ]",
            "filters.f.cells[0].x: a cell range is [from, to]",
        ),
        (
            "[filters.f]\ncells = [ { x = [0, 1], y = [0, 1], poly = \"x*y*q\" } ]",
            "unknown variable 'q'",
        ),
        (
            "[filters.f]\ncells = []",
            "a filter needs at least one cell",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"1\" } ] }\nradial = { fit = \"jinc-jinc\", radius = 2 }",
            "exactly one of",
        ),
        (
            "[filters.f]\nseparable = { family = \"bspline\", degree = 2, fit = \"lanczos\" }",
            "exactly one of `pieces`, `family` or `fit`",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"1\", extra = 1 } ] }",
            "unknown field `extra`",
        ),
        (
            "[limits]\nmax_filter_degree = -1",
            "limits.max_filter_degree",
        ),
        ("filters = 3", "invalid type"),
        (
            "[filters.f]\nseparable = { pieces = [ { from = 1e400, to = 1, poly = \"1\" } ] }",
            "",
        ),
        (
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"x^100\" } ] }",
            "exponent 100 is too large",
        ),
    ];
    for (text, want) in cases {
        match build(text) {
            Ok(n) => panic!("{text:?} built {n} filters"),
            Err(e) => assert!(
                e.contains(want),
                "{text:?}: error {e:?} does not mention {want:?}"
            ),
        }
    }
}

#[test]
fn mutated_libraries_never_panic() {
    // Random byte-level mutations of the standard library: every outcome is Ok or a message.
    let base = include_str!("../filters.toml").as_bytes().to_vec();
    let alphabet = b"[]{}=,.\"'-+*/^()0123456789xyz \n#abcdefghijklmnopqrstuvw_";
    let mut rng = Rng(99);
    for _ in 0..120 {
        let mut t = base.clone();
        for _ in 0..rng.int(1, 6) {
            let at = rng.int(0, t.len() as i64 - 1) as usize;
            match rng.int(0, 2) {
                0 => {
                    t.remove(at);
                }
                1 => t.insert(at, alphabet[rng.int(0, alphabet.len() as i64 - 1) as usize]),
                _ => t[at] = alphabet[rng.int(0, alphabet.len() as i64 - 1) as usize],
            }
        }
        if let Ok(text) = String::from_utf8(t) {
            let r = std::panic::catch_unwind(|| build(&text));
            assert!(r.is_ok(), "panic on mutated library:\n{text}");
            if let Ok(Err(e)) = r {
                assert!(!e.is_empty());
            }
        }
    }
}
