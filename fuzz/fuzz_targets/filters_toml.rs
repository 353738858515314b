//! The filter library reader and compiler (the run-time path of `--filters FILE.toml`) on
//! arbitrary text: a clear error or filters, never a panic; each filter built is interpreted
//! on a small disc and must give finite values.
#![no_main]

use filter_compiler::spec::Library;
use libfuzzer_sys::fuzz_target;
use polyraster::curve::Segment;
use polyraster::interp::Interpreted;
use polyraster::scene::{Compose, Fill, FillRule, Scene, Shape};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(lib) = Library::parse(text) else {
        return;
    };
    let names: Vec<String> = lib.names().map(str::to_owned).collect();
    for name in names {
        let Ok(f) = lib.build(&name) else {
            continue;
        };
        let k = Interpreted::new(&f);
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let (c, r) = ([4.0, 4.0], 2.5);
        let q = |dx: f64, dy: f64| [c[0] + dx * r, c[1] + dy * r];
        let disc = vec![
            Segment::Conic([q(1.0, 0.0), q(1.0, 1.0), q(0.0, 1.0)], w),
            Segment::Conic([q(0.0, 1.0), q(-1.0, 1.0), q(-1.0, 0.0)], w),
            Segment::Conic([q(-1.0, 0.0), q(-1.0, -1.0), q(0.0, -1.0)], w),
            Segment::Conic([q(0.0, -1.0), q(1.0, -1.0), q(1.0, 0.0)], w),
        ];
        let scene = Scene {
            width: 8,
            height: 8,
            background: [0.0; 4],
            compose: Compose::Over,
            shapes: vec![Shape {
                fill: Fill::Solid([1.0, 0.5, 0.25, 1.0]),
                fill_rule: FillRule::NonZero,
                contours: vec![disc],
            }],
        };
        let img = polyraster::render::render(&scene, &k).expect("renders");
        assert!(img.pixels.iter().flatten().all(|v| v.is_finite()), "{name}");
    }
});
