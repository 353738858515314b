//! Image output through the `image` crate, written atomically (temporary file, then rename),
//! so that a failure never leaves a partial file.

use crate::render::Image;
use std::path::Path;

/// Runs `save` on a temporary file beside `path`, then renames it over `path`; on failure the
/// temporary file is removed and `path` is untouched.
fn save_atomic(
    path: &Path,
    save: impl FnOnce(&Path) -> image::ImageResult<()>,
) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.partial", name.to_string_lossy()));
    let result = save(&tmp)
        .map_err(|e| e.to_string())
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

/// Writes a text file atomically.
pub fn write_text_atomic(text: &str, path: &Path) -> Result<(), String> {
    save_atomic(path, |tmp| {
        std::fs::write(tmp, text).map_err(image::ImageError::IoError)
    })
}

/// Writes an 8-bit RGBA image as PNG.
pub fn write_png_atomic(img: &image::RgbaImage, path: &Path) -> Result<(), String> {
    save_atomic(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
    })
}

/// 8-bit straight RGBA from premultiplied float: clamped to [0, 1], un-premultiplied, ×255,
/// rounded.
pub fn to_rgba8(img: &Image) -> image::RgbaImage {
    let mut out = image::RgbaImage::new(img.width as u32, img.height as u32);
    for (k, px) in img.pixels.iter().enumerate() {
        let a = px[3].clamp(0.0, 1.0);
        let c = |v: f64| -> u8 {
            let straight = if a > 0.0 {
                (v.clamp(0.0, 1.0) / a).min(1.0)
            } else {
                0.0
            };
            (straight * 255.0).round() as u8
        };
        let (x, y) = ((k % img.width) as u32, (k / img.width) as u32);
        out.put_pixel(
            x,
            y,
            image::Rgba([c(px[0]), c(px[1]), c(px[2]), (a * 255.0).round() as u8]),
        );
    }
    out
}

/// Writes `img` to `path` as PNG (8-bit, straight alpha) or OpenEXR (32-bit float,
/// premultiplied, unclamped), chosen by the extension; atomically.
pub fn write_image(img: &Image, path: &Path) -> Result<(), String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => write_png_atomic(&to_rgba8(img), path),
        Some("exr") => {
            let mut f = image::Rgba32FImage::new(img.width as u32, img.height as u32);
            for (k, px) in img.pixels.iter().enumerate() {
                let (x, y) = ((k % img.width) as u32, (k / img.width) as u32);
                f.put_pixel(x, y, image::Rgba(px.map(|v| v as f32)));
            }
            let f = image::DynamicImage::ImageRgba32F(f);
            save_atomic(path, |tmp| {
                f.save_with_format(tmp, image::ImageFormat::OpenExr)
            })
        }
        _ => Err(format!(
            "{}: the output must end in .png or .exr",
            path.display()
        )),
    }
}

/// Writes a single-channel coverage mask: PNG as 8-bit grey (clamped to [0, 1], ×255,
/// rounded), OpenEXR as one 32-bit float channel `Y`, unclamped; atomically.
pub fn write_mask(values: &[f64], width: usize, height: usize, path: &Path) -> Result<(), String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let img = image::GrayImage::from_fn(width as u32, height as u32, |x, y| {
                let v = values[y as usize * width + x as usize];
                image::Luma([(v.clamp(0.0, 1.0) * 255.0).round() as u8])
            });
            save_atomic(path, |tmp| {
                img.save_with_format(tmp, image::ImageFormat::Png)
            })
        }
        Some("exr") => {
            use exr::prelude::*;
            let channels = SpecificChannels::build()
                .with_channel("Y")
                .with_pixel_fn(|p: Vec2<usize>| (values[p.1 * width + p.0] as f32,));
            let img = Image::from_channels((width, height), channels);
            save_atomic(path, |tmp| {
                img.write()
                    .to_file(tmp)
                    .map_err(|e| image::ImageError::IoError(std::io::Error::other(e.to_string())))
            })
        }
        _ => Err(format!(
            "{}: the output must end in .png or .exr",
            path.display()
        )),
    }
}
