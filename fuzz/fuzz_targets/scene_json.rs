//! The native scene reader on arbitrary bytes: a clear error or a scene, never a panic; small
//! scenes are also rendered (box filter): an error or an image whose every value is finite.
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
    // A parsed scene renders, or is refused with an error (a crossing the overlap resolution
    // cannot take, for instance): never a panic.
    if let Ok(img) = render::render(&s, filters::BOX) {
        assert!(img.pixels.iter().flatten().all(|v| v.is_finite()));
    }
});
