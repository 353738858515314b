//! The Ghostscript tiger as a scene: usvg resolves the SVG (transforms applied here to the
//! control points, exactly), and each filled path becomes a shape with its colour times its
//! fill opacity, composited source-over ([`scene`]: the fills alone, as the report has timed
//! them from the start); and the whole tiger, its strokes too, as polyraster's SVG route
//! converts it ([`with_strokes`]). Every renderer gets the same shapes.

use polyraster::curve::{Point, Segment};
use polyraster::scene::{Compose, Fill, FillRule, Scene, Shape};

const TIGER: &str = include_str!("../data/ghostscript-tiger.svg");

fn visit(group: &usvg::Group, scale: f64, out: &mut Vec<Shape>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => visit(g, scale, out),
            usvg::Node::Path(p) => {
                let Some(fill) = p.fill() else { continue };
                if !p.is_visible() {
                    continue;
                }
                let usvg::Paint::Color(c) = fill.paint() else {
                    continue;
                };
                let t = p.abs_transform();
                let map = |q: usvg::tiny_skia_path::Point| -> Point {
                    let (x, y) = (f64::from(q.x), f64::from(q.y));
                    [
                        scale * (f64::from(t.sx) * x + f64::from(t.kx) * y + f64::from(t.tx)),
                        scale * (f64::from(t.ky) * x + f64::from(t.sy) * y + f64::from(t.ty)),
                    ]
                };
                let mut contours: Vec<Vec<Segment>> = Vec::new();
                let mut current: Vec<Segment> = Vec::new();
                let (mut start, mut last) = ([0.0; 2], [0.0; 2]);
                let mut close = |current: &mut Vec<Segment>, last: Point, start: Point| {
                    if current.is_empty() {
                        return;
                    }
                    if last != start {
                        current.push(Segment::line(last, start));
                    }
                    contours.push(std::mem::take(current));
                };
                use usvg::tiny_skia_path::PathSegment as S;
                for seg in p.data().segments() {
                    match seg {
                        S::MoveTo(a) => {
                            close(&mut current, last, start);
                            start = map(a);
                            last = start;
                        }
                        S::LineTo(a) => {
                            let a = map(a);
                            current.push(Segment::line(last, a));
                            last = a;
                        }
                        S::QuadTo(a, b) => {
                            let (a, b) = (map(a), map(b));
                            current.push(Segment::Bezier(vec![last, a, b]));
                            last = b;
                        }
                        S::CubicTo(a, b, c) => {
                            let (a, b, c) = (map(a), map(b), map(c));
                            current.push(Segment::Bezier(vec![last, a, b, c]));
                            last = c;
                        }
                        S::Close => {
                            close(&mut current, last, start);
                            last = start;
                        }
                    }
                }
                close(&mut current, last, start);
                let alpha = f64::from(fill.opacity().get());
                out.push(Shape {
                    fill: Fill::Solid([
                        f64::from(c.red) / 255.0,
                        f64::from(c.green) / 255.0,
                        f64::from(c.blue) / 255.0,
                        alpha,
                    ]),
                    fill_rule: match fill.rule() {
                        usvg::FillRule::NonZero => FillRule::NonZero,
                        usvg::FillRule::EvenOdd => FillRule::EvenOdd,
                    },
                    contours,
                });
            }
            _ => {}
        }
    }
}

/// The tiger's fills scaled to `size × size` pixels.
pub fn scene(size: usize) -> Scene {
    let tree = usvg::Tree::from_str(TIGER, &usvg::Options::default()).expect("the tiger parses");
    let s = tree.size();
    let scale = size as f64 / f64::from(s.width().max(s.height()));
    let mut shapes = Vec::new();
    visit(tree.root(), scale, &mut shapes);
    Scene {
        width: size,
        height: size,
        background: [0.0; 4],
        compose: Compose::Over,
        shapes,
    }
}

/// The whole tiger, fills and strokes, `size` pixels wide as polyraster's SVG route converts it
/// ([`polyraster::svg::Document::scene`]): one source-over scene in which each stroke is its
/// outline (joins and caps included, crossing contours resolved), which the peers fill as they
/// fill any path.
pub fn with_strokes(size: usize) -> Scene {
    let width = polyraster::svg::OutputSize::Width(size as u32);
    let doc = polyraster::svg::parse(TIGER.as_bytes(), None, width).expect("the tiger parses");
    doc.scene().expect("the tiger is solid paint alone").clone()
}
