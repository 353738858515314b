//! The scanline accumulation of §2.1.
//!
//! Every cut piece in cell `λ` adds, for each filter piece `(i, j)`, its in-cell contribution
//! to pixel `λ − (i, j)` and deposits its propagated contribution for every pixel left of that
//! on the same row. After all segments, one right-to-left sweep per row turns the deposits into
//! the running accumulator of the paper. Deposits right of the image are kept in an extra
//! column, so that geometry leaving the image on the right still counts for everything on its
//! left; geometry left of the image affects nothing inside it.

use crate::curve::Segment;
use crate::cut::{CutPiece, cut};
use crate::kernel::{FilterInfo, FilterKernels};

/// Whether a piece in the (band-relative) cell row `cy` reaches any of the rows `0..h`: the
/// pixel rows it feeds are `cy − j` for the filter pieces' `j`.
fn reaches_rows(info: &FilterInfo, cy: i64, h: i64) -> bool {
    info.pieces
        .iter()
        .any(|&(_, j)| (0..h).contains(&(cy - j as i64)))
}

/// In-cell contributions of one cut piece, constant colour.
pub fn in_cell_solid(kernels: &dyn FilterKernels, seg: &Segment, out: &mut [f64]) {
    match seg {
        Segment::Bezier(p) => kernels.bezier_solid(p, out),
        Segment::Conic(p, w) => kernels.conic_solid(p, *w, out),
    }
}

/// In-cell contributions `[F0, F1, F2]` of one cut piece, linear colour.
pub fn in_cell_linear(kernels: &dyn FilterKernels, seg: &Segment, out: &mut [[f64; 3]]) {
    match seg {
        Segment::Bezier(p) => kernels.bezier_linear(p, out),
        Segment::Conic(p, w) => kernels.conic_linear(p, *w, out),
    }
}

/// A single-channel accumulation target (coverage, or one colour channel), for the image rows
/// `row0 .. row0 + height` (a band, for parallel rendering; the whole image by default).
pub struct Accumulator {
    width: usize,
    height: usize,
    row0: i64,
    in_cell: Vec<f64>,
    /// `(width + 1)` deposits per row: entry `x` applies to pixels `< x`.
    deposit: Vec<f64>,
    pieces: Vec<CutPiece>,
    scratch: Vec<f64>,
    prop: Vec<f64>,
}

impl Accumulator {
    /// A zeroed target.
    pub fn new(width: usize, height: usize) -> Self {
        Self::band(width, 0, height)
    }

    /// A zeroed target for the image rows `row0 .. row0 + rows`.
    pub fn band(width: usize, row0: usize, rows: usize) -> Self {
        let height = rows;
        Accumulator {
            width,
            height,
            row0: row0 as i64,
            in_cell: vec![0.0; width * height],
            deposit: vec![0.0; (width + 1) * height],
            pieces: Vec::new(),
            scratch: Vec::new(),
            prop: Vec::new(),
        }
    }

    /// Adds `weight ×` the filtered boundary integral of one segment (Eq. 4 for every piece).
    pub fn add_segment(&mut self, kernels: &dyn FilterKernels, seg: &Segment, weight: f64) {
        let mut pieces = std::mem::take(&mut self.pieces);
        pieces.clear();
        cut(seg, kernels.info().offset, &mut pieces);
        self.add_pieces(kernels, &pieces, weight);
        self.pieces = pieces;
    }

    /// Adds `weight ×` the contributions of pieces already cut to the filter's grid.
    pub fn add_pieces(&mut self, kernels: &dyn FilterKernels, pieces: &[CutPiece], weight: f64) {
        let info = kernels.info();
        let np = info.pieces.len();
        self.scratch.resize(np, 0.0);
        self.prop.resize(np, 0.0);
        let (w, h) = (self.width as i64, self.height as i64);
        for piece in pieces {
            let (cx, cy) = piece.cell;
            let cy = cy - self.row0;
            if !reaches_rows(info, cy, h) {
                continue;
            }
            in_cell_solid(kernels, &piece.segment, &mut self.scratch);
            let (y0, y1) = (piece.segment.start()[1], piece.segment.end()[1]);
            kernels.propagate_solid(y0, y1, &mut self.prop);
            for (k, &(i, j)) in info.pieces.iter().enumerate() {
                let (px, py) = (cx - i as i64, cy - j as i64);
                if py < 0 || py >= h {
                    continue;
                }
                let row = py as usize;
                if (0..w).contains(&px) {
                    self.in_cell[row * self.width + px as usize] += weight * self.scratch[k];
                }
                if px > 0 {
                    let col = px.min(w) as usize;
                    self.deposit[row * (self.width + 1) + col] += weight * self.prop[k];
                }
            }
        }
    }

    /// The pixel values, row-major, after the right-to-left accumulator sweep.
    pub fn finish(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.width * self.height];
        for y in 0..self.height {
            let dep = &self.deposit[y * (self.width + 1)..(y + 1) * (self.width + 1)];
            let mut acc = 0.0;
            for x in (0..self.width).rev() {
                acc += dep[x + 1];
                out[y * self.width + x] = self.in_cell[y * self.width + x] + acc;
            }
        }
        out
    }
}

/// A multi-channel target for linear colour functions `c_k(x, y) = C0 + C1 x + C2 y` (scene
/// coordinates), one per channel: the in-cell part weights the kernels' `[F0, F1, F2]` by the
/// colour in the cell's local frame, and the propagated part is deposited as a constant and a
/// per-pixel slope `C1·∫G0` — the paper's linear accumulator (Eq. 5) — so that the sweep adds
/// `K + S·x` at pixel `x`.
pub struct LinearAccumulator {
    width: usize,
    height: usize,
    channels: usize,
    row0: i64,
    in_cell: Vec<f64>,
    constant: Vec<f64>,
    slope: Vec<f64>,
    pieces: Vec<CutPiece>,
    scratch: Vec<[f64; 3]>,
    prop: Vec<[f64; 3]>,
}

impl LinearAccumulator {
    /// A zeroed target with `channels` channels.
    pub fn new(width: usize, height: usize, channels: usize) -> Self {
        Self::band(width, 0, height, channels)
    }

    /// A zeroed target for the image rows `row0 .. row0 + rows`.
    pub fn band(width: usize, row0: usize, rows: usize, channels: usize) -> Self {
        let height = rows;
        LinearAccumulator {
            width,
            height,
            channels,
            row0: row0 as i64,
            in_cell: vec![0.0; width * height * channels],
            constant: vec![0.0; (width + 1) * height * channels],
            slope: vec![0.0; (width + 1) * height * channels],
            pieces: Vec::new(),
            scratch: Vec::new(),
            prop: Vec::new(),
        }
    }

    /// Adds `weight ×` the boundary integral of one segment for colours `colour[k] = [C0, C1,
    /// C2]` per channel.
    pub fn add_segment(
        &mut self,
        kernels: &dyn FilterKernels,
        seg: &Segment,
        colour: &[[f64; 3]],
        weight: f64,
    ) {
        let mut pieces = std::mem::take(&mut self.pieces);
        pieces.clear();
        cut(seg, kernels.info().offset, &mut pieces);
        self.add_pieces(kernels, &pieces, colour, weight);
        self.pieces = pieces;
    }

    /// Adds `weight ×` the contributions of pieces already cut to the filter's grid.
    pub fn add_pieces(
        &mut self,
        kernels: &dyn FilterKernels,
        pieces: &[CutPiece],
        colour: &[[f64; 3]],
        weight: f64,
    ) {
        assert_eq!(
            colour.len(),
            self.channels,
            "one colour function per channel"
        );
        let info = kernels.info();
        let o = info.offset;
        let np = info.pieces.len();
        self.scratch.resize(np, [0.0; 3]);
        self.prop.resize(np, [0.0; 3]);
        let (w, h, nc) = (self.width as i64, self.height as i64, self.channels);
        for piece in pieces {
            let (cx, cy_abs) = piece.cell;
            let cy = cy_abs - self.row0;
            if !reaches_rows(info, cy, h) {
                continue;
            }
            in_cell_linear(kernels, &piece.segment, &mut self.scratch);
            let (y0, y1) = (piece.segment.start()[1], piece.segment.end()[1]);
            kernels.propagate_linear(y0, y1, &mut self.prop);
            let (ox, oy) = (o + cx as f64, o + cy_abs as f64);
            for (k, &(i, j)) in info.pieces.iter().enumerate() {
                let (px, py) = (cx - i as i64, cy - j as i64);
                if py < 0 || py >= h {
                    continue;
                }
                let row = py as usize;
                let v = self.scratch[k];
                let p = self.prop[k];
                for (ch, c) in colour.iter().enumerate() {
                    if (0..w).contains(&px) {
                        let local = c[0] + c[1] * ox + c[2] * oy;
                        self.in_cell[(row * self.width + px as usize) * nc + ch] +=
                            weight * (local * v[0] + c[1] * v[1] + c[2] * v[2]);
                    }
                    if px > 0 {
                        // Pixel ℓ < px sees the segment from its piece cell ℓ + i, origin
                        // o + ℓ + i: colour there is K + S·ℓ.
                        let col = px.min(w) as usize;
                        let idx = (row * (self.width + 1) + col) * nc + ch;
                        let base = c[0] + c[1] * (o + i as f64) + c[2] * oy;
                        self.constant[idx] += weight * (base * p[0] + c[1] * p[1] + c[2] * p[2]);
                        self.slope[idx] += weight * c[1] * p[0];
                    }
                }
            }
        }
    }

    /// Pixel values, row-major, `channels` per pixel.
    pub fn finish(&self) -> Vec<f64> {
        let nc = self.channels;
        let mut out = vec![0.0; self.width * self.height * nc];
        for y in 0..self.height {
            for ch in 0..nc {
                let (mut k, mut s) = (0.0, 0.0);
                for x in (0..self.width).rev() {
                    let d = (y * (self.width + 1) + x + 1) * nc + ch;
                    k += self.constant[d];
                    s += self.slope[d];
                    let at = (y * self.width + x) * nc + ch;
                    out[at] = self.in_cell[at] + k + s * x as f64;
                }
            }
        }
        out
    }
}
