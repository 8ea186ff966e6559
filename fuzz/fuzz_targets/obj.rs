//! The OBJ mesh reader on arbitrary text: an error or a valid mesh, never a panic; a mesh read
//! back from its own OBJ text is the same mesh.
#![no_main]

use heliform_nodes::kernels::geometry::mesh::MeshLimits;
use heliform_nodes::kernels::geometry::meshio::{read_obj, write_obj};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A small vertex limit keeps each input cheap; the limit itself is part of what is tested.
    let limits = MeshLimits {
        max_vertices: 10_000,
    };
    if let Ok(mesh) = read_obj(text, &limits) {
        assert!(mesh.vertices.iter().flatten().all(|x| x.is_finite()));
        let again = read_obj(&write_obj(&mesh), &limits).expect("written OBJ reads back");
        assert_eq!(again.vertices, mesh.vertices);
        assert_eq!(again.face_count(), mesh.face_count());
    }
});
