//! The built-in demo image: every standard filter's footprint `h(u, v)` over `[-3, 3]²`,
//! evaluated from its exact pieces (positive lobes grey to white, negative lobes red).

use crate::filters;
use crate::library::standard_filter;

const TILE: u32 = 112;
const COLUMNS: u32 = 5;
const EXTENT: f64 = 3.2;

/// Renders the demo.
pub fn render() -> image::RgbaImage {
    let all = filters::standard();
    let rows = (all.len() as u32).div_ceil(COLUMNS);
    let mut img =
        image::RgbaImage::from_pixel(TILE * COLUMNS, TILE * rows, image::Rgba([16, 16, 24, 255]));
    for (k, kernels) in all.iter().enumerate() {
        let f = standard_filter(kernels.info().name).expect("standard filters build");
        let peak = f.value_f64(0.0, 0.0).abs().max(1e-300);
        let (ox, oy) = ((k as u32 % COLUMNS) * TILE, (k as u32 / COLUMNS) * TILE);
        for py in 0..TILE {
            for px in 0..TILE {
                let u = ((px as f64 + 0.5) / TILE as f64 * 2.0 - 1.0) * EXTENT;
                let v = ((py as f64 + 0.5) / TILE as f64 * 2.0 - 1.0) * EXTENT;
                let h = f.value_f64(u, v) / peak;
                // A gentle gamma so that small lobes show.
                let s = h.abs().powf(0.5).min(1.0);
                let c = if h >= 0.0 {
                    [
                        (40.0 + 215.0 * s) as u8,
                        (40.0 + 215.0 * s) as u8,
                        (48.0 + 207.0 * s) as u8,
                    ]
                } else {
                    [(40.0 + 215.0 * s) as u8, 40, 40]
                };
                img.put_pixel(ox + px, oy + py, image::Rgba([c[0], c[1], c[2], 255]));
            }
        }
    }
    img
}
