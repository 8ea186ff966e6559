//! `node.port` references, as graph files, links and the command line write them.

use std::fmt;
use std::str::FromStr;

use crate::error::GraphError;

/// A reference to a port (or a param) of a node: `node.port`. The node id is the text before the
/// first `.`; the port name is the rest, and neither may be empty.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PortRef {
    pub node: String,
    pub port: String,
}

impl PortRef {
    pub fn new(node: impl Into<String>, port: impl Into<String>) -> PortRef {
        PortRef {
            node: node.into(),
            port: port.into(),
        }
    }

    /// Parses `node.port`; the error says how to write one.
    pub fn parse(text: &str) -> Result<PortRef, GraphError> {
        let (node, port) = PortRef::split(text)?;
        Ok(PortRef::new(node, port))
    }

    /// The two parts of `node.port` borrowed from `text`, without allocating.
    pub fn split(text: &str) -> Result<(&str, &str), GraphError> {
        match text.split_once('.') {
            Some((n, p)) if !n.is_empty() && !p.is_empty() => Ok((n, p)),
            _ => Err(GraphError::BadPortRef { text: text.into() }),
        }
    }
}

impl fmt::Display for PortRef {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}.{}", self.node, self.port)
    }
}

impl FromStr for PortRef {
    type Err = GraphError;
    fn from_str(text: &str) -> Result<PortRef, GraphError> {
        PortRef::parse(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_node_dot_port() {
        let p = PortRef::parse("fe.max_displacement_m").unwrap();
        assert_eq!(
            (p.node.as_str(), p.port.as_str()),
            ("fe", "max_displacement_m")
        );
        assert_eq!(p.to_string(), "fe.max_displacement_m");
        // Only the first dot splits: the rest belongs to the port name.
        assert_eq!(PortRef::parse("a.b.c").unwrap().port, "b.c");
        for bad in ["a", ".b", "a.", "", "."] {
            let e = PortRef::parse(bad).unwrap_err();
            assert_eq!(e, GraphError::BadPortRef { text: bad.into() });
            assert!(e.to_string().contains("write `node.port`"), "{e}");
        }
        assert_eq!("x.y".parse::<PortRef>().unwrap(), PortRef::new("x", "y"));
    }
}
