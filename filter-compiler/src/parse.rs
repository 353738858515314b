//! Parsing of exact rationals and polynomial strings such as `"1/6*(7*x^3 - 12*x^2 + 16/3)"`.
//!
//! Grammar (whitespace is free):
//! ```text
//! expr   := term (('+' | '-') term)*
//! term   := unary (('*' | '/') unary)*         -- '/' only by a constant
//! unary  := ('-' | '+') unary | power
//! power  := atom ('^' integer)?
//! atom   := number | variable | '(' expr ')'
//! number := digits ('.' digits)? (('e' | 'E') ('+'|'-')? digits)?   -- exact decimal
//! ```
//! Juxtaposition (`2x`) is accepted as multiplication.

use crate::poly::{Poly, Q};
use num_bigint::BigInt;
use num_traits::{One, Zero};

/// A parse failure: what went wrong and the byte offset in the input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset of the offending character.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (at character {})", self.message, self.offset + 1)
    }
}

/// Parses a polynomial in the named variables (`vars[k]` becomes variable `k`).
///
/// ```
/// use filter_compiler::{parse::parse_poly, poly::q};
/// let p = parse_poly("1/6*(7*x^3 - 12*x^2 + 16/3)", &["x"]).unwrap();
/// assert_eq!(p.eval(&[q(1, 1)]), q(1, 18));
/// ```
pub fn parse_poly(s: &str, vars: &[&str]) -> Result<Poly, ParseError> {
    let mut p = Parser { s, pos: 0, vars };
    let v = p.expr()?;
    p.skip_ws();
    if p.pos < s.len() {
        return Err(p.err(format!("unexpected '{}'", p.peek_char().unwrap_or(' '))));
    }
    Ok(v)
}

/// Parses an exact rational: an integer, a decimal (`0.25`, `1e-3`) or a fraction (`-37/72`),
/// or any constant expression of those.
///
/// ```
/// use filter_compiler::{parse::parse_rational, poly::q};
/// assert_eq!(parse_rational("1/3").unwrap(), q(1, 3));
/// assert_eq!(parse_rational("-0.125").unwrap(), q(-1, 8));
/// ```
pub fn parse_rational(s: &str) -> Result<Q, ParseError> {
    let p = parse_poly(s, &[])?;
    Ok(p.coeff(&[]))
}

struct Parser<'a> {
    s: &'a str,
    pos: usize,
    vars: &'a [&'a str],
}

impl Parser<'_> {
    fn err(&self, message: String) -> ParseError {
        ParseError {
            offset: self.pos,
            message,
        }
    }

    fn peek_char(&self) -> Option<char> {
        self.s[self.pos..].chars().next()
    }

    fn skip_ws(&mut self) {
        while let Some(c) = self.peek_char() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_ws();
        self.peek_char()
    }

    fn nvars(&self) -> usize {
        self.vars.len()
    }

    fn expr(&mut self) -> Result<Poly, ParseError> {
        let mut acc = self.term()?;
        loop {
            match self.peek() {
                Some('+') => {
                    self.pos += 1;
                    acc = &acc + &self.term()?;
                }
                Some('-') => {
                    self.pos += 1;
                    acc = &acc - &self.term()?;
                }
                _ => return Ok(acc),
            }
        }
    }

    fn term(&mut self) -> Result<Poly, ParseError> {
        let mut acc = self.unary()?;
        loop {
            match self.peek() {
                Some('*') => {
                    self.pos += 1;
                    acc = &acc * &self.unary()?;
                }
                Some('/') => {
                    self.pos += 1;
                    let at = self.pos;
                    let d = self.unary()?;
                    if d.total_degree() > 0 {
                        return Err(ParseError {
                            offset: at,
                            message: "division by a non-constant is not a polynomial".into(),
                        });
                    }
                    let c = d.coeff(&vec![0; self.nvars()]);
                    if c.is_zero() {
                        return Err(ParseError {
                            offset: at,
                            message: "division by zero".into(),
                        });
                    }
                    acc = acc.scale(&(Q::one() / c));
                }
                // Juxtaposition: `2x`, `3(x+1)`.
                Some(c) if c == '(' || c.is_ascii_alphabetic() || c == '_' => {
                    acc = &acc * &self.unary()?;
                }
                _ => return Ok(acc),
            }
        }
    }

    fn unary(&mut self) -> Result<Poly, ParseError> {
        match self.peek() {
            Some('-') => {
                self.pos += 1;
                Ok(-&self.unary()?)
            }
            Some('+') => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Poly, ParseError> {
        let base = self.atom()?;
        if self.peek() == Some('^') {
            self.pos += 1;
            self.skip_ws();
            let start = self.pos;
            while self.peek_char().is_some_and(|c| c.is_ascii_digit()) {
                self.pos += 1;
            }
            let digits = &self.s[start..self.pos];
            let k: u32 = digits.parse().map_err(|_| ParseError {
                offset: start,
                message: "an exponent must be a non-negative integer".into(),
            })?;
            if k > 64 {
                return Err(ParseError {
                    offset: start,
                    message: format!("exponent {k} is too large (at most 64)"),
                });
            }
            return Ok(base.pow(k));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Poly, ParseError> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let v = self.expr()?;
                if self.peek() != Some(')') {
                    return Err(self.err("missing ')'".into()));
                }
                self.pos += 1;
                Ok(v)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => {
                let c = self.number()?;
                Ok(Poly::constant(self.nvars(), c))
            }
            Some(c) if c.is_ascii_alphabetic() || c == '_' => {
                let start = self.pos;
                while self
                    .peek_char()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
                {
                    self.pos += 1;
                }
                let name = &self.s[start..self.pos];
                match self.vars.iter().position(|v| *v == name) {
                    Some(k) => Ok(Poly::var(self.nvars(), k)),
                    None => Err(ParseError {
                        offset: start,
                        message: if self.vars.is_empty() {
                            format!("unknown name '{name}': a constant is expected here")
                        } else {
                            format!(
                                "unknown variable '{name}' (the variables are {})",
                                self.vars.join(", ")
                            )
                        },
                    }),
                }
            }
            Some(c) => Err(self.err(format!("unexpected '{c}'"))),
            None => Err(self.err("unexpected end of expression".into())),
        }
    }

    /// An exact decimal number.
    fn number(&mut self) -> Result<Q, ParseError> {
        let start = self.pos;
        let mut digits = String::new();
        let mut frac_digits = 0i64;
        let mut seen_dot = false;
        while let Some(c) = self.peek_char() {
            if c.is_ascii_digit() {
                digits.push(c);
                if seen_dot {
                    frac_digits += 1;
                }
                self.pos += 1;
            } else if c == '.' && !seen_dot {
                seen_dot = true;
                self.pos += 1;
            } else {
                break;
            }
        }
        if digits.is_empty() {
            return Err(ParseError {
                offset: start,
                message: "a number is expected".into(),
            });
        }
        let mut exp = 0i64;
        if matches!(self.peek_char(), Some('e' | 'E')) {
            let save = self.pos;
            self.pos += 1;
            let sign = match self.peek_char() {
                Some('-') => {
                    self.pos += 1;
                    -1
                }
                Some('+') => {
                    self.pos += 1;
                    1
                }
                _ => 1,
            };
            let es = self.pos;
            while self.peek_char().is_some_and(|c| c.is_ascii_digit()) {
                self.pos += 1;
            }
            if es == self.pos {
                // Not an exponent after all (e.g. a variable named e is not allowed anyway).
                self.pos = save;
            } else {
                let e: i64 = self.s[es..self.pos].parse().map_err(|_| ParseError {
                    offset: es,
                    message: "exponent out of range".into(),
                })?;
                if e.abs() > 400 {
                    return Err(ParseError {
                        offset: es,
                        message: "exponent out of range".into(),
                    });
                }
                exp = sign * e;
            }
        }
        let mantissa: BigInt = digits.parse().expect("digits");
        let scale = exp - frac_digits;
        let ten = BigInt::from(10);
        Ok(if scale >= 0 {
            Q::from_integer(mantissa * num_traits::pow(ten, scale as usize))
        } else {
            Q::new(mantissa, num_traits::pow(ten, (-scale) as usize))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::{q, qi};

    #[test]
    fn parses_the_mitchell_piece() {
        let p = parse_poly("1/6*(7*x^3 - 12*x^2 + 16/3)", &["x"]).unwrap();
        let want = [q(16, 18), qi(0), q(-2, 1), q(7, 6)];
        assert_eq!(p.univariate_coeffs(0).unwrap(), want);
    }

    #[test]
    fn parses_decimals_exponents_and_juxtaposition() {
        let p = parse_poly("0.5x^2 + 2(x - 1) + 1e-2", &["x"]).unwrap();
        assert_eq!(
            p.univariate_coeffs(0).unwrap(),
            [q(-199, 100), qi(2), q(1, 2)]
        );
        let p2 = parse_poly("(1 - x)*(1 - y)", &["x", "y"]).unwrap();
        assert_eq!(p2.eval(&[q(1, 2), q(1, 4)]), q(3, 8));
    }

    #[test]
    fn reports_the_place_of_errors() {
        let e = parse_poly("1 + z", &["x"]).unwrap_err();
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("unknown variable 'z'"), "{e}");
        let e = parse_poly("x / x", &["x"]).unwrap_err();
        assert!(e.message.contains("non-constant"), "{e}");
        let e = parse_poly("(1 + x", &["x"]).unwrap_err();
        assert!(e.message.contains("missing ')'"), "{e}");
        let e = parse_poly("x^-1", &["x"]).unwrap_err();
        assert!(e.message.contains("non-negative integer"), "{e}");
        assert!(
            parse_rational("1/0")
                .unwrap_err()
                .message
                .contains("division by zero")
        );
        assert!(
            parse_rational("x")
                .unwrap_err()
                .message
                .contains("constant is expected")
        );
        assert!(parse_poly("", &["x"]).is_err());
        assert!(parse_poly("2 3", &["x"]).is_err());
    }
}
