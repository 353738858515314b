//! Boundary curves: Bézier segments of any supported degree and rational quadratics.
//!
//! Both kinds are closed under affine maps (transform the control points) and under
//! subdivision (de Casteljau, in homogeneous coordinates for conics), which is all that cutting
//! to the filter grid needs.

/// A point.
pub type Point = [f64; 2];

/// One boundary segment.
#[derive(Clone, Debug, PartialEq)]
pub enum Segment {
    /// A Bézier curve given by its `degree + 1` control points.
    Bezier(Vec<Point>),
    /// A rational quadratic in standard form: control points with weights `1, w, 1`, `w > 0`.
    Conic([Point; 3], f64),
}

impl Segment {
    /// A straight line.
    pub fn line(a: Point, b: Point) -> Segment {
        Segment::Bezier(vec![a, b])
    }

    /// First point.
    pub fn start(&self) -> Point {
        match self {
            Segment::Bezier(p) => p[0],
            Segment::Conic(p, _) => p[0],
        }
    }

    /// Last point.
    pub fn end(&self) -> Point {
        match self {
            Segment::Bezier(p) => p[p.len() - 1],
            Segment::Conic(p, _) => p[2],
        }
    }

    /// The point at parameter `t`.
    pub fn eval(&self, t: f64) -> Point {
        match self {
            Segment::Bezier(p) if p.len() == 2 => [
                p[0][0] + t * (p[1][0] - p[0][0]),
                p[0][1] + t * (p[1][1] - p[0][1]),
            ],
            Segment::Bezier(p) if p.len() <= 16 => {
                // De Casteljau on the stack.
                let n = p.len();
                let mut w = [[0.0; 2]; 16];
                w[..n].copy_from_slice(p);
                for level in 1..n {
                    for k in 0..n - level {
                        w[k][0] += t * (w[k + 1][0] - w[k][0]);
                        w[k][1] += t * (w[k + 1][1] - w[k][1]);
                    }
                }
                w[0]
            }
            Segment::Bezier(p) => de_casteljau(p, t).0[p.len() - 1],
            Segment::Conic(p, w) => {
                let (b0, b1, b2) = ((1.0 - t) * (1.0 - t), 2.0 * w * t * (1.0 - t), t * t);
                let d = b0 + b1 + b2;
                [
                    (b0 * p[0][0] + b1 * p[1][0] + b2 * p[2][0]) / d,
                    (b0 * p[0][1] + b1 * p[1][1] + b2 * p[2][1]) / d,
                ]
            }
        }
    }

    /// Moves the first point.
    pub fn set_start(&mut self, p: Point) {
        match self {
            Segment::Bezier(q) => q[0] = p,
            Segment::Conic(q, _) => q[0] = p,
        }
    }

    /// Moves the last point.
    pub fn set_end(&mut self, p: Point) {
        match self {
            Segment::Bezier(q) => {
                let n = q.len();
                q[n - 1] = p
            }
            Segment::Conic(q, _) => q[2] = p,
        }
    }

    /// Splits at `t` into the parts on `[0, t]` and `[t, 1]`.
    pub fn split(&self, t: f64) -> (Segment, Segment) {
        (self.subsegment(0.0, t), self.subsegment(t, 1.0))
    }

    /// The part on `[a, b]` of the parameter (`0 ≤ a < b ≤ 1`). Conics are subdivided in
    /// homogeneous coordinates, where the parameter stays linear, and brought back to standard
    /// form (weights `(w0, w1, w2)` ≡ `(1, w1/√(w0 w2), 1)`) only at the end.
    pub fn subsegment(&self, a: f64, b: f64) -> Segment {
        match self {
            Segment::Bezier(p) => {
                let left = if b < 1.0 {
                    de_casteljau(p, b).0
                } else {
                    p.clone()
                };
                if a > 0.0 {
                    Segment::Bezier(de_casteljau(&left, a / b).1)
                } else {
                    Segment::Bezier(left)
                }
            }
            Segment::Conic(p, w) => {
                let (q, wq) = conic_part(p, *w, a, b);
                Segment::Conic(q, wq)
            }
        }
    }

    /// The control points.
    pub fn points(&self) -> &[Point] {
        match self {
            Segment::Bezier(p) => p,
            Segment::Conic(p, _) => p,
        }
    }

    /// The same segment with every control point mapped by `f` (affine maps only).
    pub fn map(&self, f: impl Fn(Point) -> Point) -> Segment {
        match self {
            Segment::Bezier(p) => Segment::Bezier(p.iter().map(|&q| f(q)).collect()),
            Segment::Conic(p, w) => Segment::Conic([f(p[0]), f(p[1]), f(p[2])], *w),
        }
    }

    /// The polynomial (numerator, for conics) of coordinate `axis` minus `c`, in the Bernstein
    /// basis: its roots in `[0, 1]` are where the segment crosses the line `axis = c`.
    pub(crate) fn crossing_bernstein(&self, axis: usize, c: f64) -> Vec<f64> {
        match self {
            Segment::Bezier(p) => p.iter().map(|q| q[axis] - c).collect(),
            // X(t) − c D(t) with weights 1, w, 1: Bernstein coefficients (P0 − c), w (P1 − c),
            // (P2 − c).
            Segment::Conic(p, w) => vec![p[0][axis] - c, w * (p[1][axis] - c), p[2][axis] - c],
        }
    }
}

/// De Casteljau's algorithm: the control points of the parts on `[0, t]` and `[t, 1]`.
pub fn de_casteljau(p: &[Point], t: f64) -> (Vec<Point>, Vec<Point>) {
    let n = p.len();
    let mut work = p.to_vec();
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    for level in 0..n {
        left.push(work[0]);
        right.push(work[n - 1 - level]);
        for k in 0..n - 1 - level {
            work[k] = [
                work[k][0] + t * (work[k + 1][0] - work[k][0]),
                work[k][1] + t * (work[k + 1][1] - work[k][1]),
            ];
        }
    }
    right.reverse();
    (left, right)
}

/// Most control points a [`Curve`] holds: degree 12, the filter compiler's limit, plus one.
pub const MAX_POINTS: usize = 13;

/// A segment held on the stack — the form cutting and accumulation work on, so that the hot
/// loop allocates nothing. Same two kinds as [`Segment`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curve {
    pts: [Point; MAX_POINTS],
    len: usize,
    /// `Some(w)` for a standard-form conic (weights `1, w, 1`).
    weight: Option<f64>,
}

impl Curve {
    /// The segment's curve.
    ///
    /// # Panics
    /// If a Bézier has more than [`MAX_POINTS`] control points (the scene reader rejects
    /// degrees above the build's maximum, which is at most 12).
    pub fn of(seg: &Segment) -> Curve {
        let p = seg.points();
        assert!(
            p.len() <= MAX_POINTS,
            "Bézier degree above the supported maximum"
        );
        let mut pts = [[0.0; 2]; MAX_POINTS];
        pts[..p.len()].copy_from_slice(p);
        Curve {
            pts,
            len: p.len(),
            weight: match seg {
                Segment::Bezier(_) => None,
                Segment::Conic(_, w) => Some(*w),
            },
        }
    }

    /// A straight line.
    pub fn line(a: Point, b: Point) -> Curve {
        let mut pts = [[0.0; 2]; MAX_POINTS];
        pts[0] = a;
        pts[1] = b;
        Curve {
            pts,
            len: 2,
            weight: None,
        }
    }

    /// The control points.
    pub fn points(&self) -> &[Point] {
        &self.pts[..self.len]
    }

    /// The conic weight, `None` for Béziers.
    pub fn weight(&self) -> Option<f64> {
        self.weight
    }

    /// Whether this is a straight line.
    pub fn is_line(&self) -> bool {
        self.len == 2 && self.weight.is_none()
    }

    /// First point.
    pub fn start(&self) -> Point {
        self.pts[0]
    }

    /// Last point.
    pub fn end(&self) -> Point {
        self.pts[self.len - 1]
    }

    /// Moves the first point (after cutting: snapping it onto its grid line).
    pub fn set_start(&mut self, p: Point) {
        self.pts[0] = p;
    }

    /// Moves the last point.
    pub fn set_end(&mut self, p: Point) {
        self.pts[self.len - 1] = p;
    }

    /// The point at parameter `t` (de Casteljau on the stack; the rational form for conics).
    pub fn eval(&self, t: f64) -> Point {
        match self.weight {
            Some(w) => {
                let p = &self.pts;
                let (b0, b1, b2) = ((1.0 - t) * (1.0 - t), 2.0 * w * t * (1.0 - t), t * t);
                let r = 1.0 / (b0 + b1 + b2);
                [
                    (b0 * p[0][0] + b1 * p[1][0] + b2 * p[2][0]) * r,
                    (b0 * p[0][1] + b1 * p[1][1] + b2 * p[2][1]) * r,
                ]
            }
            None if self.len == 2 => {
                let p = &self.pts;
                [
                    p[0][0] + t * (p[1][0] - p[0][0]),
                    p[0][1] + t * (p[1][1] - p[0][1]),
                ]
            }
            None => match self.len {
                3 => de_casteljau_point(self.fixed::<3>(), 3, t),
                4 => de_casteljau_point(self.fixed::<4>(), 4, t),
                5 => de_casteljau_point(self.fixed::<5>(), 5, t),
                6 => de_casteljau_point(self.fixed::<6>(), 6, t),
                7 => de_casteljau_point(self.fixed::<7>(), 7, t),
                8 => de_casteljau_point(self.fixed::<8>(), 8, t),
                n => de_casteljau_point(self.pts, n, t),
            },
        }
    }

    /// The part on `[a, b]` of the parameter (`0 ≤ a < b ≤ 1`, as [`Segment::subsegment`])
    /// with its end points replaced by `ends` (cut points
    /// snapped onto their grid lines), written into `out` (no fresh curve on the stack) in
    /// coordinates relative to `origin`: translated before it is stored, since reading back
    /// points just stored, to translate them, would wait on the stores.
    pub fn part_into(&self, ab: (f64, f64), ends: (Point, Point), origin: Point, out: &mut Curve) {
        out.len = self.len;
        out.weight = None;
        match (self.weight, self.len) {
            (None, n) => out.pts = local(bezier_part(self.pts, n, ab.0, ab.1), n, ends, origin),
            (Some(w), _) => {
                // The ends are replaced: only the middle point and the weight are needed.
                let h = conic_part_homogeneous(&self.fixed::<3>(), w, ab.0, ab.1);
                let q = [ends.0, projected(h[1]), ends.1];
                out.pts[..3].copy_from_slice(&local(q, 3, ends, origin));
                out.weight = Some(standard_weight(&h));
            }
        }
    }

    /// [`Curve::part_into`] for consecutive parts of a Bézier of 5 to 8 control points, with
    /// one de Casteljau split per part instead of two: `rest` holds the curve's part on
    /// `[rest.t, 1]`, and where that starts at `a` the part on `[a, b]` is its left part at
    /// `(b − a)/(1 − a)` and the new rest its right part (otherwise the rest is first found
    /// from the whole curve). Other curves as [`Curve::part_into`].
    pub fn next_part_into(
        &self,
        rest: &mut Rest,
        ab: (f64, f64),
        ends: (Point, Point),
        origin: Point,
        out: &mut Curve,
    ) {
        match (self.weight, self.len) {
            (None, 5) => self.next_part_n::<5>(rest, ab, ends, origin, out),
            (None, 6) => self.next_part_n::<6>(rest, ab, ends, origin, out),
            (None, 7) => self.next_part_n::<7>(rest, ab, ends, origin, out),
            (None, 8) => self.next_part_n::<8>(rest, ab, ends, origin, out),
            _ => self.part_into(ab, ends, origin, out),
        }
    }

    /// [`Curve::next_part_into`] for `N` control points, unrolled.
    #[inline(always)]
    fn next_part_n<const N: usize>(
        &self,
        rest: &mut Rest,
        (a, b): (f64, f64),
        ends: (Point, Point),
        origin: Point,
        out: &mut Curve,
    ) {
        let mut work: [Point; N] = if rest.t == a {
            std::array::from_fn(|k| rest.pts[k])
        } else {
            bezier_part(self.fixed::<N>(), N, a, 1.0)
        };
        // De Casteljau at s: the first point of each level is the left part's, the last the
        // right part's.
        let s = (b - a) / (1.0 - a);
        let mut part = work;
        for level in 0..N {
            part[level] = work[0];
            rest.pts[N - 1 - level] = work[N - 1 - level];
            for k in 0..N - 1 - level {
                work[k][0] += s * (work[k + 1][0] - work[k][0]);
                work[k][1] += s * (work[k + 1][1] - work[k][1]);
            }
        }
        rest.t = b;
        out.len = N;
        out.weight = None;
        out.pts[..N].copy_from_slice(&local(part, N, ends, origin));
    }

    /// The first `N` control points as an array (for the unrolled low-degree paths).
    fn fixed<const N: usize>(&self) -> [Point; N] {
        std::array::from_fn(|k| self.pts[k])
    }

    /// Moves every control point by `(-dx, -dy)`.
    pub fn translate(&mut self, dx: f64, dy: f64) {
        for p in &mut self.pts[..self.len] {
            *p = [p[0] - dx, p[1] - dy];
        }
    }

    /// Back to an owned segment.
    pub fn to_segment(&self) -> Segment {
        match self.weight {
            None => Segment::Bezier(self.points().to_vec()),
            Some(w) => Segment::Conic([self.pts[0], self.pts[1], self.pts[2]], w),
        }
    }
}

/// The part `[t, 1]` of a Bézier of up to 8 control points, carried from one part to the next
/// by [`Curve::next_part_into`].
#[derive(Clone, Copy, Debug)]
pub struct Rest {
    t: f64,
    pts: [Point; 8],
}

impl Rest {
    /// No rest yet.
    pub const NONE: Rest = Rest {
        t: f64::NAN,
        pts: [[0.0; 2]; 8],
    };
}

/// A conic in homogeneous power form, for its consecutive parts (the conics' walk,
/// [`crate::cut::Cutter::walk_conic`]): the homogeneous control points `Hᵢ = (wᵢ xᵢ, wᵢ yᵢ,
/// wᵢ)` (weights `1, w, 1`) as `H₀`, `H₁ − H₀`, `H₀ − 2 H₁ + H₂`, so that the blossom `B(a, b)
/// = H₀ + (a + b) (H₁ − H₀) + a b (H₀ − 2 H₁ + H₂)` — the part on `[a, b]` has control points
/// `B(a, a)`, `B(a, b)`, `B(b, b)` — and the weight `D(t) = B(t, t)₂` at a cut point cost a
/// few multiply-adds. (The points themselves are evaluated in the Bernstein form, which stays
/// accurate for large weights where this one loses a few bits: the walk's test at `w = 20`.)
#[derive(Clone, Copy, Debug)]
pub struct ConicPower {
    h: [[f64; 3]; 3],
}

impl ConicPower {
    /// The power form of a conic (`c.weight()` is `Some`).
    pub fn of(c: &Curve) -> ConicPower {
        let (p, w) = (&c.pts, c.weight.expect("a conic"));
        let d1 = |a: usize| w * p[1][a] - p[0][a];
        let d2 = |a: usize| (p[0][a] - w * p[1][a]) + (p[2][a] - w * p[1][a]);
        ConicPower {
            h: [
                [p[0][0], p[0][1], 1.0],
                [d1(0), d1(1), w - 1.0],
                [d2(0), d2(1), 2.0 - 2.0 * w],
            ],
        }
    }

    /// The homogeneous weight `D(t) = B(t, t)₂` at `t` (`1` at the ends, exactly).
    #[inline(always)]
    pub fn weight_at(&self, t: f64) -> f64 {
        1.0 + t * (2.0 * self.h[1][2] + t * self.h[2][2])
    }

    /// The part on `[a, b]` with its ends' weights `D(a)`, `D(b)` ([`ConicPower::weight_at`]),
    /// its end points replaced by `ends` and relative to `origin` ([`Curve::part_into`]): its
    /// control points and standard-form weight `B(a, b)₂ / √(D(a) D(b))`.
    #[inline(always)]
    pub fn part(
        &self,
        (a, b): (f64, f64),
        (da, db): (f64, f64),
        ends: (Point, Point),
        origin: Point,
    ) -> ([Point; 3], f64) {
        let (sum, product) = (a + b, a * b);
        let h = |k: usize| self.h[0][k] + sum * self.h[1][k] + product * self.h[2][k];
        let r = 1.0 / h(2);
        let q = [ends.0, [h(0) * r, h(1) * r], ends.1];
        (local(q, 3, ends, origin), h(2) / (da * db).sqrt())
    }
}

/// A quadratic or cubic Bézier in power form, `p(t) = k₀ + k₁ t + k₂ t² + k₃ t³`, for cutting:
/// the point and the tangent at a parameter by Horner's rule, and the part between two
/// parameters from the points and tangents at its ends. A cubic's part on `[a, b]` has control
/// points `p(a)`, `p(a) + h p'(a)/3`, `p(b) − h p'(b)/3`, `p(b)` with `h = b − a` (the
/// derivative of a Bézier of degree `n` at its ends is `n` times its first and last control
/// polygon legs); a quadratic's middle point is `p(a) + h p'(a)/2 = p(b) − h p'(b)/2`, taken as
/// the mean of the two. Each cut point's value and tangent serve both parts that meet there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerForm {
    /// `k₀ … k₃` (`k₃ = 0` for quadratics).
    k: [Point; 4],
    /// Control points: 3 or 4.
    n: usize,
}

impl PowerForm {
    /// The power form of a quadratic or cubic Bézier; `None` for other curves.
    pub fn of(c: &Curve) -> Option<PowerForm> {
        if c.weight.is_some() {
            return None;
        }
        let p = &c.pts;
        let comb = |f: &dyn Fn(usize) -> f64| [f(0), f(1)];
        match c.len {
            3 => Some(PowerForm {
                k: [
                    p[0],
                    comb(&|a| 2.0 * (p[1][a] - p[0][a])),
                    comb(&|a| p[0][a] - 2.0 * p[1][a] + p[2][a]),
                    [0.0; 2],
                ],
                n: 3,
            }),
            4 => Some(PowerForm {
                k: [
                    p[0],
                    comb(&|a| 3.0 * (p[1][a] - p[0][a])),
                    comb(&|a| 3.0 * (p[0][a] - 2.0 * p[1][a] + p[2][a])),
                    comb(&|a| p[3][a] - p[0][a] + 3.0 * (p[1][a] - p[2][a])),
                ],
                n: 4,
            }),
            _ => None,
        }
    }

    /// The coefficients `k₀ … k₃` of coordinate `axis`.
    pub fn axis(&self, axis: usize) -> [f64; 4] {
        self.k.map(|k| k[axis])
    }

    /// The point at `t`.
    #[inline(always)]
    pub fn point(&self, t: f64) -> Point {
        let k = &self.k;
        let v = |a: usize| ((k[3][a] * t + k[2][a]) * t + k[1][a]) * t + k[0][a];
        [v(0), v(1)]
    }

    /// The point at `t` of a quadratic (`k₃ = 0`): [`PowerForm::point`]'s value (its first
    /// step, `0 · t + k₂`, is `k₂`) in fewer operations.
    #[inline(always)]
    pub fn point_quadratic(&self, t: f64) -> Point {
        debug_assert!(self.n == 3);
        let k = &self.k;
        let v = |a: usize| (k[2][a] * t + k[1][a]) * t + k[0][a];
        [v(0), v(1)]
    }

    /// The degree: 2 or 3.
    pub fn degree(&self) -> usize {
        self.n - 1
    }

    /// Per coordinate, the Taylor coefficients about `t` after the constant:
    /// `p(t + s) = p(t) + a₁s + a₂s² + a₃s³` as `[a₁, a₂, a₃]`.
    #[inline(always)]
    pub fn taylor(&self, t: f64) -> [[f64; 3]; 2] {
        let k = &self.k;
        [0, 1].map(|a| {
            [
                (3.0 * k[3][a] * t + 2.0 * k[2][a]) * t + k[1][a],
                3.0 * k[3][a] * t + k[2][a],
                k[3][a],
            ]
        })
    }

    /// The point and the tangent `p'(t)` at `t`.
    #[inline(always)]
    pub fn eval_d(&self, t: f64) -> (Point, Point) {
        let k = &self.k;
        let v = |a: usize| ((k[3][a] * t + k[2][a]) * t + k[1][a]) * t + k[0][a];
        let d = |a: usize| (3.0 * k[3][a] * t + 2.0 * k[2][a]) * t + k[1][a];
        ([v(0), v(1)], [d(0), d(1)])
    }

    /// The point at the middle parameter of a part written by [`PowerForm::part_into`], from
    /// its control points.
    #[inline(always)]
    pub fn part_mid(&self, part: &Curve) -> Point {
        let p = &part.pts;
        if self.n == 4 {
            let m = |a: usize| 0.125 * (p[0][a] + p[3][a] + 3.0 * (p[1][a] + p[2][a]));
            [m(0), m(1)]
        } else {
            let m = |a: usize| 0.25 * (p[0][a] + p[2][a] + 2.0 * p[1][a]);
            [m(0), m(1)]
        }
    }

    /// Writes into `out` the part whose ends are `(pa, da)` and `(pb, db)` (point and tangent)
    /// at parameters `h` apart.
    #[inline(always)]
    pub fn part_into(
        &self,
        (pa, da): (Point, Point),
        (pb, db): (Point, Point),
        h: f64,
        out: &mut Curve,
    ) {
        out.weight = None;
        out.len = self.n;
        out.pts[0] = pa;
        if self.n == 4 {
            let s = h / 3.0;
            out.pts[1] = [pa[0] + s * da[0], pa[1] + s * da[1]];
            out.pts[2] = [pb[0] - s * db[0], pb[1] - s * db[1]];
            out.pts[3] = pb;
        } else {
            let s = 0.25 * h;
            out.pts[1] = [
                0.5 * (pa[0] + pb[0]) + s * (da[0] - db[0]),
                0.5 * (pa[1] + pb[1]) + s * (da[1] - db[1]),
            ];
            out.pts[2] = pb;
        }
    }
}

/// The first `n` of control points `q` with the ends replaced by `ends`, relative to `o`.
/// (In place, not by `array::map`, which the compiler left as a call per piece: 12 % of
/// Fig. 7's time at scale 8.)
#[inline(always)]
fn local<const N: usize>(
    mut q: [Point; N],
    n: usize,
    ends: (Point, Point),
    o: Point,
) -> [Point; N] {
    q[0] = ends.0;
    q[n - 1] = ends.1;
    for p in &mut q {
        *p = [p[0] - o[0], p[1] - o[1]];
    }
    q
}

/// The part on `[a, b]` (`0 ≤ a < b ≤ 1`) of the standard-form conic `p`, `w`: subdivided in
/// homogeneous coordinates, where the parameter stays linear, and brought back to standard
/// form (weights `(w0, w1, w2)` ≡ `(1, w1/√(w0 w2), 1)`) only at the end.
fn conic_part(p: &[Point; 3], w: f64, a: f64, b: f64) -> ([Point; 3], f64) {
    let h = conic_part_homogeneous(p, w, a, b);
    (h.map(projected), standard_weight(&h))
}

/// The homogeneous control points `(w x, w y, w)` of the part on `[a, b]` of the conic `p`,
/// `w` (see [`conic_part`]): the blossoms `B(a, a)`, `B(a, b)`, `B(b, b)` of the homogeneous
/// quadratic, `B(s, t) = (1−s)(1−t) H₀ + ((1−s) t + s (1−t)) H₁ + s t H₂` (a part's control
/// points are the blossom at its ends; no division, and for [`Curve::part_into`], which needs
/// only the middle point and the ends' weights, the rest folds away).
#[inline(always)]
fn conic_part_homogeneous(p: &[Point; 3], w: f64, a: f64, b: f64) -> [[f64; 3]; 3] {
    let blossom = |s: f64, t: f64| -> [f64; 3] {
        let (c0, c1, c2) = (
            (1.0 - s) * (1.0 - t),
            w * ((1.0 - s) * t + s * (1.0 - t)),
            s * t,
        );
        [
            c0 * p[0][0] + c1 * p[1][0] + c2 * p[2][0],
            c0 * p[0][1] + c1 * p[1][1] + c2 * p[2][1],
            c0 + c1 + c2,
        ]
    };
    [blossom(a, a), blossom(a, b), blossom(b, b)]
}

/// The point of a homogeneous control point `(w x, w y, w)`.
#[inline(always)]
fn projected(v: [f64; 3]) -> Point {
    let r = 1.0 / v[2];
    [v[0] * r, v[1] * r]
}

/// The middle weight of homogeneous control points brought to standard form (end weights
/// 1): `w₁ / √(w₀ w₂)`.
#[inline(always)]
fn standard_weight(h: &[[f64; 3]; 3]) -> f64 {
    h[1][2] / (h[0][2] * h[2][2]).sqrt()
}

/// The point at `t` of the Bézier with the first `n` of the control points `w`, by
/// de Casteljau (`N` fixed: unrolled for quadratics and cubics).
#[inline(always)]
fn de_casteljau_point<const N: usize>(mut w: [Point; N], n: usize, t: f64) -> Point {
    for level in 1..n {
        for k in 0..n - level {
            w[k][0] += t * (w[k + 1][0] - w[k][0]);
            w[k][1] += t * (w[k + 1][1] - w[k][1]);
        }
    }
    w[0]
}

/// The control points of the part on `[a, b]` of the Bézier with the first `n` of the control
/// points `p`: the right part at `a`, then the left part of that at `(b − a)/(1 − a)`, both by
/// de Casteljau.
#[inline(always)]
fn bezier_part<const N: usize>(p: [Point; N], n: usize, a: f64, b: f64) -> [Point; N] {
    let mut out = p;
    if a > 0.0 {
        // De Casteljau at a: the last point of each level is the right part's.
        let mut work = p;
        for level in 0..n {
            out[n - 1 - level] = work[n - 1 - level];
            for k in 0..n - 1 - level {
                work[k][0] += a * (work[k + 1][0] - work[k][0]);
                work[k][1] += a * (work[k + 1][1] - work[k][1]);
            }
        }
    }
    let s = if a > 0.0 { (b - a) / (1.0 - a) } else { b };
    if s < 1.0 {
        let mut work = out;
        for (level, o) in out.iter_mut().enumerate().take(n) {
            *o = work[0];
            for k in 0..n - 1 - level {
                work[k][0] += s * (work[k + 1][0] - work[k][0]);
                work[k][1] += s * (work[k + 1][1] - work[k][1]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consecutive_parts_trace_the_curve() {
        // Degrees 4 to 7 cut into 400 consecutive parts (and once with gaps, where the rest is
        // found again): every part, evaluated at its own parameters, lies on the whole curve
        // at the mapped ones (de Casteljau on the whole curve, an independent route).
        for n in 5..=8 {
            let pts: Vec<Point> = (0..n)
                .map(|k| {
                    let k = k as f64;
                    [300.0 * k + 40.0 * (1.7 * k).sin(), 250.0 * (0.9 * k).cos()]
                })
                .collect();
            let seg = Segment::Bezier(pts);
            let curve = Curve::of(&seg);
            for step in [1, 3] {
                let ts: Vec<f64> = (0..=400).map(|k| (k as f64 / 400.0).powf(1.3)).collect();
                let (mut rest, mut part) = (Rest::NONE, Curve::line([0.0; 2], [0.0; 2]));
                let mut worst: f64 = 0.0;
                for k in (0..400).step_by(step) {
                    let (a, b) = (ts[k], ts[k + 1]);
                    let ends = (seg.eval(a), seg.eval(b));
                    curve.next_part_into(&mut rest, (a, b), ends, [10.0, -5.0], &mut part);
                    let part = part.to_segment();
                    for s in [0.25, 0.5, 0.75] {
                        let (p, q) = (part.eval(s), seg.eval(a + (b - a) * s));
                        worst =
                            worst.max((p[0] + 10.0 - q[0]).abs().max((p[1] - 5.0 - q[1]).abs()));
                    }
                }
                // Coordinates up to ~2100 (ulp 4.5e-13): the 400 splits of the rest drift by a
                // few ulps at most (3 measured).
                assert!(worst < 3e-12, "{n} points, every {step}: {worst:e}");
            }
        }
    }

    #[test]
    fn splitting_preserves_the_curve() {
        let cubic = Segment::Bezier(vec![[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 1.0]]);
        let conic = Segment::Conic(
            [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            std::f64::consts::FRAC_1_SQRT_2,
        );
        for seg in [cubic, conic] {
            let (l, r) = seg.split(0.3);
            assert_eq!(l.end(), r.start());
            for k in 0..=10 {
                let s = k as f64 / 10.0;
                let (a, c) = (l.eval(s), r.eval(s));
                if let Segment::Conic(..) = seg {
                    // Normalising to standard form reparameterises: check the points stay on
                    // the unit circle, on the right side of the split.
                    assert!((a[0].hypot(a[1]) - 1.0).abs() < 1e-14 && a[1] <= l.end()[1] + 1e-15);
                    assert!((c[0].hypot(c[1]) - 1.0).abs() < 1e-14 && c[1] >= r.start()[1] - 1e-15);
                } else {
                    let (b, d) = (seg.eval(0.3 * s), seg.eval(0.3 + 0.7 * s));
                    assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
                    assert!((c[0] - d[0]).abs() < 1e-14 && (c[1] - d[1]).abs() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn circle_arc_split_keeps_standard_form() {
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let (l, _) = Segment::Conic([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], w).split(0.5);
        let Segment::Conic(_, wl) = l else { panic!() };
        assert!((wl - (0.5 * (1.0 + w)).sqrt()).abs() < 1e-15);
    }

    /// Parameter intervals of the part tests: whole, from either end, inside, and very short.
    const PARTS: [(f64, f64); 5] = [
        (0.0, 1.0),
        (0.0, 0.3),
        (0.25, 0.6),
        (0.7, 1.0),
        (0.4, 0.400001),
    ];

    /// The Hermite parts of the power form are the de Casteljau parts (`Segment::subsegment`,
    /// an independent route), and the part's middle is the curve's point there.
    #[test]
    fn power_form_parts_are_the_subdivided_curve() {
        let quad = vec![[0.5, 3.0], [7.25, -2.0], [3.0, 9.5]];
        let cubic = vec![[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 1.0]];
        for pts in [quad, cubic] {
            let seg = Segment::Bezier(pts);
            let c = Curve::of(&seg);
            let pf = PowerForm::of(&c).unwrap();
            for (a, b) in PARTS {
                let mut part = Curve::line([0.0; 2], [0.0; 2]);
                pf.part_into(pf.eval_d(a), pf.eval_d(b), b - a, &mut part);
                let want = seg.subsegment(a, b);
                assert_eq!(part.points().len(), want.points().len());
                for (p, q) in part.points().iter().zip(want.points()) {
                    assert!((p[0] - q[0]).abs() < 1e-14 && (p[1] - q[1]).abs() < 1e-14);
                }
                let (m, q) = (pf.part_mid(&part), seg.eval(0.5 * (a + b)));
                assert!((m[0] - q[0]).abs() < 1e-14 && (m[1] - q[1]).abs() < 1e-14);
            }
        }
        let conic = Curve::of(&Segment::Conic([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], 0.5));
        assert!(PowerForm::of(&conic).is_none());
        assert!(PowerForm::of(&Curve::line([0.0; 2], [1.0; 2])).is_none());
    }

    /// A conic's part written in place is `Segment::subsegment`'s, bitwise; a quartic's,
    /// its ends replaced and translated, is the translated subsegment.
    #[test]
    fn parts_in_place_are_the_subsegments() {
        let seg = Segment::Conic([[1.0, 0.0], [1.5, 2.0], [-0.5, 1.0]], 0.4);
        let c = Curve::of(&seg);
        for (a, b) in PARTS {
            let mut part = Curve::line([0.0; 2], [0.0; 2]);
            let Segment::Conic(want, w) = seg.subsegment(a, b) else {
                unreachable!("a conic's part")
            };
            c.part_into((a, b), (want[0], want[2]), [0.0; 2], &mut part);
            assert_eq!(part.weight(), Some(w));
            assert_eq!(part.points(), &want[..]);
        }
        let seg = Segment::Bezier(vec![
            [1.0, 0.0],
            [1.5, 2.0],
            [-0.5, 1.0],
            [3.0, 3.0],
            [2.0, 0.5],
        ]);
        let c = Curve::of(&seg);
        for (a, b) in PARTS {
            let mut part = Curve::line([0.0; 2], [0.0; 2]);
            let ends = ([7.0, 8.0], [9.0, 10.0]);
            c.part_into((a, b), ends, [2.0, 3.0], &mut part);
            let want = seg.subsegment(a, b);
            let want = want.points();
            assert_eq!(part.weight(), None);
            assert_eq!(part.points()[0], [5.0, 5.0]);
            assert_eq!(part.points()[4], [7.0, 7.0]);
            for (p, q) in part.points()[1..4].iter().zip(&want[1..4]) {
                assert!((p[0] + 2.0 - q[0]).abs() < 1e-14 && (p[1] + 3.0 - q[1]).abs() < 1e-14);
            }
        }
    }
}
