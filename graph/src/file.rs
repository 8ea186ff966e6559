//! The graph file format: JSON, human-readable, diff-friendly, canonical.
//!
//! ```json
//! {
//!   "heliform": 1,
//!   "nodes": {
//!     "a": { "type": "Number", "params": { "value": 2.0 } },
//!     "sum": { "type": "Add" }
//!   },
//!   "links": [
//!     ["a.value", "sum.a"]
//!   ],
//!   "view": { "a": { "x": 0, "y": 0 } }
//! }
//! ```
//! Writing is canonical: keys sorted (top level in the fixed order `heliform`, `nodes`, `links`,
//! `view`), links sorted and one per line, two-space indent, small values kept on one line.
//! Loading then saving gives identical bytes. Editor layout lives only under `view`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value as Json;

use crate::error::GraphError;
use crate::json::{census, inline, json_string, parse_strict, write_pretty, LINE_WIDTH};

/// The format version this build writes.
pub const FORMAT_VERSION: u64 = 1;

/// Upper bounds that keep a small hostile file from exhausting memory.
pub const MAX_FILE_BYTES: usize = 64 << 20;
pub const MAX_NODES: usize = 200_000;
pub const MAX_LINKS: usize = 1_000_000;
/// JSON values of any kind in one file, embedded graphs included (about 32 bytes each in memory).
pub const MAX_JSON_VALUES: usize = 8_000_000;

/// A graph file as written on disk, before validation against the node registry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GraphFile {
    pub nodes: BTreeMap<String, NodeEntry>,
    /// `[from "node.port", to "node.port"]`.
    pub links: Vec<[String; 2]>,
    /// Editor state by node id (position, ...). Never read by the evaluator.
    pub view: BTreeMap<String, Json>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeEntry {
    #[serde(rename = "type")]
    pub type_name: String,
    /// Only the params the user set; the rest take their declared default.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub params: BTreeMap<String, Json>,
}

/// A migration from format version N to N + 1, rewriting the JSON document.
pub type Migration = fn(Json) -> Result<Json, String>;

/// Migrations of the released format versions: entry `i` upgrades version `i + 1` to `i + 2`.
/// Version 1 is the first, so there are none yet.
pub const MIGRATIONS: &[Migration] = &[];

impl GraphFile {
    /// Parses a graph file, migrating older format versions.
    pub fn parse(text: &str) -> Result<GraphFile, GraphError> {
        GraphFile::parse_with(text, FORMAT_VERSION, MIGRATIONS)
    }

    /// Parses with an explicit current version and migration table (tests use this).
    pub fn parse_with(
        text: &str,
        current: u64,
        migrations: &[Migration],
    ) -> Result<GraphFile, GraphError> {
        if text.len() > MAX_FILE_BYTES {
            return Err(GraphError::TooLarge {
                what: "the file (bytes)",
                found: text.len(),
                limit: MAX_FILE_BYTES,
            });
        }
        // Count first, building nothing: the nodes of embedded graphs (Loop bodies) count too.
        if let Err(c) = census(text, MAX_NODES, MAX_JSON_VALUES) {
            if c.nodes > MAX_NODES {
                return Err(GraphError::TooMany {
                    what: "nodes (those of embedded graphs such as Loop bodies included)",
                    limit: MAX_NODES,
                });
            }
            if c.values > MAX_JSON_VALUES {
                return Err(GraphError::TooMany {
                    what: "JSON values",
                    limit: MAX_JSON_VALUES,
                });
            }
        }
        let doc = parse_strict(text).map_err(|e| GraphError::Syntax(e.to_string()))?;
        let doc = migrate(doc, current, migrations)?;
        GraphFile::from_json(doc)
    }

    fn from_json(doc: Json) -> Result<GraphFile, GraphError> {
        let Json::Object(mut top) = doc else {
            return Err(GraphError::Format(
                "the file must be a JSON object with `heliform` and `nodes`".into(),
            ));
        };
        top.remove("heliform");
        let nodes = top
            .remove("nodes")
            .unwrap_or_else(|| Json::Object(Default::default()));
        let links = top.remove("links").unwrap_or_else(|| Json::Array(vec![]));
        let view = top
            .remove("view")
            .unwrap_or_else(|| Json::Object(Default::default()));
        if let Some(key) = top.keys().next() {
            return Err(GraphError::Format(format!(
                "unknown top-level field `{key}`; the fields are `heliform`, `nodes`, `links` and `view`"
            )));
        }
        let Json::Object(nodes) = nodes else {
            return Err(GraphError::Format(
                "`nodes` must be an object mapping node ids to nodes".into(),
            ));
        };
        if nodes.len() > MAX_NODES {
            return Err(GraphError::TooLarge {
                what: "the number of nodes",
                found: nodes.len(),
                limit: MAX_NODES,
            });
        }
        let mut file = GraphFile::default();
        for (id, entry) in nodes {
            let entry: NodeEntry =
                serde_json::from_value(entry).map_err(|e| GraphError::NodeField {
                    node: id.clone(),
                    message: e.to_string(),
                })?;
            file.nodes.insert(id, entry);
        }
        let Json::Array(links) = links else {
            return Err(GraphError::Format(
                "`links` must be a list of [\"from.port\", \"to.port\"] pairs".into(),
            ));
        };
        if links.len() > MAX_LINKS {
            return Err(GraphError::TooLarge {
                what: "the number of links",
                found: links.len(),
                limit: MAX_LINKS,
            });
        }
        for (i, link) in links.into_iter().enumerate() {
            let pair: [String; 2] = serde_json::from_value(link.clone()).map_err(|_| {
                GraphError::Format(format!(
                    "link {} is {}; a link is [\"from.port\", \"to.port\"]",
                    i + 1,
                    crate::json::describe(&link)
                ))
            })?;
            file.links.push(pair);
        }
        let Json::Object(view) = view else {
            return Err(GraphError::Format(
                "`view` must be an object mapping node ids to editor state".into(),
            ));
        };
        file.view = view.into_iter().collect();
        Ok(file)
    }

    /// The canonical text of this file.
    pub fn to_canonical_string(&self) -> String {
        let mut links = self.links.clone();
        links.sort();
        let mut out = String::new();
        out.push_str(&format!(
            "{{\n  \"heliform\": {FORMAT_VERSION},\n  \"nodes\": {{"
        ));
        for (i, (id, entry)) in self.nodes.iter().enumerate() {
            out.push_str(if i == 0 { "\n" } else { ",\n" });
            write_node(&mut out, id, entry);
        }
        out.push_str(if self.nodes.is_empty() {
            "},\n"
        } else {
            "\n  },\n"
        });
        out.push_str("  \"links\": [");
        for (i, [from, to]) in links.iter().enumerate() {
            out.push_str(if i == 0 { "\n" } else { ",\n" });
            out.push_str(&format!("    [{}, {}]", json_string(from), json_string(to)));
        }
        out.push_str(if links.is_empty() { "]" } else { "\n  ]" });
        if !self.view.is_empty() {
            out.push_str(",\n  \"view\": ");
            let view = Json::Object(self.view.clone().into_iter().collect());
            write_pretty(&mut out, &view, 2, 10);
        }
        out.push_str("\n}\n");
        out
    }
}

/// A node entry, `type` first then `params`: on one line when it fits.
fn write_node(out: &mut String, id: &str, entry: &NodeEntry) {
    let key = format!("    {}: ", json_string(id));
    let type_field = format!("\"type\": {}", json_string(&entry.type_name));
    let params = Json::Object(entry.params.clone().into_iter().collect());
    out.push_str(&key);
    if entry.params.is_empty() {
        out.push_str(&format!("{{ {type_field} }}"));
        return;
    }
    let one_line = format!("{{ {type_field}, \"params\": {} }}", inline(&params));
    if key.len() + one_line.len() <= LINE_WIDTH {
        out.push_str(&one_line);
        return;
    }
    out.push_str(&format!("{{\n      {type_field},\n      \"params\": "));
    write_pretty(out, &params, 6, 16);
    out.push_str("\n    }");
}

fn migrate(mut doc: Json, current: u64, migrations: &[Migration]) -> Result<Json, GraphError> {
    let version = match doc.get("heliform") {
        Some(v) => v.as_u64().ok_or_else(|| {
            GraphError::Format(format!("`heliform` must be the format version number, found {v}"))
        })?,
        None => {
            return Err(GraphError::Format(
                "missing `\"heliform\": 1`: is this a Heliform graph file? (the first field names the format version)".into(),
            ))
        }
    };
    if version > current {
        return Err(GraphError::NewerVersion {
            found: version,
            supported: current,
        });
    }
    if version == 0 {
        return Err(GraphError::UnknownVersion { found: version });
    }
    for v in version..current {
        let step = migrations.get((v - 1) as usize).ok_or_else(|| {
            GraphError::Format(format!("no migration from format version {v} to {}", v + 1))
        })?;
        doc = step(doc).map_err(|e| {
            GraphError::Format(format!("migrating from version {v} to {}: {e}", v + 1))
        })?;
        doc["heliform"] = Json::from(v + 1);
    }
    Ok(doc)
}
