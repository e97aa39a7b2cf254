//! The shape of `egolab.frames/1`, declared once: the validator checks files against it and
//! the JSON Schema under `docs/` is generated from it, so the two cannot disagree.
//!
//! Source: shared/spec/eval-format.md.

use crate::json::Json;
use serde_json::{Map, Value, json};

/// What a JSON value must be.
pub(crate) enum Type {
    /// A number (JSON has no NaN or infinity, so every parsed number is finite).
    Number,
    /// A number >= 0.
    NonNegative,
    /// A number in [0, 1].
    Score,
    /// A string.
    Text,
    /// Exactly this string.
    Const(&'static str),
    /// `[x, y]`.
    Point,
    /// An array of items of one type.
    Array(&'static Type),
    /// An array of at least one item of one type.
    NonEmpty(&'static Type),
    /// An object.
    Object(&'static ObjectSpec),
}

/// An object type: its fields and the rules among them.
pub(crate) struct ObjectSpec {
    pub(crate) name: &'static str,
    pub(crate) doc: &'static str,
    pub(crate) fields: &'static [Field],
    /// At least one of these must be present.
    pub(crate) at_least_one_of: &'static [&'static str],
    /// Exactly one of these must be present.
    pub(crate) exactly_one_of: &'static [&'static str],
}

/// One field of an object.
pub(crate) struct Field {
    pub(crate) name: &'static str,
    pub(crate) required: bool,
    pub(crate) ty: Type,
    pub(crate) doc: &'static str,
}

const fn req(name: &'static str, ty: Type, doc: &'static str) -> Field {
    Field { name, required: true, ty, doc }
}

const fn opt(name: &'static str, ty: Type, doc: &'static str) -> Field {
    Field { name, required: false, ty, doc }
}

pub(crate) static POSE: ObjectSpec = ObjectSpec {
    name: "Pose",
    doc: "A pose at an evaluation time: metres, seconds, radians counter-clockwise from +x.",
    fields: &[
        req("t", Type::NonNegative, "Time in seconds since the frame; the first pose is at 0."),
        req("x", Type::Number, "Centre x, metres."),
        req("y", Type::Number, "Centre y, metres."),
        req("theta", Type::Number, "Heading, radians counter-clockwise from +x."),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

pub(crate) static BOX: ObjectSpec = ObjectSpec {
    name: "Box",
    doc: "An oriented box: centre, length along the heading, width across it (sizes >= 0).",
    fields: &[
        req("x", Type::Number, "Centre x, metres."),
        req("y", Type::Number, "Centre y, metres."),
        req("length", Type::NonNegative, "Extent along the heading, metres."),
        req("width", Type::NonNegative, "Extent across the heading, metres."),
        req("theta", Type::Number, "Heading, radians counter-clockwise from +x."),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

pub(crate) static BOUNDARY: ObjectSpec = ObjectSpec {
    name: "Boundary",
    doc: "The shape: a simple polygon (either winding, implicitly closed) or a non-empty point set.",
    fields: &[
        opt(
            "polygon",
            Type::Array(&Type::Point),
            "Vertices of a simple polygon: at least 3 distinct, not all collinear, not self-intersecting.",
        ),
        opt(
            "points",
            Type::Array(&Type::Point),
            "A non-empty set of points, e.g. aggregated lidar points.",
        ),
    ],
    at_least_one_of: &[],
    exactly_one_of: &["polygon", "points"],
};

pub(crate) static EGO: ObjectSpec = ObjectSpec {
    name: "Ego",
    doc: "The ego vehicle: its size and its poses at the evaluation times (first at t = 0, strictly increasing).",
    fields: &[
        req("length", Type::NonNegative, "Length, metres."),
        req("width", Type::NonNegative, "Width, metres."),
        req(
            "poses",
            Type::NonEmpty(&Type::Object(&POSE)),
            "Poses at the evaluation times; at least one, the first at t = 0.",
        ),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

pub(crate) static GROUND_TRUTH: ObjectSpec = ObjectSpec {
    name: "GroundTruth",
    doc: "An annotated object.",
    fields: &[
        req("id", Type::Text, "Unique within the frame."),
        req("box", Type::Object(&BOX), "The annotated box; its centre is the object's centre."),
        opt(
            "boundary",
            Type::Object(&BOUNDARY),
            "The true shape; without it the box is the shape.",
        ),
        opt(
            "poses",
            Type::NonEmpty(&Type::Object(&POSE)),
            "Poses at the first times of the ego's list, at least the one at t = 0; without it the object exists at t = 0 only.",
        ),
        opt("class", Type::Text, "Class name; metrics are also reported per class."),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

pub(crate) static DETECTION: ObjectSpec = ObjectSpec {
    name: "Detection",
    doc: "A detector output: a box, a boundary, or both.",
    fields: &[
        req("score", Type::Score, "Confidence in [0, 1]."),
        opt("box", Type::Object(&BOX), "The detected box."),
        opt(
            "boundary",
            Type::Object(&BOUNDARY),
            "The detected shape; without it the box is the shape.",
        ),
        opt(
            "object_id",
            Type::Text,
            "Id of the ground truth this detection comes from, when known; never used for matching.",
        ),
        opt("class", Type::Text, "Class name."),
    ],
    at_least_one_of: &["box", "boundary"],
    exactly_one_of: &[],
};

pub(crate) static FRAME: ObjectSpec = ObjectSpec {
    name: "Frame",
    doc: "One frame: the ego, its ground truth and its detections.",
    fields: &[
        req("id", Type::Text, "Unique within the file."),
        req("ego", Type::Object(&EGO), "The ego vehicle."),
        opt(
            "ground_truth",
            Type::Array(&Type::Object(&GROUND_TRUTH)),
            "Annotated objects (may be omitted: none).",
        ),
        opt(
            "detections",
            Type::Array(&Type::Object(&DETECTION)),
            "Detector outputs (may be omitted: none).",
        ),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

/// The format tag of the one version this crate reads.
pub const FORMAT: &str = "egolab.frames/1";

pub(crate) static FILE: ObjectSpec = ObjectSpec {
    name: "FramesFile",
    doc: "egolab.frames/1: detections and ground truth for the egocentric metrics.",
    fields: &[
        req("format", Type::Const(FORMAT), "Always \"egolab.frames/1\"."),
        req("frames", Type::Array(&Type::Object(&FRAME)), "The frames, in order."),
    ],
    at_least_one_of: &[],
    exactly_one_of: &[],
};

/// One mismatch between a value and its type: where (a path such as `box.length`, relative to
/// the value checked) and what.
pub(crate) type Mismatch = (String, String);

/// Where a value sits, as a chain of steps that is rendered only when there is a mismatch:
/// checking a file must not format a path for each of its millions of numbers.
#[derive(Clone, Copy)]
pub(crate) enum Path<'a> {
    Root(&'a str),
    Field(&'a Path<'a>, &'a str),
    Index(&'a Path<'a>, usize),
}

impl Path<'_> {
    fn render(&self) -> String {
        match self {
            Path::Root(prefix) => (*prefix).to_owned(),
            Path::Field(parent, name) => {
                let p = parent.render();
                if p.is_empty() { (*name).to_owned() } else { format!("{p}.{name}") }
            }
            Path::Index(parent, i) => format!("{}[{i}]", parent.render()),
        }
    }
}

/// Checks `value` against `ty`, appending every mismatch found, with paths below `path`.
pub(crate) fn check(value: &Json, ty: &Type, path: &str, out: &mut Vec<Mismatch>) {
    check_at(value, ty, &Path::Root(path), out);
}

fn check_at(value: &Json, ty: &Type, path: &Path<'_>, out: &mut Vec<Mismatch>) {
    let mut fail = |message: String| out.push((path.render(), message));
    match ty {
        Type::Number => match value.as_f64() {
            None => fail(format!("expected a number, found {}", value.type_name())),
            Some(x) if !egolab_geom::in_range(x) => fail(out_of_range(x)),
            Some(_) => {}
        },
        Type::NonNegative => match value.as_f64() {
            None => fail(format!("expected a non-negative number, found {}", value.type_name())),
            Some(x) if x < 0.0 => fail(format!("negative value {x}: expected a number >= 0")),
            Some(x) if !egolab_geom::in_range(x) => fail(out_of_range(x)),
            Some(_) => {}
        },
        Type::Score => match value.as_f64() {
            None => fail(format!("expected a score in [0, 1], found {}", value.type_name())),
            Some(x) if !(0.0..=1.0).contains(&x) => fail(format!("score {x} outside [0, 1]")),
            Some(_) => {}
        },
        Type::Text => {
            if value.as_str().is_none() {
                fail(format!("expected a string, found {}", value.type_name()));
            }
        }
        Type::Const(tag) => match value.as_str() {
            Some(s) if s == *tag => {}
            Some(s) => fail(format!("unsupported format {s:?}: expected {tag:?}")),
            None => fail(format!("expected the string {tag:?}, found {}", value.type_name())),
        },
        Type::Point => match value.as_point() {
            None => {
                fail(format!("expected a point [x, y] of two numbers, found {}", describe(value)))
            }
            Some((x, y)) => {
                if let Some(bad) = [x, y].into_iter().find(|v| !egolab_geom::in_range(*v)) {
                    fail(out_of_range(bad));
                }
            }
        },
        Type::NonEmpty(item) => match value.as_array() {
            Some([]) => fail(
                "empty: at least one item (for poses: the pose at t = 0; a ground truth seen at \
                 t = 0 only leaves `poses` out)"
                    .to_owned(),
            ),
            _ => check_at(value, &Type::Array(item), path, out),
        },
        Type::Array(item) => match (value.as_array(), value.as_point()) {
            (Some(items), _) => {
                for (i, v) in items.iter().enumerate() {
                    check_at(v, item, &Path::Index(path, i), out);
                }
            }
            (None, Some((x, y))) => {
                check_at(&Json::Number(x), item, &Path::Index(path, 0), out);
                check_at(&Json::Number(y), item, &Path::Index(path, 1), out);
            }
            (None, None) => fail(format!("expected an array, found {}", value.type_name())),
        },
        Type::Object(spec) => check_object(value, spec, path, out),
    }
}

/// The range every coordinate, size, angle and time is held to (`egolab_geom::in_range`).
fn out_of_range(x: f64) -> String {
    format!(
        "{x:e} is outside the range egolab computes with exactly: 0, or a magnitude from {:e} to \
         {:e} (docs/limits.md)",
        egolab_geom::MIN_MAGNITUDE,
        egolab_geom::MAX_MAGNITUDE
    )
}

fn describe(value: &Json) -> String {
    match value {
        Json::Array(items) => format!("an array of {} items", items.len()),
        other => other.type_name().to_owned(),
    }
}

fn check_object(value: &Json, spec: &ObjectSpec, path: &Path<'_>, out: &mut Vec<Mismatch>) {
    let Json::Object(entries) = value else {
        out.push((path.render(), format!("expected an object, found {}", value.type_name())));
        return;
    };
    for (i, (key, v)) in entries.iter().enumerate() {
        let here = Path::Field(path, key);
        if entries[..i].iter().any(|(k, _)| k == key) {
            out.push((here.render(), "duplicate key".to_owned()));
            continue;
        }
        match spec.fields.iter().find(|f| f.name == key) {
            Some(field) => check_at(v, &field.ty, &here, out),
            None => {
                let known: Vec<&str> = spec.fields.iter().map(|f| f.name).collect();
                out.push((
                    here.render(),
                    format!("unknown field, expected one of: {}", known.join(", ")),
                ));
            }
        }
    }
    let has = |name: &str| entries.iter().any(|(k, _)| k == name);
    for field in spec.fields.iter().filter(|f| f.required && !has(f.name)) {
        out.push((Path::Field(path, field.name).render(), "missing required field".to_owned()));
    }
    if !spec.at_least_one_of.is_empty() && !spec.at_least_one_of.iter().any(|n| has(n)) {
        let what = spec.at_least_one_of.join(" or ");
        out.push((path.render(), format!("needs at least one of {what}, has neither")));
    }
    if !spec.exactly_one_of.is_empty() && spec.exactly_one_of.iter().filter(|n| has(n)).count() != 1
    {
        let what = spec.exactly_one_of.join(" or ");
        out.push((path.render(), format!("needs exactly one of {what}")));
    }
}

fn schema_of(ty: &Type) -> Value {
    match ty {
        Type::Number => json!({"type": "number"}),
        Type::NonNegative => json!({"type": "number", "minimum": 0}),
        Type::Score => json!({"type": "number", "minimum": 0, "maximum": 1}),
        Type::Text => json!({"type": "string"}),
        Type::Const(tag) => json!({"const": tag}),
        Type::Point => {
            json!({"type": "array", "prefixItems": [{"type": "number"}, {"type": "number"}], "minItems": 2, "maxItems": 2})
        }
        Type::Array(item) => json!({"type": "array", "items": schema_of(item)}),
        Type::NonEmpty(item) => json!({"type": "array", "items": schema_of(item), "minItems": 1}),
        Type::Object(spec) => json!({"$ref": format!("#/$defs/{}", spec.name)}),
    }
}

fn object_schema(spec: &ObjectSpec) -> Value {
    let mut properties = Map::new();
    for f in spec.fields {
        let mut s = schema_of(&f.ty);
        s.as_object_mut().expect("schemas are objects").insert("description".into(), f.doc.into());
        properties.insert(f.name.into(), s);
    }
    let required: Vec<&str> = spec.fields.iter().filter(|f| f.required).map(|f| f.name).collect();
    let mut schema = json!({
        "type": "object",
        "description": spec.doc,
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    });
    let obj = schema.as_object_mut().expect("built as an object");
    if !spec.at_least_one_of.is_empty() {
        let any: Vec<Value> =
            spec.at_least_one_of.iter().map(|n| json!({"required": [n]})).collect();
        obj.insert("anyOf".into(), any.into());
    }
    if !spec.exactly_one_of.is_empty() {
        let one: Vec<Value> =
            spec.exactly_one_of.iter().map(|n| json!({"required": [n]})).collect();
        obj.insert("oneOf".into(), one.into());
    }
    schema
}

/// The JSON Schema (draft 2020-12) of `egolab.frames/1`, generated from the same declarations
/// the validator uses. It checks types and fields; the geometric rules (simple polygons,
/// times, ids) are the validator's alone.
pub fn frames_schema() -> Value {
    let mut defs = Map::new();
    for spec in [&FRAME, &EGO, &POSE, &GROUND_TRUTH, &DETECTION, &BOX, &BOUNDARY] {
        defs.insert(spec.name.into(), object_schema(spec));
    }
    let mut root = object_schema(&FILE);
    let obj = root.as_object_mut().expect("built as an object");
    obj.insert("$schema".into(), "https://json-schema.org/draft/2020-12/schema".into());
    obj.insert("$id".into(), "https://egolab.dev/schemas/egolab.frames-1.json".into());
    obj.insert("title".into(), FORMAT.into());
    obj.insert("$defs".into(), defs.into());
    root
}
