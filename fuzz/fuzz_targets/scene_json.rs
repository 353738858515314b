//! The native scene reader on arbitrary bytes: a clear error or a scene, never a panic; small
//! scenes are also rendered (box filter), and every value must be finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polyraster::{filters, render, scene};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(s) = scene::parse(text, 7) else {
        return;
    };
    if scene::check_pixel_budget(s.width, s.height, 4096).is_err() {
        return;
    }
    let img = render::render(&s, filters::BOX).expect("a parsed scene renders");
    assert!(img.pixels.iter().flatten().all(|v| v.is_finite()));
});
