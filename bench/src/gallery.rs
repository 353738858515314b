//! The gallery (issue 5, item 6): the Ghostscript tiger and a row of emoji rendered by
//! polyraster with the box, tent, Mitchell–Netravali and radial (jinc, radius 3) filters at
//! small sizes, next to resvg's rendering of the same file at the same size.
//!
//! `cargo run --release -p polyraster-bench --bin gallery -- --out docs/gallery` writes
//! `tiger.png` (a column per renderer, box, tent, Mitchell, radial3 and resvg last; a row per
//! size, 128 and 48 px) and `emoji.png` (a row per renderer in the same order, the emoji side by
//! side; the 128 px block above the 48 px one). Every image is shown over white. Not part of the
//! runtime: resvg is a dependency of this package only.

use clap::Parser;
use polyraster::kernel::FilterKernels;
use polyraster::svg::{self, OutputSize};
use resvg::{tiny_skia, usvg};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(about = "Writes the gallery: polyraster's filters next to resvg")]
struct Args {
    /// Output directory.
    #[arg(long, default_value = "docs/gallery")]
    out: PathBuf,
}

/// Straight RGBA8 over white, row-major.
struct Picture {
    width: usize,
    height: usize,
    pixels: Vec<[u8; 3]>,
}

const SIZES: [u32; 2] = [128, 48];
const GAP: usize = 6;

fn filters() -> [(&'static str, &'static dyn FilterKernels); 4] {
    use polyraster::filters::{BOX, MITCHELL, RADIAL3, TENT};
    [
        ("box", BOX),
        ("tent", TENT),
        ("mitchell", MITCHELL),
        ("radial3", RADIAL3),
    ]
}

/// Premultiplied `[0, 1]` RGBA over white, rounded to 8 bits.
fn over_white(p: [f64; 4]) -> [u8; 3] {
    let a = p[3].clamp(0.0, 1.0);
    std::array::from_fn(|k| ((p[k] + 1.0 - a).clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn polyraster_picture(
    file: &Path,
    size: u32,
    kernels: &dyn FilterKernels,
) -> Result<Picture, String> {
    let doc = svg::load(file, OutputSize::Width(size))?;
    let img = doc.render(kernels)?;
    Ok(Picture {
        width: img.width,
        height: img.height,
        pixels: img.pixels.iter().map(|&p| over_white(p)).collect(),
    })
}

/// resvg's rendering at the size polyraster chose (the document scaled by `w / width`,
/// `h / height`, as resvg's command line does).
fn resvg_picture(file: &Path, width: usize, height: usize) -> Result<Picture, String> {
    let data = std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let opt = usvg::Options {
        resources_dir: file.parent().map(Path::to_path_buf),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_data(&data, &opt).map_err(|e| format!("{e}"))?;
    let mut pixmap = tiny_skia::Pixmap::new(width as u32, height as u32)
        .ok_or_else(|| format!("cannot allocate {width}×{height}"))?;
    let s = tree.size();
    let t = tiny_skia::Transform::from_scale(width as f32 / s.width(), height as f32 / s.height());
    resvg::render(&tree, t, &mut pixmap.as_mut());
    let pixels = pixmap
        .data()
        .chunks(4)
        .map(|p| {
            let q = [p[0], p[1], p[2], p[3]].map(|v| f64::from(v) / 255.0);
            over_white(q)
        })
        .collect();
    Ok(Picture {
        width,
        height,
        pixels,
    })
}

/// The five renderings of `file` at `size`: the filters, then resvg.
fn row(file: &Path, size: u32) -> Result<Vec<Picture>, String> {
    let mut out = Vec::new();
    for (name, k) in filters() {
        let t = std::time::Instant::now();
        out.push(polyraster_picture(file, size, k)?);
        eprintln!(
            "{} at {size} px, {name}: {:.1} ms",
            file.display(),
            t.elapsed().as_secs_f64() * 1e3
        );
    }
    let (w, h) = (out[0].width, out[0].height);
    out.push(resvg_picture(file, w, h)?);
    Ok(out)
}

/// A white canvas with pictures placed at their corners.
struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<[u8; 3]>,
}

impl Canvas {
    fn new(width: usize, height: usize) -> Canvas {
        Canvas {
            width,
            height,
            pixels: vec![[255; 3]; width * height],
        }
    }

    fn place(&mut self, p: &Picture, x0: usize, y0: usize) {
        for y in 0..p.height.min(self.height.saturating_sub(y0)) {
            for x in 0..p.width.min(self.width.saturating_sub(x0)) {
                self.pixels[(y0 + y) * self.width + x0 + x] = p.pixels[y * p.width + x];
            }
        }
    }

    fn save(&self, path: &Path) -> Result<(), String> {
        let flat: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        image::RgbImage::from_raw(self.width as u32, self.height as u32, flat)
            .ok_or("canvas size")?
            .save(path)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The tiger: a column per renderer, a row per size.
fn tiger(out: &Path) -> Result<(), String> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ghostscript-tiger.svg");
    let rows: Vec<Vec<Picture>> = SIZES
        .iter()
        .map(|&s| row(&file, s))
        .collect::<Result<_, _>>()?;
    let cell = SIZES[0] as usize;
    let width = 5 * cell + 6 * GAP;
    let height: usize = rows.iter().map(|r| r[0].height + GAP).sum::<usize>() + GAP;
    let mut canvas = Canvas::new(width, height);
    let mut y = GAP;
    for r in &rows {
        for (k, p) in r.iter().enumerate() {
            canvas.place(p, GAP + k * (cell + GAP), y);
        }
        y += r[0].height + GAP;
    }
    canvas.save(&out.join("tiger.png"))
}

/// The emoji: a row per renderer, the emoji side by side, a block per size.
fn emoji(out: &Path) -> Result<(), String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/gallery/src");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    files.sort();
    let n = files.len();
    let cell = SIZES[0] as usize;
    let width = n * cell + (n + 1) * GAP;
    let height: usize = SIZES
        .iter()
        .map(|&s| 5 * (s as usize + GAP) + 2 * GAP)
        .sum();
    let mut canvas = Canvas::new(width, height);
    let mut y0 = GAP;
    for &s in &SIZES {
        let step = s as usize + GAP;
        for (col, file) in files.iter().enumerate() {
            for (k, p) in row(file, s)?.iter().enumerate() {
                canvas.place(p, GAP + col * step, y0 + k * step);
            }
        }
        y0 += 5 * step + 2 * GAP;
    }
    canvas.save(&out.join("emoji.png"))
}

fn main() {
    let args = Args::parse();
    let run = || -> Result<(), String> {
        std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
        tiger(&args.out)?;
        emoji(&args.out)
    };
    if let Err(e) = run() {
        eprintln!("gallery: {e}");
        std::process::exit(1);
    }
}
