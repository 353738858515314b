//! The filter model: a filter is a set of pixel-sized cells, each carrying a bivariate polynomial
//! piece `h^(i,j)` on `[0,1)²` (the paper's Eq. 3, `h(x,y) = Σ_i Σ_j h^(i,j)(x-i, y-j)`).
//!
//! A filter is centred on the pixel centre `(ℓx + ½, ℓy + ½)`. Its pieces either align to pixel
//! edges ([`Alignment::Edge`]: box, quadratic B-spline — breakpoints at half-integers of the
//! filter-centred coordinate) or to pixel centres ([`Alignment::Centre`]: tent, cubics, Lanczos,
//! radial — breakpoints at integers). Piece `(i, j)` of pixel `ℓ` covers the cell whose lower-left
//! corner is `ℓ + (o + i, o + j)`, `o` being [`Alignment::offset`]; the runtime cuts curves on the
//! grid `o + ℤ`. Piece polynomials are stored in that cell's local coordinates `(x, y) ∈ [0,1]²`.

use crate::poly::{Poly, Q, q, qi, to_f64};
use num_traits::{One, Signed, Zero};

/// Where the pieces' grid lies relative to the pixel grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alignment {
    /// Breakpoints at half-integers of the filter-centred coordinate: cells are pixels.
    Edge,
    /// Breakpoints at integers of the filter-centred coordinate: cells are centred on pixel
    /// corners, i.e. the grid is shifted by half a pixel.
    Centre,
}

impl Alignment {
    /// Offset `o` of the cell grid from the pixel grid (0 or ½).
    pub fn offset(self) -> Q {
        match self {
            Alignment::Edge => Q::zero(),
            Alignment::Centre => q(1, 2),
        }
    }

    /// The filter-centred coordinate of the left edge of cell `i`: `u = x_local + start(i)`.
    pub fn cell_start(self, i: i64) -> Q {
        match self {
            Alignment::Edge => qi(i) - q(1, 2),
            Alignment::Centre => qi(i),
        }
    }

    /// The cell index whose left edge is the filter-centred coordinate `u` (a grid point).
    pub fn cell_of_start(self, u: &Q) -> i64 {
        let v = match self {
            Alignment::Edge => u + q(1, 2),
            Alignment::Centre => u.clone(),
        };
        i64::try_from(v.to_integer()).expect("cell index fits in i64")
    }

    /// The alignment whose grid contains `u`, if any.
    pub fn of_breakpoint(u: &Q) -> Option<Alignment> {
        if u.is_integer() {
            Some(Alignment::Centre)
        } else if (u * qi(2)).is_integer() {
            Some(Alignment::Edge)
        } else {
            None
        }
    }
}

/// How a filter was built; separable filters keep their 1-D kernel because the derivation and
/// the generated code exploit `h(x,y) = k(x)·k(y)`.
#[derive(Clone, Debug, PartialEq)]
pub enum Structure {
    /// `h(x, y) = k(x) k(y)`; `kernel[n] = (i, k_i)` with `k_i` in the cell-local coordinate
    /// (one variable).
    Separable { kernel: Vec<(i64, Poly)> },
    /// A radially symmetric target, fitted per cell.
    Radial,
    /// General per-cell 2-D pieces.
    General,
}

/// One filter piece `h^(i,j)`, in its cell's local coordinates (two variables, `x` and `y`).
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Cell offset in x.
    pub i: i64,
    /// Cell offset in y.
    pub j: i64,
    /// The polynomial on `[0,1]²`.
    pub poly: Poly,
}

/// A fitted filter's record of how well it matches the function it approximates.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// What was fitted, e.g. `lanczos a=3, piecewise cubic, C0`.
    pub target: String,
    /// Maximum absolute difference between the normalised fit and the normalised target,
    /// divided by the target's peak.
    pub max_error: f64,
}

/// A normalised piecewise polynomial filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Filter {
    /// Name, as in filters.toml.
    pub name: String,
    /// One line for humans.
    pub description: String,
    /// Grid alignment of the pieces.
    pub alignment: Alignment,
    /// Separable, radial or general.
    pub structure: Structure,
    /// The pieces, in order of increasing `j` then `i`.
    pub pieces: Vec<Piece>,
    /// Fit record of fitted filters.
    pub fit: Option<FitReport>,
    /// The largest Bézier degree kernels are generated for.
    pub max_curve_degree: usize,
}

/// Errors found while building a filter (the spec layer adds the TOML place).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError(pub String);

/// Pieces of a 1-D kernel in the filter-centred coordinate `u`: `(from, to, k(u))`.
pub type Pieces1d = Vec<(Q, Q, Poly)>;

/// A 1-D kernel split into unit cells: `(cell index, polynomial in the local coordinate)`.
pub type Cells1d = Vec<(i64, Poly)>;

/// Splits a 1-D kernel given as pieces in the centred coordinate into unit cells, checking that
/// the pieces are aligned to a grid, ordered, contiguous and non-overlapping. Returns the
/// alignment and `(cell index, local polynomial)`. The first error names the piece (0-based).
pub fn cells_1d(pieces: &Pieces1d) -> Result<(Alignment, Cells1d), (usize, ModelError)> {
    if pieces.is_empty() {
        return Err((0, ModelError("a filter needs at least one piece".into())));
    }
    let mut alignment = None;
    let mut cells = Vec::new();
    for (n, (from, to, poly)) in pieces.iter().enumerate() {
        if to <= from {
            return Err((
                n,
                ModelError(format!("piece from {from} to {to} is empty or reversed")),
            ));
        }
        for end in [from, to] {
            let a = Alignment::of_breakpoint(end).ok_or_else(|| {
                (
                    n,
                    ModelError(format!(
                        "piece boundary {end} is not aligned to the grid (breakpoints must all be \
                         integers, aligned to pixel centres, or all half-integers, aligned to pixel edges)"
                    )),
                )
            })?;
            match alignment {
                None => alignment = Some(a),
                Some(prev) if prev != a => {
                    return Err((
                        n,
                        ModelError(format!(
                            "piece boundary {end} mixes grids: the other breakpoints are {}",
                            if prev == Alignment::Centre {
                                "integers"
                            } else {
                                "half-integers"
                            }
                        )),
                    ));
                }
                _ => {}
            }
        }
        if n > 0 {
            let prev_to = &pieces[n - 1].1;
            if from < prev_to {
                return Err((
                    n,
                    ModelError(format!(
                        "piece from {from} overlaps the previous piece, which ends at {prev_to}"
                    )),
                ));
            }
            if from > prev_to {
                return Err((
                    n,
                    ModelError(format!(
                        "missing piece between {prev_to} and {from} (write poly = \"0\" for a zero piece)"
                    )),
                ));
            }
        }
        if poly.nvars() != 1 {
            return Err((
                n,
                ModelError("a 1-D piece is a polynomial in x alone".into()),
            ));
        }
        let a = alignment.expect("set above");
        let mut start = from.clone();
        while &start < to {
            let i = a.cell_of_start(&start);
            // k_i(s) = k(s + start)
            let shifted =
                poly.substitute(0, &(&Poly::var(1, 0) + &Poly::constant(1, start.clone())));
            cells.push((i, shifted));
            start += Q::one();
        }
    }
    Ok((alignment.expect("non-empty"), cells))
}

/// Exact integral of a 1-D kernel given per cell.
pub fn integral_1d(cells: &[(i64, Poly)]) -> Q {
    cells
        .iter()
        .map(|(_, p)| {
            p.integrate_between(0, &Poly::zero(1), &Poly::one(1))
                .coeff(&[0])
        })
        .fold(Q::zero(), |a, b| a + b)
}

/// Exact integral of a 2-D piece over its cell.
pub fn integral_piece(p: &Poly) -> Q {
    let inner = p.integrate_between(0, &Poly::zero(2), &Poly::one(2));
    inner
        .integrate_between(1, &Poly::zero(2), &Poly::one(2))
        .coeff(&[0, 0])
}

impl Filter {
    /// A separable filter `k(x)k(y)` from 1-D cells, normalised so that `∫k = 1` (hence
    /// `∬h = 1`).
    pub fn separable(
        name: &str,
        description: &str,
        alignment: Alignment,
        cells: Vec<(i64, Poly)>,
        fit: Option<FitReport>,
        max_curve_degree: usize,
    ) -> Result<Filter, ModelError> {
        let total = integral_1d(&cells);
        if total.is_zero() {
            return Err(ModelError(
                "the filter integrates to zero, so it cannot be normalised".into(),
            ));
        }
        let inv = Q::one() / total;
        let kernel: Vec<(i64, Poly)> = cells.into_iter().map(|(i, p)| (i, p.scale(&inv))).collect();
        let x = Poly::var(2, 0);
        let y = Poly::var(2, 1);
        let mut pieces = Vec::new();
        for (j, ky) in &kernel {
            for (i, kx) in &kernel {
                let poly =
                    &kx.compose(std::slice::from_ref(&x)) * &ky.compose(std::slice::from_ref(&y));
                pieces.push(Piece { i: *i, j: *j, poly });
            }
        }
        Ok(Filter {
            name: name.into(),
            description: description.into(),
            alignment,
            structure: Structure::Separable { kernel },
            pieces,
            fit,
            max_curve_degree,
        })
    }

    /// A filter from general 2-D pieces (already in cell-local coordinates), normalised.
    pub fn general(
        name: &str,
        description: &str,
        alignment: Alignment,
        structure: Structure,
        mut pieces: Vec<Piece>,
        fit: Option<FitReport>,
        max_curve_degree: usize,
    ) -> Result<Filter, ModelError> {
        let total = pieces
            .iter()
            .map(|p| integral_piece(&p.poly))
            .fold(Q::zero(), |a, b| a + b);
        if total.is_zero() {
            return Err(ModelError(
                "the filter integrates to zero, so it cannot be normalised".into(),
            ));
        }
        let inv = Q::one() / total;
        for p in &mut pieces {
            p.poly = p.poly.scale(&inv);
        }
        pieces.sort_by_key(|p| (p.j, p.i));
        Ok(Filter {
            name: name.into(),
            description: description.into(),
            alignment,
            structure,
            pieces,
            fit,
            max_curve_degree,
        })
    }

    /// Exact `∬ h`; 1 for every constructed filter.
    pub fn integral(&self) -> Q {
        self.pieces
            .iter()
            .map(|p| integral_piece(&p.poly))
            .fold(Q::zero(), |a, b| a + b)
    }

    /// Half-width of the support square, in pixels.
    pub fn radius(&self) -> Q {
        let o = self.alignment.offset() - q(1, 2);
        let mut r = Q::zero();
        for p in &self.pieces {
            for k in [p.i, p.j] {
                let lo = (qi(k) + &o).abs();
                let hi = (qi(k + 1) + &o).abs();
                r = r.max(lo).max(hi);
            }
        }
        r
    }

    /// Largest degree of a piece in either variable.
    pub fn degree(&self) -> u32 {
        self.pieces
            .iter()
            .map(|p| p.poly.degree_in(0).max(p.poly.degree_in(1)))
            .max()
            .unwrap_or(0)
    }

    /// Largest total degree of a piece.
    pub fn total_degree(&self) -> u32 {
        self.pieces
            .iter()
            .map(|p| p.poly.total_degree())
            .max()
            .unwrap_or(0)
    }

    /// `separable`, `radial` or `general`.
    pub fn kind(&self) -> &'static str {
        match self.structure {
            Structure::Separable { .. } => "separable",
            Structure::Radial => "radial",
            Structure::General => "general",
        }
    }

    /// The filter's value at the filter-centred point `(u, v)`, in f64 (for plots and checks).
    pub fn value_f64(&self, u: f64, v: f64) -> f64 {
        let o = to_f64(&self.alignment.offset()) - 0.5;
        // Cell-local coordinates: u = x_local + i + o - 1/2.
        let fi = (u - o).floor();
        let fj = (v - o).floor();
        let (i, j) = (fi as i64, fj as i64);
        self.pieces
            .iter()
            .find(|p| p.i == i && p.j == j)
            .map_or(0.0, |p| p.poly.eval_f64(&[u - o - fi, v - o - fj]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse_poly;

    fn p1(s: &str) -> Poly {
        parse_poly(s, &["x"]).unwrap()
    }

    #[test]
    fn tent_is_centre_aligned_and_splits_into_cells() {
        let pieces = vec![(qi(-1), qi(0), p1("1 + x")), (qi(0), qi(1), p1("1 - x"))];
        let (a, cells) = cells_1d(&pieces).unwrap();
        assert_eq!(a, Alignment::Centre);
        assert_eq!(cells[0], (-1, p1("x")));
        assert_eq!(cells[1], (0, p1("1 - x")));
        let f = Filter::separable("tent", "", a, cells, None, 7).unwrap();
        assert_eq!(f.integral(), qi(1));
        assert_eq!(f.radius(), qi(1));
        assert_eq!(f.pieces.len(), 4);
        assert_eq!(f.value_f64(0.0, 0.0), 1.0);
        assert_eq!(f.value_f64(0.5, -0.5), 0.25);
    }

    #[test]
    fn wide_piece_splits_and_box_is_edge_aligned() {
        let (a, cells) = cells_1d(&vec![(q(-3, 2), q(3, 2), p1("1"))]).unwrap();
        assert_eq!(a, Alignment::Edge);
        assert_eq!(cells.iter().map(|c| c.0).collect::<Vec<_>>(), [-1, 0, 1]);
        let f = Filter::separable("wide-box", "", a, cells, None, 7).unwrap();
        assert_eq!(f.integral(), qi(1));
        assert_eq!(f.radius(), q(3, 2));
        assert_eq!(f.pieces[0].poly, Poly::constant(2, q(1, 9)));
    }

    #[test]
    fn malformed_pieces_are_rejected_with_reasons() {
        let e = cells_1d(&vec![(q(-1, 3), qi(0), p1("1"))]).unwrap_err();
        assert!(e.1.0.contains("not aligned"), "{e:?}");
        let e = cells_1d(&vec![(q(-1, 2), qi(0), p1("1"))]).unwrap_err();
        assert!(e.1.0.contains("mixes grids"), "{e:?}");
        let e = cells_1d(&vec![(qi(-1), qi(0), p1("1")), (qi(1), qi(2), p1("1"))]).unwrap_err();
        assert_eq!(e.0, 1);
        assert!(e.1.0.contains("missing piece"), "{e:?}");
        let e = cells_1d(&vec![(qi(-1), qi(1), p1("1")), (qi(0), qi(2), p1("1"))]).unwrap_err();
        assert!(e.1.0.contains("overlaps"), "{e:?}");
        let (a, c) = cells_1d(&vec![(qi(-1), qi(0), p1("x")), (qi(0), qi(1), p1("x"))]).unwrap();
        let e = Filter::separable("odd", "", a, c, None, 7).unwrap_err();
        assert!(e.0.contains("integrates to zero"), "{e:?}");
    }
}
