//! SVG linear gradients (pad, reflect, repeat; varying stop opacity; a hard stop; a skewed
//! `gradientTransform`) rendered with the box filter against an independent per-pixel
//! reference, within 1e-6 per channel.
//!
//! The reference integrates the premultiplied gradient colour over each pixel's part of the
//! rectangle, written from the SVG definition alone: the gradient parameter
//! `u = ((G⁻¹ p − p1) · d) / |d|²`, the spread method folding `u` into `[0, 1]`, linear
//! interpolation of straight RGBA between stops, then premultiplication (quadratic in `u`
//! where the opacity varies). Along a row, `x` is cut where `u` crosses a stop and each part
//! integrated by 3-point Gauss–Legendre (exact for the quadratic); the row integral is a cubic
//! in `y` between the heights where a stop line crosses the pixel's vertical sides, so the
//! pixel's `y` range is cut there and integrated by 3-point Gauss–Legendre too. Every number
//! in the SVG is exact in `f32`, so usvg's parsing rounds nothing. Tent and Mitchell–Netravali
//! (exact piecewise polynomials of unit integral) keep the total mass of every channel.

use polyraster::filters::{BOX, MITCHELL, TENT};
use polyraster::svg::{self, OutputSize};

const SIZE: usize = 32;
/// The rectangle `x0, y0, x1, y1`.
const RECT: [f64; 4] = [3.25, 2.5, 28.25, 29.25];
const FILL_OPACITY: f64 = 0.5;
/// `gradientTransform="matrix(a b c d e f)"`.
const G: [f64; 6] = [0.75, 0.25, -0.5, 1.0, 2.0, 3.0];
const P1: [f64; 2] = [4.0, 6.0];
const P2: [f64; 2] = [12.0, 10.0];

struct Stop {
    offset: f64,
    rgb: [u8; 3],
    opacity: f64,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Spread {
    Pad,
    Reflect,
    Repeat,
}

fn svg_text(spread: Spread, stops: &[Stop]) -> String {
    let stops: String = stops
        .iter()
        .map(|s| {
            format!(
                r##"<stop offset="{}" stop-color="#{:02x}{:02x}{:02x}" stop-opacity="{}"/>"##,
                s.offset, s.rgb[0], s.rgb[1], s.rgb[2], s.opacity
            )
        })
        .collect();
    let spread = match spread {
        Spread::Pad => "pad",
        Spread::Reflect => "reflect",
        Spread::Repeat => "repeat",
    };
    let g = G.map(|v| v.to_string()).join(" ");
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{SIZE}" height="{SIZE}">
  <linearGradient id="lg" gradientUnits="userSpaceOnUse" x1="{}" y1="{}" x2="{}" y2="{}"
      spreadMethod="{spread}" gradientTransform="matrix({g})">{stops}</linearGradient>
  <rect x="{}" y="{}" width="{}" height="{}" fill="url(#lg)" fill-opacity="{FILL_OPACITY}"/>
</svg>"#,
        P1[0],
        P1[1],
        P2[0],
        P2[1],
        RECT[0],
        RECT[1],
        RECT[2] - RECT[0],
        RECT[3] - RECT[1],
    )
}

/// `u(x, y) = a x + b y + c`.
fn parameter() -> [f64; 3] {
    // G⁻¹ p = M (p − (e, f)) with M the inverse of [[a, c], [b, d]].
    let [a, b, c, d, e, f] = G;
    let det = a * d - b * c;
    let m = [d / det, -c / det, -b / det, a / det]; // rows: [m0 m1; m2 m3]
    let dir = [P2[0] - P1[0], P2[1] - P1[1]];
    let len2 = dir[0] * dir[0] + dir[1] * dir[1];
    // q = M p − M (e, f); u = (q − p1) · dir / len2.
    let qx = [m[0], m[1], -(m[0] * e + m[1] * f)];
    let qy = [m[2], m[3], -(m[2] * e + m[3] * f)];
    [
        (qx[0] * dir[0] + qy[0] * dir[1]) / len2,
        (qx[1] * dir[0] + qy[1] * dir[1]) / len2,
        ((qx[2] - P1[0]) * dir[0] + (qy[2] - P1[1]) * dir[1]) / len2,
    ]
}

/// Premultiplied RGBA at gradient parameter `u`.
fn colour(u: f64, spread: Spread, stops: &[Stop]) -> [f64; 4] {
    let t = match spread {
        Spread::Pad => u,
        Spread::Repeat => u - u.floor(),
        Spread::Reflect => {
            let m = u - 2.0 * (u / 2.0).floor();
            if m > 1.0 { 2.0 - m } else { m }
        }
    };
    let straight = |s: &Stop| -> [f64; 4] {
        [
            f64::from(s.rgb[0]) / 255.0,
            f64::from(s.rgb[1]) / 255.0,
            f64::from(s.rgb[2]) / 255.0,
            s.opacity * FILL_OPACITY,
        ]
    };
    let c = if t <= stops[0].offset {
        straight(&stops[0])
    } else if t >= stops[stops.len() - 1].offset {
        straight(&stops[stops.len() - 1])
    } else {
        let k = (0..stops.len() - 1)
            .find(|&k| t >= stops[k].offset && t < stops[k + 1].offset)
            .unwrap();
        let (s0, s1) = (&stops[k], &stops[k + 1]);
        let w = (t - s0.offset) / (s1.offset - s0.offset);
        let (a, b) = (straight(s0), straight(s1));
        std::array::from_fn(|ch| a[ch] + w * (b[ch] - a[ch]))
    };
    [c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]]
}

/// The values of `u` where the colour has a kink, within `[lo, hi]`.
fn breaks(lo: f64, hi: f64, spread: Spread, stops: &[Stop]) -> Vec<f64> {
    let mut out = Vec::new();
    let offs: Vec<f64> = stops.iter().map(|s| s.offset).collect();
    match spread {
        Spread::Pad => out.extend(&offs),
        _ => {
            let mut p = lo.floor() - 1.0;
            while p <= hi + 1.0 {
                for &o in &offs {
                    out.push(p + o);
                    out.push(p + 1.0 - o);
                }
                out.push(p);
                p += 1.0;
            }
        }
    }
    out.retain(|&v| v > lo && v < hi);
    out.sort_by(f64::total_cmp);
    out
}

const GAUSS: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// `∫_lo^hi f`, cut at `cuts` (sorted, inside), 3-point Gauss–Legendre on each part.
fn integrate(lo: f64, hi: f64, cuts: &[f64], f: impl Fn(f64) -> [f64; 4]) -> [f64; 4] {
    let mut sum = [0.0; 4];
    let mut pts = vec![lo];
    pts.extend(cuts.iter().copied().filter(|&c| c > lo && c < hi));
    pts.push(hi);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        for (x, wt) in GAUSS {
            let v = f(m + h * x);
            for ch in 0..4 {
                sum[ch] += wt * h * v[ch];
            }
        }
    }
    sum
}

fn reference(spread: Spread, stops: &[Stop]) -> Vec<[f64; 4]> {
    let [a, b, c] = parameter();
    let mut out = vec![[0.0; 4]; SIZE * SIZE];
    for j in 0..SIZE {
        for i in 0..SIZE {
            let (xa, xb) = ((i as f64).max(RECT[0]), ((i + 1) as f64).min(RECT[2]));
            let (ya, yb) = ((j as f64).max(RECT[1]), ((j + 1) as f64).min(RECT[3]));
            if xa >= xb || ya >= yb {
                continue;
            }
            let us = [
                a * xa + b * ya,
                a * xb + b * ya,
                a * xa + b * yb,
                a * xb + b * yb,
            ]
            .map(|v| v + c);
            let (ulo, uhi) = (
                us.iter().copied().fold(f64::INFINITY, f64::min),
                us.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
            let ks = breaks(ulo - 1e-9, uhi + 1e-9, spread, stops);
            // Heights where a stop line crosses x = xa or x = xb.
            let mut ycuts: Vec<f64> = Vec::new();
            if b != 0.0 {
                for &k in &ks {
                    for x in [xa, xb] {
                        ycuts.push((k - a * x - c) / b);
                    }
                }
            }
            ycuts.sort_by(f64::total_cmp);
            out[j * SIZE + i] = integrate(ya, yb, &ycuts, |y| {
                let xcuts: Vec<f64> = if a != 0.0 {
                    let mut v: Vec<f64> = ks.iter().map(|&k| (k - b * y - c) / a).collect();
                    v.sort_by(f64::total_cmp);
                    v
                } else {
                    Vec::new()
                };
                integrate(xa, xb, &xcuts, |x| colour(a * x + b * y + c, spread, stops))
            });
        }
    }
    out
}

fn stop(offset: f64, rgb: [u8; 3], opacity: f64) -> Stop {
    Stop {
        offset,
        rgb,
        opacity,
    }
}

#[test]
fn linear_gradients_match_an_independent_per_pixel_integral() {
    let ramps = [
        vec![
            stop(0.25, [255, 128, 0], 0.25),
            stop(0.5, [32, 64, 192], 1.0),
            stop(0.75, [32, 192, 64], 0.75),
        ],
        // A hard stop, and stops reaching both ends.
        vec![
            stop(0.0, [0, 0, 0], 1.0),
            stop(0.5, [255, 0, 0], 0.5),
            stop(0.5, [0, 0, 255], 1.0),
            stop(1.0, [255, 255, 255], 0.25),
        ],
    ];
    for (r, stops) in ramps.iter().enumerate() {
        for spread in [Spread::Pad, Spread::Reflect, Spread::Repeat] {
            let text = svg_text(spread, stops);
            let doc = svg::parse(text.as_bytes(), None, OutputSize::Original).unwrap();
            let img = doc.render(BOX).unwrap();
            let want = reference(spread, stops);
            let mut worst = (0.0f64, 0);
            for (k, (p, q)) in img.pixels.iter().zip(&want).enumerate() {
                for ch in 0..4 {
                    let d = (p[ch] - q[ch]).abs();
                    if d > worst.0 {
                        worst = (d, k);
                    }
                }
            }
            let (d, k) = worst;
            println!("ramp {r}, {spread:?}: worst difference {d:.2e}");
            assert!(
                d <= 1e-6,
                "ramp {r}, {spread:?}: pixel ({}, {}) is {:?}, the reference {:?}",
                k % SIZE,
                k / SIZE,
                img.pixels[k],
                want[k]
            );
            // Not trivially zero: the gradient changes across the image.
            let alpha: f64 = want.iter().map(|p| p[3]).sum();
            assert!(alpha > 10.0, "{alpha}");
            // Every filter has unit mass: each channel's total is the integral of the colour
            // over the rectangle (which lies inside the image with room for every filter).
            let total = |pixels: &[[f64; 4]]| -> [f64; 4] {
                std::array::from_fn(|ch| pixels.iter().map(|p| p[ch]).sum())
            };
            let exact = total(&want);
            for (name, k) in [("tent", TENT), ("mitchell", MITCHELL)] {
                let got = total(&doc.render(k).unwrap().pixels);
                for ch in 0..4 {
                    assert!(
                        (got[ch] - exact[ch]).abs() <= 1e-9 * exact[3],
                        "ramp {r}, {spread:?}, {name}: channel {ch} mass {}, exact {}",
                        got[ch],
                        exact[ch]
                    );
                }
            }
        }
    }
}
