//! The graph file reader and validator on arbitrary bytes: parse (strict JSON, limits,
//! migration), validate against the full node registry, and write canonically. Must never
//! panic; a file that validates must round-trip to the same canonical text.
#![no_main]

use std::sync::OnceLock;

use heliform_graph::{Graph, GraphFile, Registry};
use libfuzzer_sys::fuzz_target;

fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(heliform_nodes::registry)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = GraphFile::parse(text) else {
        return;
    };
    let canonical = file.to_canonical_string();
    let again = GraphFile::parse(&canonical).expect("canonical text parses");
    assert_eq!(
        again.to_canonical_string(),
        canonical,
        "canonical text is stable"
    );
    if let Ok(graph) = Graph::from_file(&file, registry()) {
        let saved = graph.to_file().to_canonical_string();
        let reloaded = Graph::from_file(
            &GraphFile::parse(&saved).expect("saved text parses"),
            registry(),
        )
        .expect("a saved valid graph is valid");
        assert_eq!(reloaded.to_file().to_canonical_string(), saved);
    }
});
