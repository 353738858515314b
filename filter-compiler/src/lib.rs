//! # filter-compiler
//!
//! The build-time half of polyraster: an exact (rational) polynomial engine that derives, for
//! every piece of a piecewise polynomial filter, the closed-form contributions that analytic
//! rasterization needs (Manson & Schaefer, "Analytic Rasterization of Curves with Polynomial
//! Filters", Eurographics 2013), and emits specialised Rust kernels for them.
//!
//! The data flow follows the module list:
//! [`poly`] (exact algebra) → [`parse`] (polynomial strings) → [`family`] / [`fit`] (filter
//! definitions) → [`filter`] (the piecewise model, Eq. 3) → [`spec`] (filters.toml) →
//! [`derive`](mod@derive) (Eqs. 2, 4, 5: antiderivatives, in-cell and propagated terms, gradients) →
//! [`quadrature`] (exact Gauss–Legendre rules) and [`midpoint`] (closed forms for lines and
//! propagation) → [`codegen`] (Rust source) → [`inspect`].
//!
//! See [`derive`](mod@derive) for how a kernel is organised and why.

pub mod codegen;
pub mod derive;
pub mod family;
pub mod filter;
pub mod fit;
pub mod inspect;
pub mod midpoint;
pub mod parse;
pub mod poly;
pub mod quadrature;
pub mod spec;
