//! Prints the size of the code `filter!()` generates for every filter of a filters.toml
//! (default: the workspace's), as formatted source: lines and bytes per filter.
//!
//! `cargo run -p filter-compiler --example generated_size [-- path/to/filters.toml]`

use filter_compiler::codegen::{generate, pretty};
use filter_compiler::spec::Library;
use quote::quote;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "filters.toml".into());
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1)
    });
    let lib = Library::parse(&text).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1)
    });
    let (mut lines, mut bytes) = (0, 0);
    println!("{:<18} {:>7} {:>9}", "filter", "lines", "bytes");
    for name in lib.names() {
        let f = lib.build(name).unwrap_or_else(|e| {
            eprintln!("{path}: {e}");
            std::process::exit(1)
        });
        let src = pretty(&generate(&f, &quote!(::polyraster)).items);
        let l = src.lines().count();
        println!("{:<18} {:>7} {:>9}", name, l, src.len());
        lines += l;
        bytes += src.len();
    }
    println!("{:<18} {:>7} {:>9}", "total", lines, bytes);
}
