//! `cargo run --release -p polyraster-bench -- --out docs/bench`: renders the paper's scenes
//! (at scales 1 and 8) and the Ghostscript tiger (1024²: its fills, and whole with its strokes'
//! outlines as polyraster's SVG route makes them) with every standard filter, serial and
//! parallel, coverage-only and RGBA, and the same geometry with tiny-skia, zeno and
//! vello_common, all in one run; prints a markdown table (median times and ratios to tiny-skia
//! and vello_common) and writes it with plots under `--out`.
//!
//! polyraster's coverage masks are stored as f32 (each value summed in f64 and rounded once;
//! `render::render_mask_prepared_into::<f32>`), the box mask also as f64 and as u8 (the peers'
//! storage), on rows of their own.
//!
//! Timing: paths are built once outside the timing (for polyraster: the scene prepared once by
//! `render::PreparedScene` — crossing contours resolved, which none of these scenes need, the
//! segments converted to the cutter's curves and the fill-rule weights settled — whose time is
//! reported on its own row, "polyraster (preparation)"); a sample is one or more back-to-back
//! renders (clearing the target and drawing every shape into it) lasting at least 5 ms, after
//! 20 ms of untimed ones (in interleaved rounds, before every sample); the reported time is the
//! median of the samples' per-render times.
//! One thread and two are timed in alternated blocks of samples, each after 100 ms of untimed
//! renders. The box coverage against the peers is also timed with every renderer alternating
//! between the scene and a copy moved by [`SHIFT`] (rows "… (moving)"), where no renderer's
//! time profits from its branches being learned over one scene's repeated renders.

mod memory;
mod peers;
mod plots;
mod tiger;

use clap::Parser;
use polyraster::curve::Point;
use polyraster::kernel::FilterKernels;
use polyraster::scene::Scene;
use std::time::Instant;

#[derive(Parser)]
#[command(about = "polyraster against tiny-skia, zeno and vello_common")]
struct Args {
    /// Directory for report.md and the plots.
    #[arg(long, default_value = "docs/bench")]
    out: std::path::PathBuf,
    /// Filters to time (comma-separated; default: every standard filter).
    #[arg(long, value_delimiter = ',')]
    filters: Vec<String>,
    /// Scales of the paper's scenes.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 8.0])]
    scales: Vec<f64>,
    /// Samples per measurement (the median is reported).
    #[arg(long, default_value_t = 7)]
    samples: usize,
    /// Scenes to time (comma-separated names, e.g. `fig6_star,tiger`; default: all).
    #[arg(long, value_delimiter = ',')]
    scenes: Vec<String>,
    /// Leave out the tiger (its fills, and stroked).
    #[arg(long)]
    no_tiger: bool,
    /// Write the tiger's fills at 1024² as a native scene file and exit (for profiling with
    /// `polyraster render … --repeat N`).
    #[arg(long, value_name = "FILE")]
    dump_tiger: Option<std::path::PathBuf>,
    /// Measure only the peak memory of the 4096² tiger's coverage and RGBA renders (writes memory.md).
    #[arg(long)]
    memory_only: bool,
    /// One route of the memory measurement, in this process (run by the bench itself).
    #[arg(long, hide = true, value_name = "ROUTE")]
    memory_probe: Option<String>,
}

/// Measures the peak memory of the tiger's coverage and RGBA renders ([`memory`]) and writes
/// `memory.md` into `out`.
fn write_memory(out: &std::path::Path) {
    let section = memory::section(&memory::measure());
    std::fs::create_dir_all(out).expect("output directory");
    std::fs::write(out.join("memory.md"), &section).expect("write memory.md");
    println!("{section}");
}

/// The ratios of one filter's coverage renders of one scene, each the median over the rounds
/// of the thread comparison of a ratio between blocks timed side by side in that round (so
/// that a slow spell of the machine, longer than a round, falls on both sides of a ratio).
#[derive(Clone, Debug)]
pub struct Ratios {
    pub scene: String,
    pub scale: f64,
    pub filter: String,
    /// One thread's time over two threads'.
    pub speed_up: f64,
    /// One thread's time over the box filter's, timed in a block right after it (1 for box).
    pub over_box: f64,
}

/// The box coverage's time over the peers' on one scene, each ratio the median over the
/// interleaved rounds of the ratio of the two samples in a round.
#[derive(Clone, Debug)]
pub struct Headline {
    pub scene: String,
    pub scale: f64,
    /// Stored as f32, f64, u8 (rows) over tiny-skia's, zeno's, vello_common's (columns).
    pub over: [[f64; 3]; 3],
    /// The f32 mask's over tiny-skia's, zeno's, vello_common's, every renderer alternating
    /// between the scene and its copy moved by [`SHIFT`].
    pub moving: [f64; 3],
}

/// How closely a peer's coverage matches polyraster's exact box coverage (same geometry?).
#[derive(Clone, Debug)]
pub struct Agreement {
    pub scene: String,
    pub scale: f64,
    pub renderer: String,
    /// Mean and max |peer − polyraster box| coverage, in units of 1/255.
    pub mean: f64,
    pub max: f64,
}

/// One measured configuration.
#[derive(Clone, Debug)]
pub struct Row {
    pub scene: String,
    pub scale: f64,
    pub pixels: usize,
    pub segments: usize,
    pub renderer: String,
    pub filter: String,
    pub coverage: bool,
    pub threads: usize,
    pub ms: f64,
}

/// A rayon pool that, when dropped, waits until its workers have exited.
struct Pool {
    pool: Option<rayon::ThreadPool>,
    alive: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Pool {
    fn new(threads: usize) -> Pool {
        use std::sync::atomic::Ordering::SeqCst;
        let alive = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(threads));
        let exits = alive.clone();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .exit_handler(move |_| {
                exits.fetch_sub(1, SeqCst);
            })
            .build()
            .expect("thread pool");
        Pool {
            pool: Some(pool),
            alive,
        }
    }

    fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        self.pool.as_ref().expect("alive").install(f)
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        drop(self.pool.take());
        while self.alive.load(std::sync::atomic::Ordering::SeqCst) > 0 {
            std::thread::sleep(std::time::Duration::from_micros(100));
        }
    }
}

/// Median per-call time of `f` in milliseconds.
fn time(samples: usize, f: impl FnMut()) -> f64 {
    median(self::samples(samples, WARM, f))
}

/// The headline's interleaved rounds (box coverage against the peers) per `--samples`: each
/// round is about 150 ms (six renderers, each warmed and timed), so more of them cost little and
/// steady the medians of the ratios.
const HEADLINE_ROUNDS: usize = 3;

/// Rounds of the thread comparison, each a block of samples on one thread, then a block on two,
/// for every filter in turn (see the filter loop in `main`).
const BLOCKS: usize = 5;

/// One filter's renders of one scene in one mode over the rounds of the thread comparison:
/// all samples on one thread and on two, and per round the speed-up and (coverage of filters
/// other than box) the time over the box's.
#[derive(Default)]
struct Timed {
    per: [Vec<f64>; 2],
    speed_ups: Vec<f64>,
    over_box: Vec<f64>,
}

/// Untimed calls before a measurement's samples, in seconds (at least two calls).
const WARM: f64 = 0.02;

/// [`WARM`] for a block of the thread comparison: after a block on the other thread count, on
/// a fresh pool, the tiger's box render took 9.6–14 ms on one thread and 5.7–9.3 ms on two over
/// the next 20 ms of renders here, and a steady 9.3–9.6 and 5.4–5.5 after 100 ms.
const WARM_BLOCK: f64 = 0.1;

/// `samples` per-call times of `f` in milliseconds, after untimed calls for `warm` seconds
/// (two at least): each sample one or more calls lasting at least 5 ms in all.
fn samples(samples: usize, warm: f64, mut f: impl FnMut()) -> Vec<f64> {
    let start = Instant::now();
    f();
    while start.elapsed().as_secs_f64() < warm {
        f();
    }
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64();
    let reps = ((0.005 / once.max(1e-9)).ceil() as usize).clamp(1, 10_000);
    (0..samples)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..reps {
                f();
            }
            start.elapsed().as_secs_f64() * 1e3 / reps as f64
        })
        .collect()
}

/// The median of some times.
fn median(mut per: Vec<f64>) -> f64 {
    per.sort_by(f64::total_cmp);
    per[per.len() / 2]
}

/// Median per-call times of several functions in milliseconds, measured in interleaved
/// rounds (each sample of every function in turn), so that the machine's slow spells, which
/// last longer than a round, fall on all of them alike and their ratios hold.
fn time_interleaved(samples: usize, fs: &mut [&mut dyn FnMut()]) -> Vec<f64> {
    samples_interleaved(samples, fs)
        .into_iter()
        .map(median)
        .collect()
}

/// The median over the rounds of [`samples_interleaved`] of the ratio of `a`'s sample to `b`'s
/// in the same round.
fn round_ratio(a: &[f64], b: &[f64]) -> f64 {
    median(a.iter().zip(b).map(|(a, b)| a / b).collect())
}

/// Untimed calls of a function in each interleaved round ([`samples_interleaved`]) before its
/// sample, in seconds (at least [`WARM_CALLS`] calls).
///
/// Without them a round timed each renderer from the state the one before it had left, and
/// polyraster, timed right after vello_common, paid for it: Fig. 6 top at scale 8 rendered in
/// 0.31 ms a render in those samples against 0.23 ms in its one-thread blocks, the tiger in 3.52
/// against 3.07 ms (one run, one process). Timed render by render after 10 ms of another
/// renderer, polyraster's renders of Fig. 6 top started at 0.36–0.55 ms and took about 15
/// renders (4 ms) to settle at 0.23, zeno's two or three; after 10 ms of polyraster's own
/// renders into another target they started settled (after an 8 MiB `fill`, in one of two
/// runs); a chain of scalar
/// multiplications timed the same way ran at one speed throughout (so not the clock). What
/// settles is the processor's learning of the branches of one scene's renders: renders
/// alternating with those of a copy moved by [`SHIFT`] never settle (0.32 ms a render, the
/// moving rounds of `main`), and that cost falls on the accumulator's drain, not on the
/// cutting (`perf`, in a slow spell of the host: the drain 0.16 → 0.31 ms a render, the cutting
/// 0.40 → 0.39). Each renderer is now timed settled,
/// as in the blocks, and still in interleaved rounds; the moving rounds time the other case.
const WARM_ROUND: f64 = 0.02;

/// Fewest untimed calls before a sample in an interleaved round ([`WARM_ROUND`]).
const WARM_CALLS: usize = 3;

/// Per function, its per-call times in milliseconds in each of the interleaved rounds of
/// [`time_interleaved`], each sample after the function's untimed calls ([`WARM_ROUND`]).
fn samples_interleaved(samples: usize, fs: &mut [&mut dyn FnMut()]) -> Vec<Vec<f64>> {
    let reps: Vec<usize> = fs
        .iter_mut()
        .map(|f| {
            f();
            let start = Instant::now();
            f();
            let once = start.elapsed().as_secs_f64();
            ((0.005 / once.max(1e-9)).ceil() as usize).clamp(1, 10_000)
        })
        .collect();
    let mut per = vec![Vec::with_capacity(samples); fs.len()];
    for _ in 0..samples {
        for ((f, &n), per) in fs.iter_mut().zip(&reps).zip(&mut per) {
            let warm = Instant::now();
            let mut calls = 0;
            while calls < WARM_CALLS || warm.elapsed().as_secs_f64() < WARM_ROUND {
                f();
                calls += 1;
            }
            let start = Instant::now();
            for _ in 0..n {
                f();
            }
            per.push(start.elapsed().as_secs_f64() * 1e3 / n as f64);
        }
    }
    per
}

/// How far [`shifted`] moves a scene: a fraction of a pixel on each axis, so that every
/// crossing of the grid falls elsewhere.
pub const SHIFT: Point = [0.37, 0.26];

/// The scene moved by `d` (its gradients with it).
fn shifted(scene: &Scene, d: Point) -> Scene {
    let mut out = scene.clone();
    let moved = |p: Point| [p[0] + d[0], p[1] + d[1]];
    for shape in &mut out.shapes {
        if let polyraster::scene::Fill::Linear { origin, .. } = &mut shape.fill {
            *origin = moved(*origin);
        }
        for seg in shape.contours.iter_mut().flatten() {
            *seg = seg.map(moved);
        }
    }
    out
}

/// polyraster's box coverage of a prepared scene into `mask`, stored as `T`.
fn box_mask<T: polyraster::output::Sample>(
    prepared: &polyraster::render::PreparedScene,
    mask: &mut Vec<T>,
) {
    mask_with(prepared, polyraster::filters::BOX, mask)
}

/// [`box_mask`] with any filter's kernels.
fn mask_with<T: polyraster::output::Sample>(
    prepared: &polyraster::render::PreparedScene,
    kernels: &dyn FilterKernels,
    mask: &mut Vec<T>,
) {
    polyraster::render::render_mask_prepared_into(prepared, kernels, mask);
    std::hint::black_box(&*mask);
}

fn segments(scene: &Scene) -> usize {
    scene
        .shapes
        .iter()
        .map(|s| s.contours.iter().map(Vec::len).sum::<usize>())
        .sum()
}

struct Case {
    name: String,
    scale: f64,
    scene: Scene,
}

fn main() {
    let args = Args::parse();
    if let Some(route) = &args.memory_probe {
        memory::probe(route);
        return;
    }
    if args.memory_only {
        write_memory(&args.out);
        return;
    }
    if let Some(path) = &args.dump_tiger {
        std::fs::write(path, polyraster::scene::to_json(&tiger::scene(1024))).expect("write");
        return;
    }
    let filters: Vec<&'static dyn FilterKernels> = if args.filters.is_empty() {
        polyraster::filters::standard().to_vec()
    } else {
        args.filters
            .iter()
            .map(|n| {
                polyraster::filters::by_name(n).unwrap_or_else(|| panic!("unknown filter {n}"))
            })
            .collect()
    };
    let mut cases = Vec::new();
    for &scale in &args.scales {
        for (name, scene) in polyraster::paper::all() {
            // The shapes alone: the peers draw no background.
            let scene = Scene {
                background: [0.0; 4],
                ..scene.scaled(scale)
            };
            cases.push(Case {
                name: name.to_string(),
                scale,
                scene,
            });
        }
    }
    if !args.no_tiger {
        cases.push(Case {
            name: "tiger".into(),
            scale: 1.0,
            scene: tiger::scene(1024),
        });
        cases.push(Case {
            name: "tiger_stroked".into(),
            scale: 1.0,
            scene: tiger::with_strokes(1024),
        });
    }
    if !args.scenes.is_empty() {
        cases.retain(|c| args.scenes.contains(&c.name));
    }
    // One pool alive at a time, made for each measurement: with several rayon pools alive in
    // one process (idle workers of the others), a 2-thread pool often ran no faster than a
    // 1-thread one on renders of a millisecond or two, which the same renders from the CLI
    // (one pool) did not show.
    // A dropped pool's workers wind down asynchronously (spinning a little first), so each
    // pool is waited out when dropped: otherwise the next measurements (often the peers', of
    // a fraction of a millisecond) shared the cores with them.
    let pool = Pool::new;
    let mut rows = Vec::new();
    let (mut agreement, mut ratios, mut headlines) = (Vec::new(), Vec::new(), Vec::new());
    for case in &cases {
        // Resolved on a pool of its own, waited out (not the global pool, whose workers
        // would spin beside the first measurements).
        let resolved = pool(2)
            .install(|| polyraster::render::resolve_scene(&case.scene))
            .expect("resolves");
        let s = &resolved;
        let prepared = pool(2).install(|| polyraster::render::PreparedScene::resolved(s));
        let row = |renderer: &str, filter: &str, coverage: bool, threads: usize, ms: f64| Row {
            scene: case.name.clone(),
            scale: case.scale,
            pixels: s.width * s.height,
            segments: segments(s),
            renderer: renderer.into(),
            filter: filter.into(),
            coverage,
            threads,
            ms,
        };
        eprintln!(
            "{} ×{} ({}×{}, {} segments)",
            case.name,
            case.scale,
            s.width,
            s.height,
            segments(s)
        );
        // Box coverage, one thread, against the peers' coverage: interleaved (each round times
        // every renderer once), the headline ratios. Coverage masks stored as f32 (every value
        // summed in f64 and rounded once): four bytes a pixel against the peers' one; the f64
        // mask too. All on one worker thread (the peers are single-threaded).
        let ts = peers::TinySkia::new(s);
        let (mut mask, mut pixmap) = (ts.mask(), ts.pixmap());
        let z = peers::Zeno::new(s);
        let (mut target, mut rgba, mut scratch) = (
            vec![0u8; s.width * s.height],
            vec![0u8; 4 * s.width * s.height],
            Vec::new(),
        );
        let v = peers::Vello::new(s);
        let mut generator = v.generator();
        let mut storage = vello_common::strip_generator::StripStorage::default();
        let with_box = filters.iter().any(|k| k.info().name == "box");
        let (mut mask32, mut mask64, mut mask8) =
            (Vec::<f32>::new(), Vec::<f64>::new(), Vec::<u8>::new());
        let mut vtarget = vec![0u8; s.width * s.height];
        // The same, each renderer alternating between the scene and a copy moved by a fraction
        // of a pixel (`SHIFT`), so that no renderer's timing profits from the processor's
        // branch predictor learning one scene's branches over its repeated renders.
        let moved = shifted(s, SHIFT);
        let (ts2, z2, v2) = (
            peers::TinySkia::new(&moved),
            peers::Zeno::new(&moved),
            peers::Vello::new(&moved),
        );
        let prepared2 = pool(2).install(|| polyraster::render::PreparedScene::resolved(&moved));
        let mut rounds = |moving: bool| {
            pool(1).install(|| {
                // Whether a renderer's next render is of the moved copy.
                let next = |odd: &mut bool| {
                    *odd = moving && !*odd;
                    *odd
                };
                let mut odd = [false; 6];
                let [o0, o1, o2, o3, o4, o5] = &mut odd;
                let mut ts_cov = || match next(o0) {
                    false => ts.coverage(&mut mask),
                    true => ts2.coverage(&mut mask),
                };
                let mut z_cov = || match next(o1) {
                    false => z.coverage(&mut target, &mut scratch),
                    true => z2.coverage(&mut target, &mut scratch),
                };
                let mut v_cov = || match next(o2) {
                    false => v.coverage(&mut vtarget, &mut generator, &mut storage),
                    true => v2.coverage(&mut vtarget, &mut generator, &mut storage),
                };
                let scenes = [&prepared, &prepared2];
                let mut p32 = || box_mask(scenes[next(o3) as usize], &mut mask32);
                let mut p64 = || box_mask(scenes[next(o4) as usize], &mut mask64);
                let mut p8 = || box_mask(scenes[next(o5) as usize], &mut mask8);
                let mut fs: Vec<&mut dyn FnMut()> = vec![&mut ts_cov, &mut z_cov, &mut v_cov];
                if with_box {
                    fs.push(&mut p32);
                    // The f64 and u8 masks of the one scene only.
                    if !moving {
                        fs.push(&mut p64);
                        fs.push(&mut p8);
                    }
                }
                samples_interleaved(HEADLINE_ROUNDS * args.samples, &mut fs)
            })
        };
        let (headline, moving) = (rounds(false), rounds(true));
        let ms: Vec<f64> = headline.iter().cloned().map(median).collect();
        let moving_ms: Vec<f64> = moving.iter().cloned().map(median).collect();
        rows.push(row("tiny-skia", "-", true, 1, ms[0]));
        rows.push(row("zeno", "-", true, 1, ms[1]));
        rows.push(row("vello_common", "-", true, 1, ms[2]));
        rows.push(row("tiny-skia (moving)", "-", true, 1, moving_ms[0]));
        rows.push(row("zeno (moving)", "-", true, 1, moving_ms[1]));
        rows.push(row("vello_common (moving)", "-", true, 1, moving_ms[2]));
        if with_box {
            rows.push(row("polyraster (with peers)", "box", true, 1, ms[3]));
            rows.push(row("polyraster (f64 mask)", "box", true, 1, ms[4]));
            rows.push(row("polyraster (u8 mask)", "box", true, 1, ms[5]));
            rows.push(row("polyraster (moving)", "box", true, 1, moving_ms[3]));
            headlines.push(Headline {
                scene: case.name.clone(),
                scale: case.scale,
                over: std::array::from_fn(|k| {
                    std::array::from_fn(|peer| round_ratio(&headline[3 + k], &headline[peer]))
                }),
                moving: std::array::from_fn(|peer| round_ratio(&moving[3], &moving[peer])),
            });
        }
        // The peers' RGBA.
        rows.push(row(
            "tiny-skia",
            "-",
            false,
            1,
            time(args.samples, || ts.rgba(&mut pixmap)),
        ));
        rows.push(row(
            "zeno",
            "-",
            false,
            1,
            time(args.samples, || z.rgba(&mut rgba, &mut scratch)),
        ));
        rows.push(row(
            "vello_common",
            "-",
            false,
            1,
            time(args.samples, || {
                v.rgba(&mut rgba, &mut generator, &mut storage)
            }),
        ));
        // Same geometry: each peer's coverage against the exact box coverage.
        let exact = pool(2)
            .install(|| polyraster::render::render_mask(s, polyraster::filters::BOX))
            .expect("renders");
        ts.coverage(&mut mask);
        let tsc: Vec<u8> = mask.data().to_vec();
        z.coverage(&mut target, &mut scratch);
        let zc = target.clone();
        v.coverage(&mut target, &mut generator, &mut storage);
        for (name, cov) in [
            ("tiny-skia", &tsc),
            ("zeno", &zc),
            ("vello_common", &target),
        ] {
            let d: Vec<f64> = exact
                .iter()
                .zip(cov.iter())
                .map(|(e, c)| (e.clamp(0.0, 1.0) * 255.0 - f64::from(*c)).abs())
                .collect();
            agreement.push(Agreement {
                scene: case.name.clone(),
                scale: case.scale,
                renderer: name.into(),
                mean: d.iter().sum::<f64>() / d.len() as f64,
                max: d.iter().copied().fold(0.0, f64::max),
            });
        }
        // polyraster: the preparation once (reported on its own), then renders into one
        // target, like the peers.
        let prep_ms = pool(1).install(|| {
            time(args.samples, || {
                std::hint::black_box(polyraster::render::PreparedScene::resolved(s));
            })
        });
        rows.push(row("polyraster (preparation)", "-", true, 1, prep_ms));
        // One thread against two in alternated blocks (`BLOCKS` rounds of a block on a fresh
        // pool of each size, and for the coverage of filters other than box, a block of the
        // box's coverage on one thread), each count's time the median of all its samples,
        // each ratio (speed-up, time over the box's) the median over the rounds of the ratio
        // of the blocks' medians in that round. Each round goes through every filter, so that
        // a filter's rounds lie seconds apart: the VM's slow spells, which last a second or
        // more, fall on both sides of a ratio alike or on one of its rounds, not on all of
        // them. Each block starts with 100 ms of untimed renders (`WARM_BLOCK`): with less,
        // whole two-thread blocks ran at one-thread speed now and then. A block has three
        // samples at least: the median of two is the slower of the two, and a two-thread render
        // is slowed by a hiccup of either core (Fig. 5 at scale 8, Mitchell: two threads 1.38×
        // and 1.40× faster than one in two runs with two samples a block, 1.70–1.79× in three
        // with three, and 1.70–1.79× from the command line).
        let (mut mask, mut image) = (Vec::<f32>::new(), polyraster::render::Image::default());
        let mut timed: Vec<[Timed; 2]> = filters.iter().map(|_| Default::default()).collect();
        for round in 0..BLOCKS {
            for (k, timed) in filters.iter().zip(&mut timed) {
                for (coverage, timed) in [true, false].into_iter().zip(timed) {
                    let paired = coverage && k.info().name != "box";
                    let mut block = |kernels: &dyn FilterKernels, threads: usize| {
                        let n = args.samples.div_ceil(BLOCKS).max(3);
                        pool(threads).install(|| {
                            samples(n, WARM_BLOCK, || {
                                if coverage {
                                    polyraster::render::render_mask_prepared_into(
                                        &prepared, kernels, &mut mask,
                                    );
                                } else {
                                    polyraster::render::render_prepared_into(
                                        &prepared, kernels, &mut image,
                                    );
                                }
                                std::hint::black_box((&mask, &image));
                            })
                        })
                    };
                    let (one, two) = (block(*k, 1), block(*k, 2));
                    let one_ms = median(one.clone());
                    timed.speed_ups.push(one_ms / median(two.clone()));
                    if paired {
                        let box_ms = median(block(polyraster::filters::BOX, 1));
                        timed.over_box.push(one_ms / box_ms);
                    }
                    timed.per[0].extend(one);
                    timed.per[1].extend(two);
                }
            }
            eprintln!("  round {} of {BLOCKS} done", round + 1);
        }
        for (k, timed) in filters.iter().zip(timed) {
            for (coverage, timed) in [true, false].into_iter().zip(timed) {
                let Timed {
                    per,
                    speed_ups,
                    over_box,
                } = timed;
                for (threads, per) in [1, 2].into_iter().zip(per) {
                    rows.push(row(
                        "polyraster",
                        k.info().name,
                        coverage,
                        threads,
                        median(per),
                    ));
                }
                if coverage {
                    ratios.push(Ratios {
                        scene: case.name.clone(),
                        scale: case.scale,
                        filter: k.info().name.into(),
                        speed_up: median(speed_ups),
                        over_box: if over_box.is_empty() {
                            1.0
                        } else {
                            median(over_box)
                        },
                    });
                }
            }
        }
        // The interpreted (run-time) path, for Fig. 5, in interleaved rounds with the
        // generated kernels of the same filter.
        if case.name == "fig5_fan" {
            for name in ["box", "mitchell"] {
                let f = polyraster::library::standard_filter(name).expect("filter");
                let interp = polyraster::interp::Interpreted::new(&f);
                let generated = polyraster::filters::by_name(name).expect("a standard filter");
                let mut other = Vec::<f32>::new();
                let ms = pool(1).install(|| {
                    let mut g = || mask_with(&prepared, generated, &mut mask);
                    let mut i = || mask_with(&prepared, &interp, &mut other);
                    time_interleaved(args.samples, &mut [&mut g, &mut i])
                });
                rows.push(row("polyraster (generated)", name, true, 1, ms[0]));
                rows.push(row("polyraster (interpreted)", name, true, 1, ms[1]));
            }
        }
    }
    // Time against pixel count: Fig. 5 at more scales, box, coverage, one thread.
    let mut by_pixels = Vec::new();
    for scale in [1.0, 2.0, 4.0, 8.0, 16.0] {
        let fig5 = polyraster::paper::fig5_fan().scaled(scale);
        let s = pool(1)
            .install(|| polyraster::render::resolve_scene(&fig5))
            .expect("resolves");
        let prepared = pool(1).install(|| polyraster::render::PreparedScene::resolved(&s));
        let mut target: Vec<f32> = Vec::new();
        let ms = pool(1).install(|| {
            time(args.samples.min(5), || {
                polyraster::render::render_mask_prepared_into(
                    &prepared,
                    polyraster::filters::BOX,
                    &mut target,
                );
                std::hint::black_box(&target);
            })
        });
        let ts = peers::TinySkia::new(&s);
        let mut mask = ts.mask();
        let tms = time(args.samples.min(5), || ts.coverage(&mut mask));
        by_pixels.push((s.width * s.height, ms, tms));
    }
    let report = plots::report(&rows, (&headlines, &ratios), &agreement, &by_pixels);
    std::fs::create_dir_all(&args.out).expect("output directory");
    std::fs::write(args.out.join("report.md"), &report).expect("write report");
    plots::write_all(&rows, &by_pixels, &args.out).expect("plots");
    println!("{report}");
    write_memory(&args.out);
}
