//! The scanline accumulation of §2.1.
//!
//! Every cut piece in cell `λ` adds, for each filter piece `(i, j)`, its in-cell contribution
//! to pixel `λ − (i, j)` and deposits its propagated contribution for every pixel left of that
//! on the same row. After all segments, one right-to-left sweep per row turns the deposits into
//! the running accumulator of the paper. Deposits right of the image are kept in an extra
//! column, so that geometry leaving the image on the right still counts for everything on its
//! left; geometry left of the image affects nothing inside it.

use crate::curve::{Curve, Point, Segment};
use crate::cut::{Cutter, Window, whole_row};
use crate::kernel::{FilterInfo, FilterKernels, PieceRows};
use crate::output::Sample;
use std::cell::Cell;
use std::mem::take;

/// Filters of up to this many pieces have their per-piece contributions computed into a fixed
/// buffer of the accumulator ([`piece_buffers`]).
const STACK_PIECES: usize = 16;

/// Filters of up to this many pieces: [`Accumulator::add_piece`]'s values in a local array.
const LOCAL_PIECES: usize = 4;

/// Whether a piece in the (window-relative) cell row `cy` reaches any of the rows `0..h`: the
/// pixel rows it feeds are `cy − j` for the filter pieces' `j`.
fn reaches_rows(info: &FilterInfo, cy: i64, h: i64) -> bool {
    info.pieces
        .iter()
        .any(|&(_, j)| (0..h).contains(&(cy - j as i64)))
}

/// Whether a piece in the (window-relative) cell `(cx, cy)` of a `w × h` target puts every
/// filter piece's in-cell value inside it and its deposit in its own column (a pixel left of
/// it exists), for filters of more than one piece: then [`Accumulator::add_curve`] and
/// [`ColourAccumulator::add_curve`] add without range checks. (For the generated kernels the
/// pieces are constants and the bounds fold.)
#[inline(always)]
fn inside_all(info: &FilterInfo, (cx, cy): (i64, i64), (w, h): (i64, i64)) -> bool {
    let (mut i, mut j) = ((i64::MAX, i64::MIN), (i64::MAX, i64::MIN));
    for &(pi, pj) in info.pieces {
        i = (i.0.min(pi as i64), i.1.max(pi as i64));
        j = (j.0.min(pj as i64), j.1.max(pj as i64));
    }
    info.pieces.len() > 1 && cx - i.1 >= 1 && cx - i.0 < w && cy - j.1 >= 0 && cy - j.0 < h
}

/// The run of pixels `(n, first)` that a piece in the (window-relative) column `cx` feeds in
/// each row of [`PieceRows`] `rows`: piece `i0 + c` the pixel `cx − i0 − c`.
#[inline(always)]
fn run_of(rows: PieceRows, cx: i64) -> (usize, usize) {
    let n = rows.columns;
    (n, (cx - rows.i0 as i64 + 1 - n as i64) as usize)
}

/// The marks of a run of `n < 64` pixels from column `first`: in `first`'s word and in the
/// next (0 if the run ends in the first).
#[inline(always)]
fn run_masks(n: usize, first: usize) -> (u64, u64) {
    let (run, bit) = ((1u64 << n) - 1, first % 64);
    (run << bit, (run >> 1) >> (63 - bit))
}

/// Sets a row's marks of a run ([`run_masks`]) from its first column's word, `marks[0]`.
#[inline(always)]
fn mark_run(marks: &mut [u64], (low, high): (u64, u64)) {
    marks[0] |= low;
    if high != 0 {
        marks[1] |= high;
    }
}

/// Whether a piece in the (window-relative) column `cx` of a target `w` pixels wide feeds
/// every filter piece's pixel right of the target: then only its deposits count (in the
/// column after the target's last), its in-cell values fall outside.
#[inline(always)]
fn right_of_all(info: &FilterInfo, cx: i64, w: i64) -> bool {
    info.pieces.iter().all(|&(i, _)| cx - i as i64 >= w)
}

/// The buffers for one piece's in-cell and propagated values for `np` filter pieces: the
/// halves of `small` (a fixed array: the accumulator's, of [`STACK_PIECES`] a half, or a local
/// one) for filters that fit (nothing to size or clear per piece), else `scratch` and `prop`,
/// sized here.
#[inline(always)]
fn piece_buffers<'a>(
    small: &'a mut [f64],
    scratch: &'a mut Vec<f64>,
    prop: &'a mut Vec<f64>,
    np: usize,
) -> (&'a mut [f64], &'a mut [f64]) {
    let half = small.len() / 2;
    if np <= half {
        let (a, b) = small.split_at_mut(half);
        (&mut a[..np], &mut b[..np])
    } else {
        scratch.resize(np, 0.0);
        prop.resize(np, 0.0);
        (&mut scratch[..np], &mut prop[..np])
    }
}

/// In-cell contributions of one cut piece, constant colour.
pub fn in_cell_solid(kernels: &dyn FilterKernels, seg: &Segment, out: &mut [f64]) {
    in_cell_solid_curve(kernels, &Curve::of(seg), out)
}

/// [`in_cell_solid`] of a [`Curve`], the kernels called statically.
#[inline(always)]
fn in_cell_solid_curve<K: FilterKernels + ?Sized>(kernels: &K, piece: &Curve, out: &mut [f64]) {
    match piece.weight() {
        None => match piece.points() {
            &[a, b] => kernels.line_solid(&[a, b], out),
            p => kernels.bezier_solid(p, out),
        },
        Some(w) => {
            let p = piece.points();
            kernels.conic_solid(&[p[0], p[1], p[2]], w, out)
        }
    }
}

/// A cut piece as the kernels take it: a built curve, or a line's two ends, not built
/// ([`crate::cut::Cutter::cut_line_ends`]); both in the cell's coordinates.
#[derive(Clone, Copy)]
pub(crate) enum PieceRef<'a> {
    Curve(&'a Curve),
    Line(&'a [Point; 2]),
}

impl PieceRef<'_> {
    /// The ends' `y`.
    #[inline(always)]
    pub(crate) fn ys(self) -> (f64, f64) {
        match self {
            PieceRef::Curve(c) => (c.start()[1], c.end()[1]),
            PieceRef::Line(l) => (l[0][1], l[1][1]),
        }
    }

    /// The in-cell contributions of a constant colour.
    #[inline(always)]
    pub(crate) fn solid<K: FilterKernels + ?Sized>(self, kernels: &K, out: &mut [f64]) {
        match self {
            PieceRef::Curve(c) => in_cell_solid_curve(kernels, c, out),
            PieceRef::Line(l) => kernels.line_solid(l, out),
        }
    }

    /// The in-cell parts for linear or quadratic colours into `out`: `bezier(points, out)`
    /// for lines and Béziers, `conic(points, weight, out)` for conics (the kernels of the
    /// colour's degree).
    #[inline(always)]
    fn parts<T: ?Sized>(
        self,
        out: &mut T,
        bezier: impl FnOnce(&[Point], &mut T),
        conic: impl FnOnce(&[Point; 3], f64, &mut T),
    ) {
        match self {
            PieceRef::Curve(c) => match c.weight() {
                None => bezier(c.points(), out),
                Some(w) => {
                    let p = c.points();
                    conic(&[p[0], p[1], p[2]], w, out)
                }
            },
            PieceRef::Line(l) => bezier(l, out),
        }
    }
}

/// A colour polynomial `Σ C_ab x^a y^b` of degree ≤ 2 in scene coordinates, with its
/// coefficients in the order of the kernels' parts: `[C00, C10, C01, C20, C11, C02]`. Linear
/// colours (Eq. 5) have the last three zero; a linear colour times a linear alpha (the
/// premultiplied colour of a gradient whose alpha varies) needs them.
pub type ColourPoly = [f64; 6];

/// `c` re-expanded about `(x0, y0)`: `c(x0 + x, y0 + y) = Σ D_ab x^a y^b`.
fn shifted(c: &ColourPoly, x0: f64, y0: f64) -> ColourPoly {
    let [c00, c10, c01, c20, c11, c02] = *c;
    [
        c00 + c10 * x0 + c01 * y0 + c20 * x0 * x0 + c11 * x0 * y0 + c02 * y0 * y0,
        c10 + 2.0 * c20 * x0 + c11 * y0,
        c01 + c11 * x0 + 2.0 * c02 * y0,
        c20,
        c11,
        c02,
    ]
}

/// Cuts `seg` within the cells that affect the pixel window `(col0, width) × (row0, height)`
/// and hands each piece to `add`.
fn cut_for_window(
    cutter: &mut Cutter,
    kernels: &dyn FilterKernels,
    seg: &Segment,
    (col0, width): (i64, usize),
    (row0, height): (i64, usize),
    add: impl FnMut((i64, i64), &Curve),
) {
    let info = kernels.info();
    let window = Window::for_pixels((col0, width), (row0, height), info.pieces);
    cutter.cut(&Curve::of(seg), info.offset, &window, add);
}

/// Words of column marks per row of a target `width` pixels wide (columns `0 ..= width`).
fn words(width: usize) -> usize {
    (width + 1).div_ceil(64)
}

/// A run of one row's values from [`Accumulator::drain_spans`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Span<'a> {
    /// One value per column.
    Values(&'a [f64]),
    /// `n` columns of one value.
    Constant(usize, f64),
}

/// A single-channel accumulation target (coverage, or one colour channel), for the pixels
/// `col0 .. col0 + width × row0 .. row0 + height` (a band or a window, for parallel and
/// per-shape rendering; the whole image by default).
pub struct Accumulator {
    width: usize,
    height: usize,
    col0: i64,
    row0: i64,
    /// `(width + 1)` columns per row, each `[in-cell value, deposit]`: the in-cell value of
    /// pixel `x` (none in column `width`) and the deposit applying to pixels `< x` — kept
    /// together, as a piece adds to both at the same column.
    cells: Vec<[f64; 2]>,
    /// Per row, one bit per column `0 ..= width`: set where a piece put an in-cell value or
    /// a deposit ([`Accumulator::drain_spans`] visits only those columns).
    marks: Vec<u64>,
    /// `words(width)`: the marks' words per row.
    words: usize,
    cutter: Cutter,
    /// A piece's in-cell and propagated contributions for filters of up to [`STACK_PIECES`]
    /// pieces (a fixed array: nothing to size, clear or reload per piece).
    small: [f64; 2 * STACK_PIECES],
    scratch: Vec<f64>,
    prop: Vec<f64>,
    /// One row's values, for [`Accumulator::drain_spans`].
    row_values: Vec<f64>,
    /// The filter pieces' rows and values for [`Accumulator::add_rows_right_of`].
    order: Vec<(i64, f64)>,
    /// A row's long runs for [`Accumulator::drain_into`].
    long_runs: Vec<(usize, usize, f64)>,
    /// Whether every entry of `cells` is zero (and every mark clear), so that
    /// [`Accumulator::reset`] need not clear them.
    zeroed: bool,
}

impl Accumulator {
    /// A zeroed target.
    pub fn new(width: usize, height: usize) -> Self {
        Self::band(width, 0, height)
    }

    /// A zeroed target for the image rows `row0 .. row0 + rows`.
    pub fn band(width: usize, row0: usize, rows: usize) -> Self {
        Self::window(0, width, row0, rows)
    }

    /// A zeroed target for the pixels `col0 .. col0 + width × row0 .. row0 + rows` (geometry
    /// left of `col0` is ignored, geometry right of the window still propagates into it).
    pub fn window(col0: usize, width: usize, row0: usize, rows: usize) -> Self {
        let height = rows;
        Accumulator {
            width,
            height,
            col0: col0 as i64,
            row0: row0 as i64,
            cells: vec![[0.0; 2]; (width + 1) * height],
            marks: vec![0; words(width) * height],
            words: words(width),
            cutter: Cutter::new(),
            small: [0.0; 2 * STACK_PIECES],
            scratch: Vec::new(),
            prop: Vec::new(),
            row_values: Vec::new(),
            order: Vec::new(),
            long_runs: Vec::new(),
            zeroed: true,
        }
    }

    /// Zeroes the target and moves it to the pixels `col0 .. col0 + width × row0 .. row0 +
    /// rows`, keeping its memory (and not clearing it again after
    /// [`Accumulator::drain_spans`], which leaves it zeroed).
    pub fn reset(&mut self, col0: usize, width: usize, row0: usize, rows: usize) {
        (self.col0, self.width, self.row0, self.height) = (col0 as i64, width, row0 as i64, rows);
        if !self.zeroed {
            self.cells.clear();
            self.marks.clear();
        }
        debug_assert!(self.cells.iter().all(|&c| c == [0.0; 2]));
        debug_assert!(self.marks.iter().all(|&m| m == 0));
        let cells = (width + 1) * rows;
        self.cells.resize(cells.max(self.cells.len()), [0.0; 2]);
        self.words = words(width);
        let marks = self.words * rows;
        self.marks.resize(marks.max(self.marks.len()), 0);
        self.zeroed = true;
    }

    /// Adds `weight ×` the filtered boundary integral of one segment (Eq. 4 for every piece).
    pub fn add_segment(&mut self, kernels: &dyn FilterKernels, seg: &Segment, weight: f64) {
        let mut cutter = std::mem::take(&mut self.cutter);
        let (cols, rows) = ((self.col0, self.width), (self.row0, self.height));
        cut_for_window(&mut cutter, kernels, seg, cols, rows, |cell, piece| {
            self.add_curve(kernels, cell, piece, weight)
        });
        self.cutter = cutter;
    }

    /// Adds `weight ×` the contributions of one piece in `cell` (cell-local coordinates).
    #[inline]
    pub fn add_curve<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        piece: &Curve,
        weight: f64,
    ) {
        self.add_piece(kernels, cell, PieceRef::Curve(piece), weight)
    }

    /// [`Accumulator::add_curve`] of a built or an unbuilt piece.
    #[inline(always)]
    pub(crate) fn add_piece<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        piece: PieceRef,
        weight: f64,
    ) {
        let info = kernels.info();
        let (w, h) = (self.width as i64, self.height as i64);
        let (cx, cy) = (cell.0 - self.col0, cell.1 - self.row0);
        if !reaches_rows(info, cy, h) {
            return;
        }
        let np = info.pieces.len();
        self.zeroed = false;
        // Up to `LOCAL_PIECES` pieces (the tent's four) the values in a local array, which the
        // compiler keeps in registers (the kernels are inlined): Fig. 5's tent coverage 6 %
        // faster than through `small`. (For Mitchell's 16 a local array was 1.5 % slower.)
        let mut local = [0.0; 2 * LOCAL_PIECES];
        let small: &mut [f64] = if np <= LOCAL_PIECES {
            &mut local
        } else {
            &mut self.small
        };
        let (scratch, prop) = piece_buffers(small, &mut self.scratch, &mut self.prop, np);
        let (y0, y1) = piece.ys();
        kernels.propagate_solid(y0, y1, prop);
        let (width, words) = (self.width, self.words);
        if right_of_all(info, cx, w) {
            // Only deposits, in the column right of the window: no in-cell values to compute.
            for (k, &(_, j)) in info.pieces.iter().enumerate() {
                let py = cy - j as i64;
                if (0..h).contains(&py) {
                    let py = py as usize;
                    self.cells[py * (width + 1) + width][1] += weight * prop[k];
                    self.marks[py * words + width / 64] |= 1 << (width % 64);
                }
            }
            return;
        }
        piece.solid(kernels, scratch);
        if inside_all(info, (cx, cy), (w, h)) {
            // Every piece's pixel inside, with a deposit column left of it (its own).
            if let Some(rows) = info.rows {
                // Row by row: each row's pixels a run, marked at once.
                let (n, lo) = run_of(rows, cx);
                let (word, masks) = (lo / 64, run_masks(n, lo));
                for r in 0..np / n {
                    let py = (cy - rows.j0 as i64) as usize - r;
                    let cells = &mut self.cells[py * (width + 1) + lo..][..n];
                    for c in 0..n {
                        // Piece `i0 + c` of the row feeds the run's pixel `n − 1 − c`.
                        let (cell, k) = (&mut cells[n - 1 - c], r * n + c);
                        *cell = [cell[0] + weight * scratch[k], cell[1] + weight * prop[k]];
                    }
                    mark_run(&mut self.marks[py * words + word..], masks);
                }
                return;
            }
            for (k, &(i, j)) in info.pieces.iter().enumerate() {
                let (px, py) = ((cx - i as i64) as usize, (cy - j as i64) as usize);
                let cell = &mut self.cells[py * (width + 1) + px];
                *cell = [cell[0] + weight * scratch[k], cell[1] + weight * prop[k]];
                self.marks[py * words + px / 64] |= 1 << (px % 64);
            }
            return;
        }
        for (k, &(i, j)) in info.pieces.iter().enumerate() {
            let (px, py) = (cx - i as i64, cy - j as i64);
            if py < 0 || py >= h {
                continue;
            }
            let (row, marks) = (py as usize, py as usize * words);
            if (0..w).contains(&px) {
                self.cells[row * (width + 1) + px as usize][0] += weight * scratch[k];
                self.marks[marks + px as usize / 64] |= 1 << (px % 64);
            }
            if px > 0 {
                let col = px.min(w) as usize;
                self.cells[row * (width + 1) + col][1] += weight * prop[k];
                self.marks[marks + col / 64] |= 1 << (col % 64);
            }
        }
    }

    /// Adds a piece of the box filter's area path ([`crate::cut::Cutter::walk_area`] and the
    /// other walks) in `cell`: its in-cell value `value` and its propagated value `dy` (`Δy`),
    /// times `weight`. For filters of one piece at `(0, 0)` only, where the piece's pixel is
    /// its cell: as [`Accumulator::add_curve`] with the kernels' values given.
    #[inline(always)]
    pub fn add_area(&mut self, cell: (i64, i64), value: f64, dy: f64, weight: f64) {
        let (w, h) = (self.width as i64, self.height as i64);
        let (px, py) = (cell.0 - self.col0, cell.1 - self.row0);
        if py < 0 || py >= h || px < 0 {
            return;
        }
        self.zeroed = false;
        let (width, words) = (self.width, self.words);
        let (at, marks) = (py as usize * (width + 1), py as usize * words);
        let col = px.min(w) as usize;
        if px < w && px > 0 {
            // In the window with a deposit column left of it (its own), as `inside_all`.
            let c = &mut self.cells[at + col];
            *c = [c[0] + weight * value, c[1] + weight * dy];
        } else if px == 0 {
            // Nothing left of it to propagate into.
            self.cells[at][0] += weight * value;
        } else {
            // Right of the window: only the propagated value, in the column after it.
            self.cells[at + col][1] += weight * dy;
        }
        self.marks[marks + col / 64] |= 1 << (col % 64);
    }

    /// [`Accumulator::add_curve`] for `n` pieces right of the window (in its column `col`, which
    /// feeds every filter piece's pixel right of the target), each a whole row: the vertical
    /// lines `x = 1/2` in the rows `row`, `row + step`, … (`step` ±1), each from the grid line
    /// `offset + k` at its start to the next, times `weight`.
    ///
    /// Their propagated values are the same for every row (of the same height, checked), so
    /// each pixel row receives the same sequence of values from the rows `r = y + j` (for the
    /// filter pieces' `j`) that the run holds: added here target row by target row, in the
    /// order `add_curve` would add them source row by source row (the rows in the run's order,
    /// a row's pieces in order). The values are bitwise `add_curve`'s.
    pub fn add_rows_right_of<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        (col, row): (i64, i64),
        (n, step): (usize, i64),
        offset: f64,
        weight: f64,
    ) {
        let (w, h) = (self.width as i64, self.height as i64);
        debug_assert!(right_of_all(kernels.info(), col - self.col0, w));
        let (width, words) = (self.width, self.words);
        let (bit, word) = (1 << (width % 64), width / 64);
        let (cells, marks) = (&mut self.cells, &mut self.marks);
        let buffers = (&mut self.prop, &mut self.order);
        let run = (row, n, step, offset);
        let added = rows_right_of(
            kernels,
            run,
            weight,
            (self.row0, h),
            buffers,
            |y, order, all, js| {
                let cell = &mut cells[y * (width + 1) + width][1];
                let mut v = *cell;
                if all {
                    order.iter().for_each(|&(_, p)| v += p);
                } else {
                    for &(j, p) in order {
                        if (js.0..=js.1).contains(&j) {
                            v += p;
                        }
                    }
                }
                *cell = v;
                marks[y * words + word] |= bit;
            },
        );
        match added {
            Some(any) => self.zeroed &= !any,
            // Not exact: one by one.
            None => rows_one_by_one(self, kernels, (col, row), (n, step), offset, weight),
        }
    }

    /// The pixel values, row by row, handed to `row(y, x0, span)` as runs starting at column
    /// `x0`: the columns pieces touched one by one ([`Span::Values`]), the columns between them,
    /// where the accumulator is constant, as [`Span::Constant`] (never for a zero). The target
    /// is left zeroed, ready for [`Accumulator::reset`] without clearing it again: only the
    /// touched columns are read and cleared.
    ///
    /// Right of every piece nothing was deposited (all zero: no span). Left of a row's first
    /// piece the accumulator is constant; `left_open` says whether to hand that run too. A shape
    /// whose closed contours all lie within the window leaves only rounding noise there (the
    /// deposits of every path through a cell row telescope, §2.1): pass `false` to skip it.
    pub fn drain_spans(&mut self, left_open: bool, mut row: impl FnMut(usize, usize, Span)) {
        let mut values = std::mem::take(&mut self.row_values);
        let (width, words) = (self.width, words(self.width));
        values.resize(width.max(values.len()), 0.0);
        for y in 0..self.height {
            let marks = &mut self.marks[y * words..][..words];
            let cells = &mut self.cells[y * (width + 1)..][..width + 1];
            // Columns right to left: `next` is the last column visited (initially past the
            // deposits' column); the touched columns since the last gap, `next .. end`, are
            // written into `values` at their columns.
            let (mut acc, mut next, mut end) = (0.0, width + 1, width);
            for word in (0..words).rev() {
                let mut bits = std::mem::take(&mut marks[word]);
                while bits != 0 {
                    let c = word * 64 + 63 - bits.leading_zeros() as usize;
                    bits &= !(1 << (c % 64));
                    if c + 1 < next {
                        if next < end {
                            row(y, next, Span::Values(&values[next..end]));
                        }
                        let right = next.min(width);
                        if acc != 0.0 && c + 1 < right {
                            row(y, c + 1, Span::Constant(right - c - 1, acc));
                        }
                        end = c + 1;
                    }
                    let [in_cell, deposit] = std::mem::take(&mut cells[c]);
                    if c < width {
                        values[c] = in_cell + acc;
                    }
                    acc += deposit;
                    next = c;
                }
            }
            if next < end {
                row(y, next, Span::Values(&values[next..end]));
            }
            if left_open && acc != 0.0 && next > 0 && next <= width {
                row(y, 0, Span::Constant(next, acc));
            }
        }
        self.row_values = values;
        self.zeroed = true;
    }

    /// The pixel values onto `out` (`N` channels per pixel; the target's row `y` starts at
    /// pixel `y × stride` of `out`), straight from the sweep with no row buffer in between (for
    /// compositing in place): each touched column `x` by `value(x, pixel, v)`,
    /// the runs between and left of them where the accumulator is constant by `constant((y,
    /// x), run, v)`, the run starting at column `x` of row `y` (never for a zero; left of a
    /// row's first piece only when `left_open`, as for [`Accumulator::drain_spans`]), and
    /// `row_end(y)` after each row. Leaves the target zeroed as that does.
    pub fn drain_onto<const N: usize>(
        &mut self,
        left_open: bool,
        (out, stride): (&mut [[f64; N]], usize),
        mut value: impl FnMut(usize, &mut [f64; N], f64),
        mut constant: impl FnMut((usize, usize), &mut [[f64; N]], f64),
        mut row_end: impl FnMut(usize),
    ) {
        self.sweep::<false, _>(
            left_open,
            (out, stride),
            |row, c, v| value(c, &mut row[c], v),
            |row, (y, lo, hi), v| constant((y, lo), &mut row[lo..hi], v),
            |_, y| row_end(y),
        )
    }

    /// Every pixel value into `out` (the target's rows one after another, `width` values each),
    /// the zeros too, so that `out` need not be cleared first: the sweep of
    /// [`Accumulator::drain_onto`] (left of a row's pieces open) writing straight into
    /// `out`. Leaves the target zeroed as that does.
    ///
    /// The values are stored as `T` ([`Sample::from_f64`] of each sum).
    pub fn drain_into<T: Sample>(&mut self, out: &mut [T]) {
        self.drain_scaled(out.as_chunks_mut::<1>().0, [1.0]);
    }

    /// [`Accumulator::drain_into`] of the coverage times the colour `colour` (`N` channels,
    /// one pixel's `N` values after another): pixel value `v` stored as `colour[k] × v` in
    /// channel `k` (`T::from_pixel` of the products; `1 × v` is `v`).
    pub fn drain_scaled<T: Sample, const N: usize>(
        &mut self,
        out: &mut [[T; N]],
        colour: [f64; N],
    ) {
        self.drain_pixels(out, |v| T::from_pixel(colour.map(|c| c * v)));
    }

    /// [`Accumulator::drain_scaled`] over the premultiplied background `under` (channel `N − 1`
    /// the alpha): pixel value `v` stored as `c_k + (1 − c_α) b_k` in channel `k`, `c = colour ×
    /// v`, `b = under` (source-over onto the background; for a mask, `N = 1`, `c + (1 − c) b`),
    /// with the same operations as compositing the drained `f64` values afterwards, so the same
    /// values, in one pass and with no `f64` band in between.
    pub fn drain_under<T: Sample, const N: usize>(
        &mut self,
        out: &mut [[T; N]],
        colour: [f64; N],
        under: [f64; N],
    ) {
        self.drain_pixels(out, |v| {
            let c = colour.map(|c| c * v);
            let keep = 1.0 - c[N - 1];
            T::from_pixel(std::array::from_fn(|k| c[k] + keep * under[k]))
        });
    }

    /// [`Accumulator::drain_scaled`]'s sweep, each pixel's sum `v` stored as `px(v)`.
    #[inline(always)]
    fn drain_pixels<T: Sample, const N: usize>(
        &mut self,
        out: &mut [[T; N]],
        px: impl Fn(f64) -> [T; N],
    ) {
        let width = self.width;
        // The row's runs longer than 8, their first 8 values stored: `(lo, hi, v)`, the rest
        // to fill at the row's end; a slot written for every run and kept for the long ones.
        let mut runs = std::mem::take(&mut self.long_runs);
        runs.resize(width + 2, (0, 0, 0.0));
        let long = Cell::from_mut(&mut runs[..]).as_slice_of_cells();
        let n = Cell::new(0);
        self.sweep::<true, _>(
            true,
            (out, width),
            |row, c, v| row[c] = px(v),
            |row, (_, lo, hi), v| {
                if hi >= 8 {
                    // Every run (empty ones too, between adjacent touched columns) as one
                    // fixed-size store of the 8 values ending where it ends: the pixels it
                    // also covers on its left are handed later in the sweep (right to left,
                    // every pixel of the row) and overwritten. What a long run has left is
                    // filled at the row's end, with no branch on the run's length here: the
                    // gaps between touched columns follow the scene, and a branch on them is
                    // predicted well only in renders of one scene again and again (Fig. 6 top
                    // at scale 8 rendered alternately with a copy moved by (0.37, 0.26) px:
                    // 0.298 → 0.273 ms a render, one thread, pinned, medians of three runs of
                    // 3000; renders of the one scene unchanged, 0.209 ms; the values the same).
                    row[hi - 8..hi].copy_from_slice(&[px(v); 8]);
                    long[n.get()].set((lo, hi - 8, v));
                    n.set(n.get() + (hi - lo > 8) as usize);
                } else {
                    row[lo..hi].fill(px(v));
                }
            },
            |row, _| {
                for run in &long[..n.get()] {
                    let (lo, hi, v) = run.get();
                    // Zeros (most of an empty row) and long runs by `memset` or a loop.
                    row[lo..hi].fill(px(v));
                }
                n.set(0);
            },
        );
        self.long_runs = runs;
    }

    /// The sweep of [`Accumulator::drain_onto`] onto the rows of `out` (row `y` from element
    /// `y × stride`, `width` elements): `value(row, c, v)` for each touched column `c`,
    /// `constant(row, (y, lo, hi), v)` for the constant runs, `row_end(row, y)` after each row;
    /// `DENSE`: zero runs and the empty runs between adjacent touched columns handed too, and a
    /// row without pieces as one zero run.
    #[inline(always)]
    fn sweep<const DENSE: bool, X>(
        &mut self,
        left_open: bool,
        (out, stride): (&mut [X], usize),
        mut value: impl FnMut(&mut [X], usize, f64),
        mut constant: impl FnMut(&mut [X], (usize, usize, usize), f64),
        mut row_end: impl FnMut(&mut [X], usize),
    ) {
        let (width, words) = (self.width, words(self.width));
        for y in 0..self.height {
            let marks = &mut self.marks[y * words..][..words];
            let cells = &mut self.cells[y * (width + 1)..][..width + 1];
            let row = &mut out[y * stride..][..width];
            // Columns right to left; `next` is the leftmost column handed so far.
            let (mut acc, mut next) = (0.0, width);
            for word in (0..words).rev() {
                let mut bits = std::mem::take(&mut marks[word]);
                while bits != 0 {
                    let c = word * 64 + 63 - bits.leading_zeros() as usize;
                    bits &= !(1 << (c % 64));
                    let [in_cell, deposit] = std::mem::take(&mut cells[c]);
                    if c < width {
                        // Dense: every gap, the empty ones too (no branch on the gap's
                        // length, which the touched columns' spacing makes unpredictable).
                        // Else one branch on both tests (`&`, not `&&`).
                        if DENSE || ((acc != 0.0) & (c + 1 < next)) {
                            constant(row, (y, c + 1, next), acc);
                        }
                        value(row, c, in_cell + acc);
                        next = c;
                    }
                    acc += deposit;
                }
            }
            if left_open && (DENSE || acc != 0.0) && next > 0 {
                constant(row, (y, 0, next), acc);
            }
            row_end(row, y);
        }
        self.zeroed = true;
    }

    /// The pixel values, row-major, after the right-to-left accumulator sweep.
    pub fn finish(&self) -> Vec<f64> {
        let mut out = Vec::new();
        self.finish_into(&mut out);
        out
    }

    /// [`Accumulator::finish`] into a reused buffer.
    pub fn finish_into(&self, out: &mut Vec<f64>) {
        out.clear();
        out.resize(self.width * self.height, 0.0);
        for y in 0..self.height {
            let cells = &self.cells[y * (self.width + 1)..][..self.width + 1];
            let mut acc = 0.0;
            for x in (0..self.width).rev() {
                acc += cells[x + 1][1];
                out[y * self.width + x] = cells[x][0] + acc;
            }
        }
    }
}

/// The work of `add_rows_right_of` ([`Accumulator::add_rows_right_of`],
/// [`ColourAccumulator::add_rows_right_of`]) common to both accumulators: for the run of `n`
/// whole rows right of the window from the grid row `row` going `step`, with grid lines at
/// `offset + k`, into a target whose rows are the grid rows `row0 .. row0 + h`, calls `add(y,
/// order, all, (lo, hi))` for each target row `y` the run reaches, in order. `order` holds the
/// filter pieces' `(j, p)` (their rows and propagated values times `weight`) in the order a
/// target row receives them: by source row `y + j` in the run's order, then by piece, as
/// `add_curve` adds them; a piece adds to row `y` if the run holds its source row, `lo ≤ y + j
/// ≤ hi`, which `all` says holds for every piece. Returns whether any row was reached, or
/// `None` (nothing added) where the rows' heights could differ in their last bits (grid lines
/// not all multiples of ¼ below 2⁴⁰): the caller then adds the rows one by one.
#[inline(always)]
fn rows_right_of<K: FilterKernels + ?Sized>(
    kernels: &K,
    (row, n, step, offset): (i64, usize, i64, f64),
    weight: f64,
    (row0, h): (i64, i64),
    (prop_buf, order_buf): (&mut Vec<f64>, &mut Vec<(i64, f64)>),
    mut add: impl FnMut(usize, &[(i64, f64)], bool, (i64, i64)),
) -> Option<bool> {
    let info = kernels.info();
    let np = info.pieces.len();
    if n == 0 {
        return Some(false);
    }
    // Every row's height is the same (and `ys` every row's ends) where the grid lines are
    // multiples of ¼ below 2⁴⁰: all exact.
    let end = row + (n as i64 - 1) * step;
    let exact = (offset * 4.0).fract() == 0.0
        && offset.abs() < (1u64 << 40) as f64
        && row.unsigned_abs().max(end.unsigned_abs()) < 1 << 40;
    if !exact {
        return None;
    }
    let ys = whole_row(row, step, offset);
    let mut stack = ([0.0; STACK_PIECES], [(0, 0.0); STACK_PIECES]);
    let (prop, order) = if np <= STACK_PIECES {
        (&mut stack.0[..np], &mut stack.1[..np])
    } else {
        prop_buf.resize(np, 0.0);
        order_buf.resize(np, (0, 0.0));
        (&mut prop_buf[..np], &mut order_buf[..np])
    };
    kernels.propagate_solid(ys.0, ys.1, prop);
    for ((o, &(_, j)), &p) in order.iter_mut().zip(info.pieces).zip(&*prop) {
        *o = (j as i64, weight * p);
    }
    order.sort_by_key(|&(j, _)| j * step);
    let order = &*order;
    // Source rows `lo ..= hi` (relative to the target), pieces' rows `j_lo ..= j_hi`.
    let (first, last) = (row - row0, end - row0);
    let (lo, hi) = (first.min(last), first.max(last));
    let (j_lo, j_hi) = order
        .iter()
        .fold((i64::MAX, i64::MIN), |(a, b), &(j, _)| (a.min(j), b.max(j)));
    // The rows reached, those reached from every source row of their pieces among them.
    let (y0, y1) = ((lo - j_hi).max(0), (hi - j_lo).min(h - 1));
    let (inner0, inner1) = ((lo - j_lo).max(y0), (hi - j_hi).min(y1));
    // (Three loops, each with its `all` known: `add` is inlined into each.)
    if inner0 > inner1 {
        (y0..=y1).for_each(|y| add(y as usize, order, false, (lo - y, hi - y)));
    } else {
        (y0..inner0).for_each(|y| add(y as usize, order, false, (lo - y, hi - y)));
        (inner0..=inner1).for_each(|y| add(y as usize, order, true, (lo - y, hi - y)));
        (inner1 + 1..=y1).for_each(|y| add(y as usize, order, false, (lo - y, hi - y)));
    }
    Some(y0 <= y1)
}

/// A run of whole rows right of the window as `add_rows_right_of` takes it, added row by row as
/// the pieces the walk would have handed ([`whole_row`]): where [`rows_right_of`] cannot batch
/// them.
fn rows_one_by_one<A: Target, K: FilterKernels + ?Sized>(
    acc: &mut A,
    kernels: &K,
    (col, row): (i64, i64),
    (n, step): (usize, i64),
    offset: f64,
    weight: f64,
) {
    for r in (0..n as i64).map(|j| row + j * step) {
        let (y0, y1) = whole_row(r, step, offset);
        let piece = PieceRef::Line(&[[0.5, y0], [0.5, y1]]);
        acc.piece(kernels, (col, r), piece, weight);
    }
}

/// What both accumulators take a piece as ([`Accumulator`], [`ColourAccumulator`]): their
/// `add_piece` and `add_rows_right_of`, for sinks generic over the two.
pub(crate) trait Target {
    /// `add_piece`: one piece in `cell`, times `weight`.
    fn piece<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        piece: PieceRef,
        weight: f64,
    );
    /// `add_rows_right_of`: `n` whole rows right of the window from `cell` going `step`.
    fn rows<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        run: (usize, i64),
        offset: f64,
        weight: f64,
    );
    /// `add_area`: a piece of the box filter's area path, its in-cell value `value` and its
    /// propagated value `dy`, times `weight` (a colour accumulator's colours constant).
    fn area(&mut self, cell: (i64, i64), value: f64, dy: f64, weight: f64);
}

/// [`Target`] for an accumulator type, by its methods of the same names' prefix `add_`.
macro_rules! target {
    ($acc:ty) => {
        impl Target for $acc {
            #[inline(always)]
            fn piece<K>(&mut self, k: &K, c: (i64, i64), p: PieceRef, w: f64)
            where
                K: FilterKernels + ?Sized,
            {
                self.add_piece(k, c, p, w)
            }

            #[inline(always)]
            fn rows<K>(&mut self, k: &K, c: (i64, i64), run: (usize, i64), offset: f64, w: f64)
            where
                K: FilterKernels + ?Sized,
            {
                self.add_rows_right_of(k, c, run, offset, w)
            }

            #[inline(always)]
            fn area(&mut self, cell: (i64, i64), value: f64, dy: f64, weight: f64) {
                self.add_area(cell, value, dy, weight)
            }
        }
    };
}

target!(Accumulator);
target!(ColourAccumulator);

/// A row no piece touched (see `ColourAccumulator::extent`).
const NO_EXTENT: (usize, usize) = (usize::MAX, 0);

/// Widens a row's touched pixels `e` (see `ColourAccumulator::extent`) by what a filter piece
/// whose pixel is `px` puts in a row `width` pixels wide: its in-cell value there (if inside)
/// and its deposit left of it (if any pixel is).
#[inline(always)]
fn touch(e: &mut (usize, usize), px: i64, width: usize) {
    let w = width as i64;
    if (0..w).contains(&px) {
        *e = (e.0.min(px as usize), e.1.max(px as usize));
    }
    if px > 0 {
        let last = px.min(w) as usize - 1;
        *e = (e.0.min(last), e.1.max(last));
    }
}

/// The columns marked in one row's `marks` ([`mark`]), right to left, each mark cleared as
/// its column is taken.
#[inline(always)]
fn take_marks(marks: &mut [u64]) -> impl Iterator<Item = usize> + '_ {
    marks.iter_mut().enumerate().rev().flat_map(|(word, bits)| {
        let mut bits = std::mem::take(bits);
        std::iter::from_fn(move || {
            (bits != 0).then(|| {
                let c = 63 - bits.leading_zeros() as usize;
                bits &= !(1 << c);
                word * 64 + c
            })
        })
    })
}

/// Marks in `marks` (rows of [`words`]`(width)` words) what a filter piece whose pixel is `px`
/// puts in row `row`: its in-cell value's column (if inside) and its deposit's (if any pixel
/// is left of it).
#[inline(always)]
fn mark(marks: &mut [u64], row: usize, px: i64, width: usize) {
    let marks = &mut marks[row * words(width)..][..words(width)];
    if (0..width as i64).contains(&px) {
        marks[px as usize / 64] |= 1 << (px % 64);
    }
    if px > 0 {
        let col = px.min(width as i64) as usize;
        marks[col / 64] |= 1 << (col % 64);
    }
}

/// A run of one row's pixels from [`ColourAccumulator::drain_rows`], `channels` values per
/// pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Run<'a> {
    /// The pixels' values, one after the other.
    Values(&'a [f64]),
    /// `n` pixels of the one value.
    Constant(usize, &'a [f64]),
}

/// Most channels a [`ColourAccumulator`] holds (RGBA).
pub const MAX_CHANNELS: usize = 4;

/// How much of the kernel machinery a set of colours needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Degree {
    Constant,
    Linear,
    Quadratic,
}

/// A multi-channel target for colour polynomials of degree ≤ 2 ([`ColourPoly`], scene
/// coordinates), one per channel. The in-cell part weights the kernels' parts by the colour
/// re-expanded in the cell's local frame. The propagated part reaches pixel `ℓ` from the cell
/// `ℓ + i`, where the colour's expansion is a polynomial in `ℓ` of degree ≤ 2; it is deposited
/// as a constant, a slope and a curvature, so that the sweep adds `K + S·x + T·x²` at pixel
/// `x` — for linear colours (`T = 0`) this is the paper's linear accumulator (Eq. 5).
/// Constant colours use the solid kernels.
pub struct ColourAccumulator {
    width: usize,
    height: usize,
    channels: usize,
    col0: i64,
    row0: i64,
    in_cell: Vec<f64>,
    /// Constant deposits `K`, `(width + 1)` per row and channel.
    deposit: Vec<f64>,
    /// Slope and curvature deposits `[S, T]`, allocated only once a colour varying with `x`
    /// is set.
    deposit_st: Vec<[f64; 2]>,
    /// Whether a colour since the last reset varies with `x` (only then are the slope and
    /// curvature deposits non-zero: a colour of `y` alone has the same expansion in every
    /// cell of a row).
    sloped: bool,
    colour: Vec<ColourPoly>,
    degree: Degree,
    /// The colours' constant terms (the colours themselves where [`Degree::Constant`]).
    constant: [f64; MAX_CHANNELS],
    /// Per row, the pixels whose values pieces touched, `(lo, hi)` inclusive (in-cell values
    /// at a pixel, deposits at the pixels left of theirs); `(usize::MAX, 0)` for none.
    extent: Vec<(usize, usize)>,
    /// Per row, one bit per column `0 ..= width`, as [`Accumulator`]'s: where a piece put an
    /// in-cell value or a deposit (colours without slopes drain as runs between them).
    marks: Vec<u64>,
    /// Whether every entry of `in_cell`, `deposit` and `deposit_st` is zero, so that
    /// [`ColourAccumulator::reset`] need not clear them.
    zeroed: bool,
    /// One row's values, for [`ColourAccumulator::drain_rows`].
    row_values: Vec<f64>,
    cutter: Cutter,
    /// A piece's in-cell and propagated values for small filters (as [`Accumulator`]'s).
    small: [f64; 2 * STACK_PIECES],
    solid: Vec<f64>,
    solid_prop: Vec<f64>,
    lin: Vec<[f64; 3]>,
    lin_prop: Vec<[f64; 3]>,
    quad: Vec<[f64; 6]>,
    quad_prop: Vec<[f64; 6]>,
    /// Whole rows' pieces' values for filters of more than [`STACK_PIECES`] pieces (as
    /// [`Accumulator`]'s).
    order: Vec<(i64, f64)>,
}

impl ColourAccumulator {
    /// A zeroed target with `channels` channels.
    pub fn new(width: usize, height: usize, channels: usize) -> Self {
        Self::band(width, 0, height, channels)
    }

    /// A zeroed target for the image rows `row0 .. row0 + rows`.
    pub fn band(width: usize, row0: usize, rows: usize, channels: usize) -> Self {
        Self::window(0, width, row0, rows, channels)
    }

    /// A zeroed target for the pixels `col0 .. col0 + width × row0 .. row0 + rows`, as
    /// [`Accumulator::window`].
    ///
    /// # Panics
    /// If `channels` is 0 or above [`MAX_CHANNELS`].
    pub fn window(col0: usize, width: usize, row0: usize, rows: usize, channels: usize) -> Self {
        assert!(
            (1..=MAX_CHANNELS).contains(&channels),
            "1 to {MAX_CHANNELS} channels"
        );
        let height = rows;
        ColourAccumulator {
            width,
            height,
            channels,
            col0: col0 as i64,
            row0: row0 as i64,
            in_cell: vec![0.0; width * height * channels],
            deposit: vec![0.0; (width + 1) * height * channels],
            deposit_st: Vec::new(),
            sloped: false,
            colour: vec![[0.0; 6]; channels],
            degree: Degree::Constant,
            constant: [0.0; MAX_CHANNELS],
            extent: vec![NO_EXTENT; height],
            marks: vec![0; words(width) * height],
            zeroed: true,
            row_values: Vec::new(),
            cutter: Cutter::new(),
            small: [0.0; 2 * STACK_PIECES],
            solid: Vec::new(),
            solid_prop: Vec::new(),
            lin: Vec::new(),
            lin_prop: Vec::new(),
            quad: Vec::new(),
            quad_prop: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Zeroes the target and moves it to the pixels `col0 .. col0 + width × row0 .. row0 +
    /// rows` with `channels` channels, keeping its memory (as [`Accumulator::reset`]).
    ///
    /// # Panics
    /// If `channels` is 0 or above [`MAX_CHANNELS`].
    pub fn reset(&mut self, col0: usize, width: usize, row0: usize, rows: usize, channels: usize) {
        assert!(
            (1..=MAX_CHANNELS).contains(&channels),
            "1 to {MAX_CHANNELS} channels"
        );
        (self.col0, self.width, self.row0, self.height) = (col0 as i64, width, row0 as i64, rows);
        self.channels = channels;
        // All zero after a drain: the entries then only need to exist (any layout of zeros
        // is a zeroed target).
        let zeroed = std::mem::replace(&mut self.zeroed, true);
        for (v, n) in [
            (&mut self.in_cell, width * rows * channels),
            (&mut self.deposit, (width + 1) * rows * channels),
        ] {
            if !zeroed {
                v.clear();
            }
            v.resize(n, 0.0);
        }
        if !self.deposit_st.is_empty() {
            if !zeroed {
                self.deposit_st.clear();
            }
            self.deposit_st.resize(self.deposit.len(), [0.0; 2]);
        }
        self.extent.clear();
        self.extent.resize(rows, NO_EXTENT);
        if !zeroed {
            self.marks.clear();
        }
        debug_assert!(self.marks.iter().all(|&m| m == 0));
        let marks = words(width) * rows;
        self.marks.resize(marks.max(self.marks.len()), 0);
        self.sloped = false;
        self.colour.clear();
        self.colour.resize(channels, [0.0; 6]);
        self.degree = Degree::Constant;
        self.constant = [0.0; MAX_CHANNELS];
    }

    /// Sets the colour polynomials (one per channel) of the pieces added next.
    pub fn set_colour(&mut self, colour: &[ColourPoly]) {
        assert_eq!(
            colour.len(),
            self.channels,
            "one colour function per channel"
        );
        self.colour.clear();
        self.colour.extend_from_slice(colour);
        self.constant = [0.0; MAX_CHANNELS];
        for (k, c) in self.constant.iter_mut().zip(colour) {
            *k = c[0];
        }
        self.degree = if colour.iter().any(|c| c[3..].iter().any(|&v| v != 0.0)) {
            Degree::Quadratic
        } else if colour.iter().any(|c| c[1..3].iter().any(|&v| v != 0.0)) {
            Degree::Linear
        } else {
            Degree::Constant
        };
        // S and T (below) vanish unless C10, C20 or C11 does not.
        if colour
            .iter()
            .any(|c| c[1] != 0.0 || c[3] != 0.0 || c[4] != 0.0)
        {
            self.sloped = true;
            if self.deposit_st.len() < self.deposit.len() {
                self.deposit_st.resize(self.deposit.len(), [0.0; 2]);
            }
        }
    }

    /// Adds `weight ×` the boundary integral of one segment for the colours `colour` (one per
    /// channel).
    pub fn add_segment(
        &mut self,
        kernels: &dyn FilterKernels,
        seg: &Segment,
        colour: &[ColourPoly],
        weight: f64,
    ) {
        self.set_colour(colour);
        let mut cutter = std::mem::take(&mut self.cutter);
        let (cols, rows) = ((self.col0, self.width), (self.row0, self.height));
        cut_for_window(&mut cutter, kernels, seg, cols, rows, |cell, piece| {
            self.add_curve(kernels, cell, piece, weight)
        });
        self.cutter = cutter;
    }

    /// Adds `weight ×` the contributions of one piece in `cell` (cell-local coordinates), in
    /// the colours last set.
    #[inline]
    pub fn add_curve<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        piece: &Curve,
        weight: f64,
    ) {
        self.add_piece(kernels, cell, PieceRef::Curve(piece), weight)
    }

    /// [`ColourAccumulator::add_curve`] of a built or an unbuilt piece.
    #[inline(always)]
    pub(crate) fn add_piece<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        cell: (i64, i64),
        piece: PieceRef,
        weight: f64,
    ) {
        let info = kernels.info();
        let (w, h, nc) = (self.width as i64, self.height as i64, self.channels);
        let (cx, cy) = (cell.0 - self.col0, cell.1 - self.row0);
        if !reaches_rows(info, cy, h) {
            return;
        }
        let np = info.pieces.len();
        let (y0, y1) = piece.ys();
        // Right of the window only the deposits count: the in-cell kernels are not run (their
        // values, left as they were, are not read).
        let in_cell = !right_of_all(info, cx, w);
        // Constant colours through the solid kernels; linear and quadratic ones through their
        // parts (`add_parts`).
        match self.degree {
            Degree::Constant => {
                // As `Accumulator::add_curve`: small filters' values in a fixed array, and
                // pieces whose pixels all lie inside added without range checks.
                let (solid, prop) =
                    piece_buffers(&mut self.small, &mut self.solid, &mut self.solid_prop, np);
                if in_cell {
                    piece.solid(kernels, solid);
                }
                kernels.propagate_solid(y0, y1, prop);
                let mut wc = [0.0; MAX_CHANNELS];
                for (wc, c) in wc.iter_mut().zip(&self.colour) {
                    *wc = weight * c[0];
                }
                let wc = &wc[..nc];
                self.zeroed = false;
                let (width, words) = (self.width, words(self.width));
                if inside_all(info, (cx, cy), (w, h)) {
                    for (k, &(i, j)) in info.pieces.iter().enumerate() {
                        let (px, py) = ((cx - i as i64) as usize, (cy - j as i64) as usize);
                        let e = &mut self.extent[py];
                        *e = (e.0.min(px - 1), e.1.max(px));
                        self.marks[py * words + px / 64] |= 1 << (px % 64);
                        let at = (py * width + px) * nc;
                        for (d, c) in self.in_cell[at..at + nc].iter_mut().zip(wc) {
                            *d += c * solid[k];
                        }
                        let at = (py * (width + 1) + px) * nc;
                        for (d, c) in self.deposit[at..at + nc].iter_mut().zip(wc) {
                            *d += c * prop[k];
                        }
                    }
                    return;
                }
                for (k, &(i, j)) in info.pieces.iter().enumerate() {
                    let (px, py) = (cx - i as i64, cy - j as i64);
                    if py < 0 || py >= h {
                        continue;
                    }
                    let row = py as usize;
                    touch(&mut self.extent[row], px, self.width);
                    mark(&mut self.marks, row, px, self.width);
                    if (0..w).contains(&px) {
                        let at = (row * self.width + px as usize) * nc;
                        for (d, c) in self.in_cell[at..at + nc].iter_mut().zip(wc) {
                            *d += c * solid[k];
                        }
                    }
                    if px > 0 {
                        let at = (row * (self.width + 1) + px.min(w) as usize) * nc;
                        for (d, c) in self.deposit[at..at + nc].iter_mut().zip(wc) {
                            *d += c * prop[k];
                        }
                    }
                }
            }
            Degree::Linear => {
                self.lin.resize(np, [0.0; 3]);
                self.lin_prop.resize(np, [0.0; 3]);
                if in_cell {
                    piece.parts(
                        &mut self.lin[..],
                        |p, out| kernels.bezier_linear(p, out),
                        |p, w, out| kernels.conic_linear(p, w, out),
                    );
                }
                kernels.propagate_linear(y0, y1, &mut self.lin_prop);
                let (lin, prop) = (take(&mut self.lin), take(&mut self.lin_prop));
                self.add_parts(info, cell, weight, (&lin, &prop));
                (self.lin, self.lin_prop) = (lin, prop);
            }
            Degree::Quadratic => {
                self.quad.resize(np, [0.0; 6]);
                self.quad_prop.resize(np, [0.0; 6]);
                if in_cell {
                    piece.parts(
                        &mut self.quad[..],
                        |p, out| kernels.bezier_quadratic(p, out),
                        |p, w, out| kernels.conic_quadratic(p, w, out),
                    );
                }
                kernels.propagate_quadratic(y0, y1, &mut self.quad_prop);
                let (quad, prop) = (take(&mut self.quad), take(&mut self.quad_prop));
                self.add_parts(info, cell, weight, (&quad, &prop));
                (self.quad, self.quad_prop) = (quad, prop);
            }
        }
    }

    /// [`Accumulator::add_area`] in the constant colours last set: a piece of the box filter's
    /// area path in `cell` (the walks of [`crate::cut::Cutter`]), its in-cell value `value` and
    /// its propagated value `dy`, times `weight` and each channel's colour. For filters of one
    /// piece at `(0, 0)`, whose pixel is the piece's cell, as [`ColourAccumulator::add_curve`]
    /// with the kernels' values given.
    #[inline(always)]
    pub fn add_area(&mut self, cell: (i64, i64), value: f64, dy: f64, weight: f64) {
        debug_assert!(self.degree == Degree::Constant, "constant colours");
        let (w, h, nc) = (self.width as i64, self.height as i64, self.channels);
        let (px, py) = (cell.0 - self.col0, cell.1 - self.row0);
        if py < 0 || py >= h || px < 0 {
            return;
        }
        self.zeroed = false;
        let (row, width) = (py as usize, self.width);
        touch(&mut self.extent[row], px, width);
        mark(&mut self.marks, row, px, width);
        let (value, dy) = (weight * value, weight * dy);
        if px < w {
            let at = (row * width + px as usize) * nc;
            for (d, c) in self.in_cell[at..at + nc].iter_mut().zip(&self.constant) {
                *d += c * value;
            }
        }
        if px > 0 {
            let at = (row * (width + 1) + px.min(w) as usize) * nc;
            for (d, c) in self.deposit[at..at + nc].iter_mut().zip(&self.constant) {
                *d += c * dy;
            }
        }
    }

    /// [`ColourAccumulator::add_curve`] for `n` whole rows right of the window, as
    /// [`Accumulator::add_rows_right_of`] takes them: in constant colours each pixel row
    /// receives the same sequence of values in every channel, added target row by target row
    /// in `add_curve`'s order, bitwise its values. Colours that vary (their propagated values
    /// differ from row to row) take the rows one by one.
    pub fn add_rows_right_of<K: FilterKernels + ?Sized>(
        &mut self,
        kernels: &K,
        (col, row): (i64, i64),
        (n, step): (usize, i64),
        offset: f64,
        weight: f64,
    ) {
        let (w, h, nc) = (self.width as i64, self.height as i64, self.channels);
        debug_assert!(right_of_all(kernels.info(), col - self.col0, w));
        if self.degree == Degree::Constant {
            let mut wc = [0.0; MAX_CHANNELS];
            for (wc, c) in wc.iter_mut().zip(&self.colour) {
                *wc = weight * c[0];
            }
            let (width, words) = (self.width, words(self.width));
            let (deposit, extent, marks) = (&mut self.deposit, &mut self.extent, &mut self.marks);
            let buffers = (&mut self.solid_prop, &mut self.order);
            let run = (row, n, step, offset);
            // What a piece right of the window touches (`touch`, `mark`): the deposit's
            // column `width`, feeding the pixels up to `width − 1` (none in a window of none).
            let (bit, word, last) = (1 << (width % 64), width / 64, width.max(1) - 1);
            // The values unweighted (`1 × p`, exact): each channel's weight as `add_curve`'s.
            let added = rows_right_of(
                kernels,
                run,
                1.0,
                (self.row0, h),
                buffers,
                |y, order, all, js| {
                    if width > 0 {
                        let e = &mut extent[y];
                        *e = (e.0.min(last), e.1.max(last));
                        marks[y * words + word] |= bit;
                    }
                    let at = (y * (width + 1) + width) * nc;
                    for (d, &c) in deposit[at..at + nc].iter_mut().zip(&wc[..nc]) {
                        let mut v = *d;
                        for &(j, p) in order {
                            if all || (js.0..=js.1).contains(&j) {
                                v += c * p;
                            }
                        }
                        *d = v;
                    }
                },
            );
            if let Some(any) = added {
                self.zeroed &= !any;
                return;
            }
        }
        rows_one_by_one(self, kernels, (col, row), (n, step), offset, weight);
    }

    /// Adds `weight ×` one piece's kernel parts in `cell` (`in_cell` and `prop`, one array of
    /// the first `P` parts — `[F0, F1, F2]` for linear colours, all six for quadratic — per
    /// filter piece) in the colours last set.
    #[inline(always)]
    fn add_parts<const P: usize>(
        &mut self,
        info: &FilterInfo,
        cell: (i64, i64),
        weight: f64,
        (in_cell, prop): (&[[f64; P]], &[[f64; P]]),
    ) {
        let (w, h, nc) = (self.width as i64, self.height as i64, self.channels);
        let (cx, cy) = (cell.0 - self.col0, cell.1 - self.row0);
        let o = info.offset;
        let (ox, oy) = (o + cell.0 as f64, o + cell.1 as f64);
        // The colours in the cell's frame, the same for every filter piece.
        let mut local = [[0.0; 6]; MAX_CHANNELS];
        for (l, c) in local.iter_mut().zip(&self.colour) {
            *l = shifted(c, ox, oy);
        }
        for (k, &(i, j)) in info.pieces.iter().enumerate() {
            let (px, py) = (cx - i as i64, cy - j as i64);
            if py < 0 || py >= h {
                continue;
            }
            let row = py as usize;
            let (v, p) = (&in_cell[k], &prop[k]);
            self.zeroed = false;
            touch(&mut self.extent[row], px, self.width);
            mark(&mut self.marks, row, px, self.width);
            for (ch, c) in self.colour.iter().enumerate() {
                if (0..w).contains(&px) {
                    let value: f64 = local[ch].iter().zip(v).map(|(d, v)| d * v).sum();
                    self.in_cell[(row * self.width + px as usize) * nc + ch] += weight * value;
                }
                if px > 0 {
                    // Pixel ℓ < px sees the segment from its piece cell ℓ + i, of origin
                    // x = o + ℓ + i: the colour's expansion there, times the parts, is
                    // K + S·ℓ + T·ℓ² (exactly: the expansion is quadratic in ℓ; the parts
                    // beyond `P` are zero).
                    let col = px.min(w) as usize;
                    let d = shifted(c, o + i as f64, oy);
                    let kk: f64 = d.iter().zip(p).map(|(d, p)| d * p).sum();
                    let s = d[1] * p[0] + 2.0 * c[3] * p[1] + c[4] * p[2];
                    let t = c[3] * p[0];
                    let at = (row * (self.width + 1) + col) * nc + ch;
                    self.deposit[at] += weight * kk;
                    if self.sloped {
                        self.deposit_st[at][0] += weight * s;
                        self.deposit_st[at][1] += weight * t;
                    }
                }
            }
        }
    }

    /// Pixel values, row-major, `channels` per pixel.
    pub fn finish(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.width * self.height * self.channels];
        self.finish_into(&mut out);
        out
    }

    /// Every pixel value of the target into `out` (`height × width × channels`, row-major),
    /// open on the left (as [`ColourAccumulator::drain_rows`] with `left_open`), leaving the
    /// target zeroed. Colours without slopes are swept straight into `out`, right to left
    /// over the touched columns, the runs between them and left of them written with the
    /// accumulated constant (zero right of them and in untouched rows), so that `out` need not
    /// be cleared first nor a row's values be copied (Fig. 7's 16 colours at scale 8 spent 31 %
    /// of their render copying rows and 13 % clearing the band); colours with slopes by
    /// [`ColourAccumulator::drain_rows`] into `out` cleared.
    pub fn drain_band(&mut self, out: &mut [f64]) {
        let (nc, width) = (self.channels, self.width);
        let out = &mut out[..self.height * width * nc];
        if self.sloped {
            out.fill(0.0);
            self.drain_rows(true, |y, x0, run| {
                let at = (y * width + x0) * nc;
                match run {
                    Run::Values(v) => out[at..at + v.len()].copy_from_slice(v),
                    Run::Constant(n, v) => {
                        for p in out[at..at + n * nc].chunks_exact_mut(nc) {
                            p.copy_from_slice(v)
                        }
                    }
                }
            });
            return;
        }
        match nc {
            1 => self.drain_band_n::<1>(out),
            2 => self.drain_band_n::<2>(out),
            3 => self.drain_band_n::<3>(out),
            _ => self.drain_band_n::<4>(out),
        }
    }

    /// [`ColourAccumulator::drain_band`] of constant colours in `N` channels.
    fn drain_band_n<const N: usize>(&mut self, out: &mut [f64]) {
        debug_assert!(self.channels == N && !self.sloped);
        let (width, words) = (self.width, words(self.width));
        let out = out.as_chunks_mut::<N>().0;
        for (y, row) in out.chunks_exact_mut(width).enumerate() {
            let (lo, hi) = std::mem::replace(&mut self.extent[y], NO_EXTENT);
            if lo > hi {
                row.fill([0.0; N]);
                continue;
            }
            let marks = &mut self.marks[y * words..][..words];
            let dep = self.deposit[y * (width + 1) * N..][..(width + 1) * N].as_chunks_mut::<N>();
            let cells = self.in_cell[y * width * N..][..width * N].as_chunks_mut::<N>();
            let (dep, cells) = (dep.0, cells.0);
            // Columns right to left, as `drain_rows`: `next` is the last column visited, the
            // columns from the one right of a mark to `next` (within the row) have the sum of
            // the deposits right of them.
            let (mut acc, mut next) = ([0.0; N], width);
            for c in take_marks(marks) {
                if c + 1 < next {
                    row[c + 1..next].fill(acc);
                }
                if c < width {
                    let v = std::mem::replace(&mut cells[c], [0.0; N]);
                    row[c] = std::array::from_fn(|k| v[k] + acc[k]);
                    next = c;
                }
                let d = std::mem::replace(&mut dep[c], [0.0; N]);
                acc = std::array::from_fn(|k| acc[k] + d[k]);
            }
            row[..next].fill(acc);
        }
        self.zeroed = true;
    }

    /// The pixel values row by row, handed to `row(y, x0, run)` as runs of pixels from column
    /// `x0` that may be non-zero ([`Run`], `channels` values per pixel): the pixels pieces
    /// touched, the pixels between them, and, when `left_open`, all pixels left of them (where
    /// the accumulated polynomial is constant; see [`Accumulator::drain_spans`] for when it is
    /// zero). Colours without slopes (constant in `x` between touched columns) come as the
    /// touched columns' values and constant runs between them, as [`Accumulator::drain_spans`];
    /// colours with slopes as one run of values per row. Only those runs are swept and
    /// cleared, leaving the target zeroed for [`ColourAccumulator::reset`] without clearing it
    /// again.
    pub fn drain_rows(&mut self, left_open: bool, mut row: impl FnMut(usize, usize, Run)) {
        let (nc, width, words) = (self.channels, self.width, words(self.width));
        let mut values = std::mem::take(&mut self.row_values);
        for y in 0..self.height {
            let (lo, hi) = std::mem::replace(&mut self.extent[y], NO_EXTENT);
            let marks = &mut self.marks[y * words..][..words];
            if lo > hi {
                continue;
            }
            if self.sloped {
                marks.fill(0);
                let lo = if left_open { 0 } else { lo };
                values.resize((hi + 1 - lo) * nc, 0.0);
                self.sweep_sloped(y, (lo, hi), &mut values);
                row(y, lo, Run::Values(&values));
                continue;
            }
            values.resize(width * nc, 0.0);
            let dep = &mut self.deposit[y * (width + 1) * nc..][..(width + 1) * nc];
            let cells = &mut self.in_cell[y * width * nc..][..width * nc];
            // Columns right to left, as `Accumulator::drain_spans`: `next` is the last column
            // visited, `end` the end of the run of touched columns since the last gap (their
            // values written at their columns in `values`).
            let (mut acc, mut next, mut end) = ([0.0; MAX_CHANNELS], width + 1, width);
            for c in take_marks(marks) {
                if c + 1 < next {
                    if next < end {
                        row(y, next, Run::Values(&values[next * nc..end * nc]));
                    }
                    let gap = next.min(width);
                    if acc[..nc].iter().any(|&a| a != 0.0) && c + 1 < gap {
                        row(y, c + 1, Run::Constant(gap - c - 1, &acc[..nc]));
                    }
                    end = c + 1;
                }
                if c < width {
                    for ch in 0..nc {
                        values[c * nc + ch] = std::mem::take(&mut cells[c * nc + ch]) + acc[ch];
                    }
                }
                for (a, d) in acc.iter_mut().zip(&mut dep[c * nc..(c + 1) * nc]) {
                    *a += std::mem::take(d);
                }
                next = c;
            }
            if next < end {
                row(y, next, Run::Values(&values[next * nc..end * nc]));
            }
            if left_open && acc[..nc].iter().any(|&a| a != 0.0) && next > 0 && next <= width {
                row(y, 0, Run::Constant(next, &acc[..nc]));
            }
        }
        self.row_values = values;
        self.zeroed = true;
    }

    /// The values of row `y`'s pixels `lo ..= hi` into `values` (each written, `channels` per
    /// pixel)
    /// for colours with slopes: the sweep of the constant, slope and curvature deposits, which
    /// it clears with the in-cell values.
    fn sweep_sloped(&mut self, y: usize, span: (usize, usize), values: &mut [f64]) {
        match self.channels {
            1 => self.sweep_sloped_n::<1>(y, span, values),
            2 => self.sweep_sloped_n::<2>(y, span, values),
            3 => self.sweep_sloped_n::<3>(y, span, values),
            _ => self.sweep_sloped_n::<4>(y, span, values),
        }
    }

    /// [`ColourAccumulator::sweep_sloped`] in `N` channels, all of a pixel's at once (each
    /// channel's sums as one channel's alone).
    fn sweep_sloped_n<const N: usize>(
        &mut self,
        y: usize,
        (lo, hi): (usize, usize),
        values: &mut [f64],
    ) {
        debug_assert!(self.channels == N);
        let width = self.width;
        let (dep, st) = (
            &mut self.deposit[y * (width + 1) * N..][..(width + 1) * N],
            &mut self.deposit_st[y * (width + 1) * N..][..(width + 1) * N],
        );
        let (dep, st) = (dep.as_chunks_mut::<N>().0, st.as_chunks_mut::<N>().0);
        let cells = self.in_cell[y * width * N..][..width * N]
            .as_chunks_mut::<N>()
            .0;
        let values = values[..(hi + 1 - lo) * N].as_chunks_mut::<N>().0;
        let (mut k, mut s, mut t) = ([0.0; N], [0.0; N], [0.0; N]);
        for x in (lo..=hi).rev() {
            let d = std::mem::replace(&mut dep[x + 1], [0.0; N]);
            let e = std::mem::replace(&mut st[x + 1], [[0.0; 2]; N]);
            let c = std::mem::replace(&mut cells[x], [0.0; N]);
            let xf = (self.col0 + x as i64) as f64;
            for ch in 0..N {
                k[ch] += d[ch];
                s[ch] += e[ch][0];
                t[ch] += e[ch][1];
                values[x - lo][ch] = c[ch] + k[ch] + (s[ch] + t[ch] * xf) * xf;
            }
        }
    }

    /// [`ColourAccumulator::finish`] into `out` (`width × height × channels` values).
    pub fn finish_into(&self, out: &mut [f64]) {
        let nc = self.channels;
        assert_eq!(out.len(), self.width * self.height * nc, "output size");
        for y in 0..self.height {
            for ch in 0..nc {
                let (mut k, mut s, mut t) = (0.0, 0.0, 0.0);
                for x in (0..self.width).rev() {
                    let d = (y * (self.width + 1) + x + 1) * nc + ch;
                    k += self.deposit[d];
                    let at = (y * self.width + x) * nc + ch;
                    if !self.sloped {
                        out[at] = self.in_cell[at] + k;
                    } else {
                        s += self.deposit_st[d][0];
                        t += self.deposit_st[d][1];
                        let xf = (self.col0 + x as i64) as f64;
                        out[at] = self.in_cell[at] + k + (s + t * xf) * xf;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run's marks (`run_masks`, `mark_run`) against its bits set one by one, for every run
    /// length a row of pieces can have and starts in and across a word's end.
    #[test]
    fn run_marks_are_the_runs_bits() {
        for n in 1..64 {
            for first in 0..200 {
                let mut one_by_one = [0u64; 6];
                for px in first..first + n {
                    one_by_one[px / 64] |= 1 << (px % 64);
                }
                let mut run = [0u64; 6];
                mark_run(&mut run[first / 64..], run_masks(n, first));
                assert_eq!(run, one_by_one, "n {n}, first {first}");
            }
        }
    }

    /// A cubic from (−5, 2.5) to (150.2, 30.7) reaching outside a 130 × 38 window.
    fn arch() -> Segment {
        Segment::Bezier(vec![
            [-5.0, 2.5],
            [30.0, 60.0],
            [90.0, -20.0],
            [150.2, 30.7],
        ])
    }

    /// A run of `n` whole rows right of a window, in column `col` from the grid row `first`
    /// going `step` (grid lines at `o + k`), times 0.35: into `rows` at once (and a run of none),
    /// into `pieces` as the rows' pieces built one by one, each the vertical line `x = 1/2`
    /// from the row's grid line at its start to the next, cell-local.
    fn batched_and_one_by_one<A: Target>(
        kernels: &dyn FilterKernels,
        (rows, pieces): (&mut A, &mut A),
        ((col, first), (n, step), o): ((i64, i64), (usize, i64), f64),
    ) {
        rows.rows(kernels, (col, first), (n, step), o, 0.35);
        rows.rows(kernels, (col, first), (0, step), o, 0.35);
        for j in 0..n as i64 {
            let r = first + j * step;
            let (top, bottom) = (o + r as f64, o + (r + 1) as f64);
            let (y0, y1) = if step > 0 {
                (top, bottom)
            } else {
                (bottom, top)
            };
            let piece = Curve::line([0.5, y0 - top], [0.5, y1 - top]);
            pieces.piece(kernels, (col, r), PieceRef::Curve(&piece), 0.35);
        }
    }

    /// Whole rows right of the window added at once ([`Accumulator::add_rows_right_of`]) leave
    /// the target bitwise as [`Accumulator::add_curve`] does with each row's piece (the vertical
    /// line in the window's column right of the target, from one grid line to the next):
    /// going down and up, runs longer and shorter than the filter, at the target's top and
    /// bottom and past them, over pieces already there; for the box, the tent, Mitchell and
    /// Lanczos 3 (more pieces than are kept on the stack), at offsets 0 and ½ and far from the
    /// origin (where the rows are added one by one); a run of no rows adds nothing.
    #[test]
    fn whole_rows_right_are_their_pieces() {
        use crate::filters::{BOX, LANCZOS3, MITCHELL, TENT};
        let runs = [
            (1, 3, 9),
            (-1, 14, 6),
            (1, 1, 1),
            (1, -2, 22),
            (-1, 20, 3),
            (-1, 2, 4),
        ];
        for kernels in [BOX, TENT, MITCHELL, LANCZOS3] {
            let info = kernels.info();
            for (step, row, n) in runs {
                for shift in [0, 1 << 41] {
                    let (col0, row0) = (2 + shift, 1 + shift);
                    let col = Window::for_pixels((col0, 40), (row0, 16), info.pieces).x.1 + 1;
                    let target = || Accumulator::window(col0 as usize, 40, row0 as usize, 16);
                    let (mut rows, mut pieces) = (target(), target());
                    let (o, far) = (info.offset, shift as f64);
                    let line = Segment::line([far - 3.0, far + 0.3], [far + 50.0, far + 17.2]);
                    for acc in [&mut rows, &mut pieces] {
                        acc.add_segment(kernels, &line, 0.35);
                    }
                    let run = ((col, row0 + row), (n, step), o);
                    batched_and_one_by_one(kernels, (&mut rows, &mut pieces), run);
                    let what = format!("{} {step} {row} {n} {shift}", info.name);
                    assert!(
                        rows.cells == pieces.cells && rows.marks == pieces.marks,
                        "{what}"
                    );
                    assert!(rows.cells.iter().any(|c| c[1] != 0.0), "{what}");
                }
            }
        }
    }

    #[test]
    fn colour_whole_rows_right_are_their_pieces() {
        // As `whole_rows_right_are_their_pieces`, for RGBA: constant colours batched, bitwise
        // the pieces' values, and a gradient (whose rows differ) one by one, the same too.
        use crate::filters::{BOX, LANCZOS3, MITCHELL, TENT};
        let constant: Vec<ColourPoly> = [0.2, 0.5, 0.7, 0.9]
            .iter()
            .map(|&c| [c, 0.0, 0.0, 0.0, 0.0, 0.0])
            .collect();
        let gradient: Vec<ColourPoly> = [0.2, 0.5, 0.7, 0.9]
            .iter()
            .map(|&c| [c, 0.01, -0.02, 0.0, 0.0, 0.0])
            .collect();
        let runs = [(1, 3, 9), (-1, 14, 6), (1, 1, 1), (1, -2, 22), (-1, 20, 3)];
        for kernels in [BOX, TENT, MITCHELL, LANCZOS3] {
            let info = kernels.info();
            for colour in [&constant, &gradient] {
                for (step, row, n) in runs {
                    for shift in [0, 1 << 41] {
                        let (col0, row0) = (2 + shift, 1 + shift);
                        let col = Window::for_pixels((col0, 40), (row0, 16), info.pieces).x.1 + 1;
                        let target =
                            || ColourAccumulator::window(col0 as usize, 40, row0 as usize, 16, 4);
                        let (mut rows, mut pieces) = (target(), target());
                        let (o, far) = (info.offset, shift as f64);
                        let line = Segment::line([far - 3.0, far + 0.3], [far + 50.0, far + 17.2]);
                        for acc in [&mut rows, &mut pieces] {
                            acc.add_segment(kernels, &line, colour, 0.35);
                        }
                        let run = ((col, row0 + row), (n, step), o);
                        batched_and_one_by_one(kernels, (&mut rows, &mut pieces), run);
                        let what = format!("{} {step} {row} {n} {shift}", info.name);
                        assert!(
                            rows.deposit == pieces.deposit
                                && rows.deposit_st == pieces.deposit_st
                                && rows.extent == pieces.extent
                                && rows.marks == pieces.marks,
                            "{what}"
                        );
                        assert!(rows.finish() == pieces.finish(), "{what}");
                        assert!(rows.deposit.iter().any(|&d| d != 0.0), "{what}");
                    }
                }
            }
        }
    }

    /// The sparse drains hand exactly the dense sweep's values ([`Accumulator::finish`]),
    /// bitwise: touched columns one by one, the rest as constant runs, zeros left out (or, for
    /// `drain_into`, every value written); and they leave the target zeroed for the next shape.
    #[test]
    fn drained_spans_are_the_dense_sweep() {
        let star: Vec<Segment> = (0..7)
            .map(|k| {
                let p = |k: usize| {
                    let a = k as f64 * 3.0 * std::f64::consts::TAU / 7.0;
                    [40.3 + 37.0 * a.cos(), 20.1 + 19.0 * a.sin()]
                };
                Segment::line(p(k), p(k + 1))
            })
            .collect();
        let curve = [arch(), Segment::Bezier(vec![[150.2, 30.7], [-5.0, 2.5]])];
        let mut acc = Accumulator::window(3, 130, 1, 38);
        let shapes = [(&star[..], false), (&curve[..], true), (&star[..], true)];
        // Each drain: `drain_spans`, `drain_onto` (one call per touched pixel) and
        // `drain_into` (every value, into a target of NaNs: left of the pieces open).
        for ((shape, left_open), drain) in
            shapes.into_iter().flat_map(|s| (0..3).map(move |d| (s, d)))
        {
            acc.reset(3, 130, 1, 38);
            for k in [
                crate::filters::BOX,
                crate::filters::by_name("mitchell").unwrap(),
            ] {
                for s in shape {
                    acc.add_segment(k, s, 0.75);
                }
            }
            let dense = acc.finish();
            let mut sparse = vec![if drain == 2 { f64::NAN } else { 0.0 }; dense.len()];
            let mut runs = 0;
            let mut write = |y: usize, x0: usize, run: Span| {
                runs += 1;
                let row = &mut sparse[y * 130..(y + 1) * 130];
                match run {
                    Span::Values(v) => row[x0..x0 + v.len()].copy_from_slice(v),
                    Span::Constant(n, v) => {
                        assert_ne!(v, 0.0);
                        row[x0..x0 + n].fill(v)
                    }
                }
            };
            match drain {
                0 => acc.drain_spans(left_open, &mut write),
                1 => {
                    let (pixels, _) = sparse.as_chunks_mut::<1>();
                    acc.drain_onto(
                        left_open,
                        (pixels, 130),
                        |_, p, v| {
                            runs += 1;
                            p[0] = v
                        },
                        |_, run, v| {
                            assert_ne!(v, 0.0);
                            run.fill([v])
                        },
                        |_| {},
                    );
                }
                _ => {
                    acc.drain_into(&mut sparse);
                    runs = 39;
                }
            }
            assert!(runs > 38);
            for (k, (d, s)) in dense.iter().zip(&sparse).enumerate() {
                // Left of a closed contour's first piece the dense sweep sums rounding noise.
                let noise = !left_open && drain < 2 && d.abs() < 1e-12;
                assert!(
                    d.to_bits() == s.to_bits() || noise,
                    "{drain}: pixel {k}: {d} vs {s}"
                );
            }
            assert!(acc.cells.iter().all(|&c| c == [0.0; 2]));
            assert!(acc.marks.iter().all(|&m| m == 0));
        }
    }

    /// The colour target's drained rows are its dense sweep, bitwise, for constant colours,
    /// colours of `y` alone and colours of `x` and `y` (slopes and curvatures), one and four
    /// channels; it is left zeroed, and a reset after a drain (which skips the clearing) moved
    /// to another window renders the same as a fresh target.
    #[test]
    fn drained_colour_rows_are_the_dense_sweep() {
        let curve = [
            arch(),
            Segment::Conic([[150.2, 30.7], [60.0, 50.0], [-5.0, 2.5]], 0.6),
        ];
        let constant: ColourPoly = [0.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        let of_y: ColourPoly = [0.2, 0.0, 0.01, 0.0, 0.0, 3e-4];
        let of_xy: ColourPoly = [0.1, 0.004, 0.01, 2e-5, -3e-5, 1e-4];
        let mut acc = ColourAccumulator::window(3, 130, 1, 38, 1);
        for nc in [1, 4] {
            for colour in [constant, of_y, of_xy] {
                let colours = vec![colour; nc];
                for left_open in [true, false] {
                    let k = crate::filters::by_name("mitchell").unwrap();
                    let mut fresh = ColourAccumulator::window(3, 130, 1, 38, nc);
                    acc.reset(3, 130, 1, 38, nc);
                    for a in [&mut fresh, &mut acc] {
                        for s in &curve {
                            a.add_segment(k, s, &colours, 0.75);
                        }
                    }
                    let dense = fresh.finish();
                    let mut drained = vec![0.0; dense.len()];
                    acc.drain_rows(left_open, |y, x0, run| {
                        let at = (y * 130 + x0) * nc;
                        match run {
                            Run::Values(v) => drained[at..at + v.len()].copy_from_slice(v),
                            Run::Constant(n, v) => {
                                for p in drained[at..at + n * nc].chunks_exact_mut(nc) {
                                    p.copy_from_slice(v)
                                }
                            }
                        }
                    });
                    for (p, (d, s)) in dense.iter().zip(&drained).enumerate() {
                        // Left of a closed contour's first piece the dense sweep sums
                        // rounding noise.
                        let noise = !left_open && d.abs() < 1e-12;
                        assert!(d.to_bits() == s.to_bits() || noise, "{p}: {d} vs {s}");
                    }
                    assert!(
                        acc.in_cell.iter().chain(&acc.deposit).all(|&v| v == 0.0)
                            && acc.deposit_st.iter().all(|v| *v == [0.0; 2])
                            && acc.marks.iter().all(|&m| m == 0)
                    );
                    // Elsewhere next time: the reset skips clearing the zeroed target.
                    acc.reset(0, 17, 5, 9, nc);
                }
            }
        }
    }
}
