//! Filters defined at run time: a filters.toml file compiled by the same filter compiler and
//! evaluated from its [`Plan`]s without code generation.
//!
//! The evaluation mirrors the generated kernels step for step (same moments, same
//! Gauss–Legendre rules, same two linear stages, same conic subdivision), only with the tables
//! in memory instead of folded into straight-line code.

use crate::kernel::{FilterInfo, FilterKernels, FilterKind, PieceRows};
use filter_compiler::derive::{Plan, Stage, Variant, plan};
use filter_compiler::filter::{Filter, Structure};
use filter_compiler::poly::to_f64;
use filter_compiler::quadrature::{
    CONIC_Q_MAX, bernstein, bezier_nodes, conic_nodes, gauss_legendre,
};

/// A rule: per node, the basis values and the weighted derivative basis.
struct Rule {
    basis: Vec<Vec<f64>>,
    dbasis: Vec<Vec<f64>>,
    weights: Vec<f64>,
}

/// Largest power of x or y in a moment: filter degree ≤ `MAX_FILTER_DEGREE_LIMIT`, plus two
/// from `F1 = ∫ u h du`.
const MAX_POWER: usize = filter_compiler::spec::MAX_FILTER_DEGREE_LIMIT as usize + 2;

struct Tables {
    moments: Vec<(u32, u32)>,
    amax: u32,
    bmax: u32,
    stage1: Vec<Vec<(usize, f64)>>,
    stage2: Vec<Vec<(usize, f64)>>,
    prop_polys: Vec<Vec<f64>>,
    prop_stage2: Vec<Vec<(usize, f64)>>,
    /// Index `n − 1` for degree `n`.
    bezier: Vec<Rule>,
    conic: Rule,
}

fn stage(s: &Stage) -> Vec<Vec<(usize, f64)>> {
    s.iter()
        .map(|c| c.iter().map(|(k, w)| (*k, to_f64(w))).collect())
        .collect()
}

impl Tables {
    fn new(p: &Plan, max_degree: usize) -> Tables {
        let m = &p.in_cell.moments;
        let bezier = (1..=max_degree)
            .map(|n| {
                let (t, w) = gauss_legendre(bezier_nodes(n, m));
                Rule {
                    basis: t.iter().map(|&t| bernstein(n, t)).collect(),
                    dbasis: t
                        .iter()
                        .zip(&w)
                        .map(|(&t, &w)| {
                            bernstein(n - 1, t)
                                .iter()
                                .map(|b| b * w * n as f64)
                                .collect()
                        })
                        .collect(),
                    weights: w,
                }
            })
            .collect();
        let (t, w) = gauss_legendre(conic_nodes(m));
        let conic = Rule {
            basis: t.iter().map(|&t| bernstein(2, t)).collect(),
            dbasis: t
                .iter()
                .map(|&t| vec![-2.0 * (1.0 - t), 2.0 * (1.0 - 2.0 * t), 2.0 * t])
                .collect(),
            weights: w,
        };
        assert!(
            m.iter()
                .all(|&(a, b)| a as usize <= MAX_POWER && b as usize <= MAX_POWER),
            "moment powers are bounded by the filter degree limit"
        );
        Tables {
            moments: m.clone(),
            amax: m.iter().map(|x| x.0).max().unwrap_or(0),
            bmax: m.iter().map(|x| x.1).max().unwrap_or(0),
            stage1: stage(&p.in_cell.stage1),
            stage2: stage(&p.in_cell.stage2),
            prop_polys: p
                .propagated
                .polys
                .iter()
                .map(|q| {
                    q.univariate_coeffs(0)
                        .expect("univariate")
                        .iter()
                        .map(to_f64)
                        .collect()
                })
                .collect(),
            prop_stage2: stage(&p.propagated.stage2),
            bezier,
            conic,
        }
    }

    /// Adds one quadrature node's terms to the moments (no allocation: powers on the stack).
    fn accumulate(&self, x: f64, y: f64, dy: f64, m: &mut [f64]) {
        let mut xp = [1.0; MAX_POWER + 1];
        for a in 1..=self.amax as usize {
            xp[a] = xp[a - 1] * x;
        }
        let mut yp = [dy; MAX_POWER + 1];
        for b in 1..=self.bmax as usize {
            yp[b] = yp[b - 1] * y;
        }
        for (k, &(a, b)) in self.moments.iter().enumerate() {
            m[k] += xp[a as usize] * yp[b as usize];
        }
    }

    fn bezier_moments(&self, p: &[[f64; 2]]) -> Vec<f64> {
        let n = p.len() - 1;
        let rule = self
            .bezier
            .get(n.wrapping_sub(1))
            .unwrap_or_else(|| panic!("Bézier degree {n} is not supported by this filter"));
        let dp: Vec<f64> = (0..n).map(|i| p[i + 1][1] - p[i][1]).collect();
        let mut m = vec![0.0; self.moments.len()];
        for (b, d) in rule.basis.iter().zip(&rule.dbasis) {
            let x: f64 = b.iter().zip(p).map(|(b, q)| b * q[0]).sum();
            let y: f64 = b.iter().zip(p).map(|(b, q)| b * q[1]).sum();
            let dy: f64 = d.iter().zip(&dp).map(|(d, q)| d * q).sum();
            self.accumulate(x, y, dy, &mut m);
        }
        m
    }

    fn conic_into(&self, p: &[[f64; 2]; 3], w: f64, m: &mut [f64], depth: u32) {
        if (w - 1.0).abs() > CONIC_Q_MAX * (w + 1.0) && depth < 64 {
            let s = 1.0 / (1.0 + w);
            let l1 = [(p[0][0] + w * p[1][0]) * s, (p[0][1] + w * p[1][1]) * s];
            let r1 = [(w * p[1][0] + p[2][0]) * s, (w * p[1][1] + p[2][1]) * s];
            let mid = [0.5 * (l1[0] + r1[0]), 0.5 * (l1[1] + r1[1])];
            let w2 = (0.5 * (1.0 + w)).sqrt();
            self.conic_into(&[p[0], l1, mid], w2, m, depth + 1);
            self.conic_into(&[mid, r1, p[2]], w2, m, depth + 1);
            return;
        }
        let r = &self.conic;
        for ((b, db), wk) in r.basis.iter().zip(&r.dbasis).zip(&r.weights) {
            let (b1, db1) = (w * b[1], w * db[1]);
            let den = b[0] + b1 + b[2];
            let dden = db[0] + db1 + db[2];
            let nx = b[0] * p[0][0] + b1 * p[1][0] + b[2] * p[2][0];
            let ny = b[0] * p[0][1] + b1 * p[1][1] + b[2] * p[2][1];
            let dny = db[0] * p[0][1] + db1 * p[1][1] + db[2] * p[2][1];
            let inv = 1.0 / den;
            let (x, y) = (nx * inv, ny * inv);
            let dy = wk * (dny - y * dden) * inv;
            self.accumulate(x, y, dy, m);
        }
    }

    fn combine(&self, m: &[f64]) -> Vec<f64> {
        let s1: Vec<f64> = self
            .stage1
            .iter()
            .map(|c| c.iter().map(|(k, w)| w * m[*k]).sum())
            .collect();
        self.stage2
            .iter()
            .map(|c| c.iter().map(|(k, w)| w * s1[*k]).sum())
            .collect()
    }

    fn propagate(&self, y0: f64, y1: f64) -> Vec<f64> {
        let horner = |c: &[f64], y: f64| c.iter().rev().fold(0.0, |acc, v| acc * y + v);
        let d: Vec<f64> = self
            .prop_polys
            .iter()
            .map(|c| horner(c, y1) - horner(c, y0))
            .collect();
        self.prop_stage2
            .iter()
            .map(|c| c.iter().map(|(k, w)| w * d[*k]).sum())
            .collect()
    }
}

/// A filter evaluated from its plans.
pub struct Interpreted {
    info: &'static FilterInfo,
    solid: Tables,
    linear: Tables,
    quadratic: Tables,
}

impl Interpreted {
    /// Prepares a filter built by the filter compiler. The [`FilterInfo`] is leaked: run-time
    /// filters live for the program.
    pub fn new(f: &Filter) -> Interpreted {
        let pieces: Vec<(i32, i32)> = f.pieces.iter().map(|p| (p.i as i32, p.j as i32)).collect();
        let info = FilterInfo {
            name: Box::leak(f.name.clone().into_boxed_str()),
            description: Box::leak(f.description.clone().into_boxed_str()),
            kind: match f.structure {
                Structure::Separable { .. } => FilterKind::Separable,
                Structure::Radial => FilterKind::Radial,
                Structure::General => FilterKind::General,
            },
            offset: to_f64(&f.alignment.offset()),
            radius: to_f64(&f.radius()),
            rows: PieceRows::of(&pieces),
            pieces: Box::leak(pieces.into_boxed_slice()),
            degree: f.degree(),
            total_degree: f.total_degree(),
            max_curve_degree: f.max_curve_degree,
            fit_error: f.fit.as_ref().map(|r| r.max_error),
            fit_target: f
                .fit
                .as_ref()
                .map(|r| &*Box::leak(r.target.clone().into_boxed_str())),
        };
        Interpreted {
            info: Box::leak(Box::new(info)),
            solid: Tables::new(&plan(f, Variant::Solid), f.max_curve_degree),
            linear: Tables::new(&plan(f, Variant::Linear), f.max_curve_degree),
            quadratic: Tables::new(&plan(f, Variant::Quadratic), f.max_curve_degree),
        }
    }
}

fn write1(src: Vec<f64>, out: &mut [f64]) {
    out.copy_from_slice(&src);
}

fn write_parts<const N: usize>(src: Vec<f64>, out: &mut [[f64; N]]) {
    for (o, c) in out.iter_mut().zip(src.chunks(N)) {
        o.copy_from_slice(c);
    }
}

impl Tables {
    fn conic(&self, pts: &[[f64; 2]; 3], w: f64) -> Vec<f64> {
        let mut m = vec![0.0; self.moments.len()];
        self.conic_into(pts, w, &mut m, 0);
        self.combine(&m)
    }
}

impl FilterKernels for Interpreted {
    fn info(&self) -> &'static FilterInfo {
        self.info
    }
    fn bezier_solid(&self, pts: &[[f64; 2]], out: &mut [f64]) {
        let t = &self.solid;
        write1(t.combine(&t.bezier_moments(pts)), out);
    }
    fn bezier_linear(&self, pts: &[[f64; 2]], out: &mut [[f64; 3]]) {
        let t = &self.linear;
        write_parts(t.combine(&t.bezier_moments(pts)), out);
    }
    fn bezier_quadratic(&self, pts: &[[f64; 2]], out: &mut [[f64; 6]]) {
        let t = &self.quadratic;
        write_parts(t.combine(&t.bezier_moments(pts)), out);
    }
    fn conic_solid(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [f64]) {
        write1(self.solid.conic(pts, w), out);
    }
    fn conic_linear(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 3]]) {
        write_parts(self.linear.conic(pts, w), out);
    }
    fn conic_quadratic(&self, pts: &[[f64; 2]; 3], w: f64, out: &mut [[f64; 6]]) {
        write_parts(self.quadratic.conic(pts, w), out);
    }
    fn propagate_solid(&self, y0: f64, y1: f64, out: &mut [f64]) {
        write1(self.solid.propagate(y0, y1), out);
    }
    fn propagate_linear(&self, y0: f64, y1: f64, out: &mut [[f64; 3]]) {
        write_parts(self.linear.propagate(y0, y1), out);
    }
    fn propagate_quadratic(&self, y0: f64, y1: f64, out: &mut [[f64; 6]]) {
        write_parts(self.quadratic.propagate(y0, y1), out);
    }
}
