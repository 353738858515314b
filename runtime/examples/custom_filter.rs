//! A filter defined in user code with `filter!()` — the tent, written out by hand as two
//! polynomial pieces — rendering a scene file to an image:
//!
//! `cargo run --release --example custom_filter -- SCENE.json OUT.png`
//!
//! The kernels are generated at build time from the inline definition; they are the same
//! kernels as the built-in `tent`'s, so the image equals `polyraster render --filter tent`.

use polyraster::kernel::FilterKernels;

static HAND_TENT: &dyn FilterKernels = &polyraster::filter!(hand_tent {
    description = "tent written out by hand",
    separable = { pieces = [ { from = -1, to = 0, poly = "1 + x" },
                             { from = 0, to = 1, poly = "1 - x" } ] },
});

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, out] = args.as_slice() else {
        eprintln!("usage: custom_filter SCENE.json OUT.png");
        return std::process::ExitCode::FAILURE;
    };
    let run = || -> Result<(), String> {
        let text = std::fs::read_to_string(scene).map_err(|e| format!("{scene}: {e}"))?;
        let parsed = polyraster::scene::parse(&text, HAND_TENT.info().max_curve_degree)
            .map_err(|e| format!("{scene}: {e}"))?;
        let img =
            polyraster::render::render(&parsed, HAND_TENT).map_err(|e| format!("{scene}: {e}"))?;
        polyraster::output::write_image(&img, std::path::Path::new(out))
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("custom_filter: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
