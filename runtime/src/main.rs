//! The `polyraster` command line.

use clap::{Parser, Subcommand};
use filter_compiler::codegen::CurveKind;
use polyraster::{demo, filters, library};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "polyraster",
    version,
    about = "Exact analytic rasterization with polynomial filters"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a native scene file (.json) or an SVG file (.svg, .svgz) to PNG or OpenEXR.
    Render {
        /// The scene or SVG file.
        scene: PathBuf,
        /// Output image, .png (8-bit) or .exr (32-bit float, premultiplied).
        #[arg(short, long)]
        output: PathBuf,
        /// Filter name (see `polyraster filters`).
        #[arg(long, default_value = "box")]
        filter: String,
        /// Scale the scene and the output size.
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// SVG only: the output width in pixels (the height keeps the aspect ratio unless
        /// --height is given too, then the image fits inside both).
        #[arg(long)]
        width: Option<u32>,
        /// SVG only: the output height in pixels (the width keeps the aspect ratio).
        #[arg(long)]
        height: Option<u32>,
        /// A filters.toml file whose filters are compiled at run time (and take precedence
        /// over the built-in ones of the same name).
        #[arg(long)]
        filters: Option<PathBuf>,
        /// Write a one-channel coverage mask (grey PNG, or an EXR with one `Y` channel) instead
        /// of colour.
        #[arg(long)]
        coverage: bool,
        /// Worker threads (0: one per core). The output is identical for every count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Time the rendering: render N more times after one warm-up and print
        /// `render median <ms> ms (<N> runs, <T> threads)` to stderr (parsing, the scene's
        /// one-time preparation — crossing contours resolved, curves and fill-rule weights
        /// settled, as `render::PreparedScene` does — and writing the file are not timed).
        #[arg(long, value_name = "N")]
        repeat: Option<usize>,
        /// Refuse canvases of more pixels than this, before allocating anything.
        #[arg(long, value_name = "N", default_value_t = polyraster::scene::DEFAULT_PIXEL_BUDGET)]
        max_pixels: u64,
    },
    /// Render the built-in demo: every standard filter's footprint, and the exact box-filtered
    /// coverage of a disc, computed from the generated kernels.
    Demo {
        /// Output PNG.
        #[arg(short, long, default_value = "demo.png")]
        output: PathBuf,
    },
    /// Write the paper's test scenes (Table 1, Figs. 5–7, a gradient icon, Béziers of degrees
    /// 4–7) as native scene files into a directory.
    Scenes {
        /// Output directory (created if missing).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// List the filters: name, kind, radius, degree, pieces, fit error.
    Filters {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print the generated kernel source of a filter for a curve kind.
    Inspect {
        /// Filter name.
        filter: String,
        /// line, quadratic, cubic, degree-N or conic.
        #[arg(long, default_value = "line")]
        curve: String,
        /// Print the exact piece coefficients as JSON instead.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("polyraster: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Writes `text` and a newline to stdout; a reader that stopped reading (`| head`) is not an
/// error.
fn emit(text: &str) -> Result<(), String> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match writeln!(stdout, "{text}").and_then(|()| stdout.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("stdout: {e}")),
        _ => Ok(()),
    }
}

/// `--repeat N`: one warm-up run of `once` on `pool`, then `n` timed ones; prints the median to
/// stderr.
fn time_renders(
    pool: &rayon::ThreadPool,
    n: usize,
    mut once: impl FnMut() -> Result<(), String> + Send,
) -> Result<(), String> {
    if n == 0 {
        return Err("--repeat needs at least 1 run".into());
    }
    let mut ms = Vec::with_capacity(n);
    pool.install(|| -> Result<(), String> {
        once()?;
        for _ in 0..n {
            let start = std::time::Instant::now();
            once()?;
            ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
        Ok(())
    })?;
    let t = pool.current_num_threads();
    ms.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        ms[n / 2]
    } else {
        0.5 * (ms[n / 2 - 1] + ms[n / 2])
    };
    eprintln!("render median {median:.3} ms ({n} runs, {t} threads)");
    Ok(())
}

/// Renders samples stored as `T` by `render` (a coverage mask or RGBA; timed first, into one
/// target, when `repeat`), then once more on `pool` for the file, and writes them by `write`.
fn samples_file<T: polyraster::output::Sample>(
    mut render: impl FnMut(&mut Vec<T>) -> Result<(), String> + Send,
    pool: &rayon::ThreadPool,
    repeat: Option<usize>,
    write: impl FnOnce(&[T]) -> Result<(), String>,
) -> Result<(), String> {
    let mut samples: Vec<T> = Vec::new();
    if let Some(n) = repeat {
        time_renders(pool, n, || {
            render(&mut samples)?;
            std::hint::black_box(&samples);
            Ok(())
        })?;
    }
    pool.install(|| render(&mut samples))?;
    write(&samples)
}

/// Renders an SVG document (optionally timed, or as a coverage mask: its alpha channel) and
/// writes it.
fn render_svg(
    doc: &polyraster::svg::Document,
    kernels: &dyn polyraster::kernel::FilterKernels,
    on: &rayon::ThreadPool,
    coverage: bool,
    repeat: Option<usize>,
    (output, format): (&std::path::Path, polyraster::output::Format),
) -> Result<(), String> {
    use polyraster::output::Format;
    if coverage {
        // As a scene's mask: f32 for OpenEXR (each value rounded once), f64 for PNG.
        return match format {
            Format::Png => svg_mask::<f64>(doc, kernels, on, repeat, output),
            Format::Exr => svg_mask::<f32>(doc, kernels, on, repeat, output),
        };
    }
    let (width, height) = (doc.width, doc.height);
    if format == Format::Exr {
        // OpenEXR takes 32-bit floats: rendered as such (no f64 image for one scene).
        let render = |rgba: &mut Vec<f32>| doc.render_rgba_into(kernels, rgba);
        let write = |rgba: &[f32]| polyraster::output::write_rgba_exr(rgba, width, height, output);
        return samples_file(render, on, repeat, write);
    }
    // PNG takes 8-bit straight RGBA: rendered as such (no f64 image for one scene).
    use polyraster::output::Straight8;
    let render = |rgba: &mut Vec<Straight8>| doc.render_rgba_into(kernels, rgba);
    let write =
        |rgba: &[Straight8]| polyraster::output::write_straight_png(rgba, width, height, output);
    samples_file(render, on, repeat, write)
}

/// Renders a prepared scene's coverage mask stored as `T` ([`samples_file`]) and writes it.
fn scene_mask<T: polyraster::output::Sample>(
    prepared: &polyraster::render::PreparedScene,
    kernels: &dyn polyraster::kernel::FilterKernels,
    on: &rayon::ThreadPool,
    repeat: Option<usize>,
    output: &std::path::Path,
) -> Result<(), String> {
    let render = |mask: &mut Vec<T>| {
        polyraster::render::render_mask_prepared_into(prepared, kernels, mask);
        Ok(())
    };
    let (width, height) = prepared.size();
    let write = |mask: &[T]| polyraster::output::write_mask(mask, width, height, output);
    samples_file(render, on, repeat, write)
}

/// Renders an SVG document's coverage mask stored as `T` ([`samples_file`]) and writes it.
fn svg_mask<T: polyraster::output::Sample>(
    doc: &polyraster::svg::Document,
    kernels: &dyn polyraster::kernel::FilterKernels,
    on: &rayon::ThreadPool,
    repeat: Option<usize>,
    output: &std::path::Path,
) -> Result<(), String> {
    let render = |mask: &mut Vec<T>| doc.render_mask_into(kernels, mask);
    let write = |mask: &[T]| polyraster::output::write_mask(mask, doc.width, doc.height, output);
    samples_file(render, on, repeat, write)
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Render {
            scene,
            output,
            filter,
            scale,
            width,
            height,
            threads,
            filters: extra,
            coverage,
            repeat,
            max_pixels,
        } => {
            if !(scale.is_finite() && scale > 0.0) {
                return Err(format!("--scale must be a positive number, not {scale}"));
            }
            // Before any reading or rendering: the writers take these two formats only.
            let format = polyraster::output::format(&output)?;
            let is_svg = scene
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("svg") || e.eq_ignore_ascii_case("svgz"));
            if !is_svg && (width.is_some() || height.is_some()) {
                return Err("--width and --height are for SVG input; use --scale".into());
            }
            if (width.is_some() || height.is_some()) && scale != 1.0 {
                return Err("give either --width/--height or --scale, not both".into());
            }
            let runtime: Option<polyraster::interp::Interpreted> = match &extra {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    let lib = filter_compiler::spec::Library::parse(&text)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    if lib.contains(&filter) {
                        let f = lib
                            .build(&filter)
                            .map_err(|e| format!("{}: {e}", path.display()))?;
                        Some(polyraster::interp::Interpreted::new(&f))
                    } else {
                        None
                    }
                }
                None => None,
            };
            let kernels: &dyn polyraster::kernel::FilterKernels = match &runtime {
                Some(k) => k,
                None => filters::by_name(&filter).ok_or_else(|| {
                    let names: Vec<&str> =
                        filters::standard().iter().map(|f| f.info().name).collect();
                    format!("unknown filter '{filter}' (known: {})", names.join(", "))
                })?,
            };
            if is_svg {
                use polyraster::svg::OutputSize;
                let size = match (width, height) {
                    (Some(w), Some(h)) => OutputSize::Fit(w, h),
                    (Some(w), None) => OutputSize::Width(w),
                    (None, Some(h)) => OutputSize::Height(h),
                    (None, None) if scale != 1.0 => OutputSize::Scale(scale),
                    (None, None) => OutputSize::Original,
                };
                // Converted on the render's threads too (its outlines in parallel).
                let pool = polyraster::render::thread_pool(threads)?;
                let doc = pool.install(|| polyraster::svg::load(&scene, size))?;
                polyraster::scene::check_pixel_budget(doc.width, doc.height, max_pixels)
                    .map_err(|e| format!("{}: {e}", scene.display()))?;
                let on = &pool;
                return render_svg(&doc, kernels, on, coverage, repeat, (&output, format))
                    .map_err(|e| format!("{}: {e}", scene.display()));
            }
            let bytes = std::fs::read(&scene).map_err(|e| format!("{}: {e}", scene.display()))?;
            let text = String::from_utf8(bytes).map_err(|_| {
                format!(
                    "{}: not a scene file: not UTF-8 text (scenes are JSON; SVG files end in \
                     .svg or .svgz)",
                    scene.display()
                )
            })?;
            if text.trim_start().starts_with('<') {
                return Err(format!(
                    "{}: not a scene file: this is XML (SVG files must end in .svg or .svgz)",
                    scene.display()
                ));
            }
            let parsed = polyraster::scene::parse(&text, kernels.info().max_curve_degree)
                .map_err(|e| format!("{}: {e}", scene.display()))?;
            let parsed = if scale == 1.0 {
                parsed
            } else {
                parsed.scaled(scale)
            };
            polyraster::scene::check_pixel_budget(parsed.width, parsed.height, max_pixels)
                .map_err(|e| format!("{}: {e}", scene.display()))?;
            // The scene is prepared once (crossing contours resolved, curves and fill-rule
            // weights settled), like parsing, outside the timed renders.
            use polyraster::render::PreparedScene;
            let pool = polyraster::render::thread_pool(threads)?;
            let prepared = pool
                .install(|| PreparedScene::new(&parsed))
                .map_err(|e| format!("{}: {e}", scene.display()))?;
            if coverage {
                // OpenEXR takes 32-bit floats: rendered as such (the f64 mask's values rounded
                // once, half its memory). PNG from the f64 mask: an 8-bit mask renders faster
                // for coverage sums but slower for `over` scenes (`output::Sample`).
                use polyraster::output::Format;
                let on = &pool;
                return match format {
                    Format::Png => scene_mask::<f64>(&prepared, kernels, on, repeat, &output),
                    Format::Exr => scene_mask::<f32>(&prepared, kernels, on, repeat, &output),
                };
            }
            if format == polyraster::output::Format::Exr {
                // OpenEXR takes 32-bit floats: rendered as such, band by band (no f64 image).
                let render = |rgba: &mut Vec<f32>| {
                    polyraster::render::render_prepared_rgba_into(&prepared, kernels, rgba);
                    Ok(())
                };
                let (width, height) = prepared.size();
                let write =
                    |rgba: &[f32]| polyraster::output::write_rgba_exr(rgba, width, height, &output);
                return samples_file(render, &pool, repeat, write);
            }
            // PNG takes 8-bit straight RGBA: rendered as such, band by band (no f64 image),
            // into one target, cleared by every render, as a program drawing frames would.
            use polyraster::output::Straight8;
            let render = |rgba: &mut Vec<Straight8>| {
                polyraster::render::render_prepared_rgba_into(&prepared, kernels, rgba);
                Ok(())
            };
            let (width, height) = prepared.size();
            let write = |rgba: &[Straight8]| {
                polyraster::output::write_straight_png(rgba, width, height, &output)
            };
            samples_file(render, &pool, repeat, write)
        }
        Command::Demo { output } => {
            let img = demo::render();
            polyraster::output::write_png_atomic(&img, &output)?;
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::Scenes { output } => {
            std::fs::create_dir_all(&output).map_err(|e| format!("{}: {e}", output.display()))?;
            for (name, scene) in polyraster::paper::all() {
                let path = output.join(format!("{name}.json"));
                let text = polyraster::scene::to_json(&scene);
                polyraster::output::write_text_atomic(&text, &path)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Filters { json } => {
            let mut out = String::new();
            let all = filters::standard();
            if json {
                let list: Vec<serde_json::Value> =
                    all.iter().map(|f| library::info_json(f.info())).collect();
                return emit(&serde_json::to_string_pretty(&list).expect("JSON"));
            } else {
                let _ = writeln!(
                    out,
                    "{:<18} {:<10} {:>6} {:>6} {:>6} {:>10}  description",
                    "name", "kind", "radius", "degree", "pieces", "fit error"
                );
                for f in all {
                    let i = f.info();
                    let fit = i
                        .fit_error
                        .map_or("exact".to_string(), |e| format!("{e:.2e}"));
                    let _ = writeln!(
                        out,
                        "{:<18} {:<10} {:>6} {:>6} {:>6} {:>10}  {}",
                        i.name,
                        i.kind.name(),
                        i.radius,
                        i.degree,
                        i.pieces.len(),
                        fit,
                        i.description
                    );
                }
            }
            emit(out.trim_end())
        }
        Command::Inspect {
            filter,
            curve,
            json,
        } => {
            let f = library::standard_filter(&filter)?;
            if json {
                let v = filter_compiler::inspect::pieces_json(&f);
                return emit(&serde_json::to_string_pretty(&v).expect("JSON"));
            }
            let kind = CurveKind::parse(&curve).ok_or_else(|| {
                format!("unknown curve kind '{curve}' (line, quadratic, cubic, degree-N, conic)")
            })?;
            if let CurveKind::Bezier(n) = kind
                && n > f.max_curve_degree
            {
                return Err(format!(
                    "degree {n} is above the maximum curve degree {} of filters.toml",
                    f.max_curve_degree
                ));
            }
            let stats = filter_compiler::inspect::kernel_stats(&f, kind);
            let mut out = String::new();
            let _ = writeln!(
                out,
                "// Generated kernels of `{}` for {} segments.",
                f.name,
                kind.name()
            );
            // Conics: the longest of their series (shorter ones serve pieces nearer a
            // parabola).
            let rule = |n: usize| match (kind.name() == "conic", n) {
                (true, _) => format!("series of at most {n} terms"),
                (false, 0) => "closed form".to_string(),
                (false, _) => format!("{n}-point rule"),
            };
            for s in &stats {
                let _ = writeln!(
                    out,
                    "// {}: {} moments, {}; flops per segment: moments {}, combine {}, propagate {}",
                    s.variant,
                    s.moments,
                    rule(s.nodes),
                    s.moment_flops,
                    s.combine_flops,
                    s.propagate_flops
                );
            }
            out.push_str(&filter_compiler::inspect::kernel_source(&f, kind));
            emit(out.trim_end())
        }
    }
}
