//! The native scene format (`.json`), exactly as `scene-format.md` specifies: strict (unknown
//! fields are errors), every error naming the JSON path of the offending value.

use crate::curve::{Point, Segment};
use serde_json::{Map, Value};

/// How shapes combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compose {
    /// The sum of every shape's filtered image (the paper's model).
    Sum,
    /// Source-over in paint order, each shape's filtered premultiplied colour.
    Over,
}

/// Fill rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FillRule {
    /// Non-zero winding.
    NonZero,
    /// Even-odd.
    EvenOdd,
}

/// A shape's paint.
#[derive(Clone, Debug, PartialEq)]
pub enum Fill {
    /// Straight RGBA in [0, 1].
    Solid([f64; 4]),
    /// `c(x, y) = color + dx·(x − ox) + dy·(y − oy)` per channel, unbounded.
    Linear {
        /// `(ox, oy)`.
        origin: Point,
        /// Colour at the origin.
        color: [f64; 4],
        /// Per-channel derivative in x.
        dx: [f64; 4],
        /// Per-channel derivative in y.
        dy: [f64; 4],
    },
}

/// One filled shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// Paint.
    pub fill: Fill,
    /// Fill rule.
    pub fill_rule: FillRule,
    /// Closed contours.
    pub contours: Vec<Vec<Segment>>,
}

/// A scene document.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Output width in pixels.
    pub width: usize,
    /// Output height in pixels.
    pub height: usize,
    /// Straight RGBA background.
    pub background: [f64; 4],
    /// Composition mode.
    pub compose: Compose,
    /// Shapes in paint order.
    pub shapes: Vec<Shape>,
}

/// A rejected document: the JSON path and what was expected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// JSON path, e.g. `shapes[3].contours[0][2].weights[1]` (empty for the whole document).
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

fn err<T>(path: &str, message: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError {
        path: path.to_string(),
        message: message.into(),
    })
}

fn object<'a>(
    v: &'a Value,
    path: &str,
    allowed: &[&str],
) -> Result<&'a Map<String, Value>, SceneError> {
    let Some(m) = v.as_object() else {
        return err(path, "expected an object");
    };
    for k in m.keys() {
        if !allowed.contains(&k.as_str()) {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            return err(
                &p,
                format!("unknown field (expected one of: {})", allowed.join(", ")),
            );
        }
    }
    Ok(m)
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn number(v: &Value, path: &str) -> Result<f64, SceneError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(_) => err(path, "expected a finite number"),
        None => err(path, format!("expected a number, found {}", kind(v))),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn array<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>, SceneError> {
    v.as_array().ok_or_else(|| SceneError {
        path: path.to_string(),
        message: format!("expected an array, found {}", kind(v)),
    })
}

fn numbers<const N: usize>(v: &Value, path: &str) -> Result<[f64; N], SceneError> {
    let a = array(v, path)?;
    if a.len() != N {
        return err(path, format!("expected {N} numbers, found {}", a.len()));
    }
    let mut out = [0.0; N];
    for (k, x) in a.iter().enumerate() {
        out[k] = number(x, &format!("{path}[{k}]"))?;
    }
    Ok(out)
}

fn unit_rgba(v: &Value, path: &str) -> Result<[f64; 4], SceneError> {
    let c = numbers::<4>(v, path)?;
    for (k, x) in c.iter().enumerate() {
        if !(0.0..=1.0).contains(x) {
            return err(
                &format!("{path}[{k}]"),
                format!("expected a value in [0, 1], found {x}"),
            );
        }
    }
    Ok(c)
}

fn size(v: Option<&Value>, path: &str) -> Result<usize, SceneError> {
    let Some(v) = v else {
        return err(path, "missing (an integer ≥ 1 is required)");
    };
    match v.as_u64() {
        Some(n) if (1..=1 << 20).contains(&n) => Ok(n as usize),
        _ => err(
            path,
            format!("expected an integer from 1 to {}, found {v}", 1 << 20),
        ),
    }
}

impl Scene {
    /// The scene scaled by `s > 0`: output size `round(s·size)` (at least 1), every control
    /// point scaled (an affine map, exact for both curve kinds), linear colours re-expressed so
    /// that each point keeps its colour.
    pub fn scaled(&self, s: f64) -> Scene {
        let size = |n: usize| ((n as f64 * s).round() as usize).max(1);
        Scene {
            width: size(self.width),
            height: size(self.height),
            background: self.background,
            compose: self.compose,
            shapes: self
                .shapes
                .iter()
                .map(|sh| Shape {
                    fill: match &sh.fill {
                        Fill::Solid(c) => Fill::Solid(*c),
                        Fill::Linear {
                            origin,
                            color,
                            dx,
                            dy,
                        } => Fill::Linear {
                            origin: [origin[0] * s, origin[1] * s],
                            color: *color,
                            dx: dx.map(|v| v / s),
                            dy: dy.map(|v| v / s),
                        },
                    },
                    fill_rule: sh.fill_rule,
                    contours: sh
                        .contours
                        .iter()
                        .map(|c| {
                            c.iter()
                                .map(|seg| seg.map(|p| [p[0] * s, p[1] * s]))
                                .collect()
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

/// The default limit on a render's pixel count, `2^26` (8192 × 8192): the f64 RGBA image of
/// such a render takes 2 GiB, comfortably within a 24 GiB machine with the 8-bit copy and the
/// accumulators beside it. The command line's `--max-pixels` changes it.
pub const DEFAULT_PIXEL_BUDGET: u64 = 1 << 26;

/// Refuses a `width × height` canvas above `budget` pixels, before anything is allocated.
pub fn check_pixel_budget(width: usize, height: usize, budget: u64) -> Result<(), String> {
    let pixels = (width as u128) * (height as u128);
    if pixels > u128::from(budget) {
        return Err(format!(
            "the canvas {width}×{height} ({pixels} pixels) is above the pixel budget of \
             {budget} (raise it with --max-pixels)"
        ));
    }
    Ok(())
}

/// Parses a scene document; `max_degree` is the largest Bézier degree the build supports.
pub fn parse(text: &str, max_degree: usize) -> Result<Scene, SceneError> {
    let doc: Value = serde_json::from_str(text).map_err(|e| SceneError {
        path: String::new(),
        message: format!(
            "invalid JSON at line {}, column {}: {e}",
            e.line(),
            e.column()
        ),
    })?;
    let m = object(
        &doc,
        "",
        &["width", "height", "background", "compose", "shapes"],
    )?;
    let width = size(m.get("width"), "width")?;
    let height = size(m.get("height"), "height")?;
    let background = match m.get("background") {
        Some(v) => unit_rgba(v, "background")?,
        None => [0.0; 4],
    };
    let compose = match m.get("compose") {
        None => Compose::Over,
        Some(Value::String(s)) if s == "sum" => Compose::Sum,
        Some(Value::String(s)) if s == "over" => Compose::Over,
        Some(v) => {
            return err(
                "compose",
                format!("expected \"sum\" or \"over\", found {v}"),
            );
        }
    };
    let Some(shapes_v) = m.get("shapes") else {
        return err("shapes", "missing (an array of shapes is required)");
    };
    let mut shapes = Vec::new();
    for (n, s) in array(shapes_v, "shapes")?.iter().enumerate() {
        shapes.push(shape(s, &format!("shapes[{n}]"), max_degree)?);
    }
    Ok(Scene {
        width,
        height,
        background,
        compose,
        shapes,
    })
}

fn shape(v: &Value, path: &str, max_degree: usize) -> Result<Shape, SceneError> {
    let m = object(v, path, &["fill", "fill_rule", "contours"])?;
    let fill = match m.get("fill") {
        None => {
            return err(
                &join(path, "fill"),
                "missing (an RGBA colour or {\"linear\": …})",
            );
        }
        Some(f @ Value::Array(_)) => Fill::Solid(unit_rgba(f, &join(path, "fill"))?),
        Some(f) => {
            let fp = join(path, "fill");
            let fm = object(f, &fp, &["linear"])?;
            let Some(l) = fm.get("linear") else {
                return err(&fp, "expected an RGBA colour or {\"linear\": …}");
            };
            let lp = join(&fp, "linear");
            let lm = object(l, &lp, &["origin", "color", "dx", "dy"])?;
            let get = |k: &str| {
                lm.get(k).ok_or_else(|| SceneError {
                    path: join(&lp, k),
                    message: "missing".into(),
                })
            };
            Fill::Linear {
                origin: numbers::<2>(get("origin")?, &join(&lp, "origin"))?,
                color: numbers::<4>(get("color")?, &join(&lp, "color"))?,
                dx: numbers::<4>(get("dx")?, &join(&lp, "dx"))?,
                dy: numbers::<4>(get("dy")?, &join(&lp, "dy"))?,
            }
        }
    };
    let fill_rule = match m.get("fill_rule") {
        None => FillRule::NonZero,
        Some(Value::String(s)) if s == "nonzero" => FillRule::NonZero,
        Some(Value::String(s)) if s == "evenodd" => FillRule::EvenOdd,
        Some(v) => {
            return err(
                &join(path, "fill_rule"),
                format!("expected \"nonzero\" or \"evenodd\", found {v}"),
            );
        }
    };
    let cp = join(path, "contours");
    let Some(cv) = m.get("contours") else {
        return err(&cp, "missing (an array of contours is required)");
    };
    let mut contours = Vec::new();
    for (c, contour) in array(cv, &cp)?.iter().enumerate() {
        let ccp = format!("{cp}[{c}]");
        let mut segs: Vec<Segment> = Vec::new();
        for (s, seg) in array(contour, &ccp)?.iter().enumerate() {
            let sp = format!("{ccp}[{s}]");
            let segment = segment(seg, &sp, max_degree)?;
            if let Some(prev) = segs.last()
                && prev.end() != segment.start()
            {
                return err(
                    &format!("{sp}.points[0]"),
                    format!(
                        "segment {s} of contour {c} of {path} starts at {:?}, not at the previous segment's end {:?}",
                        segment.start(),
                        prev.end()
                    ),
                );
            }
            segs.push(segment);
        }
        if let (Some(first), Some(last)) = (segs.first(), segs.last())
            && first.start() != last.end()
        {
            let (a, b) = (last.end(), first.start());
            segs.push(Segment::line(a, b));
        }
        contours.push(segs);
    }
    Ok(Shape {
        fill,
        fill_rule,
        contours,
    })
}

fn segment(v: &Value, path: &str, max_degree: usize) -> Result<Segment, SceneError> {
    let m = object(v, path, &["points", "weights"])?;
    let pp = join(path, "points");
    let Some(pv) = m.get("points") else {
        return err(&pp, "missing");
    };
    let pts_v = array(pv, &pp)?;
    let mut pts = Vec::with_capacity(pts_v.len());
    for (k, p) in pts_v.iter().enumerate() {
        pts.push(numbers::<2>(p, &format!("{pp}[{k}]"))?);
    }
    if pts.len() < 2 {
        return err(
            &pp,
            format!("a segment needs at least 2 points, found {}", pts.len()),
        );
    }
    if let Some(wv) = m.get("weights") {
        let wp = join(path, "weights");
        if pts.len() != 3 {
            return err(
                &wp,
                format!(
                    "weights are for rational quadratics (3 points), this segment has {}",
                    pts.len()
                ),
            );
        }
        let w = numbers::<3>(wv, &wp)?;
        for (k, x) in w.iter().enumerate() {
            if *x <= 0.0 {
                return err(
                    &format!("{wp}[{k}]"),
                    format!("weights must be > 0, found {x}"),
                );
            }
        }
        // Standard form: weights (w0, w1, w2) ≡ (1, w1/√(w0 w2), 1).
        let ws = w[1] / (w[0] * w[2]).sqrt();
        if !ws.is_finite() {
            return err(&wp, "the weights are out of range");
        }
        return Ok(Segment::Conic([pts[0], pts[1], pts[2]], ws));
    }
    if pts.len() - 1 > max_degree {
        return err(
            &pp,
            format!(
                "degree {} is above the largest supported degree {max_degree}",
                pts.len() - 1
            ),
        );
    }
    Ok(Segment::Bezier(pts))
}

/// Writes a scene as a native scene document (the inverse of [`parse`]: numbers are printed in
/// their shortest round-tripping form, so `parse(&to_json(s))` gives `s` back exactly, provided
/// every contour is closed explicitly).
pub fn to_json(scene: &Scene) -> String {
    use serde_json::json;
    let point = |p: &Point| json!([p[0], p[1]]);
    let segment = |s: &Segment| match s {
        Segment::Bezier(p) => json!({ "points": p.iter().map(point).collect::<Vec<_>>() }),
        Segment::Conic(p, w) => json!({
            "points": p.iter().map(point).collect::<Vec<_>>(),
            "weights": [1.0, w, 1.0],
        }),
    };
    let shapes: Vec<Value> = scene
        .shapes
        .iter()
        .map(|sh| {
            let fill = match &sh.fill {
                Fill::Solid(c) => json!(c),
                Fill::Linear {
                    origin,
                    color,
                    dx,
                    dy,
                } => json!({ "linear": {
                    "origin": point(origin), "color": color, "dx": dx, "dy": dy,
                }}),
            };
            let rule = match sh.fill_rule {
                FillRule::NonZero => "nonzero",
                FillRule::EvenOdd => "evenodd",
            };
            let contours: Vec<Value> = sh
                .contours
                .iter()
                .map(|c| Value::Array(c.iter().map(segment).collect()))
                .collect();
            json!({ "fill": fill, "fill_rule": rule, "contours": contours })
        })
        .collect();
    let doc = json!({
        "width": scene.width,
        "height": scene.height,
        "background": scene.background,
        "compose": match scene.compose { Compose::Sum => "sum", Compose::Over => "over" },
        "shapes": shapes,
    });
    let mut text = serde_json::to_string(&doc).expect("a scene is valid JSON");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> String {
        parse(text, 7).unwrap_err().to_string()
    }

    #[test]
    fn parses_a_document() {
        let s = parse(
            r#"{"width": 4, "height": 3, "compose": "sum", "shapes": [
                {"fill": [0, 0, 1, 1], "fill_rule": "evenodd", "contours": [[
                    {"points": [[0, 0], [2, 0]]},
                    {"points": [[2, 0], [2, 2], [0, 2]], "weights": [2, 1, 2]}
                ]]}]}"#,
            7,
        )
        .unwrap();
        assert_eq!((s.width, s.height, s.compose), (4, 3, Compose::Sum));
        let c = &s.shapes[0].contours[0];
        assert_eq!(c.len(), 3, "closed by a line");
        assert_eq!(
            c[1],
            Segment::Conic([[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], 0.5)
        );
        assert_eq!(s.shapes[0].fill_rule, FillRule::EvenOdd);
    }

    #[test]
    fn errors_name_the_json_path() {
        let base = |shape: &str| format!(r#"{{"width": 4, "height": 3, "shapes": [{shape}]}}"#);
        let e = error(&base(
            r#"{"fill": [0,0,0,1], "contours": [[{"points": [[0,0],[1,1],[2,0]], "weights": [1, -1, 1]}]]}"#,
        ));
        assert_eq!(
            e,
            "shapes[0].contours[0][0].weights[1]: weights must be > 0, found -1"
        );
        let e = error(&base(
            r#"{"fill": [0,0,0,1], "contours": [[{"points": [[0,0],[1,1]]}, {"points": [[1,2],[0,0]]}]]}"#,
        ));
        assert!(
            e.starts_with("shapes[0].contours[0][1].points[0]: segment 1 of contour 0"),
            "{e}"
        );
        let e = error(&base(r#"{"fill": [0,0,0,2], "contours": []}"#));
        assert_eq!(e, "shapes[0].fill[3]: expected a value in [0, 1], found 2");
        let e = error(&base(r#"{"fill": [0,0,0,1], "contours": [], "stroke": 1}"#));
        assert!(e.starts_with("shapes[0].stroke: unknown field"), "{e}");
        let e = error(r#"{"width": 0, "height": 3, "shapes": []}"#);
        assert!(e.starts_with("width: expected an integer"), "{e}");
        let e = error(&base(
            r#"{"fill": [0,0,0,1], "contours": [[{"points": [[0,0],[1,1],[2,0],[3,1],[4,0],[5,1],[6,0],[7,1],[8,0]]}]]}"#,
        ));
        assert!(e.contains("degree 8 is above"), "{e}");
        let e = error("{\"width\": 1,");
        assert!(e.starts_with("invalid JSON at line 1"), "{e}");
        let e = error(&base(
            r#"{"fill": {"linear": {"origin": [0, 0], "color": [0,0,0,1], "dx": [0,0,0]}}, "contours": []}"#,
        ));
        assert!(
            e.starts_with("shapes[0].fill.linear.dx: expected 4 numbers"),
            "{e}"
        );
    }
}
