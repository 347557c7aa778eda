//! The room file format (TOML, schema 1) → [`RoomSpec`], with errors naming the entry.
//!
//! ```toml
//! schema = 1
//! name = "Room 3: two halls and a door"
//! size = 2750.0        # optional, square side, mm; default 2750
//! zones = 50           # optional, zones per side; default 50
//! [start]              # optional; default x = 55, y = 55, heading_deg = 0
//! x = 55.0
//! y = 55.0
//! heading_deg = 0.0    # or heading_rad (radians), not both
//! [[walls]]            # inner walls; the four outer walls always exist
//! from = [1375.0, 0.0]
//! to = [1375.0, 1200.0]
//! [[obstacles]]
//! center = [2000.0, 2000.0]
//! radius = 150.0
//! ```
//!
//! Round trip: [`write`] gives text that [`parse`] reads back to the same spec bit for bit,
//! so that the text (the room key is the SHA-256 of it) stands for one room. Numbers are
//! written in Rust's shortest form that reads back exactly. The start heading is held in
//! radians; it is written as the `heading_deg` that [`parse`] turns into exactly that value
//! (`d.to_radians()`, the degrees given in a file or the nearest that does) or, for a
//! heading that no degree value gives (rooms built in code), as `heading_rad`.

use super::spec::{MAX_OBSTACLES, MAX_WALLS, RoomSpec, check_zones};
use crate::error::{Error, Result};
use toml::{Table, Value};

/// Largest room file accepted, bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Parses room TOML `text`; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<RoomSpec> {
    let table = parse_table(text, source)?;
    let t = Fields::new(&table, "", source);
    t.only(&[
        "schema",
        "name",
        "size",
        "zones",
        "start",
        "walls",
        "obstacles",
    ])?;
    let schema = t.integer("schema")?;
    if schema != 1 {
        return Err(t.err("schema", format!("expected 1, got {schema}")));
    }
    let default = RoomSpec::default();
    let name = t.opt_string("name")?.unwrap_or_else(|| source.to_owned());
    let size = t.opt_number("size")?.unwrap_or(default.size);
    let zones = match t.opt_integer("zones")? {
        None => default.zones,
        Some(z) => check_zones(z, source)?,
    };
    let start = match table.get("start") {
        None => default.start,
        Some(v) => parse_start(&Fields::table(v, "start", source)?, default.start)?,
    };
    Ok(RoomSpec {
        name,
        size,
        zones,
        start,
        walls: parse_walls(&t, source)?,
        obstacles: parse_obstacles(&t, source)?,
    })
}

/// The TOML table of `text`, at most [`MAX_FILE_BYTES`] long; syntax errors name the line
/// and column.
fn parse_table(text: &str, source: &str) -> Result<Table> {
    if text.len() > MAX_FILE_BYTES {
        return Err(Error::room(
            source,
            "",
            format!(
                "file is {} bytes, more than the {MAX_FILE_BYTES} bytes a room file may have",
                text.len()
            ),
        ));
    }
    text.parse().map_err(|e: toml::de::Error| {
        let at = e
            .span()
            .map(|s| {
                let (line, col) = line_col(text, s.start);
                format!(" at line {line}, column {col}")
            })
            .unwrap_or_default();
        Error::room(
            source,
            "",
            format!("invalid TOML{at}: {}", e.message().trim()),
        )
    })
}

/// The `[start]` table over the `default` start; the heading in degrees or radians.
fn parse_start(s: &Fields<'_>, default: [f64; 3]) -> Result<[f64; 3]> {
    s.only(&["x", "y", "heading_deg", "heading_rad"])?;
    let x = s.opt_number("x")?.unwrap_or(default[0]);
    let y = s.opt_number("y")?.unwrap_or(default[1]);
    let heading = match (s.opt_number("heading_deg")?, s.opt_number("heading_rad")?) {
        (Some(_), Some(_)) => {
            return Err(s.err(
                "heading_rad",
                "give heading_deg or heading_rad, not both".to_owned(),
            ));
        }
        (Some(deg), None) => deg.to_radians(),
        (None, Some(rad)) => rad,
        (None, None) => 0.0,
    };
    Ok([x, y, heading])
}

/// The `[[walls]]` array as `[x0, y0, x1, y1]`.
fn parse_walls(t: &Fields<'_>, source: &str) -> Result<Vec<[f64; 4]>> {
    let mut walls = Vec::new();
    for (i, w) in t.array("walls", MAX_WALLS)?.iter().enumerate() {
        let w = Fields::table(w, &format!("walls[{i}]"), source)?;
        w.only(&["from", "to"])?;
        let [x0, y0] = w.point("from")?;
        let [x1, y1] = w.point("to")?;
        walls.push([x0, y0, x1, y1]);
    }
    Ok(walls)
}

/// The `[[obstacles]]` array as `[x, y, radius]`.
fn parse_obstacles(t: &Fields<'_>, source: &str) -> Result<Vec<[f64; 3]>> {
    let mut obstacles = Vec::new();
    for (i, o) in t.array("obstacles", MAX_OBSTACLES)?.iter().enumerate() {
        let o = Fields::table(o, &format!("obstacles[{i}]"), source)?;
        o.only(&["center", "radius"])?;
        let [x, y] = o.point("center")?;
        obstacles.push([x, y, o.number("radius")?]);
    }
    Ok(obstacles)
}

/// Writes `spec` as room TOML (schema 1) that [`parse`] reads back to the same spec.
pub fn write(spec: &RoomSpec) -> String {
    let mut out = String::new();
    let q = |s: &str| Value::String(s.to_owned()).to_string();
    out.push_str(&format!("schema = 1\nname = {}\n", q(&spec.name)));
    out.push_str(&format!("size = {:?}\nzones = {}\n", spec.size, spec.zones));
    let heading = match exact_degrees(spec.start[2]) {
        Some(deg) => format!("heading_deg = {deg:?}"),
        None => format!("heading_rad = {:?}", spec.start[2]),
    };
    out.push_str(&format!(
        "\n[start]\nx = {:?}\ny = {:?}\n{heading}\n",
        spec.start[0], spec.start[1]
    ));
    for w in &spec.walls {
        out.push_str(&format!(
            "\n[[walls]]\nfrom = [{:?}, {:?}]\nto = [{:?}, {:?}]\n",
            w[0], w[1], w[2], w[3]
        ));
    }
    for o in &spec.obstacles {
        out.push_str(&format!(
            "\n[[obstacles]]\ncenter = [{:?}, {:?}]\nradius = {:?}\n",
            o[0], o[1], o[2]
        ));
    }
    out
}

/// The degrees `d` with `d.to_radians() == rad` bit for bit, if any: `rad.to_degrees()`
/// when it is one (so the text of a heading that already round-trips stays as it was),
/// else the nearest of its neighbours within [`NEAR_ULPS`] units in the last place that is.
pub fn exact_degrees(rad: f64) -> Option<f64> {
    let d0 = rad.to_degrees();
    let exact = |d: f64| d.is_finite() && d.to_radians().to_bits() == rad.to_bits();
    if exact(d0) {
        return Some(d0);
    }
    let bits = d0.to_bits();
    (1..=NEAR_ULPS)
        .flat_map(|k| [bits.checked_add(k), bits.checked_sub(k)])
        .flatten()
        .map(f64::from_bits)
        .find(|&d| exact(d))
}

/// How far (units in the last place) from `rad.to_degrees()` [`exact_degrees`] looks: a
/// degree → radian → degree trip rounds three times (twice in the products, once in
/// `180 / π`) and lands within a few units of where it began (`tests/room_files.rs`).
const NEAR_ULPS: u64 = 4;

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A TOML table being read, with the path of its entry for messages.
struct Fields<'a> {
    table: &'a Table,
    path: String,
    source: &'a str,
}

impl<'a> Fields<'a> {
    fn new(table: &'a Table, path: &str, source: &'a str) -> Self {
        Fields {
            table,
            path: path.to_owned(),
            source,
        }
    }

    fn table(value: &'a Value, path: &str, source: &'a str) -> Result<Self> {
        match value {
            Value::Table(t) => Ok(Fields::new(t, path, source)),
            other => Err(Error::room(
                source,
                path,
                format!("expected a table, got {}", other.type_str()),
            )),
        }
    }

    fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn err(&self, key: &str, message: String) -> Error {
        Error::room(self.source, &self.field(key), message)
    }

    fn only(&self, allowed: &[&str]) -> Result<()> {
        for key in self.table.keys() {
            if !allowed.contains(&key.as_str()) {
                return Err(self.err(
                    key,
                    format!("unknown key; expected one of {}", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    fn required(&self, key: &str) -> Result<&'a Value> {
        self.table
            .get(key)
            .ok_or_else(|| self.err(key, "missing".to_owned()))
    }

    fn integer(&self, key: &str) -> Result<i64> {
        match self.required(key)? {
            Value::Integer(i) => Ok(*i),
            other => Err(self.err(
                key,
                format!("expected an integer, got {}", other.type_str()),
            )),
        }
    }

    fn opt_integer(&self, key: &str) -> Result<Option<i64>> {
        self.table.get(key).map(|_| self.integer(key)).transpose()
    }

    fn opt_string(&self, key: &str) -> Result<Option<String>> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(other) => {
                Err(self.err(key, format!("expected a string, got {}", other.type_str())))
            }
        }
    }

    fn number(&self, key: &str) -> Result<f64> {
        to_number(self.required(key)?).map_err(|m| self.err(key, m))
    }

    fn opt_number(&self, key: &str) -> Result<Option<f64>> {
        self.table.get(key).map(|_| self.number(key)).transpose()
    }

    fn array(&self, key: &str, max: usize) -> Result<&'a [Value]> {
        match self.table.get(key) {
            None => Ok(&[]),
            Some(Value::Array(a)) if a.len() > max => Err(self.err(
                key,
                format!("{} entries, more than the {max} allowed", a.len()),
            )),
            Some(Value::Array(a)) => Ok(a.as_slice()),
            Some(other) => Err(self.err(
                key,
                format!("expected an array of tables, got {}", other.type_str()),
            )),
        }
    }

    fn point(&self, key: &str) -> Result<[f64; 2]> {
        match self.required(key)? {
            Value::Array(a) if a.len() == 2 => {
                let x = to_number(&a[0]).map_err(|m| self.err(key, format!("x: {m}")))?;
                let y = to_number(&a[1]).map_err(|m| self.err(key, format!("y: {m}")))?;
                Ok([x, y])
            }
            Value::Array(a) => Err(self.err(
                key,
                format!("expected [x, y] (2 numbers, mm), got {} values", a.len()),
            )),
            other => Err(self.err(
                key,
                format!("expected [x, y] (2 numbers, mm), got {}", other.type_str()),
            )),
        }
    }
}

fn to_number(v: &Value) -> std::result::Result<f64, String> {
    let x = match v {
        Value::Float(f) => *f,
        Value::Integer(i) => *i as f64,
        other => return Err(format!("expected a number, got {}", other.type_str())),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("expected a finite number, got {x}"))
    }
}
