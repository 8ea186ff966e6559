//! JSON text helpers shared by the file format, values and declarations: the strict reader
//! (duplicate keys refused) and the canonical writer. Depends on no other module of the crate.

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::Value as Json;

/// Parses JSON like `serde_json::from_str`, but refuses a key that appears twice in one object
/// (serde_json keeps the last silently, and a canonical rewrite would then drop the first).
/// The error names the line and column.
pub fn parse_strict(text: &str) -> Result<Json, serde_json::Error> {
    serde_json::from_str::<Strict>(text).map(|s| s.0)
}

struct Strict(Json);

impl<'de> Deserialize<'de> for Strict {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Strict, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Json;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Json, E> {
        Ok(Json::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Json, E> {
        Ok(Json::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Json, E> {
        Ok(Json::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Json, E> {
        // JSON text cannot spell NaN or infinity; serde_json maps overflowing literals to
        // infinity, which has no JSON value: null, as `serde_json::Value` does.
        Ok(serde_json::Number::from_f64(v).map_or(Json::Null, Json::Number))
    }
    fn visit_str<E>(self, v: &str) -> Result<Json, E> {
        Ok(Json::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> Result<Json, E> {
        Ok(Json::String(v))
    }
    fn visit_unit<E>(self) -> Result<Json, E> {
        Ok(Json::Null)
    }
    fn visit_none<E>(self) -> Result<Json, E> {
        Ok(Json::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Json, A::Error> {
        let mut items = Vec::new();
        while let Some(Strict(v)) = seq.next_element()? {
            items.push(v);
        }
        Ok(Json::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Json, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "the key `{}` appears twice in one object; keep one",
                    shorten(&key, 60)
                )));
            }
            let Strict(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Json::Object(out))
    }
}

/// What [`census`] counts in a JSON text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Census {
    /// Entries of every object under a `nodes` key, at any depth: the nodes of a graph file and
    /// of the graphs embedded in it (a Loop's body).
    pub nodes: usize,
    /// JSON values of any kind.
    pub values: usize,
}

/// Counts nodes and values in `text` in one pass that builds nothing, stopping as soon as a
/// count passes its limit, so a hostile file is refused before it costs memory. `Err` carries
/// the counts so far when the text is not JSON or a limit was passed.
pub fn census(text: &str, max_nodes: usize, max_values: usize) -> Result<Census, Census> {
    let counts = Counts {
        census: std::cell::Cell::new(Census::default()),
        max_nodes,
        max_values,
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let walk = Walk {
        counts: &counts,
        nodes_map: false,
    };
    let ok = de::DeserializeSeed::deserialize(walk, &mut de).is_ok() && de.end().is_ok();
    let c = counts.census.get();
    if ok {
        Ok(c)
    } else {
        Err(c)
    }
}

struct Counts {
    census: std::cell::Cell<Census>,
    max_nodes: usize,
    max_values: usize,
}

impl Counts {
    fn add<E: de::Error>(&self, nodes: usize, values: usize) -> Result<(), E> {
        let mut c = self.census.get();
        c.nodes += nodes;
        c.values += values;
        self.census.set(c);
        if c.nodes > self.max_nodes || c.values > self.max_values {
            return Err(E::custom("limit"));
        }
        Ok(())
    }
}

#[derive(Clone, Copy)]
struct Walk<'c> {
    counts: &'c Counts,
    /// The value under a `nodes` key: an object's entries are nodes.
    nodes_map: bool,
}

impl<'de> de::DeserializeSeed<'de> for Walk<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.counts.add(0, 1)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        self.counts.add(0, 1)?;
        let item = Walk {
            counts: self.counts,
            nodes_map: false,
        };
        while seq.next_element_seed(item)?.is_some() {}
        Ok(())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        self.counts.add(0, 1)?;
        while let Some(is_nodes) = map.next_key_seed(IsNodesKey)? {
            if self.nodes_map {
                self.counts.add(1, 0)?;
            }
            map.next_value_seed(Walk {
                counts: self.counts,
                nodes_map: is_nodes,
            })?;
        }
        Ok(())
    }
}

/// A map key, read as whether it is `nodes`.
struct IsNodesKey;

impl<'de> de::DeserializeSeed<'de> for IsNodesKey {
    type Value = bool;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<bool, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for IsNodesKey {
    type Value = bool;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a key")
    }
    fn visit_str<E>(self, v: &str) -> Result<bool, E> {
        Ok(v == "nodes")
    }
}

/// At most `max` bytes of `text`, cut at a character boundary, with `...` when cut.
pub fn shorten(text: &str, max: usize) -> String {
    if text.len() <= max {
        return text.to_string();
    }
    let mut end = max.saturating_sub(3);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}...", &text[..end])
}

/// `a number (3)`, `a string ("x")`, ... for error messages.
pub fn describe(v: &Json) -> String {
    let kind = match v {
        Json::Null => return "null".into(),
        Json::Bool(_) => "a boolean",
        Json::Number(_) => "a number",
        Json::String(_) => "a string",
        Json::Array(_) => "a list",
        Json::Object(_) => "an object",
    };
    format!("{kind} ({})", shorten(&v.to_string(), 40))
}

/// The widest a value may be to stay on one line, counting its indentation and key.
pub(crate) const LINE_WIDTH: usize = 100;

pub(crate) fn json_string(s: &str) -> String {
    serde_json::to_string(s).expect("a string serializes")
}

/// JSON on one line with the spacing of the canonical format: `{ "a": 1, "b": [1, 2] }`.
pub(crate) fn inline(v: &Json) -> String {
    match v {
        Json::Array(items) => format!(
            "[{}]",
            items.iter().map(inline).collect::<Vec<_>>().join(", ")
        ),
        Json::Object(map) if map.is_empty() => "{}".into(),
        Json::Object(map) => {
            let fields: Vec<String> = sorted(map)
                .into_iter()
                .map(|(k, v)| format!("{}: {}", json_string(k), inline(v)))
                .collect();
            format!("{{ {} }}", fields.join(", "))
        }
        scalar => scalar.to_string(),
    }
}

/// Object fields in key order, whatever map type serde_json was built with.
fn sorted(map: &serde_json::Map<String, Json>) -> Vec<(&String, &Json)> {
    let mut fields: Vec<_> = map.iter().collect();
    fields.sort_by(|a, b| a.0.cmp(b.0));
    fields
}

/// Canonical JSON text of any value (sorted keys, canonical spacing); used for hashing params.
pub fn canonical_json(v: &Json) -> String {
    let mut out = String::new();
    write_pretty(&mut out, v, 0, 0);
    out
}

/// Writes `v` at `indent`, `used` columns already taken on the current line: on one line when
/// it fits, else one item per line.
pub(crate) fn write_pretty(out: &mut String, v: &Json, indent: usize, used: usize) {
    let one_line = inline(v);
    let is_container = matches!(v, Json::Array(a) if !a.is_empty())
        || matches!(v, Json::Object(o) if !o.is_empty());
    if !is_container || used + one_line.len() <= LINE_WIDTH {
        out.push_str(&one_line);
        return;
    }
    let pad = " ".repeat(indent + 2);
    match v {
        Json::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                out.push_str(if i == 0 { "\n" } else { ",\n" });
                out.push_str(&pad);
                write_pretty(out, item, indent + 2, indent + 2);
            }
            out.push_str(&format!("\n{}]", " ".repeat(indent)));
        }
        Json::Object(map) => {
            out.push('{');
            for (i, (k, item)) in sorted(map).into_iter().enumerate() {
                out.push_str(if i == 0 { "\n" } else { ",\n" });
                let key = format!("{pad}{}: ", json_string(k));
                out.push_str(&key);
                write_pretty(out, item, indent + 2, key.len());
            }
            out.push_str(&format!("\n{}}}", " ".repeat(indent)));
        }
        _ => unreachable!("scalars are written inline"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicate_keys_are_refused_with_their_line() {
        let e = parse_strict("{\n  \"a\": 1,\n  \"a\": 2\n}").unwrap_err();
        assert_eq!(e.line(), 3, "{e}");
        assert!(e.to_string().contains("`a` appears twice"), "{e}");
        // Nested objects too, and equal keys in different objects are fine.
        assert!(parse_strict(r#"{"x": {"b": 1, "b": 1}}"#).is_err());
        assert_eq!(
            parse_strict(r#"{"x": {"b": 1}, "y": {"b": [1.5, "s", null, true]}}"#).unwrap(),
            serde_json::json!({"x": {"b": 1}, "y": {"b": [1.5, "s", null, true]}})
        );
    }

    #[test]
    fn the_census_counts_embedded_nodes_and_stops_at_a_limit() {
        let text = r#"{"heliform": 1, "nodes": {"a": {"type": "Loop", "params": {"body":
            {"heliform": 1, "nodes": {"x": {"type": "Number"}, "y": {"type": "Number"}}}}}}}"#;
        let c = census(text, 10, 1000).unwrap();
        assert_eq!(c.nodes, 3);
        // 1 heliform + nodes map + a + type + params + body + heliform + nodes + x, type + y, type.
        assert_eq!(c.values, 13);
        assert_eq!(census(text, 2, 1000).unwrap_err().nodes, 3);
        assert!(census("{\"nodes\": ", 10, 10).is_err());
    }

    #[test]
    fn descriptions_cut_long_text_at_a_character_boundary() {
        // 'é' is two bytes: a cut at a fixed byte count lands inside one.
        let v = Json::String(format!("a{}", "é".repeat(40)));
        let d = describe(&v);
        assert!(
            d.starts_with("a string (\"aé") && d.ends_with("...)"),
            "{d}"
        );
        assert_eq!(shorten("abc", 10), "abc");
        assert_eq!(shorten("ééééé", 6), "é...");
    }
}
