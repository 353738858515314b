//! A subset of resvg's own test suite (`data/resvg/`, see its `SOURCE.txt`): every SVG rendered
//! by polyraster with the box filter at the size of resvg's reference PNG and compared in
//! premultiplied RGBA, per channel in 0..255.
//!
//! resvg antialiases by supersampling, polyraster computes the exact covered area, so the
//! images differ along every edge: the criterion per file is a maximum channel difference of at
//! most 48 and a mean difference under 2 (over all channels of all pixels). Every file must
//! render without error and pass, except those listed with a reason in
//! `data/resvg/KNOWN_FAILURES.tsv`, each of which must still fail (so the list cannot rot).
//! `cargo test --test resvg_corpus -- --nocapture` prints the distribution; a failing file's
//! comparison (ours | resvg | difference × 4) is written under the cargo target's temporary
//! directory.

use polyraster::filters::BOX;
use polyraster::svg::{self, OutputSize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const MAX_DIFF: f64 = 48.0;
const MEAN_DIFF: f64 = 2.0;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/resvg")
}

fn svg_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            svg_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "svg") {
            out.push(p);
        }
    }
}

/// `KNOWN_FAILURES.tsv`: `test<TAB>reason` per line (test named as in `MANIFEST.tsv`), `#`
/// comments.
fn known_failures() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(corpus().join("KNOWN_FAILURES.tsv")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (name, reason) = l
                .split_once('\t')
                .unwrap_or_else(|| panic!("KNOWN_FAILURES.tsv: no reason in '{l}'"));
            (name.to_string(), reason.to_string())
        })
        .collect()
}

/// One file's comparison.
struct Outcome {
    name: String,
    max: f64,
    mean: f64,
}

/// Premultiplied RGBA in 0..255 of a straight 8-bit reference pixel.
fn premultiplied(p: &image::Rgba<u8>) -> [f64; 4] {
    let a = f64::from(p[3]);
    [
        f64::from(p[0]) * a / 255.0,
        f64::from(p[1]) * a / 255.0,
        f64::from(p[2]) * a / 255.0,
        a,
    ]
}

/// Writes ours | reference | |difference| × 4 side by side (straight RGBA on white).
fn write_diff(name: &str, ours: &[[f64; 4]], reference: &image::RgbaImage) -> PathBuf {
    let (w, h) = reference.dimensions();
    let mut out = image::RgbaImage::new(3 * w, h);
    let on_white = |p: [f64; 4]| -> image::Rgba<u8> {
        let v = |c: f64| ((c + 255.0 - p[3]).clamp(0.0, 255.0)).round() as u8;
        image::Rgba([v(p[0]), v(p[1]), v(p[2]), 255])
    };
    for y in 0..h {
        for x in 0..w {
            let k = (y * w + x) as usize;
            let o = ours[k].map(|v| v.clamp(0.0, 1.0) * 255.0);
            let r = premultiplied(reference.get_pixel(x, y));
            out.put_pixel(x, y, on_white(o));
            out.put_pixel(w + x, y, on_white(r));
            let d = (0..4).map(|c| (o[c] - r[c]).abs()).fold(0.0, f64::max);
            let g = (255.0 - 4.0 * d).clamp(0.0, 255.0).round() as u8;
            out.put_pixel(2 * w + x, y, image::Rgba([255, g, g, 255]));
        }
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("resvg-corpus");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.png", name.replace('/', "__")));
    out.save(&path).unwrap();
    path
}

fn compare(file: &Path, root: &Path) -> Result<(Outcome, Vec<[f64; 4]>, image::RgbaImage), String> {
    let name = file
        .strip_prefix(root)
        .unwrap()
        .with_extension("")
        .to_string_lossy()
        .into_owned();
    let reference = image::open(file.with_extension("png"))
        .map_err(|e| format!("{name}: reference: {e}"))?
        .into_rgba8();
    let (w, h) = reference.dimensions();
    let doc = svg::load(file, OutputSize::Width(w))?;
    if (doc.width, doc.height) != (w as usize, h as usize) {
        return Err(format!(
            "{name}: size {}×{} but the reference is {w}×{h}",
            doc.width, doc.height
        ));
    }
    let img = doc.render(BOX)?;
    let (mut max, mut sum) = (0.0f64, 0.0);
    for (ours, theirs) in img.pixels.iter().zip(reference.pixels()) {
        let r = premultiplied(theirs);
        for c in 0..4 {
            let d = (ours[c].clamp(0.0, 1.0) * 255.0 - r[c]).abs();
            max = max.max(d);
            sum += d;
        }
    }
    let mean = sum / (4 * w * h) as f64;
    Ok((Outcome { name, max, mean }, img.pixels, reference))
}

fn histogram(title: &str, values: &[f64], edges: &[f64]) {
    println!("{title}:");
    let n = values.len().max(1);
    for k in 0..=edges.len() {
        let (lo, hi) = (
            if k == 0 {
                f64::NEG_INFINITY
            } else {
                edges[k - 1]
            },
            edges.get(k).copied().unwrap_or(f64::INFINITY),
        );
        let count = values.iter().filter(|&&v| v >= lo && v < hi).count();
        let label = match (k, edges.get(k)) {
            (0, Some(h)) => format!("       < {h:>5}"),
            (_, Some(h)) => format!("{lo:>5} .. < {h:>5}"),
            (_, None) => format!("      ≥ {lo:>5}"),
        };
        println!(
            "  {label}: {count:>4} ({:>5.1}%) {}",
            100.0 * count as f64 / n as f64,
            "#".repeat(count.div_ceil(2))
        );
    }
}

#[test]
fn resvg_corpus_against_the_reference_images() {
    let root = corpus().join("tests");
    let mut files = Vec::new();
    svg_files(&root, &mut files);
    assert!(files.len() >= 140, "{} files", files.len());
    let known = known_failures();
    let mut errors = Vec::new();
    let mut outcomes = Vec::new();
    let mut unexpected = Vec::new();
    for file in &files {
        match compare(file, &root) {
            Err(e) => errors.push(e),
            Ok((o, ours, reference)) => {
                let pass = o.max <= MAX_DIFF && o.mean < MEAN_DIFF;
                if !pass && !known.contains_key(&o.name) {
                    let diff = write_diff(&o.name, &ours, &reference);
                    unexpected.push(format!(
                        "{}: max {:.1}, mean {:.3} (comparison: {})",
                        o.name,
                        o.max,
                        o.mean,
                        diff.display()
                    ));
                }
                outcomes.push((o, pass));
            }
        }
    }
    assert!(errors.is_empty(), "render errors:\n{}", errors.join("\n"));
    let passed = outcomes.iter().filter(|(_, p)| *p).count();
    println!(
        "resvg corpus, box filter: {} files, {} rendered, {passed} pass ({:.1}%), criterion max ≤ {MAX_DIFF}, mean < {MEAN_DIFF} (premultiplied, 0..255)",
        files.len(),
        outcomes.len(),
        100.0 * passed as f64 / files.len() as f64
    );
    let maxes: Vec<f64> = outcomes.iter().map(|(o, _)| o.max).collect();
    let means: Vec<f64> = outcomes.iter().map(|(o, _)| o.mean).collect();
    histogram(
        "max channel difference per file",
        &maxes,
        &[1.0, 4.0, 8.0, 16.0, 24.0, 32.0, 40.0, 48.0001, 64.0, 128.0],
    );
    histogram(
        "mean channel difference per file",
        &means,
        &[0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 2.0, 4.0, 8.0],
    );
    let mut worst: Vec<&(Outcome, bool)> = outcomes.iter().collect();
    worst.sort_by(|a, b| b.0.max.total_cmp(&a.0.max));
    println!("largest max differences:");
    for (o, pass) in worst.iter().take(8) {
        println!(
            "  {:<70} max {:>6.1}  mean {:.3}{}",
            o.name,
            o.max,
            o.mean,
            if *pass { "" } else { "  FAIL" }
        );
    }
    for (o, pass) in &outcomes {
        if let Some(reason) = known.get(&o.name) {
            println!(
                "known failure {}: max {:.1}, mean {:.3} — {reason}",
                o.name, o.max, o.mean
            );
            assert!(
                !pass,
                "{} is listed in KNOWN_FAILURES.tsv but passes (max {:.1}, mean {:.3}): remove it",
                o.name, o.max, o.mean
            );
        }
    }
    for name in known.keys() {
        assert!(
            outcomes.iter().any(|(o, _)| &o.name == name),
            "KNOWN_FAILURES.tsv lists {name}, which is not a rendered test"
        );
    }
    assert!(
        unexpected.is_empty(),
        "files failing the criterion:\n{}",
        unexpected.join("\n")
    );
}
