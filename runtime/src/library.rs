//! The standard filter library's exact definitions, for listing and inspection.
//!
//! The compiled kernels come from [`crate::filters`]; this module re-reads the same
//! `filters.toml` (embedded at build time) through the filter compiler to reach the exact
//! rational pieces behind them.

use crate::kernel::FilterInfo;
use filter_compiler::filter::Filter;
use filter_compiler::spec::Library;
use serde_json::{Value, json};

/// The workspace `filters.toml`, as compiled into [`crate::filters`].
pub const FILTERS_TOML: &str = include_str!("../../filters.toml");

/// The exact definition of a standard filter.
pub fn standard_filter(name: &str) -> Result<Filter, String> {
    let lib = Library::parse(FILTERS_TOML).map_err(|e| format!("filters.toml: {e}"))?;
    lib.build(name).map_err(|e| e.to_string())
}

/// A compiled filter's facts as JSON.
pub fn info_json(i: &FilterInfo) -> Value {
    json!({
        "name": i.name,
        "description": i.description,
        "kind": i.kind.name(),
        "radius": i.radius,
        "offset": i.offset,
        "degree": i.degree,
        "total_degree": i.total_degree,
        "pieces": i.pieces.len(),
        "max_curve_degree": i.max_curve_degree,
        "fit_error": i.fit_error,
        "fit_target": i.fit_target,
    })
}
