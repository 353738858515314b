//! The SVG loader on arbitrary bytes (plain or gzip): a clear error or a document, never a
//! panic; documents are rendered at most 32 × 32 with the box filter, every value finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polyraster::filters;
use polyraster::svg::{OutputSize, parse};

fuzz_target!(|data: &[u8]| {
    let Ok(doc) = parse(data, None, OutputSize::Fit(32, 32)) else {
        return;
    };
    let img = doc.render(filters::BOX).expect("a loaded document renders");
    assert!(img.pixels.iter().flatten().all(|v| v.is_finite()));
});
