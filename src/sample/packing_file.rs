//! Packing files: a versioned JSON description of a sample of polygonal grains.
//!
//! ```text
//! {
//!   "format": "polydem-packing",
//!   "version": 1,
//!   "box": {"width": 0.0443, "height": 0.0266, "periodic_x": true, "periodic_y": false},
//!   "mean_diameter": 0.001,          // m
//!   "density": 2500.0,               // kg/m²
//!   "seed": 7,
//!   "material": {...},               // optional: contact material of the experiment
//!   "preparation": {...},            // optional: how it was compressed (see `preparation`)
//!   "tessellation_neighbours": [[0, 1], [0, 50], ...],  // optional: see below
//!   "grains": [
//!     {"id": 0, "vertices": [[x, y], ...], "velocity": [vx, vy], "angular_velocity": w,
//!      "angle": a, "wall": null},
//!     ...
//!   ]
//! }
//! ```
//!
//! Vertices are in the world frame (m), counter-clockwise; `velocity` (m/s),
//! `angular_velocity` (rad/s) and `angle` (rad, rotation applied to the grain since its
//! generation; informational) are optional; `wall` is an optional tag (string or null)
//! naming the rigid wall layer a grain belongs to. `tessellation_neighbours` (optional) lists
//! the pairs of grain ids `[a, b]`, `a < b`, whose cells shared an edge in the tessellation
//! the grains were cut from ([`super::adjacency`]); a shear run measures from it how much of
//! the tiling the packing remembers ([`crate::measure::memory`]). [`Packing::write`] puts one grain per
//! line.
//!
//! [`Packing::read`] validates the format name and version before anything else, then
//! the header fields' types (each named: `seed: must be a non-negative integer, …`), the
//! box, then each grain: field types (`vertices[3]: must be a pair [x, y] …`), finite
//! numbers, at least three vertices, convex, counter-clockwise, positive area, unique id,
//! a `wall` tag of `"top"`, `"bottom"` or null, inside the box (enlarged by one mean
//! diameter); then that there are grains and that their mean area-equivalent diameter is
//! within a factor 2 of `mean_diameter` (a unit mix-up). An empty file and a file that
//! ends early (truncated) are reported as such. Errors name the offending grain by id and
//! index. JSON cannot hold NaN or infinities: `serde_json` writes them as `null`, and
//! Python's `json.dump` writes bare `NaN` / `Infinity` tokens; both are reported as a
//! non-finite value of the grain (or header field) that holds them, by its path, e.g.
//! `vertices[2][1]`. [`Packing::write`] refuses to write an invalid packing, so a written
//! file always reads back, and numbers are parsed correctly rounded (private module `exact_json`) so
//! it reads back **bit for bit** equal.

use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::exact_json;
use super::preparation::{Preparation, check_material};
use super::tessellation::Domain;
use crate::geometry::{Polygon, PolygonError, is_convex_ccw, polygon_area};
use crate::params::Material;

/// The `format` string of a packing file.
pub const FORMAT: &str = "polydem-packing";
/// The `version` this code reads and writes.
pub const VERSION: u64 = 1;

/// A packing: the box, material constants and the grains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Packing {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// Simulation box `[0, width] × [0, height]`, m, and its periodic directions.
    #[serde(rename = "box")]
    pub domain: Domain,
    /// Mean area-equivalent grain diameter, m.
    pub mean_diameter: f64,
    /// Areal density of the grains, kg/m².
    pub density: f64,
    /// Seed the sample was generated from.
    pub seed: u64,
    /// Contact material for the experiment (its `friction` is the μ to use), if recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Material>,
    /// How the sample was compressed; present exactly for compressed samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preparation: Option<Preparation>,
    /// Pairs of grain ids `[a, b]` (`a < b`) that were neighbours in the tessellation the
    /// grains came from, if recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tessellation_neighbours: Option<Vec<[u64; 2]>>,
    /// The grains.
    pub grains: Vec<GrainRecord>,
}

/// One grain of a packing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainRecord {
    /// Identifier, unique within the file.
    pub id: u64,
    /// Vertices in the world frame, counter-clockwise, m.
    pub vertices: Vec<DVec2>,
    /// Velocity of the centroid, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<DVec2>,
    /// Angular velocity, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<f64>,
    /// Rotation since generation, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// Wall layer tag (e.g. `"top"`, `"bottom"`), or none for a free grain.
    #[serde(default)]
    pub wall: Option<String>,
}

/// What is wrong with one grain.
#[derive(Clone, Debug, PartialEq)]
pub enum GrainProblem {
    /// The record does not match the schema (missing or mistyped field).
    Malformed(String),
    /// A NaN or infinite number, in the named field.
    NonFinite(String),
    /// The vertices are not a convex counter-clockwise polygon of positive area.
    Polygon(PolygonError),
    /// The grain lies outside the box (enlarged by one mean diameter): where it is.
    Outside(String),
}

/// Why a packing could not be read or written.
#[derive(Debug)]
pub enum PackingError {
    /// File system error.
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not JSON, or a header field of the wrong type.
    Json(serde_json::Error),
    /// The top level is not a JSON object.
    NotAnObject,
    /// The `format` field is missing or not [`FORMAT`] (found value shown).
    WrongFormat(String),
    /// The `version` field is missing or not [`VERSION`] (found value shown).
    UnsupportedVersion(String),
    /// A header value is not finite and positive: field name and value.
    Header(String, f64),
    /// A bad grain: its index in `grains`, its id if readable, and the problem.
    Grain {
        /// Index in the `grains` array.
        index: usize,
        /// The grain's `id`, when it could be read.
        id: Option<u64>,
        /// What is wrong.
        problem: GrainProblem,
    },
    /// An optional header field (material, preparation) is out of range.
    Invalid(String),
    /// Two grains share an id.
    DuplicateId {
        /// Index of the second grain with the id.
        index: usize,
        /// The id.
        id: u64,
        /// Index of the first grain with the id.
        first: usize,
    },
}

impl std::fmt::Display for PackingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Self::Json(e) if e.is_eof() => {
                write!(f, "the packing JSON ends early ({e}): the file is truncated or incomplete")
            }
            Self::Json(e) => write!(f, "invalid packing JSON: {e}"),
            Self::NotAnObject => write!(f, "packing file is not a JSON object"),
            Self::WrongFormat(s) => write!(f, "format is {s}, expected \"{FORMAT}\""),
            Self::UnsupportedVersion(s) => {
                write!(f, "packing version {s} is not supported (this build reads {VERSION})")
            }
            Self::Header(field, v) => write!(f, "{field} = {v} must be finite and > 0"),
            Self::Invalid(s) => write!(f, "{s}"),
            Self::Grain { index, id, problem } => {
                match id {
                    Some(id) => write!(f, "grain id {id} (index {index}): ")?,
                    None => write!(f, "grain at index {index} (id unreadable): ")?,
                }
                match problem {
                    GrainProblem::Malformed(m) => write!(f, "malformed record: {m}"),
                    GrainProblem::NonFinite(field) => write!(f, "non-finite number in {field}"),
                    GrainProblem::Polygon(e) => write!(f, "{e}"),
                    GrainProblem::Outside(m) => write!(f, "{m}"),
                }
            }
            Self::DuplicateId { index, id, first } => {
                write!(f, "grain id {id} (index {index}) repeats the id of index {first}")
            }
        }
    }
}

impl std::error::Error for PackingError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            Self::Json(e) => Some(e),
            _ => None,
        }
    }
}

impl Packing {
    /// A packing of `polygons` (world frame, m) with ids `0, 1, …` and no optional data.
    pub fn new(domain: Domain, mean_diameter: f64, density: f64, seed: u64, polygons: &[Polygon]) -> Self {
        let grains = polygons
            .iter()
            .enumerate()
            .map(|(k, p)| GrainRecord {
                id: k as u64,
                vertices: p.vertices.clone(),
                velocity: None,
                angular_velocity: None,
                angle: None,
                wall: None,
            })
            .collect();
        Self {
            format: FORMAT.into(),
            version: VERSION,
            domain,
            mean_diameter,
            density,
            seed,
            material: None,
            preparation: None,
            tessellation_neighbours: None,
            grains,
        }
    }

    /// The grains' polygons (world frame, m), in file order.
    pub fn polygons(&self) -> Vec<Polygon> {
        self.grains.iter().map(|g| Polygon { vertices: g.vertices.clone() }).collect()
    }

    /// Check everything [`Packing::read`] checks.
    pub fn validate(&self) -> Result<(), PackingError> {
        if self.format != FORMAT {
            return Err(PackingError::WrongFormat(format!("{:?}", self.format)));
        }
        if self.version != VERSION {
            return Err(PackingError::UnsupportedVersion(self.version.to_string()));
        }
        let d = &self.domain;
        for (field, v) in [
            ("box.width", d.width),
            ("box.height", d.height),
            ("mean_diameter", self.mean_diameter),
            ("density", self.density),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PackingError::Header(field.into(), v));
            }
        }
        if let Some(m) = &self.material {
            check_material(m, self.density).map_err(PackingError::Invalid)?;
        }
        if let Some(p) = &self.preparation {
            p.check().map_err(PackingError::Invalid)?;
        }
        let mut first = std::collections::HashMap::with_capacity(self.grains.len());
        for (index, g) in self.grains.iter().enumerate() {
            let bad = |problem| PackingError::Grain { index, id: Some(g.id), problem };
            let finite = [
                ("vertices", g.vertices.iter().all(|v| v.is_finite())),
                ("velocity", g.velocity.is_none_or(|v| v.is_finite())),
                ("angular_velocity", g.angular_velocity.is_none_or(f64::is_finite)),
                ("angle", g.angle.is_none_or(f64::is_finite)),
            ];
            if let Some((field, _)) = finite.iter().find(|(_, ok)| !ok) {
                return Err(bad(GrainProblem::NonFinite((*field).into())));
            }
            is_convex_ccw(&g.vertices).map_err(|e| bad(GrainProblem::Polygon(e)))?;
            if let Some(&f) = first.get(&g.id) {
                return Err(PackingError::DuplicateId { index, id: g.id, first: f });
            }
            first.insert(g.id, index);
            if let Some(w) = g.wall.as_deref().filter(|w| !WALL_TAGS.contains(w)) {
                let m = format!("wall = {w:?} is not a wall tag: must be \"top\", \"bottom\" or null");
                return Err(bad(GrainProblem::Malformed(m)));
            }
        }
        if self.grains.is_empty() {
            return Err(PackingError::Invalid("grains is empty: a packing needs grains".into()));
        }
        for (k, [a, b]) in self.tessellation_neighbours.iter().flatten().enumerate() {
            if a >= b || !first.contains_key(a) || !first.contains_key(b) {
                return Err(PackingError::Invalid(format!(
                    "tessellation_neighbours[{k}] = [{a}, {b}]: must be two grain ids of this packing, the smaller first"
                )));
            }
        }
        self.check_scale()
    }

    /// The grains against the header: each grain reaches into the box (enlarged by one
    /// mean diameter on every side), and their mean area-equivalent diameter is within a
    /// factor 2 of `mean_diameter` (vertices and header in the same unit).
    fn check_scale(&self) -> Result<(), PackingError> {
        let (d, w, h) = (self.mean_diameter, self.domain.width, self.domain.height);
        for (index, g) in self.grains.iter().enumerate() {
            let (lo, hi) =
                g.vertices.iter().fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            if hi.x < -d || hi.y < -d || lo.x > w + d || lo.y > h + d {
                let c = crate::geometry::polygon_centroid(&g.vertices);
                let m = format!(
                    "lies outside the box [0, {w:.4e}] × [0, {h:.4e}] m by more than a mean diameter (centroid at \
                     ({:.4e}, {:.4e}) m)",
                    c.x, c.y
                );
                return Err(PackingError::Grain { index, id: Some(g.id), problem: GrainProblem::Outside(m) });
            }
        }
        let n = self.grains.len() as f64;
        let mean =
            self.grains.iter().map(|g| (polygon_area(&g.vertices) / std::f64::consts::FRAC_PI_4).sqrt()).sum::<f64>()
                / n;
        if !(mean >= 0.5 * d && mean <= 2.0 * d) {
            return Err(PackingError::Invalid(format!(
                "mean_diameter = {d:e} m, but the grains' mean area-equivalent diameter is {mean:.4e} m: they must \
                 agree within a factor 2 (vertices and mean_diameter in metres)"
            )));
        }
        Ok(())
    }

    /// Validate and render as JSON text: header fields one per line, one grain per line.
    pub fn to_json_string(&self) -> Result<String, PackingError> {
        self.validate()?;

        let mut s = String::from("{\n");
        s += &format!("  \"format\": {},\n", compact(&self.format)?);
        s += &format!("  \"version\": {},\n", self.version);
        s += &format!("  \"box\": {},\n", compact(&self.domain)?);
        s += &format!("  \"mean_diameter\": {},\n", compact(&self.mean_diameter)?);
        s += &format!("  \"density\": {},\n", compact(&self.density)?);
        s += &format!("  \"seed\": {},\n", self.seed);
        if let Some(m) = &self.material {
            s += &format!("  \"material\": {},\n", compact(m)?);
        }
        if let Some(p) = &self.preparation {
            s += &format!("  \"preparation\": {},\n", compact(p)?);
        }
        if let Some(t) = &self.tessellation_neighbours {
            s += &format!("  \"tessellation_neighbours\": {},\n", compact(t)?);
        }
        s += "  \"grains\": [";
        for (k, g) in self.grains.iter().enumerate() {
            s += if k == 0 { "\n    " } else { ",\n    " };
            s += &compact(g)?;
        }
        s += "\n  ]\n}\n";
        Ok(s)
    }

    /// Parse and validate JSON text (see the module documentation).
    pub fn from_json_str(text: &str) -> Result<Self, PackingError> {
        if text.trim().is_empty() {
            return Err(PackingError::Invalid("the packing file is empty".into()));
        }
        let value = exact_json::parse(text).map_err(PackingError::Json)?;
        let Value::Object(mut obj) = value else {
            return Err(PackingError::NotAnObject);
        };
        match obj.get("format") {
            Some(Value::String(f)) if f == FORMAT => {}
            other => return Err(PackingError::WrongFormat(show(other))),
        }
        match obj.get("version") {
            Some(v) if v.as_u64() == Some(VERSION) => {}
            other => return Err(PackingError::UnsupportedVersion(show(other))),
        }
        let grains = match obj.insert("grains".into(), Value::Array(Vec::new())) {
            Some(Value::Array(g)) => g,
            _ => {
                return Err(PackingError::Json(serde::de::Error::custom("`grains` must be an array")));
            }
        };
        let header = Value::Object(obj);
        if let Some((field, v)) = find_nonfinite(&header, "") {
            return Err(PackingError::Header(field, v));
        }
        check_header_fields(&header)?;
        let mut packing: Packing = serde_json::from_value(header).map_err(PackingError::Json)?;
        packing.grains.reserve(grains.len());
        for (index, g) in grains.into_iter().enumerate() {
            let id = g.get("id").and_then(Value::as_u64);
            let bad = |problem| PackingError::Grain { index, id, problem };
            if let Some((field, _)) = find_nonfinite(&g, "") {
                return Err(bad(GrainProblem::NonFinite(field)));
            }
            check_grain_fields(&g).map_err(|m| bad(GrainProblem::Malformed(m)))?;
            let rec = serde_json::from_value(g).map_err(|e| bad(GrainProblem::Malformed(e.to_string())))?;
            packing.grains.push(rec);
        }
        packing.validate()?;
        Ok(packing)
    }

    /// Write to `path` (validated first; nothing is written for an invalid packing).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), PackingError> {
        let path = path.as_ref();
        let text = self.to_json_string()?;
        std::fs::write(path, text).map_err(|source| PackingError::Io { path: path.into(), source })
    }

    /// Read and validate `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, PackingError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| PackingError::Io { path: path.into(), source })?;
        Self::from_json_str(&text)
    }
}

/// Compact JSON of a serializable value.
fn compact<T: Serialize + ?Sized>(v: &T) -> Result<String, PackingError> {
    serde_json::to_string(v).map_err(PackingError::Json)
}

/// A JSON value for an error message (`missing` when absent).
fn show(v: Option<&Value>) -> String {
    v.map_or_else(|| "missing".into(), Value::to_string)
}

/// Path (`vertices[2][1]`, `box.width`, …) of the first non-finite number in `v`: a
/// value `exact_json` left marked (NaN, ±Infinity, overflow) or a `null` inside an array
/// (serde_json's rendering of NaN), with the offending token.
fn find_nonfinite(v: &Value, path: &str) -> Option<(String, f64)> {
    if let Some(tok) = exact_json::nonfinite_marker(v) {
        return Some((path.into(), tok.parse().unwrap_or(f64::NAN)));
    }
    match v {
        Value::Array(a) => a.iter().enumerate().find_map(|(k, x)| {
            let p = format!("{path}[{k}]");
            if x.is_null() { Some((p, f64::NAN)) } else { find_nonfinite(x, &p) }
        }),
        Value::Object(o) => o
            .iter()
            .find_map(|(k, x)| find_nonfinite(x, &if path.is_empty() { k.clone() } else { format!("{path}.{k}") })),
        _ => None,
    }
}

/// The values a grain's `wall` tag may take (besides null).
const WALL_TAGS: [&str; 2] = ["top", "bottom"];

/// The JSON kind of a value, for a message.
fn kind(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

/// A pair `[x, y]` of numbers.
fn is_pair(v: &Value) -> bool {
    v.as_array().is_some_and(|a| a.len() == 2 && a.iter().all(Value::is_number))
}

/// Check the types of the header fields, naming the field (`seed: must be …`).
fn check_header_fields(header: &Value) -> Result<(), PackingError> {
    let bad = |field: &str, want: &str, v: &Value| {
        Err(PackingError::Invalid(format!("{field}: must be {want}, found {}", kind(v))))
    };
    for field in ["box", "mean_diameter", "density", "seed"] {
        let Some(v) = header.get(field) else {
            return Err(PackingError::Invalid(format!("missing field `{field}` in the header")));
        };
        match field {
            "box" if !v.is_object() => return bad(field, "an object {width, height, periodic_x, periodic_y}", v),
            "box" => {
                serde_json::from_value::<Domain>(v.clone()).map_err(|e| PackingError::Invalid(format!("box: {e}")))?;
            }
            "seed" if !v.is_u64() => return bad(field, "a non-negative integer", v),
            "mean_diameter" | "density" if !v.is_number() => return bad(field, "a number", v),
            _ => {}
        }
    }
    if let Some(v) = header.get("material").filter(|v| !v.is_null()) {
        if let Some((k, x)) = v.as_object().and_then(|o| o.iter().find(|(_, x)| !x.is_number())) {
            return bad(&format!("material.{k}"), "a number", x);
        }
        serde_json::from_value::<Material>(v.clone()).map_err(|e| PackingError::Invalid(format!("material: {e}")))?;
    }
    if let Some(v) = header.get("tessellation_neighbours").filter(|v| !v.is_null()) {
        serde_json::from_value::<Vec<[u64; 2]>>(v.clone()).map_err(|e| {
            PackingError::Invalid(format!("tessellation_neighbours: must be a list of pairs of grain ids ({e})"))
        })?;
    }
    if let Some(v) = header.get("preparation").filter(|v| !v.is_null()) {
        serde_json::from_value::<Preparation>(v.clone())
            .map_err(|e| PackingError::Invalid(format!("preparation: {e}")))?;
    }
    Ok(())
}

/// Check the types of a grain record's fields, naming the field (`vertices[2]: …`).
fn check_grain_fields(g: &Value) -> Result<(), String> {
    let Some(o) = g.as_object() else {
        return Err(format!("a grain must be an object, found {}", kind(g)));
    };
    if let Some(v) = o.get("id")
        && !v.is_u64()
    {
        return Err(format!("id: must be a non-negative integer, found {}", kind(v)));
    }
    if let Some(v) = o.get("vertices") {
        let Some(a) = v.as_array() else {
            return Err(format!("vertices: must be an array of [x, y] pairs, found {}", kind(v)));
        };
        if let Some(k) = a.iter().position(|p| !is_pair(p)) {
            return Err(format!("vertices[{k}]: must be a pair [x, y] of numbers, found {}", kind(&a[k])));
        }
    }
    if let Some(v) = o.get("velocity").filter(|v| !v.is_null() && !is_pair(v)) {
        return Err(format!("velocity: must be a pair [vx, vy] of numbers, found {}", kind(v)));
    }
    for field in ["angular_velocity", "angle"] {
        if let Some(v) = o.get(field).filter(|v| !v.is_null() && !v.is_number()) {
            return Err(format!("{field}: must be a number, found {}", kind(v)));
        }
    }
    if let Some(v) = o.get("wall").filter(|v| !v.is_null() && !v.is_string()) {
        return Err(format!("wall: must be \"top\", \"bottom\" or null, found {}", kind(v)));
    }
    Ok(())
}
