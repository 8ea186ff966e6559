//! The set of node types a graph may use. Passed explicitly: the engine has no global state.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::decl::NodeDecl;
use crate::node::NodeType;

/// A node type with its declaration, read once.
#[derive(Clone)]
pub struct NodeKind {
    pub decl: Arc<NodeDecl>,
    pub imp: Arc<dyn NodeType>,
}

#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<&'static str, NodeKind>,
}

impl Registry {
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Adds a node type. Panics on a duplicate name or an inconsistent declaration: both are
    /// programming errors in the node library, caught by its tests.
    pub fn register(&mut self, imp: impl NodeType + 'static) -> &mut Self {
        let decl = imp.declare();
        let name = decl.type_name;
        assert!(
            !self.kinds.contains_key(name),
            "node type `{name}` registered twice"
        );
        let mut seen = std::collections::HashSet::new();
        for n in decl
            .inputs
            .iter()
            .map(|p| p.name)
            .chain(decl.params.iter().map(|p| p.name))
        {
            assert!(seen.insert(n), "node type `{name}` declares `{n}` twice");
        }
        for p in &decl.params {
            if let Some(d) = &p.default {
                if let Err(e) = p.check(d) {
                    panic!(
                        "node type `{name}`: default of `{}` is invalid: {e}",
                        p.name
                    );
                }
            }
        }
        self.kinds.insert(
            name,
            NodeKind {
                decl: Arc::new(decl),
                imp: Arc::new(imp),
            },
        );
        self
    }

    pub fn get(&self, type_name: &str) -> Option<&NodeKind> {
        self.kinds.get(type_name)
    }

    /// All node types, sorted by name.
    pub fn kinds(&self) -> impl Iterator<Item = &NodeKind> {
        self.kinds.values()
    }

    /// The registered name closest to a mistyped one.
    pub fn suggest(&self, type_name: &str) -> Option<String> {
        crate::error::closest(type_name, self.kinds.keys().copied())
    }
}
