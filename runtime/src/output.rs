//! Output: how a mask's or an image's values are stored ([`Sample`]: `f64`, `f32`, `u16` or
//! `u8`, and for RGBA [`Straight8`], converted once from the exact `f64` sums as they are
//! written), and image files (PNG
//! through the `image` crate, OpenEXR through the `exr` crate), written atomically (temporary
//! file, then rename), so that a failure never leaves a partial file.

use crate::render::Image;
use std::path::Path;

/// The type a coverage mask stores per pixel ([`crate::render::render_mask_prepared_into`]),
/// or an RGBA image per channel ([`crate::render::render_prepared_rgba_into`]).
///
/// Every value is computed in `f64` and converted once, when it is written: `f64` keeps it
/// as computed, `f32` rounds it to nearest, `u16` and `u8` clamp it to [0, 1] (filters with
/// negative lobes overshoot), scale it by 65535 or 255 and round half away from zero, the
/// quantization the PNG writer applies. Whichever the type, the mask holds bitwise what
/// converting the `f64` mask afterwards gives; a narrower one writes fewer bytes. Measured
/// (box, one thread): `f32` masks render up to twice as fast as `f64` where the output's
/// stores dominate (mostly empty scenes at high resolution) and level elsewhere. `u8` masks
/// of coverage sums (drained straight from the sweep) take 0.5–1.0× the `f64` time; those of
/// `over` scenes (an `f64` band, quantized when done: two lanes at a time on baseline x86-64)
/// up to 1.7×.
pub trait Sample: Copy + Default + Send + Sync + 'static {
    /// The stored form of the value `v`.
    fn from_f64(v: f64) -> Self;

    /// The stored value as 8-bit grey (PNG): `u8::from_f64` of the value it stands for
    /// (itself for `u8`).
    fn to_u8(self) -> u8;

    /// The stored value as a 32-bit float (OpenEXR).
    fn to_f32(self) -> f32;

    /// `out[k] = from_f64(values[k])` for every `k` (of the shorter).
    #[inline(always)]
    fn from_f64s(out: &mut [Self], values: &[f64]) {
        for (o, &v) in out.iter_mut().zip(values) {
            *o = Self::from_f64(v);
        }
    }

    /// A pixel's `N` premultiplied values (the last its alpha) in stored form: each value's
    /// [`Sample::from_f64`], but for a straight-alpha type ([`Straight8`]), whose colour
    /// channels are un-premultiplied by the pixel's alpha when `N` is 4.
    #[inline(always)]
    fn from_pixel<const N: usize>(px: [f64; N]) -> [Self; N] {
        px.map(Self::from_f64)
    }

    /// [`Sample::from_f64s`] of premultiplied RGBA pixels (`values` whole pixels, four values
    /// each): each pixel's [`Sample::from_pixel`] (the same as `from_f64s` but for
    /// [`Straight8`]).
    #[inline(always)]
    fn from_rgba_f64s(out: &mut [Self], values: &[f64]) {
        Self::from_f64s(out, values)
    }

    /// A band of `f64` samples as the `f64` values they are (rendered into directly); `None`
    /// for other types, which are rendered into an `f64` band and converted.
    #[doc(hidden)]
    fn as_f64s(_band: &mut [Self]) -> Option<&mut [f64]> {
        None
    }
}

impl Sample for f64 {
    #[inline(always)]
    fn from_f64(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        u8::from_f64(self)
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn as_f64s(band: &mut [f64]) -> Option<&mut [f64]> {
        Some(band)
    }
}

impl Sample for f32 {
    #[inline(always)]
    fn from_f64(v: f64) -> f32 {
        v as f32
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        u8::from_f64(f64::from(self))
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
}

/// Just below ½: `⌊s + H⌋` is `round(s)` with ties away from zero for `0 ≤ s < 2⁵²`, where
/// `⌊s + ½⌋` is not (`s = ½ − 2⁻⁵⁴` sums to 1): a tie `k + ½` sums to `k + 1 − 2⁻⁵⁴`, which
/// rounds to `k + 1`, and anything below a tie stays below `k + 1`.
const H: f64 = 0.49999999999999994;

/// `round(clamp(v, 0, 1) × max)` with ties away from zero, as `f64::round` gives it (a
/// library call on baseline x86-64, which has no SSE 4.1), by truncation of `s + H`; NaN
/// gives 0.
#[inline(always)]
fn quantize(v: f64, max: f64) -> u32 {
    let s = if v > 0.0 { v } else { 0.0 };
    let s = if s < 1.0 { s } else { 1.0 } * max;
    (s + H) as u32
}

/// [`quantize`] to bytes, eight at a time: on x86-64 in SSE2 operations (the compiler
/// vectorises the scalar form poorly: the saturating `as` keeps it scalar, and a lane-wise
/// rewrite spilled each byte through the stack). `x = min(1, v) × 255 + H` is `quantize`'s
/// for `v` in `[0, 1]` (the same operations) and truncated toward zero as its `as` does;
/// the packs saturate what lies outside `0 ..= 255`: `v > 1` gives 255 (`min`), `v ≤ 0`
/// gives at most `H` (0) or a negative (0), and NaN (`minpd` passes its second operand, `v`)
/// the conversion's `i32::MIN` (0): bitwise the same bytes as [`quantize`] (tested).
#[inline(always)]
fn quantize_u8x8(v: &[f64; 8]) -> [u8; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; the loads read the eight values of `v` and the
        // store writes the eight bytes of `out` (unaligned forms).
        unsafe {
            let (one, max, h) = (_mm_set1_pd(1.0), _mm_set1_pd(255.0), _mm_set1_pd(H));
            let p = v.as_ptr();
            let q = |k: usize| {
                let s = _mm_min_pd(one, _mm_loadu_pd(p.add(k)));
                _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(s, max), h))
            };
            let lo = _mm_unpacklo_epi64(q(0), q(2));
            let hi = _mm_unpacklo_epi64(q(4), q(6));
            let bytes = _mm_packus_epi16(_mm_packs_epi32(lo, hi), _mm_setzero_si128());
            let mut out = [0u8; 8];
            _mm_storel_epi64(out.as_mut_ptr().cast(), bytes);
            out
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    v.map(|v| quantize(v, 255.0) as u8)
}

impl Sample for u16 {
    #[inline(always)]
    fn from_f64(v: f64) -> u16 {
        quantize(v, 65535.0) as u16
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        u8::from_f64(f64::from(self) / 65535.0)
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        (f64::from(self) / 65535.0) as f32
    }
}

impl Sample for u8 {
    #[inline(always)]
    fn from_f64(v: f64) -> u8 {
        quantize(v, 255.0) as u8
    }
    /// Quantized eight at a time (see `quantize_u8x8`).
    #[inline(always)]
    fn from_f64s(out: &mut [u8], values: &[f64]) {
        let n = out.len().min(values.len());
        let (out, values) = (&mut out[..n], &values[..n]);
        let (oc, orest) = out.as_chunks_mut::<8>();
        let (vc, vrest) = values.as_chunks::<8>();
        for (o, v) in oc.iter_mut().zip(vc) {
            *o = quantize_u8x8(v);
        }
        for (o, &v) in orest.iter_mut().zip(vrest) {
            *o = quantize(v, 255.0) as u8;
        }
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        self
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        (f64::from(self) / 255.0) as f32
    }
}

/// One channel of 8-bit straight (not premultiplied) RGBA, as PNG stores it: a pixel's
/// premultiplied values as [`to_rgba8`] converts them (clamped to [0, 1], the colour channels
/// divided by the alpha, at most 1 and 0 where the alpha is 0, ×255, rounded half away from
/// zero), so an RGBA render into these ([`crate::render::render_prepared_rgba_into`],
/// [`crate::svg::Document::render_rgba_into`]) holds bitwise what [`to_rgba8`] makes of the
/// `f64` image, with no `f64` image: each band converted as it is done, a pixel at a time
/// ([`Sample::from_pixel`], [`Sample::from_rgba_f64s`]). Straight alpha is for RGBA: one
/// value by itself ([`Sample::from_f64`], [`Sample::from_f64s`]) is taken for an alpha, so a
/// mask of these is an 8-bit alpha mask (as `u8`'s, rounded by `f64::round`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(transparent)]
pub struct Straight8(pub u8);

/// An alpha as 8 bits: clamped to [0, 1], ×255, rounded half away from zero.
#[inline(always)]
fn alpha8(a: f64) -> u8 {
    (a.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// A premultiplied pixel as 8-bit straight RGBA ([`to_rgba8`], [`Straight8`]).
#[inline(always)]
fn straight_rgba8(px: [f64; 4]) -> [u8; 4] {
    let a = px[3].clamp(0.0, 1.0);
    let c = |v: f64| -> u8 {
        let straight = if a > 0.0 {
            (v.clamp(0.0, 1.0) / a).min(1.0)
        } else {
            0.0
        };
        (straight * 255.0).round() as u8
    };
    [c(px[0]), c(px[1]), c(px[2]), alpha8(a)]
}

impl Sample for Straight8 {
    /// As an alpha.
    #[inline(always)]
    fn from_f64(v: f64) -> Straight8 {
        Straight8(alpha8(v))
    }
    #[inline(always)]
    fn from_pixel<const N: usize>(px: [f64; N]) -> [Straight8; N] {
        if N == 4 {
            let s = straight_rgba8([px[0], px[1], px[2], px[3]]);
            std::array::from_fn(|k| Straight8(s[k]))
        } else {
            px.map(Self::from_f64)
        }
    }
    #[inline(always)]
    fn from_rgba_f64s(out: &mut [Straight8], values: &[f64]) {
        debug_assert!(out.len().is_multiple_of(4) && values.len().is_multiple_of(4));
        for (o, v) in out
            .as_chunks_mut::<4>()
            .0
            .iter_mut()
            .zip(values.as_chunks::<4>().0)
        {
            *o = Self::from_pixel(*v);
        }
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        self.0
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        (f64::from(self.0) / 255.0) as f32
    }
}

/// Writes 8-bit straight RGBA ([`Straight8`]: `r, g, b, a` a pixel, row-major, `width ×
/// height` pixels) as PNG, atomically: the file [`write_image`] writes for the `f64` image.
pub fn write_straight_png(
    values: &[Straight8],
    width: usize,
    height: usize,
    path: &Path,
) -> Result<(), String> {
    rgba_samples(values.len(), (width, height), path)?;
    // SAFETY: `Straight8` is `repr(transparent)` over `u8`: the same bytes, the same length.
    let bytes = unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<u8>(), values.len()) };
    let (w, h) = (dimension(width, path)?, dimension(height, path)?);
    save_atomic(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            bytes,
            w,
            h,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )
    })
}

/// Whether `n` samples make an RGBA image of `width × height` pixels (else the error).
fn rgba_samples(n: usize, (width, height): (usize, usize), path: &Path) -> Result<(), String> {
    if n != width * height * 4 {
        return Err(format!(
            "{}: {n} samples for a {width} × {height} RGBA image",
            path.display()
        ));
    }
    Ok(())
}

/// An image dimension as the `u32` the PNG writer takes.
fn dimension(n: usize, path: &Path) -> Result<u32, String> {
    u32::try_from(n).map_err(|_| format!("{}: {n} pixels is too large for PNG", path.display()))
}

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
        let (x, y) = ((k % img.width) as u32, (k / img.width) as u32);
        out.put_pixel(x, y, image::Rgba(straight_rgba8(*px)));
    }
    out
}

/// The image file formats written, chosen by the output's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.png`: 8-bit.
    Png,
    /// `.exr`: 32-bit float.
    Exr,
}

/// The format of an output path by its extension (either case), or the error naming the path.
pub fn format(path: &Path) -> Result<Format, String> {
    let ext = path.extension().and_then(|e| e.to_str());
    match ext.map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(Format::Png),
        Some("exr") => Ok(Format::Exr),
        _ => Err(format!(
            "{}: the output must end in .png or .exr",
            path.display()
        )),
    }
}

/// Writes `img` to `path` as PNG (8-bit, straight alpha) or OpenEXR (32-bit float,
/// premultiplied, unclamped), chosen by the extension; atomically.
pub fn write_image(img: &Image, path: &Path) -> Result<(), String> {
    match format(path)? {
        Format::Png => write_png_atomic(&to_rgba8(img), path),
        Format::Exr => write_rgba_exr(img.pixels.as_flattened(), img.width, img.height, path),
    }
}

/// How the OpenEXR files are encoded: the `exr` crate's default (RLE in 64 × 64 tiles) with
/// its tiles in increasing order, so that the same image gives the same file (the blocks are
/// compressed in parallel, and in no set order they were written as they were done).
const EXR_ENCODING: exr::image::Encoding = exr::image::Encoding {
    line_order: exr::meta::attribute::LineOrder::Increasing,
    ..exr::image::Encoding::FAST_LOSSLESS
};

/// Writes premultiplied RGBA samples (`r, g, b, a` a pixel, row-major, `width × height`
/// pixels) as OpenEXR: four 32-bit float channels `R`, `G`, `B`, `A` ([`Sample::to_f32`],
/// unclamped), converted as the encoder reads them (no copy of the image); atomically. The
/// file [`write_image`] writes for the same values.
pub fn write_rgba_exr<T: Sample>(
    values: &[T],
    width: usize,
    height: usize,
    path: &Path,
) -> Result<(), String> {
    use exr::prelude::*;
    rgba_samples(values.len(), (width, height), path)?;
    let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
        let px = &values[(p.1 * width + p.0) * 4..][..4];
        (
            px[0].to_f32(),
            px[1].to_f32(),
            px[2].to_f32(),
            px[3].to_f32(),
        )
    });
    let img = Image::from_encoded_channels((width, height), EXR_ENCODING, channels);
    save_atomic(path, |tmp| img.write().to_file(tmp).map_err(exr_error))
}

/// An `exr` crate error as the `image` crate's, for [`save_atomic`].
fn exr_error(e: exr::error::Error) -> image::ImageError {
    image::ImageError::IoError(std::io::Error::other(e.to_string()))
}

/// Writes a single-channel coverage mask: PNG as 8-bit grey ([`Sample::to_u8`]: clamped to
/// [0, 1], ×255, rounded), OpenEXR as one 32-bit float channel `Y` ([`Sample::to_f32`],
/// unclamped); atomically.
pub fn write_mask<T: Sample>(
    values: &[T],
    width: usize,
    height: usize,
    path: &Path,
) -> Result<(), String> {
    match format(path)? {
        Format::Png => {
            let img = image::GrayImage::from_fn(width as u32, height as u32, |x, y| {
                image::Luma([values[y as usize * width + x as usize].to_u8()])
            });
            save_atomic(path, |tmp| {
                img.save_with_format(tmp, image::ImageFormat::Png)
            })
        }
        Format::Exr => {
            use exr::prelude::*;
            let channels = SpecificChannels::build()
                .with_channel("Y")
                .with_pixel_fn(|p: Vec2<usize>| (values[p.1 * width + p.0].to_f32(),));
            let img = Image::from_encoded_channels((width, height), EXR_ENCODING, channels);
            save_atomic(path, |tmp| img.write().to_file(tmp).map_err(exr_error))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quantization is `round(clamp(v, 0, 1) × max)` by `f64::round`, bitwise: on ties,
    /// their neighbours (one ulp either side, including 0.5 − ulp, where `⌊s + 0.5⌋` is
    /// wrong), the ends, values outside [0, 1] and NaN.
    #[test]
    fn quantization_is_round_of_the_clamped_scaled_value() {
        let reference = |v: f64, max: f64| -> u32 {
            let s = if v.is_nan() {
                0.0
            } else {
                v.clamp(0.0, 1.0) * max
            };
            s.round() as u32
        };
        let mut values = vec![
            f64::NAN,
            -1.0,
            -0.0,
            0.0,
            1.0,
            1.5,
            f64::INFINITY,
            -f64::INFINITY,
            -f64::MIN_POSITIVE,
            // Beyond `i32` once scaled (the conversion's sentinel), either sign.
            1e10,
            -1e10,
            f64::MAX,
            f64::MIN,
        ];
        for max in [255.0, 65535.0] {
            for k in 0..=max as u32 {
                for s in [k as f64, k as f64 + 0.5] {
                    let v = s / max;
                    values.extend([v, v.next_up(), v.next_down()]);
                }
            }
        }
        values.push(0.5f64.next_down() / 255.0);
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push((x >> 11) as f64 / (1u64 << 53) as f64 * 1.2 - 0.1);
        }
        // The vectorised conversion of a run as one by one.
        let mut bytes = vec![0u8; values.len()];
        u8::from_f64s(&mut bytes, &values);
        for (b, &v) in bytes.iter().zip(&values) {
            assert_eq!(*b, u8::from_f64(v), "u8 of {v:e} in a run");
        }
        for &v in &values {
            assert_eq!(u8::from_f64(v) as u32, reference(v, 255.0), "u8 of {v:e}");
            assert_eq!(
                u16::from_f64(v) as u32,
                reference(v, 65535.0),
                "u16 of {v:e}"
            );
            assert_eq!(f32::from_f64(v).to_bits(), (v as f32).to_bits());
            assert_eq!(f64::from_f64(v).to_bits(), v.to_bits());
        }
        // 0.49999999999999994 × 1: rounds down (`⌊s + ½⌋` would give 1).
        assert_eq!(quantize(0.5f64.next_down(), 1.0), 0);
        assert_eq!(quantize(0.5, 1.0), 1);
    }

    /// OpenEXR files are the same bytes each time the same values are written, their blocks
    /// compressed in parallel (`EXR_ENCODING`); before, the order of the blocks in the file
    /// was the order they were done in.
    #[test]
    fn the_same_image_gives_the_same_openexr_file() {
        let dir = std::env::temp_dir().join(format!("polyraster-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // Many 64 × 64 tiles, each compressing to a different length.
        let (w, h) = (700, 450);
        let mask: Vec<f32> = (0..w * h)
            .map(|k| ((k % w) as f32 * 0.01).sin() * ((k / w) as f32 * 0.013).cos())
            .collect();
        let rgba: Vec<f32> = (0..w * h * 4)
            .map(|k| mask[k / 4] * (k % 4) as f32)
            .collect();
        let files = |name: &str, write: &dyn Fn(&Path)| -> Vec<Vec<u8>> {
            (0..4)
                .map(|n| {
                    let path = dir.join(format!("{name}{n}.exr"));
                    write(&path);
                    std::fs::read(path).unwrap()
                })
                .collect()
        };
        let masks = files("mask", &|p| write_mask(&mask, w, h, p).unwrap());
        let images = files("rgba", &|p| write_rgba_exr(&rgba, w, h, p).unwrap());
        for written in [masks, images] {
            assert!(written.windows(2).all(|f| f[0] == f[1]));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// RGBA samples written as OpenEXR decode (by the `image` crate) to their `f32` values,
    /// bitwise, outside [0, 1] too, as [`write_image`] writes the same image; a sample count
    /// that is not the image's is an error naming the file, and writes nothing.
    #[test]
    fn rgba_samples_written_as_openexr_read_back_as_their_f32_values() {
        let dir = std::env::temp_dir().join(format!("polyraster-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (w, h) = (5, 3);
        let values: Vec<f64> = (0..w * h * 4)
            .map(|k| (k as f64 * 0.37).sin() * 1.3 + 1e-9 * k as f64)
            .collect();
        let img = Image {
            width: w,
            height: h,
            pixels: values.as_chunks::<4>().0.to_vec(),
        };
        let (a, b) = (dir.join("samples.exr"), dir.join("image.exr"));
        write_rgba_exr(&values, w, h, &a).unwrap();
        write_image(&img, &b).unwrap();
        for path in [&a, &b] {
            let back = image::open(path).unwrap().into_rgba32f();
            assert_eq!(back.dimensions(), (w as u32, h as u32));
            let got: Vec<u32> = back.as_raw().iter().map(|v| v.to_bits()).collect();
            let expected: Vec<u32> = values.iter().map(|&v| (v as f32).to_bits()).collect();
            assert_eq!(got, expected, "{}", path.display());
        }
        let bad = dir.join("short.exr");
        let err = write_rgba_exr(&values[4..], w, h, &bad).unwrap_err();
        assert!(err.contains("short.exr") && err.contains("5 × 3"), "{err}");
        assert!(!bad.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
