//! Peak memory of a 4096² render of the tiger (issue 4: a coverage render at most 1.5× the
//! output buffer plus a few MB), measured as the command line renders it: in a child process
//! of the bench (this binary run with `--memory-probe`), which loads the scene, renders the box
//! filter's coverage (or its premultiplied RGBA) as 32-bit floats, writes the OpenEXR file and
//! prints its own peak resident set (`VmHWM` of `/proc/self/status`, Linux). Two sources: the
//! SVG file itself (fills and strokes, `polyraster::svg`) and the tiger's fills as a native
//! scene (the bench's scene).

use std::process::Command;

/// The output's width and height.
pub const SIZE: usize = 4096;

/// One route's measurement.
pub struct Peak {
    pub route: &'static str,
    /// Peak resident set of the child, in bytes.
    pub bytes: u64,
    /// The output buffer (width × height × channels × 4 bytes).
    pub output: u64,
}

/// The routes [`probe`] takes: the source, and `-rgba` for RGBA rather than coverage.
pub const ROUTES: [&str; 4] = ["svg", "scene", "svg-rgba", "scene-rgba"];

/// Renders and writes the tiger by `route` in this process, then prints the peak resident set
/// in bytes (the child's side of [`measure`]).
pub fn probe(route: &str) {
    use polyraster::filters::BOX;
    let path = std::env::temp_dir().join(format!("polyraster-memory-{}.exr", std::process::id()));
    let mut samples: Vec<f32> = Vec::new();
    let (source, rgba) = match route.strip_suffix("-rgba") {
        Some(source) => (source, true),
        None => (route, false),
    };
    let (w, h) = match source {
        "svg" => {
            let doc = polyraster::svg::parse(
                include_bytes!("../data/ghostscript-tiger.svg"),
                None,
                polyraster::svg::OutputSize::Width(SIZE as u32),
            )
            .expect("the tiger converts");
            if rgba {
                doc.render_rgba_into(BOX, &mut samples).expect("renders");
            } else {
                doc.render_mask_into(BOX, &mut samples).expect("renders");
            }
            (doc.width, doc.height)
        }
        "scene" => {
            let scene = crate::tiger::scene(SIZE);
            let prepared = polyraster::render::PreparedScene::new(&scene).expect("prepares");
            if rgba {
                polyraster::render::render_prepared_rgba_into(&prepared, BOX, &mut samples);
            } else {
                polyraster::render::render_mask_prepared_into(&prepared, BOX, &mut samples);
            }
            prepared.size()
        }
        _ => {
            eprintln!("--memory-probe: unknown route '{route}' (known: {ROUTES:?})");
            std::process::exit(1);
        }
    };
    if rgba {
        polyraster::output::write_rgba_exr(&samples, w, h, &path).expect("writes");
    } else {
        polyraster::output::write_mask(&samples, w, h, &path).expect("writes");
    }
    let _ = std::fs::remove_file(&path);
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb: Option<u64> = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok());
    let channels = if rgba { 4 } else { 1 };
    println!("{} {}", kb.map_or(0, |k| k * 1024), w * h * channels * 4);
}

/// Each route's peak, each from a fresh child process ([`probe`]); none where the platform
/// does not say.
pub fn measure() -> Vec<Peak> {
    let exe = std::env::current_exe().expect("the bench's path");
    ROUTES
        .iter()
        .filter_map(|&route| {
            let out = Command::new(&exe)
                .args(["--memory-probe", route])
                .output()
                .expect("the probe runs");
            assert!(out.status.success(), "memory probe {route} failed");
            let text = String::from_utf8_lossy(&out.stdout);
            let mut v = text.split_whitespace().map(|s| s.parse::<u64>().ok());
            match (v.next().flatten(), v.next().flatten()) {
                (Some(bytes), Some(output)) if bytes > 0 => Some(Peak {
                    route,
                    bytes,
                    output,
                }),
                _ => None,
            }
        })
        .collect()
}

/// The report's section on the peaks.
pub fn section(peaks: &[Peak]) -> String {
    let mut s = format!(
        "## Peak memory, {SIZE}² tiger, box filter (f32 OpenEXR written)\n\n\
         Peak resident set of a child process that loads the tiger, renders its coverage (or \
         its premultiplied RGBA) into 32-bit floats and writes the file (`polyraster render … \
         [--coverage] -o tiger.exr` does the same), against the output buffer; issue 4 asks \
         for at most 1.5× the buffer plus a few MB for coverage.\n\n\
         | route | output | peak MB | output MB | peak − 1.5 × output, MB |\n\
         | --- | --- | ---: | ---: | ---: |\n"
    );
    let mb = |b: u64| b as f64 / 1e6;
    for p in peaks {
        let route = match p.route.starts_with("svg") {
            true => "SVG file (fills and strokes)",
            false => "native scene (the fills)",
        };
        let output = if p.route.ends_with("-rgba") {
            "RGBA"
        } else {
            "coverage"
        };
        s += &format!(
            "| {route} | {output} | {:.1} | {:.1} | {:.1} |\n",
            mb(p.bytes),
            mb(p.output),
            mb(p.bytes) - 1.5 * mb(p.output)
        );
    }
    if peaks.is_empty() {
        s += "| (not measured: no /proc/self/status) | | | | |\n";
    }
    s
}
