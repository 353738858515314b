//! The filters.toml schema: parsing, validation with precise error places, and construction of
//! [`Filter`]s.
//!
//! ```toml
//! [limits]                 # optional
//! max_curve_degree = 7     # Bézier degrees kernels are generated for (1..=12)
//! max_filter_degree = 8    # largest per-variable degree of a filter piece
//!
//! [filters.my-tent]
//! description = "tent written out by hand"
//! separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" },
//!                          { from = 0,  to = 1, poly = "1 - x" } ] }
//! [filters.mitchell]
//! separable = { family = "mitchell-netravali", b = "1/3", c = "1/3" }
//! [filters.quadratic-bspline]
//! separable = { family = "bspline", degree = 2 }
//! [filters.lanczos3]
//! separable = { fit = "lanczos", a = 3, degree = 3 }
//! [filters.gaussian]
//! separable = { fit = "gaussian", sigma = "1/2", radius = 2, degree = 3 }
//! [filters.radial3]
//! radial = { fit = "jinc-jinc", radius = 3, total_degree = 3 }
//! [filters.pyramid]        # general 2-D pieces, in filter-centred coordinates
//! cells = [ { x = [-1, 0], y = [-1, 0], poly = "(1 + x)*(1 + y)" }, … ]
//! ```
//! Rationals may be written as integers, floats (their exact binary value) or strings such as
//! `"1/3"` or `"0.1"` (exact decimal). Polynomials are strings in `x` (and `y` for cells).
//!
//! Every error names its place as a TOML key path (`filters.mitchell.separable.b`) and carries
//! the byte span in the source, which the `filter!` macro maps back to the offending token.

use crate::filter::{
    Alignment, Filter, FitReport, ModelError, Piece, Pieces1d, Structure, cells_1d,
};
use crate::parse::{parse_poly, parse_rational};
use crate::poly::{Poly, Q, from_f64, q, qi, to_f64};
use crate::{family, fit};
use num_traits::{One, Signed, ToPrimitive};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use toml::Spanned;

/// Default for `limits.max_curve_degree`.
pub const DEFAULT_MAX_CURVE_DEGREE: usize = 7;
/// Hard ceiling for `limits.max_curve_degree`.
pub const MAX_CURVE_DEGREE_LIMIT: usize = 12;
/// Default for `limits.max_filter_degree`.
pub const DEFAULT_MAX_FILTER_DEGREE: u32 = 8;
/// Hard ceiling for `limits.max_filter_degree`.
pub const MAX_FILTER_DEGREE_LIMIT: u32 = 12;

/// A problem in a filter definition.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecError {
    /// TOML key path, e.g. `filters.mitchell.separable.b` (empty when the file itself is bad).
    pub place: String,
    /// Byte range in the TOML source.
    pub span: Option<Range<usize>>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.place.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.place, self.message)
        }
    }
}

impl std::error::Error for SpecError {}

fn err<T>(
    place: impl Into<String>,
    span: Range<usize>,
    message: impl Into<String>,
) -> Result<T, SpecError> {
    Err(SpecError {
        place: place.into(),
        span: Some(span),
        message: message.into(),
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    #[serde(default)]
    limits: Option<Spanned<LimitsSpec>>,
    #[serde(default)]
    filters: BTreeMap<String, Spanned<FilterSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsSpec {
    max_curve_degree: Option<Spanned<i64>>,
    max_filter_degree: Option<Spanned<i64>>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct FilterSpec {
    description: Option<Spanned<String>>,
    separable: Option<Spanned<SeparableSpec>>,
    radial: Option<Spanned<RadialSpec>>,
    cells: Option<Spanned<Vec<Spanned<CellSpec>>>>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct SeparableSpec {
    pieces: Option<Spanned<Vec<Spanned<PieceSpec>>>>,
    family: Option<Spanned<String>>,
    fit: Option<Spanned<String>>,
    b: Option<Spanned<Num>>,
    c: Option<Spanned<Num>>,
    a: Option<Spanned<i64>>,
    degree: Option<Spanned<i64>>,
    sigma: Option<Spanned<Num>>,
    radius: Option<Spanned<i64>>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct PieceSpec {
    from: Spanned<Num>,
    to: Spanned<Num>,
    poly: Spanned<String>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RadialSpec {
    fit: Spanned<String>,
    radius: Spanned<i64>,
    total_degree: Option<Spanned<i64>>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct CellSpec {
    x: Spanned<Vec<Spanned<Num>>>,
    y: Spanned<Vec<Spanned<Num>>>,
    poly: Spanned<String>,
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
enum Num {
    Int(i64),
    Float(f64),
    Str(String),
}

fn rational(n: &Spanned<Num>, place: &str) -> Result<Q, SpecError> {
    match n.get_ref() {
        Num::Int(i) => Ok(qi(*i)),
        Num::Float(f) => match from_f64(*f) {
            Some(v) => Ok(v),
            None => err(place, n.span(), format!("{f} is not a finite number")),
        },
        Num::Str(s) => parse_rational(s).map_err(|e| SpecError {
            place: place.into(),
            span: Some(n.span()),
            message: format!("\"{s}\" is not a rational: {e}"),
        }),
    }
}

fn poly(s: &Spanned<String>, vars: &[&str], place: &str) -> Result<Poly, SpecError> {
    parse_poly(s.get_ref(), vars).map_err(|e| {
        // Point into the string (the span includes the opening quote).
        let start = s.span().start + 1 + e.offset;
        SpecError {
            place: place.into(),
            span: Some(start..(start + 1).min(s.span().end)),
            message: format!("in \"{}\": {e}", s.get_ref()),
        }
    })
}

/// The farthest a filter's support may reach from the pixel centre, in pixels (the same bound
/// as the fitted filters' radius): wider supports would cost `(2·8)²` pieces per pixel and more.
pub const MAX_SUPPORT: i64 = 8;

/// A support breakpoint within `±MAX_SUPPORT`.
fn within_support(n: &Spanned<Num>, place: &str) -> Result<Q, SpecError> {
    let v = rational(n, place)?;
    if v.abs() > qi(MAX_SUPPORT) {
        return err(
            place,
            n.span(),
            format!("{v} is outside the largest support, ±{MAX_SUPPORT} pixels"),
        );
    }
    Ok(v)
}

fn small_int(
    v: &Spanned<i64>,
    lo: i64,
    hi: i64,
    place: &str,
    what: &str,
) -> Result<u32, SpecError> {
    let x = *v.get_ref();
    if x < lo || x > hi {
        return err(
            place,
            v.span(),
            format!("{what} must be an integer from {lo} to {hi}, not {x}"),
        );
    }
    Ok(x as u32)
}

/// A parsed, syntax-checked filter library; filters are built (and fitted) on demand so that a
/// `filter!` call compiles just the filter it names.
pub struct Library {
    specs: BTreeMap<String, Spanned<FilterSpec>>,
    /// `limits.max_curve_degree`.
    pub max_curve_degree: usize,
    /// `limits.max_filter_degree`.
    pub max_filter_degree: u32,
}

impl Library {
    /// Parses a filters.toml text.
    pub fn parse(text: &str) -> Result<Library, SpecError> {
        let file: FileSpec = toml::from_str(text).map_err(|e| SpecError {
            place: String::new(),
            span: e.span(),
            message: e.message().trim().to_string(),
        })?;
        let mut max_curve_degree = DEFAULT_MAX_CURVE_DEGREE;
        let mut max_filter_degree = DEFAULT_MAX_FILTER_DEGREE;
        if let Some(l) = &file.limits {
            if let Some(v) = &l.get_ref().max_curve_degree {
                max_curve_degree = small_int(
                    v,
                    1,
                    MAX_CURVE_DEGREE_LIMIT as i64,
                    "limits.max_curve_degree",
                    "the maximum curve degree",
                )? as usize;
            }
            if let Some(v) = &l.get_ref().max_filter_degree {
                max_filter_degree = small_int(
                    v,
                    0,
                    MAX_FILTER_DEGREE_LIMIT as i64,
                    "limits.max_filter_degree",
                    "the maximum filter degree",
                )?;
            }
        }
        Ok(Library {
            specs: file.filters,
            max_curve_degree,
            max_filter_degree,
        })
    }

    /// The filter names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.specs.keys().map(String::as_str)
    }

    /// Whether the library defines `name`.
    pub fn contains(&self, name: &str) -> bool {
        self.specs.contains_key(name)
    }

    /// Builds one filter.
    pub fn build(&self, name: &str) -> Result<Filter, SpecError> {
        let Some(spec) = self.specs.get(name) else {
            let known: Vec<&str> = self.names().collect();
            return Err(SpecError {
                place: String::new(),
                span: None,
                message: format!("unknown filter '{name}' (known: {})", known.join(", ")),
            });
        };
        self.build_spec(name, spec)
    }

    /// Builds every filter, in name order.
    pub fn build_all(&self) -> Result<Vec<Filter>, SpecError> {
        self.specs
            .iter()
            .map(|(n, s)| self.build_spec(n, s))
            .collect()
    }

    fn build_spec(&self, name: &str, spec: &Spanned<FilterSpec>) -> Result<Filter, SpecError> {
        let base = format!("filters.{name}");
        let s = spec.get_ref();
        let description = s
            .description
            .as_ref()
            .map(|d| d.get_ref().clone())
            .unwrap_or_default();
        let forms = [s.separable.is_some(), s.radial.is_some(), s.cells.is_some()];
        let count = forms.iter().filter(|b| **b).count();
        if count != 1 {
            return err(
                base,
                spec.span(),
                if count == 0 {
                    "a filter needs one of `separable`, `radial` or `cells`"
                } else {
                    "a filter takes exactly one of `separable`, `radial` or `cells`"
                },
            );
        }
        let filter = if let Some(sep) = &s.separable {
            self.separable(name, &description, &format!("{base}.separable"), sep)?
        } else if let Some(rad) = &s.radial {
            self.radial(name, &description, &format!("{base}.radial"), rad)?
        } else {
            let cells = s.cells.as_ref().expect("counted above");
            self.cells(name, &description, &format!("{base}.cells"), cells)?
        };
        let degree = filter.degree();
        if degree > self.max_filter_degree {
            return err(
                base,
                spec.span(),
                format!(
                    "the filter's degree {degree} is above the supported maximum {} \
                     (limits.max_filter_degree)",
                    self.max_filter_degree
                ),
            );
        }
        Ok(filter)
    }

    fn separable(
        &self,
        name: &str,
        description: &str,
        place: &str,
        sep: &Spanned<SeparableSpec>,
    ) -> Result<Filter, SpecError> {
        let s = sep.get_ref();
        let forms = [s.pieces.is_some(), s.family.is_some(), s.fit.is_some()];
        if forms.iter().filter(|b| **b).count() != 1 {
            return err(
                place,
                sep.span(),
                "`separable` takes exactly one of `pieces`, `family` or `fit`",
            );
        }
        // Which keys each form allows, to reject ones that would silently be ignored.
        let given: [(&str, Option<Range<usize>>); 6] = [
            ("b", s.b.as_ref().map(|v| v.span())),
            ("c", s.c.as_ref().map(|v| v.span())),
            ("a", s.a.as_ref().map(|v| v.span())),
            ("degree", s.degree.as_ref().map(|v| v.span())),
            ("sigma", s.sigma.as_ref().map(|v| v.span())),
            ("radius", s.radius.as_ref().map(|v| v.span())),
        ];
        let allow = |form: &str, allowed: &[&str]| -> Result<(), SpecError> {
            for (k, span) in &given {
                if let Some(span) = span
                    && !allowed.contains(k)
                {
                    return err(
                        format!("{place}.{k}"),
                        span.clone(),
                        format!("`{k}` does not apply to {form}"),
                    );
                }
            }
            Ok(())
        };
        let md = self.max_curve_degree;
        if let Some(pieces) = &s.pieces {
            allow("explicit `pieces`", &[])?;
            let mut list: Pieces1d = Vec::new();
            for (n, p) in pieces.get_ref().iter().enumerate() {
                let pp = format!("{place}.pieces[{n}]");
                let pr = p.get_ref();
                let from = within_support(&pr.from, &format!("{pp}.from"))?;
                let to = within_support(&pr.to, &format!("{pp}.to"))?;
                let poly = poly(&pr.poly, &["x"], &format!("{pp}.poly"))?;
                list.push((from, to, poly));
            }
            if list.is_empty() {
                return err(
                    format!("{place}.pieces"),
                    pieces.span(),
                    "a filter needs at least one piece",
                );
            }
            let (alignment, cells) = cells_1d(&list).map_err(|(n, ModelError(m))| SpecError {
                place: format!("{place}.pieces[{n}]"),
                span: Some(pieces.get_ref()[n].span()),
                message: m,
            })?;
            return model(
                place,
                sep.span(),
                Filter::separable(name, description, alignment, cells, None, md),
            );
        }
        if let Some(fam) = &s.family {
            let (pieces, _source) = match fam.get_ref().as_str() {
                "mitchell-netravali" => {
                    allow("family = \"mitchell-netravali\"", &["b", "c"])?;
                    let b = match &s.b {
                        Some(b) => rational(b, &format!("{place}.b"))?,
                        None => q(1, 3),
                    };
                    let c = match &s.c {
                        Some(c) => rational(c, &format!("{place}.c"))?,
                        None => q(1, 3),
                    };
                    let source = format!("mitchell-netravali b={b} c={c}");
                    (family::mitchell_netravali(&b, &c), source)
                }
                "bspline" => {
                    allow("family = \"bspline\"", &["degree"])?;
                    let Some(d) = &s.degree else {
                        return err(place, sep.span(), "family = \"bspline\" needs `degree`");
                    };
                    let d = small_int(
                        d,
                        0,
                        self.max_filter_degree as i64,
                        &format!("{place}.degree"),
                        "the B-spline degree",
                    )?;
                    (family::bspline(d), format!("bspline degree={d}"))
                }
                other => {
                    return err(
                        format!("{place}.family"),
                        fam.span(),
                        format!(
                            "unknown family \"{other}\" (known: \"mitchell-netravali\", \"bspline\")"
                        ),
                    );
                }
            };
            let (alignment, cells) = cells_1d(&pieces).map_err(|(_, ModelError(m))| SpecError {
                place: place.into(),
                span: Some(sep.span()),
                message: m,
            })?;
            return model(
                place,
                sep.span(),
                Filter::separable(name, description, alignment, cells, None, md),
            );
        }
        let fit = s.fit.as_ref().expect("counted above");
        let degree = match &s.degree {
            Some(d) => small_int(
                d,
                1,
                self.max_filter_degree as i64,
                &format!("{place}.degree"),
                "the fit degree",
            )?,
            None => 3,
        };
        let (target, radius, what): (Box<dyn Fn(f64) -> f64>, u32, String) = match fit
            .get_ref()
            .as_str()
        {
            "lanczos" => {
                allow("fit = \"lanczos\"", &["a", "degree"])?;
                let Some(a) = &s.a else {
                    return err(
                        place,
                        sep.span(),
                        "fit = \"lanczos\" needs `a` (the number of lobes)",
                    );
                };
                let a = small_int(a, 1, 8, &format!("{place}.a"), "lanczos `a`")?;
                (
                    Box::new(fit::lanczos(a)),
                    a,
                    format!("lanczos a={a}, piecewise degree {degree}, C0"),
                )
            }
            "gaussian" => {
                allow("fit = \"gaussian\"", &["sigma", "radius", "degree"])?;
                let sigma = match &s.sigma {
                    Some(v) => rational(v, &format!("{place}.sigma"))?,
                    None => q(1, 2),
                };
                if !sigma.is_positive() {
                    let span = s.sigma.as_ref().map_or(sep.span(), |v| v.span());
                    return err(format!("{place}.sigma"), span, "sigma must be positive");
                }
                let radius = match &s.radius {
                    Some(r) => small_int(r, 1, 8, &format!("{place}.radius"), "the radius")?,
                    None => 2,
                };
                let sf = to_f64(&sigma);
                (
                    Box::new(fit::gaussian(sf)),
                    radius,
                    format!(
                        "gaussian sigma={sigma} truncated at radius {radius}, piecewise degree {degree}, C0"
                    ),
                )
            }
            other => {
                return err(
                    format!("{place}.fit"),
                    fit.span(),
                    format!("unknown separable fit \"{other}\" (known: \"lanczos\", \"gaussian\")"),
                );
            }
        };
        let fitted = fit::fit_1d(&*target, radius, degree).map_err(|m| SpecError {
            place: place.into(),
            span: Some(sep.span()),
            message: m,
        })?;
        let filter = model(
            place,
            sep.span(),
            Filter::separable(name, description, Alignment::Centre, fitted.cells, None, md),
        )?;
        let scale = 1.0 / fit::integral_1d(&*target, radius);
        let max_error = separable_fit_error(&filter, &*target, scale);
        Ok(Filter {
            fit: Some(FitReport {
                target: what,
                max_error,
            }),
            ..filter
        })
    }

    fn radial(
        &self,
        name: &str,
        description: &str,
        place: &str,
        rad: &Spanned<RadialSpec>,
    ) -> Result<Filter, SpecError> {
        let r = rad.get_ref();
        if r.fit.get_ref() != "jinc-jinc" {
            return err(
                format!("{place}.fit"),
                r.fit.span(),
                format!(
                    "unknown radial fit \"{}\" (known: \"jinc-jinc\")",
                    r.fit.get_ref()
                ),
            );
        }
        let radius = small_int(&r.radius, 1, 8, &format!("{place}.radius"), "the radius")?;
        let total_degree = match &r.total_degree {
            Some(d) => small_int(
                d,
                1,
                self.max_filter_degree as i64,
                &format!("{place}.total_degree"),
                "the total degree",
            )?,
            None => 3,
        };
        let profile = fit::jinc_jinc(radius);
        let fitted = fit::fit_radial(&profile, radius, total_degree).map_err(|m| SpecError {
            place: place.into(),
            span: Some(rad.span()),
            message: m,
        })?;
        let pieces = fitted
            .cells
            .into_iter()
            .map(|((i, j), poly)| Piece { i, j, poly })
            .collect();
        let filter = model(
            place,
            rad.span(),
            Filter::general(
                name,
                description,
                Alignment::Centre,
                Structure::Radial,
                pieces,
                None,
                self.max_curve_degree,
            ),
        )?;
        let scale = 1.0 / fit::integral_radial(&profile, radius);
        let cells: Vec<((i64, i64), Poly)> = filter
            .pieces
            .iter()
            .map(|p| ((p.i, p.j), p.poly.clone()))
            .collect();
        let max_error = fit::max_error_2d(&cells, &profile, scale) / (profile(0.0) * scale);
        Ok(Filter {
            fit: Some(FitReport {
                target: format!(
                    "jinc-jinc radius {radius}, total degree {total_degree} per cell, C0"
                ),
                max_error,
            }),
            ..filter
        })
    }

    fn cells(
        &self,
        name: &str,
        description: &str,
        place: &str,
        cells: &Spanned<Vec<Spanned<CellSpec>>>,
    ) -> Result<Filter, SpecError> {
        let mut alignment: Option<Alignment> = None;
        let mut pieces: BTreeMap<(i64, i64), (usize, Poly)> = BTreeMap::new();
        for (n, c) in cells.get_ref().iter().enumerate() {
            let cp = format!("{place}[{n}]");
            let cs = c.get_ref();
            let mut ranges = Vec::new();
            for (axis, v) in [("x", &cs.x), ("y", &cs.y)] {
                let vals = v.get_ref();
                if vals.len() != 2 {
                    return err(
                        format!("{cp}.{axis}"),
                        v.span(),
                        "a cell range is [from, to]",
                    );
                }
                let lo = within_support(&vals[0], &format!("{cp}.{axis}[0]"))?;
                let hi = within_support(&vals[1], &format!("{cp}.{axis}[1]"))?;
                if hi <= lo {
                    return err(
                        format!("{cp}.{axis}"),
                        v.span(),
                        format!("the range {lo} to {hi} is empty or reversed"),
                    );
                }
                for (k, end) in [&lo, &hi].into_iter().enumerate() {
                    let a = Alignment::of_breakpoint(end).ok_or_else(|| SpecError {
                        place: format!("{cp}.{axis}[{k}]"),
                        span: Some(vals[k].span()),
                        message: format!(
                            "{end} is not aligned to the grid (integers or half-integers)"
                        ),
                    })?;
                    match alignment {
                        None => alignment = Some(a),
                        Some(prev) if prev != a => {
                            return err(
                                format!("{cp}.{axis}[{k}]"),
                                vals[k].span(),
                                format!("{end} mixes grids with the other cells' breakpoints"),
                            );
                        }
                        _ => {}
                    }
                }
                ranges.push((lo, hi));
            }
            let p = poly(&cs.poly, &["x", "y"], &format!("{cp}.poly"))?;
            let a = alignment.expect("set");
            let (xr, yr) = (&ranges[0], &ranges[1]);
            let mut u = xr.0.clone();
            while u < xr.1 {
                let mut v = yr.0.clone();
                while v < yr.1 {
                    let i = a.cell_of_start(&u);
                    let j = a.cell_of_start(&v);
                    let local = p.compose(&[
                        &Poly::var(2, 0) + &Poly::constant(2, u.clone()),
                        &Poly::var(2, 1) + &Poly::constant(2, v.clone()),
                    ]);
                    if let Some((m, _)) = pieces.get(&(i, j)) {
                        return err(
                            &cp,
                            c.span(),
                            format!(
                                "cell [{u}, {}]×[{v}, {}] overlaps cells[{m}]",
                                &u + Q::one(),
                                &v + Q::one()
                            ),
                        );
                    }
                    pieces.insert((i, j), (n, local));
                    v += Q::one();
                }
                u += Q::one();
            }
        }
        let Some(alignment) = alignment else {
            return err(place, cells.span(), "a filter needs at least one cell");
        };
        // The cells must tile their bounding rectangle.
        let (imin, imax) = minmax(pieces.keys().map(|k| k.0));
        let (jmin, jmax) = minmax(pieces.keys().map(|k| k.1));
        for j in jmin..=jmax {
            for i in imin..=imax {
                if !pieces.contains_key(&(i, j)) {
                    let u = alignment.cell_start(i);
                    let v = alignment.cell_start(j);
                    return err(
                        place,
                        cells.span(),
                        format!(
                            "missing cell [{u}, {}]×[{v}, {}]: the cells must tile a rectangle \
                             (write poly = \"0\" for a zero cell)",
                            &u + Q::one(),
                            &v + Q::one()
                        ),
                    );
                }
            }
        }
        let pieces = pieces
            .into_iter()
            .map(|((i, j), (_, poly))| Piece { i, j, poly })
            .collect();
        model(
            place,
            cells.span(),
            Filter::general(
                name,
                description,
                alignment,
                Structure::General,
                pieces,
                None,
                self.max_curve_degree,
            ),
        )
    }
}

fn minmax(it: impl Iterator<Item = i64>) -> (i64, i64) {
    it.fold((i64::MAX, i64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

fn model(
    place: &str,
    span: Range<usize>,
    r: Result<Filter, ModelError>,
) -> Result<Filter, SpecError> {
    r.map_err(|ModelError(m)| SpecError {
        place: place.into(),
        span: Some(span),
        message: m,
    })
}

/// Max over a dense grid of `|k(x)k(y) − g(x)g(y)|/g(0)²` with `g = scale·target`.
fn separable_fit_error(f: &Filter, target: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    let Structure::Separable { kernel } = &f.structure else {
        unreachable!("separable filter")
    };
    let r = to_f64(&f.radius());
    let o = to_f64(&f.alignment.offset()) - 0.5;
    let k = |u: f64| -> f64 {
        let c = (u - o).floor();
        kernel
            .iter()
            .find(|(i, _)| *i as f64 == c)
            .map_or(0.0, |(_, p)| p.eval_f64(&[u - o - c]))
    };
    let n = 256;
    let samples: Vec<(f64, f64)> = (0..=n)
        .map(|s| {
            let u = -r + 2.0 * r * s as f64 / n as f64;
            (k(u), scale * target(u))
        })
        .collect();
    let peak = (scale * target(0.0)).powi(2);
    let mut worst: f64 = 0.0;
    for (ka, ga) in &samples {
        for (kb, gb) in &samples {
            worst = worst.max((ka * kb - ga * gb).abs());
        }
    }
    worst / peak
}

/// Parses an integer-valued rational as i64 (helper for callers).
pub fn rational_to_i64(v: &Q) -> Option<i64> {
    if v.is_integer() {
        v.to_integer().to_i64()
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn build(text: &str, name: &str) -> Result<Filter, SpecError> {
        Library::parse(text)?.build(name)
    }

    #[test]
    fn the_issue_forms_parse() {
        let t = r#"
[filters.my-tent]
description = "tent written out by hand"
separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" },
                         { from = 0,  to = 1, poly = "1 - x" } ] }
[filters.mitchell]
separable = { family = "mitchell-netravali", b = "1/3", c = "1/3" }
[filters.pyramid]
cells = [ { x = [-1, 0], y = [-1, 0], poly = "(1 + x)*(1 + y)" },
          { x = [0, 1], y = [-1, 0], poly = "(1 - x)*(1 + y)" },
          { x = [-1, 0], y = [0, 1], poly = "(1 + x)*(1 - y)" },
          { x = [0, 1], y = [0, 1], poly = "(1 - x)*(1 - y)" } ]
"#;
        let lib = Library::parse(t).unwrap();
        let tent = lib.build("my-tent").unwrap();
        let pyramid = lib.build("pyramid").unwrap();
        assert_eq!(tent.pieces, pyramid.pieces);
        assert_eq!(tent.integral(), Q::one());
        assert_eq!(tent.description, "tent written out by hand");
        let m = lib.build("mitchell").unwrap();
        assert_eq!(m.pieces.len(), 16);
        assert_eq!(m.integral(), Q::one());
    }

    fn error_of(text: &str, name: &str) -> SpecError {
        match build(text, name) {
            Ok(_) => panic!("expected an error for {text}"),
            Err(e) => e,
        }
    }

    #[test]
    fn bad_definitions_name_their_place() {
        let e = error_of(
            "[filters.f]\nseparable = { family = \"mitchell-netravali\", b = \"1/x\" }",
            "f",
        );
        assert_eq!(e.place, "filters.f.separable.b");
        assert!(e.message.contains("not a rational"), "{e}");
        let e = error_of(
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 0.3, poly = \"1\" } ] }",
            "f",
        );
        assert_eq!(e.place, "filters.f.separable.pieces[0]");
        assert!(e.message.contains("not aligned"), "{e}");
        let e = error_of(
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 0, poly = \"1 + y\" } ] }",
            "f",
        );
        assert_eq!(e.place, "filters.f.separable.pieces[0].poly");
        assert!(e.message.contains("unknown variable 'y'"), "{e}");
        let e = error_of(
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"x\" } ] }",
            "f",
        );
        assert!(e.message.contains("integrates to zero"), "{e}");
        let e = error_of(
            "[filters.f]\nseparable = { pieces = [ { from = -1, to = 1, poly = \"x^9 + 1\" } ] }",
            "f",
        );
        assert!(e.message.contains("above the supported maximum"), "{e}");
        let e = error_of("[filters.f]\nsepable = { }", "f");
        assert!(e.message.contains("unknown field"), "{e}");
        let e = error_of(
            "[filters.f]\nseparable = { fit = \"lanczos\", a = 3, b = 1 }",
            "f",
        );
        assert_eq!(e.place, "filters.f.separable.b");
        let e = error_of("[filters.f]\nseparable = { family = \"hermite\" }", "f");
        assert!(e.message.contains("unknown family"), "{e}");
        let e = error_of("[filters.f]\ndescription = \"none\"", "f");
        assert!(e.message.contains("needs one of"), "{e}");
        let e = error_of("[filters.f", "f");
        assert!(e.place.is_empty() && e.span.is_some(), "{e:?}");
        let e = error_of(
            "[filters.f]\nseparable = { family = \"bspline\", degree = 2 }",
            "g",
        );
        assert!(e.message.contains("unknown filter 'g'"), "{e}");
        let e = error_of(
            "[limits]\nmax_curve_degree = 40\n[filters.f]\nseparable = { family = \"bspline\", degree = 2 }",
            "f",
        );
        assert_eq!(e.place, "limits.max_curve_degree");
        let e = error_of(
            "[filters.f]\ncells = [ { x = [0, 1], y = [0, 1], poly = \"1\" }, { x = [0, 2], y = [0, 1], poly = \"1\" } ]",
            "f",
        );
        assert!(e.message.contains("overlaps"), "{e}");
        let e = error_of(
            "[filters.f]\ncells = [ { x = [0, 1], y = [0, 1], poly = \"1\" }, { x = [1, 2], y = [1, 2], poly = \"1\" } ]",
            "f",
        );
        assert!(e.message.contains("missing cell"), "{e}");
    }
}
