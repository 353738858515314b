//! The peers: the same geometry through tiny-skia, zeno and vello_common (strip generation
//! plus a plain blit of the strips into the target, the part vello_cpu would do).
//!
//! The peers take lines, quadratics and cubics. Conics and Béziers of degree > 3 are converted
//! once, outside the timing: each is split in halves until one quadratic (conics) or one cubic
//! (higher Béziers) with the same end points and end tangents stays within 0.01 px of it at
//! 32 sample parameters.

use polyraster::curve::{Point, Segment};
use polyraster::scene::{Fill, FillRule, Scene};

/// Greatest distance allowed between a converted curve and the original, in pixels.
pub const TOLERANCE: f64 = 0.01;

/// A path element in the peers' vocabulary.
#[derive(Clone, Copy, Debug)]
pub enum El {
    Move(Point),
    Line(Point),
    Quad(Point, Point),
    Cubic(Point, Point, Point),
    Close,
}

/// One filled path for the peers: elements, fill rule, premultiplied solid colour (linear
/// colours are replaced by their value at the origin: the peers are timed on solid fills).
pub struct PeerPath {
    pub els: Vec<El>,
    pub even_odd: bool,
    pub rgba: [f64; 4],
}

fn dist(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn close_enough(orig: &Segment, approx: &Segment) -> bool {
    (0..=32).all(|k| {
        let t = k as f64 / 32.0;
        dist(orig.eval(t), approx.eval(t)) <= TOLERANCE
    })
}

fn convert(seg: &Segment, out: &mut Vec<El>, depth: u32) {
    match seg {
        Segment::Bezier(p) if p.len() == 2 => out.push(El::Line(p[1])),
        Segment::Bezier(p) if p.len() == 3 => out.push(El::Quad(p[1], p[2])),
        Segment::Bezier(p) if p.len() == 4 => out.push(El::Cubic(p[1], p[2], p[3])),
        _ => {
            let approx = match seg {
                Segment::Conic(p, _) => Segment::Bezier(p.to_vec()),
                Segment::Bezier(p) => {
                    // Same ends and end tangents: control points at 3/n of the end legs.
                    let n = (p.len() - 1) as f64;
                    let (a, b) = (p[0], p[p.len() - 1]);
                    let (a1, b1) = (p[1], p[p.len() - 2]);
                    let c1 = [
                        a[0] + n / 3.0 * (a1[0] - a[0]),
                        a[1] + n / 3.0 * (a1[1] - a[1]),
                    ];
                    let c2 = [
                        b[0] + n / 3.0 * (b1[0] - b[0]),
                        b[1] + n / 3.0 * (b1[1] - b[1]),
                    ];
                    Segment::Bezier(vec![a, c1, c2, b])
                }
            };
            if depth >= 16 || close_enough(seg, &approx) {
                convert(&approx, out, depth);
            } else {
                let (l, r) = seg.split(0.5);
                convert(&l, out, depth + 1);
                convert(&r, out, depth + 1);
            }
        }
    }
}

/// The scene's shapes as peer paths.
pub fn paths(scene: &Scene) -> Vec<PeerPath> {
    scene
        .shapes
        .iter()
        .map(|sh| {
            let mut els = Vec::new();
            for c in &sh.contours {
                let Some(first) = c.first() else { continue };
                els.push(El::Move(first.start()));
                for seg in c {
                    convert(seg, &mut els, 0);
                }
                els.push(El::Close);
            }
            let c = match &sh.fill {
                Fill::Solid(c) => *c,
                Fill::Linear { color, .. } => *color,
            };
            PeerPath {
                els,
                even_odd: sh.fill_rule == FillRule::EvenOdd,
                rgba: [c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]],
            }
        })
        .collect()
}

fn f32p(p: Point) -> (f32, f32) {
    (p[0] as f32, p[1] as f32)
}

/// tiny-skia, prepared.
pub struct TinySkia {
    paths: Vec<(tiny_skia::Path, tiny_skia::FillRule, tiny_skia::Color)>,
    width: u32,
    height: u32,
}

impl TinySkia {
    pub fn new(scene: &Scene) -> TinySkia {
        let paths = paths(scene)
            .into_iter()
            .filter_map(|p| {
                let mut b = tiny_skia::PathBuilder::new();
                for e in &p.els {
                    match *e {
                        El::Move(a) => b.move_to(f32p(a).0, f32p(a).1),
                        El::Line(a) => b.line_to(f32p(a).0, f32p(a).1),
                        El::Quad(a, c) => {
                            let ((x1, y1), (x, y)) = (f32p(a), f32p(c));
                            b.quad_to(x1, y1, x, y)
                        }
                        El::Cubic(a, c, d) => {
                            let ((x1, y1), (x2, y2), (x, y)) = (f32p(a), f32p(c), f32p(d));
                            b.cubic_to(x1, y1, x2, y2, x, y)
                        }
                        El::Close => b.close(),
                    }
                }
                let rule = if p.even_odd {
                    tiny_skia::FillRule::EvenOdd
                } else {
                    tiny_skia::FillRule::Winding
                };
                let a = p.rgba[3].clamp(1e-6, 1.0);
                let color = tiny_skia::Color::from_rgba(
                    (p.rgba[0] / a).clamp(0.0, 1.0) as f32,
                    (p.rgba[1] / a).clamp(0.0, 1.0) as f32,
                    (p.rgba[2] / a).clamp(0.0, 1.0) as f32,
                    p.rgba[3].clamp(0.0, 1.0) as f32,
                )?;
                Some((b.finish()?, rule, color))
            })
            .collect();
        TinySkia {
            paths,
            width: scene.width as u32,
            height: scene.height as u32,
        }
    }

    /// Clears a mask and fills every path into it.
    pub fn coverage(&self, mask: &mut tiny_skia::Mask) {
        mask.data_mut().fill(0);
        for (p, rule, _) in &self.paths {
            mask.fill_path(p, *rule, true, tiny_skia::Transform::identity());
        }
    }

    /// Clears a pixmap and fills every path into it, source-over.
    pub fn rgba(&self, pixmap: &mut tiny_skia::Pixmap) {
        pixmap.fill(tiny_skia::Color::TRANSPARENT);
        let mut paint = tiny_skia::Paint {
            anti_alias: true,
            ..Default::default()
        };
        for (p, rule, color) in &self.paths {
            paint.set_color(*color);
            pixmap.fill_path(p, &paint, *rule, tiny_skia::Transform::identity(), None);
        }
    }

    pub fn mask(&self) -> tiny_skia::Mask {
        tiny_skia::Mask::new(self.width, self.height).expect("mask size")
    }

    pub fn pixmap(&self) -> tiny_skia::Pixmap {
        tiny_skia::Pixmap::new(self.width, self.height).expect("pixmap size")
    }
}

/// Source-over of 8-bit coverage `m` with premultiplied colour `c` onto RGBA8 `d`.
#[inline(always)]
fn blend(d: &mut [u8], m: u8, c: [u8; 4]) {
    let a = u32::from(m);
    for k in 0..4 {
        let s = (u32::from(c[k]) * a + 127) / 255;
        let keep = 255 - (u32::from(c[3]) * a + 127) / 255;
        d[k] = (s + (u32::from(d[k]) * keep + 127) / 255).min(255) as u8;
    }
}

fn to_u8(c: [f64; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// zeno, prepared: one mask per path, placed at its bounding box and composited.
pub struct Zeno {
    paths: Vec<(Vec<zeno::Command>, zeno::Fill, [u8; 4])>,
    width: usize,
    height: usize,
}

impl Zeno {
    pub fn new(scene: &Scene) -> Zeno {
        let pt = |p: Point| zeno::Point::new(p[0] as f32, p[1] as f32);
        let paths = paths(scene)
            .into_iter()
            .map(|p| {
                let cmds = p
                    .els
                    .iter()
                    .map(|e| match *e {
                        El::Move(a) => zeno::Command::MoveTo(pt(a)),
                        El::Line(a) => zeno::Command::LineTo(pt(a)),
                        El::Quad(a, b) => zeno::Command::QuadTo(pt(a), pt(b)),
                        El::Cubic(a, b, c) => zeno::Command::CurveTo(pt(a), pt(b), pt(c)),
                        El::Close => zeno::Command::Close,
                    })
                    .collect();
                let fill = if p.even_odd {
                    zeno::Fill::EvenOdd
                } else {
                    zeno::Fill::NonZero
                };
                (cmds, fill, to_u8(p.rgba))
            })
            .collect();
        Zeno {
            paths,
            width: scene.width,
            height: scene.height,
        }
    }

    /// Every path's mask, rendered by zeno, composited into a target by `blit` row by row
    /// ([`Blit::row`]: loops the compiler vectorises).
    fn each(&self, scratch: &mut Vec<u8>, blit: &mut impl Blit) {
        for (cmds, fill, color) in &self.paths {
            let mut mask = zeno::Mask::new(&cmds[..]);
            mask.style(*fill);
            let mut size = (0, 0);
            mask.inspect(|_, w, h| size = (w as usize, h as usize));
            scratch.clear();
            scratch.resize(size.0 * size.1, 0);
            let place = mask.render_into(scratch, None);
            let (left, pw) = (i64::from(place.left), place.width as usize);
            // The mask's columns inside the target.
            let (x0, x1) = (left.max(0), (left + pw as i64).min(self.width as i64));
            if x0 >= x1 {
                continue;
            }
            let (from, len) = ((x0 - left) as usize, (x1 - x0) as usize);
            for y in 0..place.height as usize {
                let gy = i64::from(place.top) + y as i64;
                if gy < 0 || gy >= self.height as i64 {
                    continue;
                }
                let masks = &scratch[y * pw + from..][..len];
                blit.row(gy as usize, x0 as usize, masks, *color);
            }
        }
    }

    /// Clears an 8-bit coverage target and composites every path's mask into it.
    pub fn coverage(&self, target: &mut [u8], scratch: &mut Vec<u8>) {
        target.fill(0);
        let width = self.width;
        self.each(scratch, &mut CoverageBlit { target, width });
    }

    /// Clears an RGBA8 target and composites every path source-over.
    pub fn rgba(&self, target: &mut [u8], scratch: &mut Vec<u8>) {
        target.fill(0);
        let width = self.width;
        self.each(scratch, &mut RgbaBlit { target, width });
    }
}

/// vello_common's sparse strips, prepared.
pub struct Vello {
    paths: Vec<(
        vello_common::kurbo::BezPath,
        vello_common::peniko::Fill,
        [u8; 4],
    )>,
    width: u16,
    height: u16,
}

impl Vello {
    pub fn new(scene: &Scene) -> Vello {
        use vello_common::kurbo::{BezPath, Point as KPoint};
        let kp = |p: Point| KPoint::new(p[0], p[1]);
        let paths = paths(scene)
            .into_iter()
            .map(|p| {
                let mut b = BezPath::new();
                for e in &p.els {
                    match *e {
                        El::Move(a) => b.move_to(kp(a)),
                        El::Line(a) => b.line_to(kp(a)),
                        El::Quad(a, c) => b.quad_to(kp(a), kp(c)),
                        El::Cubic(a, c, d) => b.curve_to(kp(a), kp(c), kp(d)),
                        El::Close => b.close_path(),
                    }
                }
                let fill = if p.even_odd {
                    vello_common::peniko::Fill::EvenOdd
                } else {
                    vello_common::peniko::Fill::NonZero
                };
                (b, fill, to_u8(p.rgba))
            })
            .collect();
        Vello {
            paths,
            width: scene.width as u16,
            height: scene.height as u16,
        }
    }

    pub fn generator(&self) -> vello_common::strip_generator::StripGenerator {
        let level = vello_common::fearless_simd::Level::new();
        vello_common::strip_generator::StripGenerator::new(self.width, self.height, level)
    }

    /// Every path's strips composited into a target by `blit`: its alpha tiles pixel by
    /// pixel, its solid spans ([`Blit::span`]) row by row. The per-pixel work is a trait's
    /// method inlined into the loops here, not a closure handed through vello_common's generic
    /// visitor: with `put` a closure called per pixel from inside the visitor's callbacks, the
    /// icon at scale 8 took 0.38 ms in one build of this binary and 0.07 ms in another, as the
    /// inliner chose.
    fn each(
        &self,
        generator: &mut vello_common::strip_generator::StripGenerator,
        storage: &mut vello_common::strip_generator::StripStorage,
        blit: &mut impl Blit,
    ) {
        use vello_common::strip::visit_strip_fill_segments;
        use vello_common::tile::Tile;
        let (tw, th) = (usize::from(Tile::WIDTH), usize::from(Tile::HEIGHT));
        let bounds = vello_common::geometry::RectU16::new(
            0,
            0,
            self.width.div_ceil(Tile::WIDTH),
            self.height.div_ceil(Tile::HEIGHT),
        );
        let (w, h) = (usize::from(self.width), usize::from(self.height));
        for (path, fill, color) in &self.paths {
            storage.clear();
            generator.generate_filled_path(
                path.elements().iter().copied(),
                *fill,
                vello_common::kurbo::Affine::IDENTITY,
                None,
                storage,
                None,
            );
            let alphas = &storage.alphas;
            visit_strip_fill_segments(
                &storage.strips,
                bounds,
                &mut *blit,
                |blit, seg| {
                    let mut idx = seg.alpha_idx as usize;
                    for tx in seg.fill.tile_x0..seg.fill.tile_x1 {
                        for cx in 0..tw {
                            let x = usize::from(tx) * tw + cx;
                            for cy in 0..th {
                                let y = usize::from(seg.fill.tile_y) * th + cy;
                                let m = alphas[idx];
                                idx += 1;
                                if m != 0 && x < w && y < h {
                                    blit.pixel(x, y, m, *color);
                                }
                            }
                        }
                    }
                },
                |blit, seg| {
                    for cy in 0..th {
                        let y = usize::from(seg.tile_y) * th + cy;
                        if y >= h {
                            continue;
                        }
                        let x0 = usize::from(seg.tile_x0) * tw;
                        let x1 = (usize::from(seg.tile_x1) * tw).min(w);
                        if x0 < x1 {
                            blit.span(y, (x0, x1), *color);
                        }
                    }
                },
            );
        }
    }

    /// Clears an 8-bit coverage target and composites every path's strips into it.
    pub fn coverage(
        &self,
        target: &mut [u8],
        generator: &mut vello_common::strip_generator::StripGenerator,
        storage: &mut vello_common::strip_generator::StripStorage,
    ) {
        target.fill(0);
        let width = usize::from(self.width);
        self.each(generator, storage, &mut CoverageBlit { target, width });
    }

    /// Clears an RGBA8 target and composites every path source-over.
    pub fn rgba(
        &self,
        target: &mut [u8],
        generator: &mut vello_common::strip_generator::StripGenerator,
        storage: &mut vello_common::strip_generator::StripStorage,
    ) {
        target.fill(0);
        let width = usize::from(self.width);
        self.each(generator, storage, &mut RgbaBlit { target, width });
    }
}

/// Where the peers' coverage is composited ([`Vello::each`], [`Zeno::each`]): a pixel of
/// coverage `m` in colour `c`, a span of full coverage (what `pixel` gives for `m = 255`), and
/// a row of coverages from column `x0` (what `pixel` gives for each; a coverage of 0 leaves a
/// pixel as it is).
trait Blit {
    fn pixel(&mut self, x: usize, y: usize, m: u8, c: [u8; 4]);
    fn span(&mut self, y: usize, xs: (usize, usize), c: [u8; 4]);
    fn row(&mut self, y: usize, x0: usize, masks: &[u8], c: [u8; 4]);
}

/// An 8-bit coverage target, `width` pixels a row: coverages composited source-over.
struct CoverageBlit<'a> {
    target: &'a mut [u8],
    width: usize,
}

impl Blit for CoverageBlit<'_> {
    #[inline(always)]
    fn pixel(&mut self, x: usize, y: usize, m: u8, _: [u8; 4]) {
        let d = &mut self.target[y * self.width + x];
        *d = over(*d, m);
    }

    /// `m + (d (255 − m) + 127) / 255` is 255 for `m = 255`.
    #[inline(always)]
    fn span(&mut self, y: usize, (x0, x1): (usize, usize), _: [u8; 4]) {
        self.target[y * self.width..][x0..x1].fill(255);
    }

    /// [`CoverageBlit::pixel`] for each, without a branch (`m = 0` gives `d`).
    #[inline(always)]
    fn row(&mut self, y: usize, x0: usize, masks: &[u8], _: [u8; 4]) {
        let row = &mut self.target[y * self.width + x0..][..masks.len()];
        for (d, &m) in row.iter_mut().zip(masks) {
            *d = over(*d, m);
        }
    }
}

/// Coverage `m` source-over coverage `d`, in 8 bits: `m + (d (255 − m) + 127) / 255`.
#[inline(always)]
fn over(d: u8, m: u8) -> u8 {
    let (m, d) = (u32::from(m), u32::from(d));
    (m + (d * (255 - m) + 127) / 255) as u8
}

/// An RGBA8 target, `width` pixels a row: colours composited source-over ([`blend`]).
struct RgbaBlit<'a> {
    target: &'a mut [u8],
    width: usize,
}

impl Blit for RgbaBlit<'_> {
    #[inline(always)]
    fn pixel(&mut self, x: usize, y: usize, m: u8, c: [u8; 4]) {
        let at = (y * self.width + x) * 4;
        blend(&mut self.target[at..at + 4], m, c);
    }

    /// An opaque colour at full coverage replaces the pixel ([`blend`]'s `keep` is 0).
    #[inline(always)]
    fn span(&mut self, y: usize, (x0, x1): (usize, usize), c: [u8; 4]) {
        let row = &mut self.target[(y * self.width + x0) * 4..(y * self.width + x1) * 4];
        if c[3] == 255 {
            for d in row.chunks_exact_mut(4) {
                d.copy_from_slice(&c);
            }
        } else {
            for d in row.chunks_exact_mut(4) {
                blend(d, 255, c);
            }
        }
    }

    #[inline(always)]
    fn row(&mut self, y: usize, x0: usize, masks: &[u8], c: [u8; 4]) {
        let at = (y * self.width + x0) * 4;
        let row = &mut self.target[at..at + 4 * masks.len()];
        for (d, &m) in row.chunks_exact_mut(4).zip(masks) {
            if m != 0 {
                blend(d, m, c);
            }
        }
    }
}
