//! General-purpose nodes every dataflow tool has: numbers, arithmetic, lists, notes.

mod arithmetic;
mod list_item;
mod note;
mod number;
mod range;
mod statistics;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(number::Number);
    for op in arithmetic::OPERATIONS {
        r.register(op);
    }
    r.register(range::Range);
    r.register(list_item::ListItem);
    r.register(statistics::Statistics);
    r.register(note::Note);
}
