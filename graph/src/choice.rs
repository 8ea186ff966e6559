//! Choice params as enums: a node declares a choice by its Rust enum, and reads it back as that
//! enum, so an unknown name is refused when the graph is validated and can never reach a fallback
//! arm. The names are the enum's serde names (`#[serde(rename_all = "snake_case")]`), read from
//! serde itself so the declaration and the parser cannot disagree.

use serde::de::{self, DeserializeOwned, Visitor};
use serde::Serialize;

/// An enum usable as a choice param: any fieldless enum that derives `Serialize` and
/// `Deserialize`.
pub trait Choice: DeserializeOwned + Serialize + Copy + 'static {
    /// The variants' names in declaration order.
    fn names() -> &'static [&'static str] {
        variant_names::<Self>()
    }

    /// This variant's name.
    fn name(self) -> &'static str {
        let text = serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        Self::names()
            .iter()
            .find(|n| **n == text)
            .copied()
            .unwrap_or("")
    }
}

impl<T: DeserializeOwned + Serialize + Copy + 'static> Choice for T {}

/// The variant names serde knows for `T`, found by asking `T` to deserialize itself from a
/// deserializer that only records what it is asked for.
fn variant_names<T: DeserializeOwned>() -> &'static [&'static str] {
    let mut names: &'static [&'static str] = &[];
    let _ = T::deserialize(NameProbe { names: &mut names });
    names
}

struct NameProbe<'a> {
    names: &'a mut &'static [&'static str],
}

#[derive(Debug)]
struct Probed;

impl std::fmt::Display for Probed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("variant names probed")
    }
}

impl std::error::Error for Probed {}

impl de::Error for Probed {
    fn custom<M: std::fmt::Display>(_: M) -> Self {
        Probed
    }
}

impl<'de> de::Deserializer<'de> for NameProbe<'_> {
    type Error = Probed;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probed> {
        Err(Probed)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Probed> {
        *self.names = variants;
        Err(Probed)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct identifier
        ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum Sky {
        Tregenza,
        ReinhartMf2,
    }

    #[test]
    fn names_come_from_serde_in_declaration_order() {
        assert_eq!(Sky::names(), &["tregenza", "reinhart_mf2"]);
        assert_eq!(Sky::ReinhartMf2.name(), "reinhart_mf2");
    }
}
