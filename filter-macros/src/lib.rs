//! `filter!()`: compiled analytic-rasterization kernels for a filter, generated at build time by
//! [`filter_compiler`].
//!
//! ```ignore
//! // From the workspace filters.toml (found by searching upward from the calling crate's
//! // manifest directory; the standard library built into this crate otherwise):
//! static MITCHELL: &dyn polyraster::kernel::FilterKernels = &polyraster::filter!(mitchell);
//! // A name that is not an identifier:
//! let b = polyraster::filter!("box");
//! // From another TOML file (relative to the calling crate's manifest directory):
//! let f = polyraster::filter!(my_filter from "filters/mine.toml");
//! // Inline, in the filters.toml schema:
//! let tent = polyraster::filter!(my_tent {
//!     description = "tent written out by hand",
//!     separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" },
//!                              { from = 0, to = 1, poly = "1 - x" } ] },
//! });
//! ```
//! The expansion is a value of a unit struct that implements
//! `polyraster::kernel::FilterKernels`. Bad definitions are compile errors at the offending
//! token.

use filter_compiler::codegen::{generate, module_ident};
use filter_compiler::spec::{Library, SpecError};
use proc_macro::TokenStream;
use proc_macro2::{Delimiter, Span, TokenStream as TokenStream2, TokenTree};
use quote::quote;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The standard filter library, used when no filters.toml is found above the calling crate.
const STANDARD: &str = include_str!("../../filters.toml");

/// See the crate documentation.
#[proc_macro]
pub fn filter(input: TokenStream) -> TokenStream {
    match expand(input.into()) {
        Ok(ts) => ts.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn expand(input: TokenStream2) -> syn::Result<TokenStream2> {
    let mut it = input.clone().into_iter().peekable();
    let (name, name_span) = match it.next() {
        Some(TokenTree::Ident(i)) => (i.to_string(), i.span()),
        Some(TokenTree::Literal(l)) => {
            match syn::parse2::<syn::LitStr>(TokenTree::Literal(l.clone()).into()) {
                Ok(s) => (s.value(), l.span()),
                Err(_) => return Err(syn::Error::new(l.span(), "expected a filter name")),
            }
        }
        Some(t) => return Err(syn::Error::new(t.span(), "expected a filter name")),
        None => {
            return Err(syn::Error::new(
                Span::call_site(),
                "expected a filter name: filter!(mitchell), filter!(name from \"file.toml\") or filter!(name { … })",
            ));
        }
    };
    let krate = quote!(::polyraster);
    let (filter, tracked) = match it.next() {
        None => {
            let (text, path) = workspace_library();
            let lib = Library::parse(&text)
                .map_err(|e| file_error(&e, path.as_deref(), &text, name_span))?;
            let f = build(&lib, &name, name_span, path.as_deref(), &text)?;
            (f, path)
        }
        Some(TokenTree::Ident(kw)) if kw == "from" => {
            let lit = match it.next() {
                Some(TokenTree::Literal(l)) => l,
                other => {
                    let span = other.map_or(kw.span(), |t| t.span());
                    return Err(syn::Error::new(
                        span,
                        "expected a TOML file path string after `from`",
                    ));
                }
            };
            let path_lit: syn::LitStr = syn::parse2(TokenTree::Literal(lit.clone()).into())
                .map_err(|_| syn::Error::new(lit.span(), "expected a TOML file path string"))?;
            if let Some(t) = it.next() {
                return Err(syn::Error::new(
                    t.span(),
                    "unexpected token after the file path",
                ));
            }
            let path = manifest_dir().join(path_lit.value());
            let text = std::fs::read_to_string(&path).map_err(|e| {
                syn::Error::new(lit.span(), format!("cannot read {}: {e}", path.display()))
            })?;
            let lib = Library::parse(&text)
                .map_err(|e| file_error(&e, Some(&path), &text, lit.span()))?;
            let f = build(&lib, &name, name_span, Some(&path), &text)?;
            (f, Some(path))
        }
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
            if let Some(t) = it.next() {
                return Err(syn::Error::new(
                    t.span(),
                    "unexpected token after the definition",
                ));
            }
            let mut text = format!(
                "[filters.\"{}\"]\n",
                name.replace('\\', "\\\\").replace('"', "\\\"")
            );
            let mut spans = Vec::new();
            to_toml(g.stream(), true, &mut text, &mut spans)?;
            let at = |e: &SpecError| -> Span {
                e.span
                    .as_ref()
                    .and_then(|r| token_at(&spans, r))
                    .unwrap_or(g.span())
            };
            let lib = Library::parse(&text).map_err(|e| syn::Error::new(at(&e), e.to_string()))?;
            let f = lib
                .build(&name)
                .map_err(|e| syn::Error::new(at(&e), e.to_string()))?;
            (f, None)
        }
        Some(t) => {
            return Err(syn::Error::new(
                t.span(),
                "expected `from \"file.toml\"` or an inline definition `{ … }` after the filter name",
            ));
        }
    };
    let module = module_ident(&filter.name);
    let items = generate(&filter, &krate).items;
    // Make the compiler rebuild when the TOML file changes.
    let track = tracked.map(|p| {
        let s = p.display().to_string();
        quote!(
            const _: &str = include_str!(#s);
        )
    });
    Ok(quote! {
        {
            #[allow(unused, clippy::all, clippy::pedantic, clippy::nursery, missing_docs)]
            mod #module {
                #items
                #track
            }
            #module::Kernels
        }
    })
}

fn manifest_dir() -> PathBuf {
    std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// The nearest filters.toml above the calling crate, or the built-in standard library.
fn workspace_library() -> (String, Option<PathBuf>) {
    let mut dir = Some(manifest_dir());
    while let Some(d) = dir {
        let candidate = d.join("filters.toml");
        if let Ok(text) = std::fs::read_to_string(&candidate) {
            return (text, Some(candidate));
        }
        dir = d.parent().map(Path::to_path_buf);
    }
    (STANDARD.to_string(), None)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn file_error(e: &SpecError, path: Option<&Path>, text: &str, span: Span) -> syn::Error {
    let file = path.map_or_else(
        || "the standard filters.toml".to_string(),
        |p| p.display().to_string(),
    );
    let at = e.span.as_ref().map_or(String::new(), |r| {
        let (l, c) = line_col(text, r.start);
        format!(" (line {l}, column {c})")
    });
    syn::Error::new(span, format!("{file}: {e}{at}"))
}

fn build(
    lib: &Library,
    name: &str,
    span: Span,
    path: Option<&Path>,
    text: &str,
) -> syn::Result<filter_compiler::filter::Filter> {
    // Names may be written with `_` for `-` (identifiers cannot hold dashes).
    let resolved = if lib.contains(name) {
        name.to_string()
    } else {
        name.replace('_', "-")
    };
    lib.build(&resolved)
        .map_err(|e| file_error(&e, path, text, span))
}

/// Renders tokens as TOML text, recording which byte range each token produced.
fn to_toml(
    ts: TokenStream2,
    top: bool,
    out: &mut String,
    spans: &mut Vec<(Range<usize>, Span)>,
) -> syn::Result<()> {
    let tokens: Vec<TokenTree> = ts.into_iter().collect();
    for t in tokens {
        match t {
            TokenTree::Group(g) => {
                let (open, close) = match g.delimiter() {
                    Delimiter::Brace => ("{ ", " }"),
                    Delimiter::Bracket => ("[ ", " ]"),
                    _ => {
                        return Err(syn::Error::new(
                            g.span(),
                            "only { inline tables } and [ arrays ] are allowed in a filter definition",
                        ));
                    }
                };
                push(out, spans, open, g.span_open());
                to_toml(g.stream(), false, out, spans)?;
                push(out, spans, close, g.span_close());
            }
            TokenTree::Ident(i) => {
                let s = i.to_string();
                let s = s.strip_prefix("r#").unwrap_or(&s).to_string();
                push(out, spans, &s, i.span());
            }
            TokenTree::Punct(p) => match p.as_char() {
                '=' => push(out, spans, " = ", p.span()),
                ',' if top => push(out, spans, "\n", p.span()),
                ',' => push(out, spans, ", ", p.span()),
                '-' => push(out, spans, "-", p.span()),
                '+' => push(out, spans, "+", p.span()),
                '.' => push(out, spans, ".", p.span()),
                c => {
                    return Err(syn::Error::new(
                        p.span(),
                        format!(
                            "'{c}' is not TOML: write rationals such as 1/3 as strings, \"1/3\""
                        ),
                    ));
                }
            },
            TokenTree::Literal(l) => {
                let lit = syn::Lit::new(l.clone());
                let s = match &lit {
                    syn::Lit::Str(s) => toml_string(&s.value()),
                    syn::Lit::Int(i) if i.suffix().is_empty() => i.base10_digits().to_string(),
                    syn::Lit::Float(f) if f.suffix().is_empty() => {
                        let d = f.base10_digits().to_string();
                        if d.contains('.') || d.contains('e') {
                            d
                        } else {
                            format!("{d}.0")
                        }
                    }
                    syn::Lit::Bool(b) => b.value.to_string(),
                    _ => {
                        return Err(syn::Error::new(
                            l.span(),
                            "expected a string, an integer or a float without suffix",
                        ));
                    }
                };
                push(out, spans, &s, l.span());
            }
        }
    }
    if top {
        out.push('\n');
    }
    Ok(())
}

fn toml_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            '\t' => o.push_str("\\t"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04X}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn push(out: &mut String, spans: &mut Vec<(Range<usize>, Span)>, s: &str, span: Span) {
    let start = out.len();
    out.push_str(s);
    spans.push((start..out.len(), span));
}

/// The token whose text covers the start of `r` (or the nearest after it).
fn token_at(spans: &[(Range<usize>, Span)], r: &Range<usize>) -> Option<Span> {
    spans
        .iter()
        .find(|(range, _)| range.end > r.start && range.start <= r.start)
        .or_else(|| spans.iter().find(|(range, _)| range.start >= r.start))
        .map(|(_, s)| *s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    /// Expands `src` and returns the error message and the text of the token it points at.
    fn error_of(src: &str) -> (String, String) {
        let ts = TokenStream2::from_str(src).expect("tokens");
        let e = expand(ts).expect_err("expected a compile error");
        let span = e.span();
        let (start, end) = (span.start(), span.end());
        assert_eq!(start.line, end.line, "single-line spans in these tests");
        let line = src.lines().nth(start.line - 1).unwrap_or("");
        let text: String = line
            .chars()
            .skip(start.column)
            .take(end.column - start.column)
            .collect();
        (e.to_string(), text)
    }

    #[test]
    fn inline_errors_point_at_the_offending_token() {
        let (m, at) = error_of(r#"f { separable = { family = "mitchell-netravali", b = "1/x" } }"#);
        assert!(
            m.contains("filters.f.separable.b") && m.contains("not a rational"),
            "{m}"
        );
        assert_eq!(at, r#""1/x""#);

        let (m, at) =
            error_of(r#"f { separable = { pieces = [ { from = -1, to = 0, poly = "1 + z" } ] } }"#);
        assert!(m.contains("unknown variable 'z'"), "{m}");
        assert_eq!(at, r#""1 + z""#);

        let (m, at) =
            error_of(r#"f { separable = { pieces = [ { from = -1, to = 0.25, poly = "1" } ] } }"#);
        assert!(m.contains("not aligned to the grid"), "{m}");
        assert_eq!(at, "{");

        let (m, at) =
            error_of(r#"f { separable = { pieces = [ { from = -1, to = 1, poly = "x" } ] } }"#);
        assert!(m.contains("integrates to zero"), "{m}");
        assert_eq!(at, "{");

        let (m, at) = error_of(
            r#"f { separable = { pieces = [ { from = -1, to = 1, poly = "x^9 + 1" } ] } }"#,
        );
        assert!(m.contains("above the supported maximum"), "{m}");
        assert_eq!(at, "separable");

        let (m, at) = error_of(r#"f { separable = { fit = "lanczos", a = 3, sigma = 2 } }"#);
        assert!(m.contains("`sigma` does not apply"), "{m}");
        assert_eq!(at, "2");

        let (m, at) = error_of(r#"f { sepable = { } }"#);
        assert!(m.contains("unknown field"), "{m}");
        assert_eq!(at, "sepable");

        let (m, at) = error_of(
            r#"f { separable = { pieces = [ { from = -1, to = 0, poly = "1" }, { from = 1, to = 2, poly = "1" } ] } }"#,
        );
        assert!(m.contains("missing piece"), "{m}");
        assert_eq!(at, "{");

        let (m, at) = error_of(r#"f { separable = { family = "mitchell-netravali", b = 1/3 } }"#);
        assert!(m.contains("is not TOML"), "{m}");
        assert_eq!(at, "/");
    }

    #[test]
    fn names_and_files_are_checked() {
        let (m, at) = error_of("no_such_filter");
        assert!(m.contains("unknown filter 'no-such-filter'"), "{m}");
        assert_eq!(at, "no_such_filter");
        let (m, at) = error_of(r#"tent from "does/not/exist.toml""#);
        assert!(m.contains("cannot read"), "{m}");
        assert_eq!(at, r#""does/not/exist.toml""#);
        let (m, _) = error_of("tent junk");
        assert!(m.contains("expected `from"), "{m}");
        assert!(expand(TokenStream2::from_str("mitchell").unwrap()).is_ok());
        assert!(expand(TokenStream2::from_str("\"quadratic-bspline\"").unwrap()).is_ok());
        assert!(expand(TokenStream2::from_str("catmull_rom").unwrap()).is_ok());
    }
}
