//! Closed-form filter families, as exact 1-D pieces in the filter-centred coordinate.

use crate::filter::Pieces1d;
use crate::poly::{Poly, Q, q, qi};
use num_integer::binomial;
use num_traits::{One, Zero};

/// The Mitchell–Netravali cubic (Mitchell & Netravali 1988, "Reconstruction filters in
/// computer graphics", Eq. 8):
///
/// ```text
///        ⎧ (12 − 9B − 6C)|x|³ + (−18 + 12B + 6C)|x|² + (6 − 2B)              |x| < 1
/// k(x) = ⎨ (−B − 6C)|x|³ + (6B + 30C)|x|² + (−12B − 48C)|x| + (8B + 24C)     1 ≤ |x| < 2
///        ⎩ 0                                                                 otherwise
/// ```
/// all over 6. `B = C = 1/3` is Mitchell's recommendation, `B = 0, C = 1/2` Catmull–Rom,
/// `B = 1, C = 0` the cubic B-spline.
pub fn mitchell_netravali(b: &Q, c: &Q) -> Pieces1d {
    let sixth = q(1, 6);
    let inner = [
        (qi(6) - qi(2) * b) * &sixth,
        Q::zero(),
        (qi(-18) + qi(12) * b + qi(6) * c) * &sixth,
        (qi(12) - qi(9) * b - qi(6) * c) * &sixth,
    ];
    let outer = [
        (qi(8) * b + qi(24) * c) * &sixth,
        (qi(-12) * b - qi(48) * c) * &sixth,
        (qi(6) * b + qi(30) * c) * &sixth,
        (-b - qi(6) * c) * &sixth,
    ];
    symmetric(&[
        (qi(0), qi(1), inner.to_vec()),
        (qi(1), qi(2), outer.to_vec()),
    ])
}

/// The centred cardinal B-spline of degree `n` (the `n+1`-fold convolution of the unit box),
/// `B_n(x) = 1/n! Σ_{k=0}^{n+1} (−1)^k C(n+1, k) (x + (n+1)/2 − k)_+^n`, supported on
/// `[−(n+1)/2, (n+1)/2]`. Degree 0 is the box, 1 the tent, 2 the quadratic B-spline.
pub fn bspline(n: u32) -> Pieces1d {
    let half = q(n as i64 + 1, 2);
    let x = Poly::var(1, 0);
    let mut fact = Q::one();
    for k in 1..=n {
        fact *= qi(k as i64);
    }
    let mut out = Vec::new();
    // On the cell [lo, lo+1], the terms with knot (k − half) ≤ lo are active.
    for cell in 0..=n as i64 {
        let lo = qi(cell) - &half;
        let mut poly = Poly::zero(1);
        for k in 0..=cell {
            let c = binomial(n as i64 + 1, k) * if k % 2 == 0 { 1 } else { -1 };
            let shifted = &x + &Poly::constant(1, &half - qi(k));
            poly = &poly + &shifted.pow(n).scale(&(qi(c) / &fact));
        }
        out.push((lo.clone(), lo + Q::one(), poly));
    }
    out
}

/// Mirrors pieces given on `x ≥ 0` (as coefficients in `|x|`) to the whole line.
fn symmetric(right: &[(Q, Q, Vec<Q>)]) -> Pieces1d {
    let mut out = Vec::new();
    for (from, to, c) in right.iter().rev() {
        // k(x) = p(−x) on [−to, −from].
        let mirrored: Vec<Q> = c
            .iter()
            .enumerate()
            .map(|(k, v)| if k % 2 == 1 { -v.clone() } else { v.clone() })
            .collect();
        out.push((
            -to.clone(),
            -from.clone(),
            Poly::from_coeffs(1, 0, &mirrored),
        ));
    }
    for (from, to, c) in right {
        out.push((from.clone(), to.clone(), Poly::from_coeffs(1, 0, c)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse_poly;

    fn piece_integral(p: &(Q, Q, Poly)) -> Q {
        p.2.integrate_between(
            0,
            &Poly::constant(1, p.0.clone()),
            &Poly::constant(1, p.1.clone()),
        )
        .coeff(&[0])
    }

    #[test]
    fn mitchell_piece_integrals_are_37_72_and_minus_1_72() {
        let pieces = mitchell_netravali(&q(1, 3), &q(1, 3));
        assert_eq!(pieces.len(), 4);
        assert_eq!(piece_integral(&pieces[2]), q(37, 72));
        assert_eq!(piece_integral(&pieces[3]), q(-1, 72));
        assert_eq!(piece_integral(&pieces[0]), q(-1, 72));
        let total: Q = pieces.iter().map(piece_integral).sum();
        assert_eq!(total, qi(1));
        // The |x| < 1 piece is the string in the issue.
        assert_eq!(
            pieces[2].2,
            parse_poly("1/6*(7*x^3 - 12*x^2 + 16/3)", &["x"]).unwrap()
        );
    }

    #[test]
    fn mitchell_b1_c0_is_the_cubic_bspline() {
        let m = mitchell_netravali(&qi(1), &qi(0));
        let b = bspline(3);
        assert_eq!(m, b);
    }

    #[test]
    fn bsplines_match_closed_forms() {
        assert_eq!(bspline(0), vec![(q(-1, 2), q(1, 2), Poly::one(1))]);
        let tent = bspline(1);
        assert_eq!(tent[0].2, parse_poly("1 + x", &["x"]).unwrap());
        assert_eq!(tent[1].2, parse_poly("1 - x", &["x"]).unwrap());
        let quad = bspline(2);
        assert_eq!(quad[1].2, parse_poly("3/4 - x^2", &["x"]).unwrap());
        assert_eq!(quad[2].2, parse_poly("1/2*(3/2 - x)^2", &["x"]).unwrap());
        for n in 0..6 {
            let total: Q = bspline(n).iter().map(piece_integral).sum();
            assert_eq!(total, qi(1), "degree {n}");
        }
    }
}
