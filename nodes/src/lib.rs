//! # heliform-nodes: the node library
//!
//! `kernels` holds the numerical kernels as plain functions on plain data, testable without the
//! graph. Each node is a thin adapter, one file per node, that declares its ports and params and
//! calls a kernel.

mod adapter;
pub mod design;
pub mod environment;
pub mod form;
pub mod general;
pub mod kernels;
pub mod site;
pub mod structure;
pub mod values;

use heliform_graph::Registry;

/// Every node type Heliform ships.
pub fn registry() -> Registry {
    let mut r = Registry::new();
    general::register(&mut r);
    site::register(&mut r);
    form::register(&mut r);
    structure::register(&mut r);
    environment::register(&mut r);
    design::register(&mut r);
    r
}
