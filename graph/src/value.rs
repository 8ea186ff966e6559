//! Values that flow along links, and the port types that check links.
//!
//! A [`Value`] is immutable and cheap to clone (an `Arc` or a scalar). Its content hash is computed
//! once, when the value is made, so the evaluator can build cache keys from input hashes without
//! rehashing a mesh at every evaluation.

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use xxhash_rust::xxh3::Xxh3;

/// A 128-bit content hash (xxh3). Not cryptographic: it keys caches, it does not authenticate.
pub type ContentHash = u128;

/// The type of a port. Domain crates add their own types with [`PortType::Data`] and a name
/// (`"Mesh"`, `"Weather"`); the engine only needs to compare them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PortType {
    /// One finite `f64`.
    Number,
    /// A list of finite `f64` (a series). A `Number` output may feed a `Numbers` input.
    Numbers,
    Bool,
    Text,
    /// A structured JSON value.
    Json,
    /// A domain value implementing [`Data`], named by its type name.
    Data(&'static str),
    /// Accepts any value (generic nodes such as a viewer or a list item picker).
    Any,
}

impl PortType {
    /// Whether a link from an output of type `from` may feed an input of this type.
    pub fn accepts(self, from: PortType) -> bool {
        self == from
            || self == PortType::Any
            || (self == PortType::Numbers && from == PortType::Number)
    }

    pub fn name(self) -> &'static str {
        match self {
            PortType::Number => "Number",
            PortType::Numbers => "Numbers",
            PortType::Bool => "Bool",
            PortType::Text => "Text",
            PortType::Json => "Json",
            PortType::Data(name) => name,
            PortType::Any => "Any",
        }
    }
}

impl fmt::Display for PortType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A domain value (a mesh, a weather year, a sun path). Implemented by the node library.
pub trait Data: Any + Send + Sync + fmt::Debug {
    /// The port type name this value travels under, e.g. `"Mesh"`.
    fn type_name(&self) -> &'static str;
    /// Feed the value's full content to the hasher. Called once, when the value is wrapped.
    fn hash_content(&self, hasher: &mut Xxh3);
    /// A small JSON summary for reports (counts, ranges), never the full content.
    fn summary(&self) -> serde_json::Value;
    /// The full value as JSON (for `heliform get`).
    fn to_json(&self) -> serde_json::Value;
    /// `Err(what)` when the value holds a non-finite number where a number is expected.
    /// The evaluator calls this on every output so a NaN never travels silently.
    fn check_finite(&self) -> Result<(), String> {
        Ok(())
    }
}

#[derive(Clone)]
enum Kind {
    Number(f64),
    Numbers(Arc<[f64]>),
    Bool(bool),
    Text(Arc<str>),
    Json(Arc<serde_json::Value>),
    Data(Arc<dyn Data>),
}

/// An immutable value with its content hash.
#[derive(Clone)]
pub struct Value {
    kind: Kind,
    hash: ContentHash,
}

/// Numbers are hashed by their bit pattern, so `0.0` and `-0.0` differ; that only costs a
/// recomputation, never a wrong cache hit.
fn hash_f64s(tag: u8, values: &[f64]) -> ContentHash {
    let mut h = Xxh3::new();
    h.update(&[tag]);
    for v in values {
        h.update(&v.to_bits().to_le_bytes());
    }
    h.digest128()
}

fn hash_bytes(tag: u8, bytes: &[u8]) -> ContentHash {
    let mut h = Xxh3::new();
    h.update(&[tag]);
    h.update(bytes);
    h.digest128()
}

impl Value {
    pub fn number(v: f64) -> Value {
        Value {
            kind: Kind::Number(v),
            hash: hash_f64s(1, &[v]),
        }
    }

    pub fn numbers(values: impl Into<Arc<[f64]>>) -> Value {
        let values = values.into();
        let hash = hash_f64s(2, &values);
        Value {
            kind: Kind::Numbers(values),
            hash,
        }
    }

    pub fn bool(v: bool) -> Value {
        Value {
            kind: Kind::Bool(v),
            hash: hash_bytes(3, &[v as u8]),
        }
    }

    pub fn text(v: impl Into<Arc<str>>) -> Value {
        let v = v.into();
        let hash = hash_bytes(4, v.as_bytes());
        Value {
            kind: Kind::Text(v),
            hash,
        }
    }

    pub fn json(v: serde_json::Value) -> Value {
        let hash = hash_bytes(5, crate::json::canonical_json(&v).as_bytes());
        Value {
            kind: Kind::Json(Arc::new(v)),
            hash,
        }
    }

    /// Wrap a domain value; its content is hashed here, once.
    pub fn data<T: Data>(v: T) -> Value {
        Value::shared_data(Arc::new(v))
    }

    pub fn shared_data(v: Arc<dyn Data>) -> Value {
        let mut h = Xxh3::new();
        h.update(&[6]);
        h.update(v.type_name().as_bytes());
        v.hash_content(&mut h);
        Value {
            hash: h.digest128(),
            kind: Kind::Data(v),
        }
    }

    pub fn content_hash(&self) -> ContentHash {
        self.hash
    }

    pub fn port_type(&self) -> PortType {
        match &self.kind {
            Kind::Number(_) => PortType::Number,
            Kind::Numbers(_) => PortType::Numbers,
            Kind::Bool(_) => PortType::Bool,
            Kind::Text(_) => PortType::Text,
            Kind::Json(_) => PortType::Json,
            Kind::Data(d) => PortType::Data(d.type_name()),
        }
    }

    pub fn as_number(&self) -> Option<f64> {
        match self.kind {
            Kind::Number(v) => Some(v),
            _ => None,
        }
    }

    /// A `Numbers` value, or a `Number` seen as a one-element list.
    pub fn as_numbers(&self) -> Option<&[f64]> {
        match &self.kind {
            Kind::Numbers(v) => Some(v),
            Kind::Number(v) => Some(std::slice::from_ref(v)),
            _ => None,
        }
    }

    pub fn as_bool(&self) -> Option<bool> {
        match self.kind {
            Kind::Bool(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_text(&self) -> Option<&str> {
        match &self.kind {
            Kind::Text(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_json(&self) -> Option<&serde_json::Value> {
        match &self.kind {
            Kind::Json(v) => Some(v),
            _ => None,
        }
    }

    /// The domain value, if it is a `T`.
    pub fn downcast<T: Data>(&self) -> Option<&T> {
        match &self.kind {
            Kind::Data(d) => (&**d as &dyn Any).downcast_ref::<T>(),
            _ => None,
        }
    }

    /// The shared domain value, if it is a `T` (to pass it on without copying).
    pub fn downcast_arc<T: Data>(&self) -> Option<Arc<T>> {
        match &self.kind {
            Kind::Data(d) => {
                let any: Arc<dyn Any + Send + Sync> = d.clone();
                any.downcast::<T>().ok()
            }
            _ => None,
        }
    }

    /// `Err(what)` if the value holds a NaN or an infinity.
    pub fn check_finite(&self) -> Result<(), String> {
        match &self.kind {
            Kind::Number(v) if !v.is_finite() => Err(format!("the number is {v}")),
            Kind::Numbers(vs) => match vs.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(format!("item {i} of the list is {}", vs[i])),
                None => Ok(()),
            },
            Kind::Data(d) => d.check_finite(),
            _ => Ok(()),
        }
    }

    /// A short JSON form for reports: scalars in full, large values summarised.
    pub fn summary(&self) -> serde_json::Value {
        const FULL_LIST_MAX: usize = 16;
        match &self.kind {
            Kind::Numbers(vs) if vs.len() > FULL_LIST_MAX => {
                let (min, max, sum) = vs.iter().fold(
                    (f64::INFINITY, f64::NEG_INFINITY, 0.0),
                    |(lo, hi, s), &v| (lo.min(v), hi.max(v), s + v),
                );
                serde_json::json!({
                    "type": "Numbers", "len": vs.len(), "min": min, "max": max,
                    "sum": sum, "mean": sum / vs.len() as f64,
                })
            }
            Kind::Text(t) if t.len() > 200 => serde_json::json!({ "type": "Text", "len": t.len() }),
            Kind::Data(d) => d.summary(),
            _ => self.to_json(),
        }
    }

    /// The full value as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        match &self.kind {
            Kind::Number(v) => serde_json::json!(v),
            Kind::Numbers(vs) => serde_json::json!(&vs[..]),
            Kind::Bool(v) => serde_json::json!(v),
            Kind::Text(v) => serde_json::json!(&v[..]),
            Kind::Json(v) => (**v).clone(),
            Kind::Data(d) => d.to_json(),
        }
    }
}

impl fmt::Debug for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            Kind::Data(d) => write!(f, "{}({:032x})", d.type_name(), self.hash),
            _ => write!(f, "{}", self.to_json()),
        }
    }
}
