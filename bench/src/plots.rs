//! The report: a markdown table and SVG plots (plotters).

use crate::{Agreement, Headline, Ratios, Row};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use std::fmt::Write;
use std::path::Path;

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rustc = std::process::Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    format!("{cpu}, {cores} cores; {rustc}; release profile")
}

fn find<'a>(
    rows: &'a [Row],
    scene: &str,
    scale: f64,
    renderer: &str,
    coverage: bool,
) -> Option<&'a Row> {
    rows.iter().find(|r| {
        r.scene == scene && r.scale == scale && r.renderer == renderer && r.coverage == coverage
    })
}

/// The times of one scene's row of a table against the peers (`polyraster (ours)` and the
/// peers' rows named with `suffix`), as the row's four time cells, with the scene's headline.
fn against_peers<'a>(
    rows: &[Row],
    headlines: &'a [Headline],
    (scene, scale): (&str, f64),
    ours: &str,
    suffix: &str,
) -> Option<(String, &'a Headline)> {
    let time = |renderer: &str| find(rows, scene, scale, renderer, true).map(|r| r.ms);
    let peer = |name: &str| time(&format!("{name}{suffix}"));
    let (p, t, z, v) = (
        time(&format!("polyraster ({ours})"))?,
        peer("tiny-skia")?,
        peer("zeno")?,
        peer("vello_common")?,
    );
    let h = headlines
        .iter()
        .find(|h| h.scene == scene && h.scale == scale)?;
    Some((format!("{p:.3} | {t:.3} | {z:.3} | {v:.3}"), h))
}

/// The markdown report.
pub fn report(
    rows: &[Row],
    (headlines, ratios): (&[Headline], &[Ratios]),
    agreement: &[Agreement],
    by_pixels: &[(usize, f64, f64)],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# polyraster benchmark report\n");
    let _ = writeln!(s, "Machine: {}.\n", machine());
    let _ = writeln!(
        s,
        "Command: `cargo run --release -p polyraster-bench -- --out docs/bench`. Median time per \
         render (clear + every shape into one target), paths built outside the timing (for \
         polyraster the scene prepared once by `render::PreparedScene`: crossing contours \
         resolved, curves and fill-rule weights settled; its time is listed in the rows \
         `polyraster (preparation)` under Every measurement). Peers are single-threaded and \
         draw 8-bit coverage; \
         polyraster computes every value exactly in f64 with the named filter and stores \
         coverage masks as f32 (each value rounded once: 4 bytes a pixel against the peers' \
         1), RGBA as f64; the box mask stored as the f64 values themselves and as \
         8-bit values like the peers' is timed too (`f64 mask`, `u8 mask`). In the masks of \
         `over` scenes (the icon, the tiger) polyraster skips a shape's rows whose pixels are \
         all 1 already (`render::unsettled_rows`: source-over leaves an exact 1 at 1, so the \
         values are the same); the peers draw every path whole. `× ts` and `× vello` are \
         polyraster's time over tiny-skia's and vello_common's (same scene, scale and mode; \
         below 1 is faster); in the first table each ratio is the median over the interleaved \
         rounds (three times `--samples`) of the ratio of the two samples timed side by side \
         in a round. The box coverage against the peers is timed in interleaved rounds \
         with them (`polyraster (with peers)`), each renderer's sample in a round after 20 ms \
         (three renders at least) of its own untimed renders: timed straight after another \
         renderer, polyraster's first renders ran up to 1.6× slower and took about 15 renders \
         to settle, the peers' two or three (`WARM_ROUND` in the bench's source); every filter's own rows, the box's too, time one \
         thread and two in alternated blocks (five rounds, each block after 100 ms of untimed \
         renders, the median of all samples). The filter ratios and the speed-ups are each the \
         median over the five rounds of a ratio between blocks timed side by side in a round \
         (each filter's one-thread block is followed by one of the box's), and each round goes \
         through every filter of a scene, so that a filter's rounds lie seconds apart: the \
         machine's slow spells fall on both sides of a ratio or on one or two of its rounds, \
         not on all of them; the interpreted kernels are timed in interleaved rounds with the \
         generated ones.\n"
    );
    // Summary against the targets.
    let mut cases: Vec<(String, f64)> = Vec::new();
    for r in rows {
        if !cases.iter().any(|c| c.0 == r.scene && c.1 == r.scale) {
            cases.push((r.scene.clone(), r.scale));
        }
    }
    let _ = writeln!(s, "## Box filter, coverage only, one thread\n");
    let _ = writeln!(
        s,
        "| scene | scale | polyraster ms | tiny-skia ms | zeno ms | vello_common ms | × tiny-skia | × zeno | × vello | f64 mask ms | f64 × tiny-skia | u8 mask ms | u8 × tiny-skia |"
    );
    let _ = writeln!(
        s,
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for (scene, scale) in &cases {
        let Some((times, h)) = against_peers(rows, headlines, (scene, *scale), "with peers", "")
        else {
            continue;
        };
        // The same mask stored otherwise: its time and ratio to tiny-skia's.
        let other = |renderer: &str, k: usize| match rows
            .iter()
            .find(|r| r.scene == *scene && r.scale == *scale && r.renderer == renderer)
        {
            Some(w) => format!("{:.3} | {:.2}", w.ms, h.over[k][0]),
            None => "– | –".into(),
        };
        let (wide, narrow) = (
            other("polyraster (f64 mask)", 1),
            other("polyraster (u8 mask)", 2),
        );
        let _ = writeln!(
            s,
            "| {scene} | {scale} | {times} | {:.2} | {:.2} | {:.2} | {wide} | {narrow} |",
            h.over[0][0], h.over[0][1], h.over[0][2]
        );
    }
    let _ = writeln!(
        s,
        "\n## Box filter, coverage only, one thread, the scene and a moved copy alternately\n"
    );
    let _ = writeln!(
        s,
        "Each renderer alternating between the scene and a copy moved by ({}, {}) px, render \
         by render (in interleaved rounds as above): the same work, but no renderer's time \
         profits from the processor learning the branches of one scene rendered again and \
         again (an animation's frames differ too); the renderers profit unequally (compare each \
         column with the table above).\n",
        crate::SHIFT[0],
        crate::SHIFT[1]
    );
    let _ = writeln!(
        s,
        "| scene | scale | polyraster ms | tiny-skia ms | zeno ms | vello_common ms | × tiny-skia | × zeno | × vello |"
    );
    let _ = writeln!(
        s,
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for (scene, scale) in &cases {
        let moving = " (moving)";
        let Some((times, h)) = against_peers(rows, headlines, (scene, *scale), "moving", moving)
        else {
            continue;
        };
        let _ = writeln!(
            s,
            "| {scene} | {scale} | {times} | {:.2} | {:.2} | {:.2} |",
            h.moving[0], h.moving[1], h.moving[2]
        );
    }
    let _ = writeln!(s, "\n## Filters relative to box (coverage, one thread)\n");
    let mut filters: Vec<String> = Vec::new();
    for r in rows.iter().filter(|r| r.renderer == "polyraster") {
        if !filters.contains(&r.filter) {
            filters.push(r.filter.clone());
        }
    }
    let _ = write!(s, "| scene | scale |");
    for f in &filters {
        let _ = write!(s, " {f} |");
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|{}", " --- |".repeat(filters.len() + 2));
    let ratio = |scene: &str, scale: f64, f: &str| {
        ratios
            .iter()
            .find(|r| r.scene == scene && r.scale == scale && r.filter == f)
    };
    for (scene, scale) in &cases {
        if ratio(scene, *scale, "box").is_none() {
            continue;
        }
        let _ = write!(s, "| {scene} | {scale} |");
        for f in &filters {
            match ratio(scene, *scale, f) {
                Some(r) => {
                    let _ = write!(s, " {:.1}× |", r.over_box);
                }
                None => {
                    let _ = write!(s, " – |");
                }
            }
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\n## Two threads against one (coverage; one and two threads timed in alternated blocks)\n"
    );
    let _ = write!(s, "| scene | scale |");
    for f in &filters {
        let _ = write!(s, " {f} |");
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|{}", " --- |".repeat(filters.len() + 2));
    for (scene, scale) in &cases {
        let _ = write!(s, "| {scene} | {scale} |");
        for f in &filters {
            match ratio(scene, *scale, f) {
                Some(r) => {
                    let _ = write!(s, " {:.2}× |", r.speed_up);
                }
                None => {
                    let _ = write!(s, " – |");
                }
            }
        }
        let _ = writeln!(s);
    }
    let interp: Vec<&Row> = rows
        .iter()
        .filter(|r| r.renderer.contains("interpreted"))
        .collect();
    if !interp.is_empty() {
        let _ = writeln!(
            s,
            "\n## Generated against interpreted kernels (Fig. 5, coverage, one thread)\n"
        );
        let _ = writeln!(
            s,
            "| filter | scale | generated ms | interpreted ms | interpreted / generated |"
        );
        let _ = writeln!(s, "| --- | ---: | ---: | ---: | ---: |");
        for r in interp {
            let generated = rows.iter().find(|g| {
                g.renderer == "polyraster (generated)"
                    && g.scene == r.scene
                    && g.scale == r.scale
                    && g.filter == r.filter
            });
            if let Some(g) = generated {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.3} | {:.3} | {:.2}× |",
                    r.filter,
                    r.scale,
                    g.ms,
                    r.ms,
                    r.ms / g.ms
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## Time against pixel count (Fig. 5 scaled, box, coverage, one thread)\n"
    );
    let _ = writeln!(s, "| pixels | polyraster ms | tiny-skia ms |");
    let _ = writeln!(s, "| ---: | ---: | ---: |");
    for (px, ms, t) in by_pixels {
        let _ = writeln!(s, "| {px} | {ms:.3} | {t:.3} |");
    }
    let _ = writeln!(
        s,
        "\n## Same geometry: peers' coverage against polyraster's exact box coverage\n"
    );
    let _ = writeln!(
        s,
        "Mean and max |difference| per pixel in units of 1/255 (the peers antialias approximately; conics and Béziers of degree > 3 are converted for them within 0.01 px).\n"
    );
    let _ = writeln!(s, "| scene | scale | renderer | mean | max |");
    let _ = writeln!(s, "| --- | ---: | --- | ---: | ---: |");
    for a in agreement {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.0} |",
            a.scene, a.scale, a.renderer, a.mean, a.max
        );
    }
    let _ = writeln!(s, "\n## Every measurement\n");
    let _ = writeln!(
        s,
        "| scene | scale | pixels | segments | renderer | filter | mode | threads | ms | × ts | × vello |"
    );
    let _ = writeln!(
        s,
        "| --- | ---: | ---: | ---: | --- | --- | --- | ---: | ---: | ---: | ---: |"
    );
    for r in rows {
        // The moving renders ("… (moving)") against the peers' moving renders.
        let peer = |name: &str| match r.renderer.ends_with(" (moving)") {
            true => format!("{name} (moving)"),
            false => name.to_string(),
        };
        let t = find(rows, &r.scene, r.scale, &peer("tiny-skia"), r.coverage);
        let v = find(rows, &r.scene, r.scale, &peer("vello_common"), r.coverage);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {} | {} |",
            r.scene,
            r.scale,
            r.pixels,
            r.segments,
            r.renderer,
            r.filter,
            if r.coverage { "coverage" } else { "rgba" },
            r.threads,
            r.ms,
            t.map_or("–".into(), |t| format!("{:.2}", r.ms / t.ms)),
            v.map_or("–".into(), |v| format!("{:.2}", r.ms / v.ms)),
        );
    }
    s
}

type Res = Result<(), Box<dyn std::error::Error>>;

fn scatter(
    path: &Path,
    title: &str,
    (xl, yl): (&str, &str),
    series: &[(String, Vec<(f64, f64)>)],
    log: bool,
) -> Res {
    let root = SVGBackend::new(path, (720, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let pts = series.iter().flat_map(|s| s.1.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        return Ok(());
    }
    let colors = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        BLACK,
        RGBColor(200, 120, 0),
    ];
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    if log {
        let chart = builder.build_cartesian_2d(
            (x0 * 0.8..x1 * 1.25).log_scale(),
            (y0 * 0.8..y1 * 1.25).log_scale(),
        )?;
        draw(chart, (xl, yl), series, &colors)?;
    } else {
        let chart = builder.build_cartesian_2d(0.0..x1 * 1.1, 0.0..y1 * 1.15)?;
        draw(chart, (xl, yl), series, &colors)?;
    }
    root.present()?;
    Ok(())
}

/// Axes, one line with dots per series, and the legend.
fn draw<'a, X, Y>(
    mut chart: ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    (xl, yl): (&str, &str),
    series: &[(String, Vec<(f64, f64)>)],
    colors: &[RGBColor],
) -> Res
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart.configure_mesh().x_desc(xl).y_desc(yl).draw()?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let c = colors[k % colors.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn area(filter: &str) -> f64 {
    let r = polyraster::filters::by_name(filter).map_or(0.5, |k| k.info().radius);
    4.0 * r * r
}

/// Writes the four plots.
pub fn write_all(rows: &[Row], by_pixels: &[(usize, f64, f64)], dir: &Path) -> Res {
    // Time against filter area (Table 1's trend), Fig. 5, per scale.
    let mut series = Vec::new();
    for scale in [1.0, 8.0] {
        let mut pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| {
                r.scene == "fig5_fan"
                    && r.scale == scale
                    && r.renderer == "polyraster"
                    && r.coverage
                    && r.threads == 1
            })
            .map(|r| (area(&r.filter), r.ms))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        if !pts.is_empty() {
            series.push((format!("Fig. 5 ×{scale}"), pts));
        }
    }
    scatter(
        &dir.join("filter-area.svg"),
        "Time against filter support area (coverage, 1 thread)",
        ("support area (px²)", "ms"),
        &series,
        false,
    )?;
    // Speed-up against threads (Fig. 8), per filter on the largest scenes.
    let mut series = Vec::new();
    let mut names: Vec<String> = Vec::new();
    for r in rows.iter().filter(|r| r.renderer == "polyraster") {
        if !names.contains(&r.filter) {
            names.push(r.filter.clone());
        }
    }
    for f in names.iter().take(7) {
        let mut pts = vec![(1.0, 1.0)];
        let total = |threads: usize| -> f64 {
            rows.iter()
                .filter(|r| {
                    r.renderer == "polyraster"
                        && &r.filter == f
                        && r.coverage
                        && r.threads == threads
                        && r.scale >= 8.0
                })
                .map(|r| r.ms)
                .sum()
        };
        let (one, two) = (total(1), total(2));
        if one > 0.0 && two > 0.0 {
            pts.push((2.0, one / two));
            series.push((f.clone(), pts));
        }
    }
    series.push(("ideal".into(), vec![(1.0, 1.0), (2.0, 2.0)]));
    scatter(
        &dir.join("threads.svg"),
        "Speed-up against threads (scale-8 scenes, coverage)",
        ("threads", "speed-up"),
        &series,
        false,
    )?;
    // Time against segment count, box coverage one thread, and tiny-skia.
    let mut series = Vec::new();
    for renderer in ["polyraster (with peers)", "tiny-skia", "vello_common"] {
        let mut pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| {
                r.renderer == renderer
                    && r.coverage
                    && r.threads == 1
                    && (r.filter == "box" || r.filter == "-")
            })
            .map(|r| (r.segments as f64, r.ms))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push((renderer.to_string(), pts));
    }
    scatter(
        &dir.join("segments.svg"),
        "Time against segment count (box, coverage, 1 thread)",
        ("segments", "ms"),
        &series,
        true,
    )?;
    // Time against pixel count.
    let series = vec![
        (
            "polyraster box".to_string(),
            by_pixels.iter().map(|p| (p.0 as f64, p.1)).collect(),
        ),
        (
            "tiny-skia".to_string(),
            by_pixels.iter().map(|p| (p.0 as f64, p.2)).collect(),
        ),
    ];
    scatter(
        &dir.join("pixels.svg"),
        "Time against pixel count (Fig. 5 scaled, coverage, 1 thread)",
        ("pixels", "ms"),
        &series,
        true,
    )?;
    Ok(())
}
