//! # polyraster
//!
//! Exact analytic rasterization of curves with polynomial filters (Manson & Schaefer,
//! "Analytic Rasterization of Curves with Polynomial Filters", Eurographics 2013).
//!
//! Filters are compiled at build time by [`filter!`] from `filters.toml` into kernels
//! implementing [`kernel::FilterKernels`]; [`filters`] holds the standard library.

extern crate self as polyraster;

pub use filter_macros::filter;

pub mod accumulate;
pub mod curve;
pub mod cut;
pub mod demo;
pub mod filters;
pub mod interp;
pub mod kernel;
pub mod library;
pub mod output;
pub mod overlap;
pub mod paper;
pub mod render;
pub mod scene;
pub mod svg;
