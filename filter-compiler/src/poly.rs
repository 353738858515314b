//! Exact multivariate polynomials with rational coefficients.
//!
//! This is the algebra the whole derivation runs on: every filter piece, every antiderivative
//! `F_x = ∫ h dx` (the paper's Eq. 2) and every propagated term is a [`Poly`] whose coefficients
//! are [`Q`] (`BigRational`), so nothing is rounded until code generation prints an `f64`.
//!
//! Variables are numbered `0..nvars`; a term is an exponent vector and a non-zero coefficient.
//!
//! ```
//! use filter_compiler::poly::{Poly, q};
//! let x = Poly::var(2, 0);
//! let y = Poly::var(2, 1);
//! // (x + y)^2 = x^2 + 2xy + y^2
//! let p = (&x + &y).pow(2);
//! assert_eq!(p.eval(&[q(1, 2), q(1, 3)]), q(25, 36));
//! // ∫_0^1 (x + y)^2 dx = 1/3 + y + y^2
//! let f = p.integrate_between(0, &Poly::zero(2), &Poly::one(2));
//! assert_eq!(f.eval(&[q(0, 1), q(1, 1)]), q(7, 3));
//! ```

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::collections::BTreeMap;
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// Exact rational number.
pub type Q = BigRational;

/// `n/d` as a [`Q`].
pub fn q(n: i64, d: i64) -> Q {
    Q::new(BigInt::from(n), BigInt::from(d))
}

/// An integer as a [`Q`].
pub fn qi(n: i64) -> Q {
    Q::from_integer(BigInt::from(n))
}

/// The nearest `f64` to an exact rational (correctly rounded up to the last bit or so: numerator
/// and denominator are scaled to 64 significant bits before the one division).
pub fn to_f64(v: &Q) -> f64 {
    if v.is_zero() {
        return 0.0;
    }
    if let (Some(n), Some(d)) = (v.numer().to_f64(), v.denom().to_f64())
        && n.is_finite()
        && d.is_finite()
        && n.abs() < 2f64.powi(53)
        && d < 2f64.powi(53)
    {
        return n / d;
    }
    // Scale so that the quotient has ~64 significant bits, then divide in integers.
    let nb = v.numer().bits() as i64;
    let db = v.denom().bits() as i64;
    let shift = 64 - (nb - db);
    let (n, d) = if shift >= 0 {
        (v.numer().abs() << shift as usize, v.denom().clone())
    } else {
        (v.numer().abs(), v.denom().clone() << (-shift) as usize)
    };
    let quot = (n / d).to_f64().unwrap_or(f64::INFINITY);
    let r = quot * 2f64.powi(-shift as i32);
    if v.is_negative() { -r } else { r }
}

/// The exact rational value of a finite `f64`.
pub fn from_f64(v: f64) -> Option<Q> {
    Q::from_float(v)
}

/// A multivariate polynomial with exact rational coefficients in `nvars` variables.
#[derive(Clone, PartialEq, Eq, Debug, Hash)]
pub struct Poly {
    nvars: usize,
    /// Exponent vector → coefficient; never holds a zero coefficient.
    terms: BTreeMap<Vec<u32>, Q>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero(nvars: usize) -> Self {
        Poly {
            nvars,
            terms: BTreeMap::new(),
        }
    }

    /// The constant `1`.
    pub fn one(nvars: usize) -> Self {
        Self::constant(nvars, Q::one())
    }

    /// A constant polynomial.
    pub fn constant(nvars: usize, c: Q) -> Self {
        let mut p = Self::zero(nvars);
        p.add_term(vec![0; nvars], c);
        p
    }

    /// The variable number `i`.
    pub fn var(nvars: usize, i: usize) -> Self {
        assert!(i < nvars, "variable {i} out of range for {nvars} variables");
        let mut e = vec![0; nvars];
        e[i] = 1;
        Self::monomial(e, Q::one())
    }

    /// `c · Π vars^exps`.
    pub fn monomial(exps: Vec<u32>, c: Q) -> Self {
        let mut p = Self::zero(exps.len());
        p.add_term(exps, c);
        p
    }

    /// A univariate polynomial in variable `i` from coefficients of `v^0, v^1, …`.
    pub fn from_coeffs(nvars: usize, i: usize, coeffs: &[Q]) -> Self {
        let mut p = Self::zero(nvars);
        for (k, c) in coeffs.iter().enumerate() {
            let mut e = vec![0; nvars];
            e[i] = k as u32;
            p.add_term(e, c.clone());
        }
        p
    }

    /// Number of variables.
    pub fn nvars(&self) -> usize {
        self.nvars
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms, in increasing lexicographic order of exponents.
    pub fn terms(&self) -> impl Iterator<Item = (&[u32], &Q)> {
        self.terms.iter().map(|(e, c)| (e.as_slice(), c))
    }

    /// Number of non-zero terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms (same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The coefficient of a monomial.
    pub fn coeff(&self, exps: &[u32]) -> Q {
        self.terms.get(exps).cloned().unwrap_or_else(Q::zero)
    }

    /// Adds `c · monomial` in place.
    pub fn add_term(&mut self, exps: Vec<u32>, c: Q) {
        assert_eq!(exps.len(), self.nvars, "exponent vector length");
        if c.is_zero() {
            return;
        }
        match self.terms.entry(exps) {
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::btree_map::Entry::Occupied(mut o) => {
                *o.get_mut() += c;
                if o.get().is_zero() {
                    o.remove();
                }
            }
        }
    }

    /// Degree in variable `i` (0 for the zero polynomial).
    pub fn degree_in(&self, i: usize) -> u32 {
        self.terms.keys().map(|e| e[i]).max().unwrap_or(0)
    }

    /// Total degree (0 for the zero polynomial).
    pub fn total_degree(&self) -> u32 {
        self.terms
            .keys()
            .map(|e| e.iter().sum::<u32>())
            .max()
            .unwrap_or(0)
    }

    /// Multiplies every coefficient by `c`.
    pub fn scale(&self, c: &Q) -> Self {
        if c.is_zero() {
            return Self::zero(self.nvars);
        }
        Poly {
            nvars: self.nvars,
            terms: self.terms.iter().map(|(e, v)| (e.clone(), v * c)).collect(),
        }
    }

    /// `self^k` by repeated squaring.
    pub fn pow(&self, mut k: u32) -> Self {
        let mut base = self.clone();
        let mut acc = Self::one(self.nvars);
        while k > 0 {
            if k & 1 == 1 {
                acc = &acc * &base;
            }
            k >>= 1;
            if k > 0 {
                base = &base * &base;
            }
        }
        acc
    }

    /// `∂/∂v_i`.
    pub fn diff(&self, i: usize) -> Self {
        let mut out = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            if e[i] > 0 {
                let mut e2 = e.clone();
                e2[i] -= 1;
                out.add_term(e2, c * qi(e[i] as i64));
            }
        }
        out
    }

    /// The antiderivative in `v_i` that vanishes at `v_i = 0`.
    pub fn integrate(&self, i: usize) -> Self {
        let mut out = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            let mut e2 = e.clone();
            e2[i] += 1;
            let k = qi(e2[i] as i64);
            out.add_term(e2, c / k);
        }
        out
    }

    /// `∫_{lo}^{hi} self dv_i`, where the limits may be polynomials in the other variables.
    pub fn integrate_between(&self, i: usize, lo: &Poly, hi: &Poly) -> Self {
        let anti = self.integrate(i);
        &anti.substitute(i, hi) - &anti.substitute(i, lo)
    }

    /// Replaces variable `i` by the polynomial `by` (composition).
    pub fn substitute(&self, i: usize, by: &Poly) -> Self {
        assert_eq!(
            by.nvars, self.nvars,
            "substitution needs the same variables"
        );
        // Group terms by the power of v_i, then Horner in `by`.
        let deg = self.degree_in(i);
        let mut by_power: Vec<Poly> = vec![Self::zero(self.nvars); deg as usize + 1];
        for (e, c) in &self.terms {
            let mut e2 = e.clone();
            e2[i] = 0;
            by_power[e[i] as usize].add_term(e2, c.clone());
        }
        let mut acc = Self::zero(self.nvars);
        for p in by_power.iter().rev() {
            acc = &(&acc * by) + p;
        }
        acc
    }

    /// Composition into another set of variables: variable `k` of `self` becomes `map[k]`
    /// (all of which share one variable count, the result's).
    pub fn compose(&self, map: &[Poly]) -> Self {
        assert_eq!(map.len(), self.nvars, "one polynomial per variable");
        let nv = map.first().map_or(0, |p| p.nvars);
        let mut powers: Vec<Vec<Poly>> =
            map.iter().map(|m| vec![Self::one(nv), m.clone()]).collect();
        let mut out = Self::zero(nv);
        for (e, c) in &self.terms {
            let mut t = Self::constant(nv, c.clone());
            for (k, &ek) in e.iter().enumerate() {
                while powers[k].len() <= ek as usize {
                    let next = &powers[k][powers[k].len() - 1] * &map[k];
                    powers[k].push(next);
                }
                t = &t * &powers[k][ek as usize];
            }
            out = &out + &t;
        }
        out
    }

    /// Exact evaluation at a rational point.
    pub fn eval(&self, at: &[Q]) -> Q {
        assert_eq!(at.len(), self.nvars, "one value per variable");
        let mut sum = Q::zero();
        for (e, c) in &self.terms {
            let mut t = c.clone();
            for (k, &ek) in e.iter().enumerate() {
                if ek > 0 {
                    t *= num_traits::pow(at[k].clone(), ek as usize);
                }
            }
            sum += t;
        }
        sum
    }

    /// Evaluation in `f64` (coefficients rounded first; for diagnostics and fitting, never for
    /// the kernels, which are generated).
    pub fn eval_f64(&self, at: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|(e, c)| {
                e.iter()
                    .zip(at)
                    .fold(to_f64(c), |t, (&ek, &a)| t * a.powi(ek as i32))
            })
            .sum()
    }

    /// The polynomial with variable `i` replaced by the constant `v`.
    pub fn eval_var(&self, i: usize, v: &Q) -> Self {
        self.substitute(i, &Self::constant(self.nvars, v.clone()))
    }

    /// Univariate coefficients in variable `i` (`v^0, v^1, …`) when the polynomial depends on
    /// `v_i` only; `None` otherwise.
    pub fn univariate_coeffs(&self, i: usize) -> Option<Vec<Q>> {
        let mut out = vec![Q::zero(); self.degree_in(i) as usize + 1];
        for (e, c) in &self.terms {
            if e.iter().enumerate().any(|(k, &ek)| k != i && ek != 0) {
                return None;
            }
            out[e[i] as usize] = c.clone();
        }
        Some(out)
    }

    /// Formats with the given variable names, e.g. `1/6*x^3 - 2*x*y + 1`.
    pub fn display<'a>(&'a self, names: &'a [&'a str]) -> impl fmt::Display + 'a {
        Displayed { p: self, names }
    }
}

struct Displayed<'a> {
    p: &'a Poly,
    names: &'a [&'a str],
}

impl fmt::Display for Displayed<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.p.is_zero() {
            return write!(f, "0");
        }
        // Highest total degree first reads best.
        let mut terms: Vec<_> = self.p.terms.iter().collect();
        terms.sort_by(|a, b| {
            let da: u32 = a.0.iter().sum();
            let db: u32 = b.0.iter().sum();
            db.cmp(&da).then_with(|| b.0.cmp(a.0))
        });
        for (k, (e, c)) in terms.into_iter().enumerate() {
            let neg = c.is_negative();
            let a = c.abs();
            match (k, neg) {
                (0, true) => write!(f, "-")?,
                (0, false) => {}
                (_, true) => write!(f, " - ")?,
                (_, false) => write!(f, " + ")?,
            }
            let vars: Vec<String> = e
                .iter()
                .enumerate()
                .filter(|(_, ek)| **ek > 0)
                .map(|(i, &ek)| {
                    let n = self.names.get(i).copied().unwrap_or("v");
                    if ek == 1 {
                        n.to_string()
                    } else {
                        format!("{n}^{ek}")
                    }
                })
                .collect();
            if vars.is_empty() {
                write!(f, "{a}")?;
            } else if a.is_one() {
                write!(f, "{}", vars.join("*"))?;
            } else {
                write!(f, "{a}*{}", vars.join("*"))?;
            }
        }
        Ok(())
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        assert_eq!(
            self.nvars, rhs.nvars,
            "adding polynomials in different variables"
        );
        let mut out = self.clone();
        for (e, c) in &rhs.terms {
            out.add_term(e.clone(), c.clone());
        }
        out
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, rhs: &Poly) -> Poly {
        self + &(-rhs)
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        Poly {
            nvars: self.nvars,
            terms: self.terms.iter().map(|(e, c)| (e.clone(), -c)).collect(),
        }
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, rhs: &Poly) -> Poly {
        assert_eq!(
            self.nvars, rhs.nvars,
            "multiplying polynomials in different variables"
        );
        let mut out = Poly::zero(self.nvars);
        for (ea, ca) in &self.terms {
            for (eb, cb) in &rhs.terms {
                let e: Vec<u32> = ea.iter().zip(eb).map(|(a, b)| a + b).collect();
                out.add_term(e, ca * cb);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x() -> Poly {
        Poly::var(2, 0)
    }
    fn y() -> Poly {
        Poly::var(2, 1)
    }

    #[test]
    fn ring_operations_are_exact() {
        let p = &(&x() + &y()) * &(&x() - &y());
        let want = &x().pow(2) - &y().pow(2);
        assert_eq!(p, want);
        assert!((&p - &want).is_zero());
        assert_eq!(p.total_degree(), 2);
        assert_eq!((&x() + &Poly::one(2)).pow(5).coeff(&[2, 0]), qi(10));
    }

    #[test]
    fn calculus_matches_closed_forms() {
        // d/dx x^3 y^2 = 3 x^2 y^2; ∫ x^3 dx = x^4/4.
        let m = Poly::monomial(vec![3, 2], qi(1));
        assert_eq!(m.diff(0), Poly::monomial(vec![2, 2], qi(3)));
        assert_eq!(m.integrate(0), Poly::monomial(vec![4, 2], q(1, 4)));
        // ∫_0^1 ∫_0^1 x^2 y dx dy = 1/6.
        let inner =
            Poly::monomial(vec![2, 1], qi(1)).integrate_between(0, &Poly::zero(2), &Poly::one(2));
        let outer = inner.integrate_between(1, &Poly::zero(2), &Poly::one(2));
        assert_eq!(outer.eval(&[qi(0), qi(0)]), q(1, 6));
        // Integrating to a variable limit: ∫_0^y x dx = y^2/2.
        let tri = x().integrate_between(0, &Poly::zero(2), &y());
        assert_eq!(tri, Poly::monomial(vec![0, 2], q(1, 2)));
    }

    #[test]
    fn substitution_and_composition() {
        // (x + 1)^2 with x := 2y - 1 is 4y^2.
        let p = (&x() + &Poly::one(2)).pow(2);
        let s = p.substitute(0, &(&y().scale(&qi(2)) - &Poly::one(2)));
        assert_eq!(s, Poly::monomial(vec![0, 2], qi(4)));
        // compose into one variable t: x = t, y = t^2 → x*y = t^3.
        let t = Poly::var(1, 0);
        let c = (&x() * &y()).compose(&[t.clone(), t.pow(2)]);
        assert_eq!(c, Poly::monomial(vec![3], qi(1)));
    }

    #[test]
    fn rational_to_f64_rounds_correctly() {
        assert_eq!(to_f64(&q(1, 3)), 1.0 / 3.0);
        assert_eq!(to_f64(&q(-37, 72)), -37.0 / 72.0);
        let big = Q::new(
            BigInt::from(10).pow(400) + 1u32,
            BigInt::from(3) * BigInt::from(10).pow(400),
        );
        assert_eq!(to_f64(&big), 1.0 / 3.0);
        assert_eq!(to_f64(&from_f64(0.1).unwrap()), 0.1);
    }

    #[test]
    fn display_reads_like_maths() {
        let p = &(&x().pow(3).scale(&q(7, 6)) - &(&x() * &y()).scale(&qi(2))) + &Poly::one(2);
        assert_eq!(p.display(&["x", "y"]).to_string(), "7/6*x^3 - 2*x*y + 1");
    }
}
