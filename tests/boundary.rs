//! An independent per-pixel reference renderer: Eq. 2 of the paper,
//! `pixel = ∮ F_x(p(t)) p_y'(t) dt`, evaluated pixel by pixel by numerical quadrature.
//!
//! It shares no code with the rasterizer: only the scene data types and the filter's piece
//! polynomials (the filter's definition) come in. Everything else is done differently here:
//! - `F_x` is built per pixel from the pieces as plain f64 coefficient arrays: the running
//!   integral of the row of pieces to the left, plus the partial integral inside the piece
//!   (no moments, no factoring, no generated code);
//! - curves are split where they cross the piece grid by dense sampling and bisection (no
//!   Bernstein sign-change isolation, no de Casteljau: the pieces are parameter intervals of
//!   the original curve);
//! - the integral over each piece is a Gauss–Legendre rule of enough points to be exact for the
//!   polynomial integrand of a Bézier (nodes computed here by Newton's method), or adaptive
//!   Gauss–Kronrod for the rational integrand of a conic; right of the filter's support the
//!   integrand is a polynomial in `y` only, integrated in closed form;
//! - fill rules come from winding numbers counted by ray casting against the same sampled
//!   root finder, and colours, compositing and background follow `scene-format.md` directly.

use crate::gauss_kronrod;
use filter_compiler::filter::{Alignment, Filter};
use polyraster::curve::{Point, Segment};
use polyraster::scene::{Compose, Fill, FillRule, Scene};

/// `Σ c[a][b] x^a y^b`.
#[derive(Clone, Debug, Default)]
struct Poly2(Vec<Vec<f64>>);

impl Poly2 {
    fn zeros(nx: usize, ny: usize) -> Self {
        Poly2(vec![vec![0.0; ny]; nx])
    }

    fn add(&mut self, a: usize, b: usize, c: f64) {
        if self.0.len() <= a {
            let ny = self.0.first().map_or(0, Vec::len);
            self.0.resize(a + 1, vec![0.0; ny]);
        }
        for row in &mut self.0 {
            if row.len() <= b {
                row.resize(b + 1, 0.0);
            }
        }
        self.0[a][b] += c;
    }

    fn eval(&self, x: f64, y: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, row| {
            acc * x + row.iter().rev().fold(0.0, |s, c| s * y + c)
        })
    }

    /// `∫_0^x p(s, y) ds`.
    fn integrate_x(&self) -> Poly2 {
        let mut out = Poly2::zeros(0, 0);
        for (a, row) in self.0.iter().enumerate() {
            for (b, c) in row.iter().enumerate() {
                out.add(a + 1, b, c / (a + 1) as f64);
            }
        }
        out
    }

    /// `p(1, y)` as a polynomial in `y` (coefficients in `b`).
    fn at_x1(&self) -> Vec<f64> {
        let ny = self.0.iter().map(Vec::len).max().unwrap_or(0);
        let mut out = vec![0.0; ny];
        for row in &self.0 {
            for (b, c) in row.iter().enumerate() {
                out[b] += c;
            }
        }
        out
    }

    fn total_degree(&self) -> usize {
        let mut d = 0;
        for (a, row) in self.0.iter().enumerate() {
            for (b, c) in row.iter().enumerate() {
                if *c != 0.0 {
                    d = d.max(a + b);
                }
            }
        }
        d
    }
}

fn add_y(p: &mut Poly2, q: &[f64]) {
    for (b, c) in q.iter().enumerate() {
        p.add(0, b, *c);
    }
}

fn eval_1d(c: &[f64], y: f64) -> f64 {
    c.iter().rev().fold(0.0, |s, v| s * y + v)
}

fn antiderivative_1d(c: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0];
    out.extend(c.iter().enumerate().map(|(b, v)| v / (b + 1) as f64));
    out
}

/// Number of weight functions: `h`, `u h`, `v h`, `u² h`, `uv h`, `v² h` (`u, v` relative to
/// the pixel centre).
const PARTS: usize = 6;

/// The powers `(u, v)` of the weight functions.
const POWERS: [(usize, usize); PARTS] = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)];

/// `p · (x + s)` (`axis` 0) or `p · (y + s)` (`axis` 1).
fn times_shifted(p: &Poly2, axis: usize, s: f64) -> Poly2 {
    let mut out = Poly2::zeros(1, 1);
    for (a, row) in p.0.iter().enumerate() {
        for (b, c) in row.iter().enumerate() {
            if axis == 0 {
                out.add(a + 1, b, *c);
            } else {
                out.add(a, b + 1, *c);
            }
            out.add(a, b, c * s);
        }
    }
    out
}

/// One cell of the filter's support: for each weight function, `F_x` inside the cell in the
/// cell's local coordinates (the row to the left plus the partial integral).
struct Cell {
    f: [Poly2; PARTS],
    degree: usize,
}

/// A filter prepared for the reference.
pub struct RefFilter {
    /// The piece grid lies on `integer + offset` in image coordinates.
    offset: f64,
    i0: i64,
    i1: i64,
    j0: i64,
    j1: i64,
    /// `cells[(j − j0)(i1 − i0 + 1) + (i − i0)]`.
    cells: Vec<Cell>,
    /// Per row `j`: the antiderivative in `y` of the whole row's integral (`F_x` right of the
    /// support), per weight function.
    right: Vec<[Vec<f64>; PARTS]>,
}

impl RefFilter {
    /// Prepares a filter from its pieces.
    pub fn new(filter: &Filter) -> Self {
        let to_f = |q: &num_rational::BigRational| crate::f(q);
        let (offset, start): (f64, fn(i64) -> f64) = match filter.alignment {
            // Cells are pixels; cell i's left edge is at u = i − ½ from the pixel centre.
            Alignment::Edge => (0.0, |i| i as f64 - 0.5),
            // Cells are centred on pixel corners; cell i's left edge is at u = i.
            Alignment::Centre => (0.5, |i| i as f64),
        };
        let i0 = filter.pieces.iter().map(|p| p.i).min().expect("pieces");
        let i1 = filter.pieces.iter().map(|p| p.i).max().expect("pieces");
        let j0 = filter.pieces.iter().map(|p| p.j).min().expect("pieces");
        let j1 = filter.pieces.iter().map(|p| p.j).max().expect("pieces");
        let mut cells = Vec::new();
        let mut right = Vec::new();
        for j in j0..=j1 {
            let mut left: [Vec<f64>; PARTS] = Default::default();
            for i in i0..=i1 {
                let mut h = Poly2::zeros(1, 1);
                if let Some(p) = filter.pieces.iter().find(|p| p.i == i && p.j == j) {
                    for (e, c) in p.poly.terms() {
                        h.add(e[0] as usize, e[1] as usize, to_f(c));
                    }
                }
                // Weight functions in local coordinates: u = x + start(i), v = y + start(j).
                let (si, sj) = (start(i), start(j));
                let parts: [Poly2; PARTS] = std::array::from_fn(|k| {
                    let (pu, pv) = POWERS[k];
                    let mut w = h.clone();
                    for _ in 0..pu {
                        w = times_shifted(&w, 0, si);
                    }
                    for _ in 0..pv {
                        w = times_shifted(&w, 1, sj);
                    }
                    w
                });
                let f: [Poly2; PARTS] = std::array::from_fn(|k| {
                    let mut fk = parts[k].integrate_x();
                    let row_so_far = fk.at_x1();
                    add_y(&mut fk, &left[k]);
                    let l = &mut left[k];
                    l.resize(l.len().max(row_so_far.len()), 0.0);
                    for (b, c) in row_so_far.iter().enumerate() {
                        l[b] += c;
                    }
                    fk
                });
                let degree = f.iter().map(Poly2::total_degree).max().unwrap_or(0);
                cells.push(Cell { f, degree });
            }
            right.push(std::array::from_fn(|k| antiderivative_1d(&left[k])));
        }
        RefFilter {
            offset,
            i0,
            i1,
            j0,
            j1,
            cells,
            right,
        }
    }

    fn cell(&self, i: i64, j: i64) -> &Cell {
        let w = (self.i1 - self.i0 + 1) as usize;
        &self.cells[(j - self.j0) as usize * w + (i - self.i0) as usize]
    }
}

/// Gauss–Legendre nodes and weights on `[0, 1]`, by Newton's method on `P_n`.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for m in 2..=n {
                    let p2 = ((2 * m - 1) as f64 * x * p1 - (m - 1) as f64 * p0) / m as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 1 { x } else { p1 };
                let pm = if n == 1 { 1.0 } else { p0 };
                dp = n as f64 * (x * pn - pm) / (x * x - 1.0);
                let dx = pn / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            ((1.0 - x) / 2.0, w / 2.0)
        })
        .collect()
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// A curve as plain functions of `t`: position and `dy/dt`.
#[derive(Clone)]
enum Curve {
    Bezier(Vec<Point>),
    Conic([Point; 3], f64),
}

impl Curve {
    fn of(s: &Segment) -> Curve {
        match s {
            Segment::Bezier(p) => Curve::Bezier(p.clone()),
            Segment::Conic(p, w) => Curve::Conic(*p, *w),
        }
    }

    fn degree(&self) -> usize {
        match self {
            Curve::Bezier(p) => p.len() - 1,
            Curve::Conic(..) => 2,
        }
    }

    /// `(x, y, dy/dt)` at `t`, by the Bernstein sums.
    fn at(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Curve::Bezier(p) => {
                let n = p.len() - 1;
                let b = |k: usize, m: usize| {
                    binomial(m, k) * t.powi(k as i32) * (1.0 - t).powi((m - k) as i32)
                };
                let (mut x, mut y, mut dy) = (0.0, 0.0, 0.0);
                for (k, q) in p.iter().enumerate() {
                    x += b(k, n) * q[0];
                    y += b(k, n) * q[1];
                }
                for k in 0..n {
                    dy += n as f64 * b(k, n - 1) * (p[k + 1][1] - p[k][1]);
                }
                (x, y, dy)
            }
            Curve::Conic(p, w) => {
                let (b0, b1, b2) = ((1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t);
                let d = b0 + w * b1 + b2;
                let ny = b0 * p[0][1] + w * b1 * p[1][1] + b2 * p[2][1];
                let nx = b0 * p[0][0] + w * b1 * p[1][0] + b2 * p[2][0];
                let (db0, db1, db2) = (-2.0 * (1.0 - t), 2.0 - 4.0 * t, 2.0 * t);
                let dd = db0 + w * db1 + db2;
                let dny = db0 * p[0][1] + w * db1 * p[1][1] + db2 * p[2][1];
                (nx / d, ny / d, (dny * d - ny * dd) / (d * d))
            }
        }
    }

    /// Parameters in `(0, 1)` where coordinate `axis` equals one of `lines` (sorted): sampled
    /// at 64 points per degree, each sign change refined by bisection to the last bit.
    fn crossings(&self, axis: usize, lines: &[f64], out: &mut Vec<f64>) {
        let coord = |t: f64| {
            let (x, y, _) = self.at(t);
            if axis == 0 { x } else { y }
        };
        let n = 64 * self.degree();
        let mut t0 = 0.0;
        let mut v0 = coord(0.0);
        for k in 1..=n {
            let t1 = k as f64 / n as f64;
            let v1 = coord(t1);
            let (lo, hi) = (v0.min(v1), v0.max(v1));
            let first = lines.partition_point(|&l| l < lo);
            for &l in lines[first..].iter().take_while(|&&l| l <= hi) {
                // A sample exactly on the line is a crossing (or a touch) at that sample.
                if l == v0 || l == v1 {
                    out.push(if l == v0 { t0 } else { t1 });
                    continue;
                }
                let (mut a, mut b) = (t0, t1);
                let up = v1 > v0;
                while b - a > 1e-17 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if (coord(m) < l) == up {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                out.push(0.5 * (a + b));
            }
            (t0, v0) = (t1, v1);
        }
    }
}

/// A parameter interval of a curve lying in one cell of the piece grid.
struct Piece {
    curve: usize,
    t0: f64,
    t1: f64,
    gx: i64,
    gy: i64,
    /// Weight of the contour the curve belongs to (fill rule settlement).
    weight: f64,
}

/// Winding number of the contours around `p`, by casting a ray towards `+x` and counting the
/// signed crossings of `y = p.y`.
fn winding(contours: &[Vec<Curve>], p: Point) -> i32 {
    let mut w = 0;
    let mut ts = Vec::new();
    for c in contours.iter().flatten() {
        ts.clear();
        c.crossings(1, &[p[1]], &mut ts);
        for &t in &ts {
            let (x, _, dy) = c.at(t);
            if x > p[0] {
                w += if dy > 0.0 { 1 } else { -1 };
            }
        }
    }
    w
}

fn filled(rule: FillRule, w: i32) -> f64 {
    match rule {
        FillRule::NonZero => (w != 0) as i32 as f64,
        FillRule::EvenOdd => (w % 2 != 0) as i32 as f64,
    }
}

/// The weight of each contour: for contours that do not cross, the filled indicator is
/// `Σ_C a_C · winding_C`, with `a_C` the jump of the filled indicator across `C` divided by the
/// jump of `C`'s own winding number, both measured at two points either side of `C`.
fn contour_weights(contours: &[Vec<Curve>], rule: FillRule) -> Vec<f64> {
    contours
        .iter()
        .map(|c| {
            // The longest chord's curve, a little off its middle.
            let Some(curve) = c.iter().max_by(|a, b| {
                let len = |k: &Curve| {
                    let (a, b) = (k.at(0.0), k.at(1.0));
                    (a.0 - b.0).hypot(a.1 - b.1)
                };
                len(a).total_cmp(&len(b))
            }) else {
                return 0.0;
            };
            let t = 0.4371;
            let (x, y, _) = curve.at(t);
            let (x2, y2, _) = curve.at(t + 1e-7);
            let (dx, dy) = (x2 - x, y2 - y);
            let len = dx.hypot(dy);
            if len == 0.0 {
                return 0.0;
            }
            let e = 1e-6 * (1.0 + x.abs().max(y.abs()));
            let (nx, ny) = (-dy / len * e, dx / len * e);
            let (a, b) = ([x + nx, y + ny], [x - nx, y - ny]);
            let own = winding(std::slice::from_ref(c), a) - winding(std::slice::from_ref(c), b);
            let all = filled(rule, winding(contours, a)) - filled(rule, winding(contours, b));
            all / own as f64
        })
        .collect()
}

/// Filtered weight functions `∬_shape (1, u, v) h` per pixel of one shape
/// (`u, v` relative to the pixel centre).
fn shape_moments(
    contours: &[Vec<Curve>],
    weights: &[f64],
    filter: &RefFilter,
    width: usize,
    height: usize,
    parts: usize,
) -> Vec<[f64; PARTS]> {
    let o = filter.offset;
    let reach = filter.i1.max(-filter.i0).max(filter.j1).max(-filter.j0) + 2;
    let xlines: Vec<f64> = (-reach..=width as i64 + reach)
        .map(|g| g as f64 + o)
        .collect();
    let ylines: Vec<f64> = (-reach..=height as i64 + reach)
        .map(|g| g as f64 + o)
        .collect();
    let curves: Vec<(&Curve, f64)> = contours
        .iter()
        .zip(weights)
        .flat_map(|(c, &w)| c.iter().map(move |k| (k, w)))
        .collect();
    // Cut every curve into cell pieces, bucketed by cell row.
    let rows = height as i64 + 2 * reach;
    let mut buckets: Vec<Vec<Piece>> = (0..rows).map(|_| Vec::new()).collect();
    let mut ts = Vec::new();
    for (n, (c, w)) in curves.iter().enumerate() {
        ts.clear();
        ts.push(0.0);
        c.crossings(0, &xlines, &mut ts);
        c.crossings(1, &ylines, &mut ts);
        ts.push(1.0);
        ts.sort_by(f64::total_cmp);
        for k in 0..ts.len() - 1 {
            let (t0, t1) = (ts[k], ts[k + 1]);
            if t1 <= t0 {
                continue;
            }
            let (x, y, _) = c.at(0.5 * (t0 + t1));
            let (gx, gy) = ((x - o).floor() as i64, (y - o).floor() as i64);
            if gy < -reach || gy >= height as i64 + reach {
                continue;
            }
            buckets[(gy + reach) as usize].push(Piece {
                curve: n,
                t0,
                t1,
                gx,
                gy,
                weight: *w,
            });
        }
    }
    let mut out = vec![[0.0; PARTS]; width * height];
    let gl: Vec<Vec<(f64, f64)>> = (0..=64).map(gauss_legendre).collect();
    for py in 0..height as i64 {
        for j in filter.j0..=filter.j1 {
            let gy = py + j;
            let bucket = &buckets[(gy + reach) as usize];
            let ry = &filter.right[(j - filter.j0) as usize];
            for piece in bucket {
                let (c, _) = curves[piece.curve];
                let cy = piece.gy as f64 + o;
                let (_, y0, _) = c.at(piece.t0);
                let (_, y1, _) = c.at(piece.t1);
                // Right of the support: F_x is the whole row's integral, a polynomial in y.
                let right: [f64; PARTS] = std::array::from_fn(|k| {
                    if k >= parts {
                        return 0.0;
                    }
                    piece.weight * (eval_1d(&ry[k], y1 - cy) - eval_1d(&ry[k], y0 - cy))
                });
                for px in 0..width as i64 {
                    let i = piece.gx - px;
                    let dst = &mut out[(py as usize) * width + px as usize];
                    if i < filter.i0 {
                        continue;
                    }
                    if i > filter.i1 {
                        for k in 0..parts {
                            dst[k] += right[k];
                        }
                        continue;
                    }
                    let cell = filter.cell(i, j);
                    let cx = piece.gx as f64 + o;
                    let integrand = |t: f64, v: &mut [f64]| {
                        let (x, y, dy) = c.at(t);
                        for (vk, fk) in v.iter_mut().zip(&cell.f[..parts]) {
                            *vk = fk.eval(x - cx, y - cy) * dy;
                        }
                    };
                    let mut v = [0.0; PARTS];
                    match c {
                        Curve::Bezier(p) => {
                            // Degree of F(p(t)) p_y'(t) in t.
                            let n = p.len() - 1;
                            let deg = n * cell.degree + n - 1;
                            let h = piece.t1 - piece.t0;
                            let mut tmp = [0.0; PARTS];
                            for &(s, wt) in &gl[deg / 2 + 1] {
                                integrand(piece.t0 + h * s, &mut tmp);
                                for k in 0..parts {
                                    v[k] += wt * h * tmp[k];
                                }
                            }
                        }
                        Curve::Conic(..) => {
                            let r = gauss_kronrod(&integrand, parts, piece.t0, piece.t1, 1e-15);
                            v[..parts].copy_from_slice(&r);
                        }
                    }
                    for k in 0..parts {
                        dst[k] += piece.weight * v[k];
                    }
                }
            }
        }
    }
    out
}

/// Renders a scene with the reference: premultiplied RGBA per pixel, as `scene-format.md`
/// defines the values written.
pub fn render(scene: &Scene, filter: &RefFilter) -> Vec<[f64; 4]> {
    let (w, h) = (scene.width, scene.height);
    let mut px = vec![[0.0; 4]; w * h];
    for shape in &scene.shapes {
        let contours: Vec<Vec<Curve>> = shape
            .contours
            .iter()
            .map(|c| c.iter().map(Curve::of).collect())
            .collect();
        let weights = contour_weights(&contours, shape.fill_rule);
        let src: Vec<[f64; 4]> = match &shape.fill {
            Fill::Solid(c) => shape_moments(&contours, &weights, filter, w, h, 1)
                .iter()
                .map(|m| {
                    [
                        c[0] * c[3] * m[0],
                        c[1] * c[3] * m[0],
                        c[2] * c[3] * m[0],
                        c[3] * m[0],
                    ]
                })
                .collect(),
            Fill::Linear {
                origin,
                color,
                dx,
                dy,
            } => shape_moments(&contours, &weights, filter, w, h, PARTS)
                .iter()
                .enumerate()
                .map(|(n, m)| {
                    // Each channel about the pixel centre: l_k(c + (u, v)) = e_k + dx_k u + dy_k v;
                    // premultiplied colour l_k · l_alpha, integrated against the weights.
                    let (cx, cy) = ((n % w) as f64 + 0.5, (n / w) as f64 + 0.5);
                    let e =
                        |k: usize| color[k] + dx[k] * (cx - origin[0]) + dy[k] * (cy - origin[1]);
                    let lin = |k: usize| [e(k), dx[k], dy[k]];
                    let a = lin(3);
                    let channel = |k: usize| {
                        let l = lin(k);
                        let q = [
                            l[0] * a[0],
                            l[0] * a[1] + l[1] * a[0],
                            l[0] * a[2] + l[2] * a[0],
                            l[1] * a[1],
                            l[1] * a[2] + l[2] * a[1],
                            l[2] * a[2],
                        ];
                        q.iter().zip(m).map(|(q, m)| q * m).sum::<f64>()
                    };
                    [
                        channel(0),
                        channel(1),
                        channel(2),
                        a[0] * m[0] + a[1] * m[1] + a[2] * m[2],
                    ]
                })
                .collect(),
        };
        for (d, s) in px.iter_mut().zip(&src) {
            for k in 0..4 {
                d[k] = match scene.compose {
                    Compose::Sum => d[k] + s[k],
                    Compose::Over => s[k] + (1.0 - s[3]) * d[k],
                };
            }
        }
    }
    let b = scene.background;
    for d in &mut px {
        let a = d[3];
        for k in 0..4 {
            d[k] += (1.0 - a) * b[k] * if k == 3 { 1.0 } else { b[3] };
        }
    }
    px
}
