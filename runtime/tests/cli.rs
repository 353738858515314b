//! The real `polyraster` binary on good and bad input: one-line errors naming the file and the
//! problem, exit code 1, and no output file left behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polyraster"))
}

/// Runs `polyraster render SCENE -o OUT` with more arguments added by `more`.
fn render(scene: &Path, out: &Path, more: impl FnOnce(&mut Command) -> &mut Command) -> Output {
    let mut c = bin();
    c.arg("render").arg(scene).arg("-o").arg(out);
    more(&mut c).output().unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("polyraster-cli-{}", std::process::id()));
    // A directory left by an earlier run whose process had the same id may hold its files:
    // the tests' "no output written" checks need it empty, so it is emptied once per run.
    static FRESH: std::sync::Once = std::sync::Once::new();
    FRESH.call_once(|| {
        let _ = std::fs::remove_dir_all(&dir);
    });
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const GOOD: &str = r#"{"width": 8, "height": 6, "compose": "sum", "shapes": [
  {"fill": [1, 0, 0, 1], "contours": [[{"points": [[1, 1], [7, 1]]}, {"points": [[7, 1], [7, 5], [1, 5]], "weights": [1, 0.5, 1]}]]}]}"#;

#[test]
fn renders_png_and_exr() {
    let scene = temp("good.json");
    std::fs::write(&scene, GOOD).unwrap();
    for ext in ["png", "exr"] {
        let out = temp(&format!("good.{ext}"));
        let r = render(&scene, &out, |c| c.args(["--filter", "mitchell"]));
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let img = image::open(&out).unwrap();
        assert_eq!((img.width(), img.height()), (8, 6));
    }
}

#[test]
fn bad_input_is_one_line_exit_1_and_no_file() {
    let cases: Vec<(&str, String, &str)> = vec![
        ("bad-json.json", "{\"width\": 8,".into(), "invalid JSON"),
        (
            "bad-weight.json",
            GOOD.replace("0.5", "-0.5"),
            "shapes[0].contours[0][1].weights[1]: weights must be > 0",
        ),
        (
            "bad-field.json",
            GOOD.replace("\"compose\"", "\"composite\""),
            "composite: unknown field",
        ),
        (
            "bad-gap.json",
            GOOD.replace("[[7, 1], [7, 5]", "[[7, 2], [7, 5]"),
            "shapes[0].contours[0][1].points[0]",
        ),
    ];
    for (name, text, want) in cases {
        let scene = temp(name);
        std::fs::write(&scene, text).unwrap();
        let out = temp(&format!("{name}.png"));
        let r = render(&scene, &out, |c| c);
        assert_eq!(r.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name) && err.contains(want), "{name}: {err}");
        assert!(!out.exists(), "{name}: output written");
    }
    // Unknown filter, missing file, bad extension.
    let scene = temp("ok.json");
    std::fs::write(&scene, GOOD).unwrap();
    let r = bin()
        .arg("render")
        .arg(&scene)
        .args(["-o", "x.png", "--filter", "nope"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown filter 'nope'"));
    let r = bin()
        .args(["render", "/no/such/scene.json", "-o", "x.png"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("/no/such/scene.json"));
    let out = temp("ok.bmp");
    let r = render(&scene, &out, |c| c);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("must end in .png or .exr"));
    assert!(!out.exists());
    // Told before the scene is read (this one does not exist), for SVG input too.
    for input in ["/no/such/scene.json", "/no/such/drawing.svg"] {
        let r = bin()
            .args(["render", input, "--coverage", "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(1));
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            err.contains("ok.bmp: the output must end in .png or .exr"),
            "{err}"
        );
        assert!(!out.exists());
    }
}

#[test]
fn filters_and_inspect() {
    let r = bin().args(["filters", "--json"]).output().unwrap();
    assert!(r.status.success());
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(
        v.as_array()
            .unwrap()
            .iter()
            .any(|f| f["name"] == "lanczos3" && f["fit_error"].as_f64().unwrap() < 1e-2)
    );
    let r = bin()
        .args(["inspect", "mitchell", "--curve", "cubic"])
        .output()
        .unwrap();
    assert!(r.status.success());
    assert!(String::from_utf8_lossy(&r.stdout).contains("pub fn solid_moments_bezier3"));
    let r = bin()
        .args(["inspect", "mitchell", "--curve", "degree-9"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
}

#[test]
fn run_time_filters_from_a_toml_file() {
    let scene = temp("rt.json");
    std::fs::write(&scene, GOOD).unwrap();
    let toml = temp("mine.toml");
    std::fs::write(
        &toml,
        "[filters.my-tent]\nseparable = { pieces = [ { from = -1, to = 0, poly = \"1 + x\" }, { from = 0, to = 1, poly = \"1 - x\" } ] }\n",
    )
    .unwrap();
    let (a, b) = (temp("rt-mine.exr"), temp("rt-tent.exr"));
    let r = render(&scene, &a, |c| {
        c.arg("--filters").arg(&toml).args(["--filter", "my-tent"])
    });
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = render(&scene, &b, |c| c.args(["--filter", "tent"]));
    assert!(r.status.success());
    let (ia, ib) = (
        image::open(&a).unwrap().into_rgba32f(),
        image::open(&b).unwrap().into_rgba32f(),
    );
    for (x, y) in ia.as_raw().iter().zip(ib.as_raw()) {
        assert!((x - y).abs() <= 1e-6, "{x} vs {y}");
    }
    // A bad run-time definition names the file and the key.
    std::fs::write(
        &toml,
        "[filters.bad]\nseparable = { family = \"bspline\", degree = \"two\" }\n",
    )
    .unwrap();
    let r = render(&scene, &a, |c| {
        c.arg("--filters").arg(&toml).args(["--filter", "bad"])
    });
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("mine.toml") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn coverage_masks_are_one_channel_and_equal_the_alpha_of_the_colour_render() {
    let scene = temp("mask.json");
    std::fs::write(&scene, GOOD).unwrap();
    let (mask, colour) = (temp("mask.exr"), temp("colour.exr"));
    let r = render(&scene, &mask, |c| {
        c.args(["--coverage", "--filter", "lanczos3"])
    });
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = render(&scene, &colour, |c| c.args(["--filter", "lanczos3"]));
    assert!(r.status.success());
    let m = exr::prelude::read_first_flat_layer_from_file(&mask).unwrap();
    assert_eq!(m.layer_data.channel_data.list.len(), 1, "one channel");
    let y: Vec<f32> = m.layer_data.channel_data.list[0]
        .sample_data
        .values_as_f32()
        .collect();
    let c = image::open(&colour).unwrap().into_rgba32f();
    let alpha: Vec<f32> = c.pixels().map(|p| p[3]).collect();
    assert_eq!(y, alpha);
    let png = temp("mask.png");
    let r = render(&scene, &png, |c| c.arg("--coverage"));
    assert!(r.status.success());
    assert_eq!(image::open(&png).unwrap().color(), image::ColorType::L8);
}

/// The RGBA channels of an OpenEXR file, pixel by pixel, as the `image` crate decodes them.
fn exr_rgba(path: &Path) -> Vec<[f32; 4]> {
    let img = image::open(path).unwrap().into_rgba32f();
    img.pixels().map(|p| p.0).collect()
}

/// `input` rendered with Mitchell's filter into the temporary file `name` (timed with
/// `--repeat` when `repeat` says), which the command must write, printing the timing line
/// exactly when timed.
fn render_mitchell(input: &Path, name: &str, repeat: Option<&str>) -> PathBuf {
    let out = temp(name);
    let _ = std::fs::remove_file(&out);
    let r = render(input, &out, |c| {
        c.args(["--filter", "mitchell"]);
        if let Some(n) = repeat {
            c.args(["--repeat", n]);
        }
        c
    });
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let timed = String::from_utf8_lossy(&r.stderr).contains("render median");
    assert_eq!(timed, repeat.is_some());
    out
}

/// The colour tests' inputs, written as files (names tagged `tag`): a native scene (a sum), an
/// SVG file of one source-over scene and one with a group's opacity; each with the library's
/// `f64` render under Mitchell's filter.
fn colour_inputs(tag: &str) -> Vec<(PathBuf, polyraster::render::Image)> {
    let scene = temp(&format!("rgba-{tag}.json"));
    std::fs::write(&scene, GOOD).unwrap();
    let solid = SVG.replace(r#"<g opacity="0.5">"#, "<g>");
    let svg_solid = temp(&format!("rgba-{tag}-solid.svg"));
    let svg_layered = temp(&format!("rgba-{tag}-layered.svg"));
    std::fs::write(&svg_solid, &solid).unwrap();
    std::fs::write(&svg_layered, SVG).unwrap();
    let k = polyraster::filters::by_name("mitchell").unwrap();
    let parsed = polyraster::scene::parse(GOOD, 7).unwrap();
    let svg = |text: &str| {
        let size = polyraster::svg::OutputSize::Original;
        let doc = polyraster::svg::parse(text.as_bytes(), None, size).unwrap();
        doc.render(k).unwrap()
    };
    vec![
        (scene, polyraster::render::render(&parsed, k).unwrap()),
        (svg_solid, svg(&solid)),
        (svg_layered, svg(SVG)),
    ]
}

#[test]
fn colour_exr_is_the_library_render_rounded_once() {
    // A native scene (a sum) and an SVG file of one source-over scene, rendered band by band
    // into `f32`, and an SVG file with a group's opacity, composited on an `f64` canvas; each
    // equal to the library's `f64` render rounded once, and so too when timed (`--repeat`).
    for (input, image) in colour_inputs("exr") {
        let expected: Vec<[f32; 4]> = image.pixels.iter().map(|p| p.map(|v| v as f32)).collect();
        assert!(expected.iter().any(|p| p[3] > 0.5) && expected.iter().any(|p| p[3] == 0.0));
        for repeat in [None, Some("2")] {
            let out = render_mitchell(&input, "rgba.exr", repeat);
            let got = exr_rgba(&out);
            assert_eq!(got.len(), expected.len(), "{}", input.display());
            for (n, (g, e)) in got.iter().zip(&expected).enumerate() {
                assert_eq!(
                    g.map(f32::to_bits),
                    e.map(f32::to_bits),
                    "{}: pixel {n}",
                    input.display()
                );
            }
        }
    }
}

#[test]
fn colour_png_is_the_library_render_converted_once() {
    // As `colour_exr_is_the_library_render_rounded_once`, into PNG: 8-bit straight RGBA, band
    // by band for the native scene and the SVG file of one source-over scene, from the `f64`
    // canvas for the SVG file with a group's opacity; each byte for byte what
    // `output::to_rgba8` makes of the library's `f64` render (half-covered pixels too).
    for (input, image) in colour_inputs("png") {
        let expected = polyraster::output::to_rgba8(&image).into_raw();
        let alphas = || expected.iter().skip(3).step_by(4);
        assert!(alphas().any(|&a| a > 0 && a < 255) && alphas().any(|&a| a == 0));
        for repeat in [None, Some("2")] {
            let out = render_mitchell(&input, "rgba.png", repeat);
            let got = image::open(&out).unwrap();
            assert_eq!(got.color(), image::ColorType::Rgba8);
            assert!(
                got.into_rgba8().into_raw() == expected,
                "{}",
                input.display()
            );
        }
    }
}

#[test]
fn scenes_writes_the_paper_scenes_as_native_files() {
    let dir = temp("scenes");
    let r = bin().arg("scenes").arg("-o").arg(&dir).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for (name, scene) in polyraster::paper::all() {
        let path = dir.join(format!("{name}.json"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(polyraster::scene::parse(&text, 7).unwrap(), scene, "{name}");
        // And each renders through the CLI.
        let out = dir.join(format!("{name}.png"));
        let r = render(&path, &out, |c| c.args(["--filter", "tent"]));
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
}

#[test]
fn repeat_prints_one_timing_line() {
    let scene = temp("timed.json");
    std::fs::write(&scene, GOOD).unwrap();
    let out = temp("timed.png");
    let r = render(&scene, &out, |c| {
        c.args(["--repeat", "3", "--threads", "2"])
    });
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let err = String::from_utf8_lossy(&r.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("render median"))
        .unwrap();
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(words[0..2], ["render", "median"], "{line}");
    assert!(words[2].parse::<f64>().unwrap() >= 0.0, "{line}");
    assert_eq!(words[3..], ["ms", "(3", "runs,", "2", "threads)"], "{line}");
    assert!(out.exists(), "the image is still written");
    let r = render(&scene, &out, |c| c.args(["--repeat", "0"]));
    assert_eq!(r.status.code(), Some(1));
}

const SVG: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 20">
  <rect x="2" y="2" width="20" height="10" fill="green" stroke="black"/>
  <g opacity="0.5"><circle cx="30" cy="10" r="6" fill="blue"/></g>
</svg>"#;

#[test]
fn renders_svg_at_the_requested_size() {
    let svg = temp("good.svg");
    std::fs::write(&svg, SVG).unwrap();
    for (args, size) in [
        (vec![], (40, 20)),
        (vec!["--width", "100"], (100, 50)),
        (vec!["--height", "30"], (60, 30)),
        (vec!["--width", "100", "--height", "30"], (60, 30)),
        (vec!["--scale", "2.5"], (100, 50)),
    ] {
        let out = temp("good-svg.png");
        let r = render(&svg, &out, |c| c.args(&args).args(["--filter", "mitchell"]));
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let img = image::open(&out).unwrap().into_rgba8();
        assert_eq!(img.dimensions(), size, "{args:?}");
        // The rectangle's inside is opaque green, the half-transparent circle's blue.
        let (w, h) = size;
        let green = img.get_pixel(w * 12 / 40, h * 7 / 20);
        assert_eq!(green.0, [0, 128, 0, 255], "{args:?}");
        let blue = img.get_pixel(w * 30 / 40, h / 2);
        assert!(
            blue[2] == 255 && (127..=128).contains(&blue[3]),
            "{args:?}: {blue:?}"
        );
    }
}

#[test]
fn bad_svg_is_one_line_exit_1_and_no_file() {
    let cases = [
        (
            "broken.svg",
            "<svg xmlns=\"http://www.w3.org/2000/svg\"",
            "not a valid SVG",
        ),
        (
            "masked.svg",
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="9" height="9"><mask id="m"><rect width="4" height="4" fill="white"/></mask><g id="layer" mask="url(#m)"><rect width="9" height="9"/></g></svg>"#,
            "group 'layer': masks are not supported",
        ),
        (
            "image.svg",
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="9" height="9"><image id="photo" width="9" height="9" href="data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="/></svg>"#,
            "image in group 'photo': images are not supported",
        ),
    ];
    for (name, text, want) in cases {
        let svg = temp(name);
        std::fs::write(&svg, text).unwrap();
        let out = temp(&format!("{name}.png"));
        let r = render(&svg, &out, |c| c);
        assert_eq!(r.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name) && err.contains(want), "{name}: {err}");
        assert!(!out.exists(), "{name}: output written");
    }
    // Size options: SVG only, and one kind at a time.
    let scene = temp("sized.json");
    std::fs::write(&scene, GOOD).unwrap();
    let r = render(&scene, &temp("sized.png"), |c| c.args(["--width", "10"]));
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--width and --height are for SVG"));
    let svg = temp("sized.svg");
    std::fs::write(&svg, SVG).unwrap();
    let r = render(&svg, &temp("sized.png"), |c| {
        c.args(["--width", "10", "--scale", "2"])
    });
    assert_eq!(r.status.code(), Some(1));
    let r = bin()
        .args(["render", "/no/such/file.svg", "-o", "x.png"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("/no/such/file.svg"));
}

#[test]
fn limits_and_mislabelled_files_are_refused_with_one_line() {
    let good = temp("limits-good.json");
    std::fs::write(&good, GOOD).unwrap();
    // A Bézier of degree 8 from (7, 1) to (1, 5).
    let nine = "[7, 1], [6, 2], [5, 1], [4, 2], [3, 1], [2, 2], [1, 1], [2, 4], [1, 5]";
    let files: Vec<(&str, Vec<u8>)> = vec![
        (
            "huge.json",
            br#"{"width": 100000, "height": 100000, "shapes": []}"#.to_vec(),
        ),
        ("nan.json", GOOD.replace("0.5", "NaN").into_bytes()),
        ("inf.json", GOOD.replace("0.5", "1e999").into_bytes()),
        (
            "degree.json",
            GOOD.replace(
                r#"[[7, 1], [7, 5], [1, 5]], "weights": [1, 0.5, 1]"#,
                &format!("[{nine}]"),
            )
            .into_bytes(),
        ),
        (
            "png-bytes.json",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe".to_vec(),
        ),
        (
            "svg-text.json",
            br#"<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"/>"#.to_vec(),
        ),
        ("json-text.svg", GOOD.as_bytes().to_vec()),
    ];
    let want = [
        "above the pixel budget",
        "invalid JSON",
        "number out of range",
        "degree 8 is above the largest supported degree 7",
        "not UTF-8 text",
        "this is XML",
        "json-text.svg",
    ];
    for ((name, bytes), want) in files.into_iter().zip(want) {
        let scene = temp(name);
        std::fs::write(&scene, bytes).unwrap();
        let out = temp(&format!("{name}.png"));
        let r = render(&scene, &out, |c| c);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name) && err.contains(want), "{name}: {err}");
        assert!(!out.exists(), "{name}: output written");
    }
    // The budget is configurable, and --scale counts: 8 × 6 = 48 pixels.
    let out = temp("limits-budget.png");
    let r = render(&good, &out, |c| c.args(["--max-pixels", "47"]));
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("8×6 (48 pixels)"));
    assert!(!out.exists());
    let r = render(&good, &out, |c| c.args(["--max-pixels", "48"]));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = render(&good, &temp("limits-scaled.png"), |c| {
        c.args(["--scale", "1e6"])
    });
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("above the pixel budget"));
    // An unwritable output path: one line, exit 1, nothing left behind.
    let r = render(&good, Path::new("/no/such/dir/out.png"), |c| c);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("/no/such/dir/out.png") && err.trim_end().lines().count() == 1);
    // An existing output is replaced whole (written beside it, then renamed), leaving no
    // temporary file in the directory.
    let dir = temp("replace").with_extension("d");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out.png");
    std::fs::write(&out, b"old contents").unwrap();
    let r = render(&good, &out, |c| c);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(image::open(&out).unwrap().width(), 8);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("out.png")]);
}

#[test]
fn fuzz_regression_an_unresolvable_crossing_is_a_clear_error() {
    // fuzz/scene_json: a self-crossing contour whose quartic has a control point at 2e12 cannot
    // be brought within 1e-6 px of cubics for the overlap resolution: one line, exit 1.
    let text = r#"{"width": 64, "height": 64, "compose": "sum", "shapes": [{"fill": [0, 0, 0, 1], "contours": [[
        {"points": [[-0.01464508627262262, 32.00000000000001], [-0.014645086272629726, -0.014645086272615515], [31.999999999999993, -0.01464508627262262]]},
        {"points": [[31.999999999999993, -0.01464508627262262], [64.01464508627262, -0.014645086272629726], [64.01464508627262, 31.999999999999993]]},
        {"points": [[64.01464508627262, 31.999999999999993], [62.96469764102339, 31.999999999999993]]},
        {"points": [[62.96469764102339, 31.999999999999993], [62.964697641023385, 1.035302358976601], [31.999999999999993, 1.0353023589766046]]},
        {"points": [[31.999999999999993, 1.0353023589766046], [1.035302358976601, 1.0353023589766117], [1999999999993, -9.860631863362975], [-9.860631863362983, -9.860631863362968], [-9.860631863362975, 32.00000000000001]]},
        {"points": [[-9.860631863362975, 32.00000000000001], [-10.64314130080006, 32.00000000000001]]}]]}]}"#;
    let scene = temp("unresolvable.json");
    std::fs::write(&scene, text).unwrap();
    let out = temp("unresolvable.png");
    let r = render(&scene, &out, |c| c);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("unresolvable.json: shape 0: a curve could not be brought"),
        "{err}"
    );
    assert!(!out.exists());
}

/// A reader that stops early (`polyraster inspect … | head`) ends the output quietly: no panic
/// message, exit code 0.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    use std::io::Read;
    let mut child = bin()
        .args(["inspect", "radial3", "--curve", "degree-7"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 100];
    child.stdout.take().unwrap().read_exact(&mut head).unwrap();
    // The pipe's reading end is closed here, with ~500 kB still to write.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(head.starts_with(b"// Generated kernels of `radial3`"));
}
