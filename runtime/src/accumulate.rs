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
use crate::kernel::FilterKernels;

/// A single-channel accumulation target (coverage, or one colour channel).
pub struct Accumulator {
    width: usize,
    height: usize,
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
        Accumulator {
            width,
            height,
            in_cell: vec![0.0; width * height],
            deposit: vec![0.0; (width + 1) * height],
            pieces: Vec::new(),
            scratch: Vec::new(),
            prop: Vec::new(),
        }
    }

    /// Adds `weight ×` the filtered boundary integral of one segment (Eq. 4 for every piece).
    pub fn add_segment(&mut self, kernels: &dyn FilterKernels, seg: &Segment, weight: f64) {
        let info = kernels.info();
        let np = info.pieces.len();
        self.scratch.resize(np, 0.0);
        self.prop.resize(np, 0.0);
        self.pieces.clear();
        cut(seg, info.offset, &mut self.pieces);
        let (w, h) = (self.width as i64, self.height as i64);
        for piece in &self.pieces {
            let (cx, cy) = piece.cell;
            // Rows this cell reaches: cy − j for the pieces' j.
            if info
                .pieces
                .iter()
                .all(|&(_, j)| cy - (j as i64) < 0 || cy - (j as i64) >= h)
            {
                continue;
            }
            match &piece.segment {
                Segment::Bezier(p) => kernels.bezier_solid(p, &mut self.scratch),
                Segment::Conic(p, wt) => kernels.conic_solid(p, *wt, &mut self.scratch),
            }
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
