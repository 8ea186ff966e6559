// Empty: its presence makes Cargo resolve this crate's build-dependencies, whose features are the point.
fn main() {}
