//! The interface between generated filter kernels and the rasterizer.
//!
//! Every filter compiled by [`filter!`](crate::filter) is a unit struct implementing
//! [`FilterKernels`]. All coordinates handed to a kernel are **cell-local**: the segment has been
//! cut to one cell of the filter's grid and translated so that the cell is `[0,1]²`.
//!
//! For a segment in cell `λ`, piece `p = (i, j)` of [`FilterInfo::pieces`] contributes
//! * `in_cell[p]` to pixel `λ − (i, j)` (Eq. 4 of Manson & Schaefer 2013), and
//! * `propagated[p]` to every pixel `λ − (i, j) − (k, 0)`, `k ≥ 1`, on the same row: the
//!   scanline accumulator of §2.1 (the filter piece sees the segment on its right, where
//!   `F_x` no longer depends on `x`).
//!
//! For a linear colour `c = C0 + C1 x + C2 y`, expressed in the cell's local coordinates (so
//! `C0` absorbs the cell origin), a contribution is `C0·v[0] + C1·v[1] + C2·v[2]` of the
//! `[f64; 3]` the `_linear` kernels return.

/// How a filter is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    /// `h(x, y) = k(x)·k(y)`.
    Separable,
    /// Fitted to a radially symmetric function.
    Radial,
    /// General per-cell pieces.
    General,
}

impl FilterKind {
    /// `separable`, `radial` or `general`.
    pub fn name(self) -> &'static str {
        match self {
            FilterKind::Separable => "separable",
            FilterKind::Radial => "radial",
            FilterKind::General => "general",
        }
    }
}

/// Static facts about a compiled filter.
#[derive(Debug)]
pub struct FilterInfo {
    /// Name in filters.toml.
    pub name: &'static str,
    /// One line for humans.
    pub description: &'static str,
    /// Separable, radial or general.
    pub kind: FilterKind,
    /// Offset of the cell grid from the pixel grid: 0 (pieces align to pixel edges) or 0.5
    /// (pieces align to pixel centres). Curves are cut on the lines `offset + k`.
    pub offset: f64,
    /// Half-width of the support square, in pixels.
    pub radius: f64,
    /// Cell offsets `(i, j)` of the pieces: piece `(i, j)` of pixel `ℓ` covers the cell with
    /// lower-left corner `ℓ + (offset + i, offset + j)`.
    pub pieces: &'static [(i32, i32)],
    /// The pieces as whole rows of one rectangle of cells, when they are
    /// ([`PieceRows::of`]).
    pub rows: Option<PieceRows>,
    /// Largest per-variable degree of a piece.
    pub degree: u32,
    /// Largest total degree of a piece.
    pub total_degree: u32,
    /// Largest Bézier degree the kernels accept.
    pub max_curve_degree: usize,
    /// For fitted filters, the maximum error of the fit relative to the peak.
    pub fit_error: Option<f64>,
    /// For fitted filters, what was fitted.
    pub fit_target: Option<&'static str>,
}

/// Pieces that are every cell of a rectangle, `columns` wide from `(i0, j0)`, in the order
/// `(j, i)` (the filter compiler's): piece `k` is `(i0 + k mod columns, j0 + k div columns)`.
/// A piece of a curve then feeds, in each of the rectangle's rows, one run of adjacent
/// pixels, which the accumulators address as a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PieceRows {
    /// Cells in a row (fewer than 64).
    pub columns: usize,
    /// The first piece's cell.
    pub i0: i32,
    /// The first row's.
    pub j0: i32,
}

impl PieceRows {
    /// Whether `pieces` are whole rows of a rectangle, and which (a `const fn`, so that the
    /// generated kernels' [`FilterInfo`] holds it as a constant).
    pub const fn of(pieces: &[(i32, i32)]) -> Option<PieceRows> {
        if pieces.is_empty() {
            return None;
        }
        let (i0, j0) = pieces[0];
        let mut columns = 1;
        while columns < pieces.len() && pieces[columns].1 == j0 {
            columns += 1;
        }
        if columns >= 64 || !pieces.len().is_multiple_of(columns) {
            return None;
        }
        let mut k = 0;
        while k < pieces.len() {
            let (i, j) = pieces[k];
            if i != i0 + (k % columns) as i32 || j != j0 + (k / columns) as i32 {
                return None;
            }
            k += 1;
        }
        Some(PieceRows { columns, i0, j0 })
    }
}

/// The generated kernels of one filter. Output slices have exactly one entry per piece
/// ([`FilterInfo::pieces`]); the kernels overwrite them.
pub trait FilterKernels: Sync + Send {
    /// Static facts.
    fn info(&self) -> &'static FilterInfo;
    /// In-cell contributions of a Bézier segment given by its `degree + 1` control points.
    ///
    /// # Panics
    /// If the degree is 0 or above [`FilterInfo::max_curve_degree`].
    fn bezier_solid(&self, pts: &[[f64; 2]], out: &mut [f64]);
    /// [`FilterKernels::bezier_solid`] of a line segment (a call the compiler can inline).
    fn line_solid(&self, pts: &[[f64; 2]; 2], out: &mut [f64]) {
        self.bezier_solid(pts, out)
    }
    /// In-cell contributions `[F0, F1, F2]` of a Bézier segment, for linear colours.
    ///
    /// # Panics
    /// As [`FilterKernels::bezier_solid`].
    fn bezier_linear(&self, pts: &[[f64; 2]], out: &mut [[f64; 3]]);
    /// In-cell contributions `[F0, …, F5]` of a Bézier segment, for quadratic colours
    /// (weights `1, x, y, x², xy, y²`: a linear colour times a linear alpha).
    ///
    /// # Panics
    /// As [`FilterKernels::bezier_solid`].
    fn bezier_quadratic(&self, pts: &[[f64; 2]], out: &mut [[f64; 6]]);
    /// In-cell contributions of a rational quadratic segment in standard form: control points
    /// `pts` with weights `1, w, 1`, `w > 0`.
    fn conic_solid(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [f64]);
    /// In-cell contributions `[F0, F1, F2]` of a rational quadratic segment.
    fn conic_linear(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 3]]);
    /// In-cell contributions `[F0, …, F5]` of a rational quadratic segment.
    fn conic_quadratic(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 6]]);
    /// Propagated contributions of any segment from cell-local `y0` to `y1`.
    fn propagate_solid(&self, y0: f64, y1: f64, out: &mut [f64]);
    /// Propagated contributions `[F0, F1, F2]` for linear colours.
    fn propagate_linear(&self, y0: f64, y1: f64, out: &mut [[f64; 3]]);
    /// Propagated contributions `[F0, …, F5]` for quadratic colours.
    fn propagate_quadratic(&self, y0: f64, y1: f64, out: &mut [[f64; 6]]);

    /// For a filter whose solid kernels are the box filter's (one piece, in-cell value
    /// `∫ (x − x_c) dy`, propagated value `Δy`): writes into `c` (`2n − 1` values) the
    /// coefficients `c₂ … c_2n` of the antiderivative `G(s) = ∫₀ˢ (x − x₀) dy = Σ c_m s^m` along
    /// the Bézier of degree `n` whose Taylor coefficients about a point are
    /// `x(s) = x₀ + a₁s + … + a_n sⁿ`, `y(s) = y₀ + b₁s + … + b_n sⁿ` (`a = [a₁, …, a_n]`), and
    /// returns `true`. A piece of the curve from `s_a` to `s_b` then contributes
    /// `G(s_b) − G(s_a) + (x₀ − x_c)(y(s_b) − y(s_a))` to its cell, one evaluation of `G` per cut
    /// point (the runtime's area path, [`crate::cut::Cutter::walk_cubic`] and the other walks).
    /// `false` (the default) for every other filter and degree.
    #[inline]
    fn solid_antiderivative(&self, a: &[f64], b: &[f64], c: &mut [f64]) -> bool {
        let _ = (a, b, c);
        false
    }

    /// The rasterizer's per-band work with these kernels ([`crate::render::render_band`]).
    /// Provided, never to be overridden: through it the band loop is compiled once per filter
    /// type, with every kernel call above static and inlinable, while callers hold a
    /// `&dyn FilterKernels`.
    #[doc(hidden)]
    fn render_band(
        &self,
        job: &crate::render::BandJob<'_>,
        scratch: &mut crate::render::Scratch,
        r0: usize,
        rows: usize,
        out: &mut [f64],
    ) {
        crate::render::render_band(self, job, scratch, r0, rows, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `PieceRows::of` against the pieces themselves: every standard filter's rows, where it
    /// has them, name each piece's cell; a hole, a short row or a piece out of order gives none.
    #[test]
    fn piece_rows_name_every_piece() {
        for k in crate::filters::standard() {
            let info = k.info();
            assert_eq!(info.rows, PieceRows::of(info.pieces), "{}", info.name);
            if info.kind == FilterKind::Separable {
                assert!(
                    info.rows.is_some(),
                    "{}: separable, so a rectangle",
                    info.name
                );
            }
            if let Some(PieceRows { columns, i0, j0 }) = info.rows {
                for (k, &(i, j)) in info.pieces.iter().enumerate() {
                    let c = columns as i32;
                    assert_eq!(
                        (i, j),
                        (i0 + k as i32 % c, j0 + k as i32 / c),
                        "{}",
                        info.name
                    );
                }
            }
        }
        let rect = [(-1, 0), (0, 0), (-1, 1), (0, 1)];
        assert_eq!(
            PieceRows::of(&rect),
            Some(PieceRows {
                columns: 2,
                i0: -1,
                j0: 0
            })
        );
        assert_eq!(
            PieceRows::of(&[(0, 0)]),
            Some(PieceRows {
                columns: 1,
                i0: 0,
                j0: 0
            })
        );
        assert_eq!(PieceRows::of(&rect[..3]), None, "a short last row");
        assert_eq!(
            PieceRows::of(&[(0, 0), (1, 0), (0, 1), (2, 1)]),
            None,
            "a hole"
        );
        assert_eq!(PieceRows::of(&[(1, 0), (0, 0)]), None, "out of order");
        assert_eq!(
            PieceRows::of(&[(0, 0), (1, 0), (1, 1), (0, 1)]),
            None,
            "out of order"
        );
        assert_eq!(PieceRows::of(&[]), None);
    }
}
