//! Wavefront OBJ read/write and PLY write for [`Mesh`].
//!
//! OBJ reading: `v x y z [w]` (w ignored; `v x y z r g b` colour extension accepted, colour
//! ignored), `f` with `i`, `i/t`, `i//n`, `i/t/n` and negative (relative) indices, polygons of
//! any size. `vt vn vp o g s usemtl mtllib` and `#` comments are ignored; any other statement
//! is an error. Errors carry the 1-based line number. The vertex limit is checked as vertices
//! are read, so an oversized file is refused before its vertex array grows past the limit.
//! OBJ carries no result fields; [`write_obj`] writes geometry only, with Rust's shortest
//! round-trip float formatting, so `read_obj(write_obj(m))` reproduces `m` bit for bit.
//!
//! PLY (Turk 1994 format, as read by MeshLab and Blender): vertex `x y z` plus every vertex
//! field as properties `<name>` (1 component) or `<name>_0 .. <name>_{n-1}`; faces as
//! `vertex_indices` (list uchar int, or list uint int for faces above 255 vertices) plus face
//! fields likewise. Names are sanitised to `[A-Za-z0-9_]`. ASCII or binary little-endian,
//! float or double.

use thiserror::Error;

use crate::kernels::geometry::mesh::{Mesh, MeshError, MeshLimits};

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ObjError {
    #[error("OBJ line {line}: {msg}")]
    Parse { line: usize, msg: String },
    #[error(
        "OBJ line {line}: more than {limit} vertices; the file exceeds MeshLimits::max_vertices"
    )]
    TooManyVertices { line: usize, limit: usize },
    #[error("OBJ: {0}")]
    Mesh(#[from] MeshError),
}

fn perr(line: usize, msg: impl Into<String>) -> ObjError {
    ObjError::Parse {
        line,
        msg: msg.into(),
    }
}

/// Parse OBJ text into a mesh.
pub fn read_obj(text: &str, limits: &MeshLimits) -> Result<Mesh, ObjError> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut face_lines: Vec<usize> = Vec::new();
    for (ln0, raw) in text.lines().enumerate() {
        let line = ln0 + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut tok = content.split_whitespace();
        let Some(kw) = tok.next() else { continue };
        match kw {
            "v" => {
                let nums: Vec<&str> = tok.collect();
                if !matches!(nums.len(), 3 | 4 | 6) {
                    return Err(perr(
                        line,
                        format!(
                            "vertex needs 'v x y z [w]' (3 or 4 numbers, or 6 with colour), got {}",
                            nums.len()
                        ),
                    ));
                }
                let mut p = [0.0; 3];
                for (k, s) in nums.iter().enumerate() {
                    let x: f64 = s
                        .parse()
                        .map_err(|_| perr(line, format!("'{s}' is not a number")))?;
                    if !x.is_finite() {
                        return Err(perr(line, format!("coordinate '{s}' is not finite")));
                    }
                    if k < 3 {
                        p[k] = x;
                    }
                }
                if vertices.len() >= limits.max_vertices {
                    return Err(ObjError::TooManyVertices {
                        line,
                        limit: limits.max_vertices,
                    });
                }
                vertices.push(p);
            }
            "f" => {
                let mut f = Vec::new();
                for t in tok {
                    let first = t.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        perr(line, format!("face index '{t}' is not an integer (use i, i/t, i//n or i/t/n)"))
                    })?;
                    let n = vertices.len() as i64;
                    let idx = if i > 0 {
                        i - 1
                    } else if i < 0 {
                        n + i
                    } else {
                        return Err(perr(line, "face index 0 is invalid; OBJ indices start at 1"));
                    };
                    if idx < 0 {
                        return Err(perr(
                            line,
                            format!("relative index {i} points before the first vertex ({n} defined so far)"),
                        ));
                    }
                    if idx > u32::MAX as i64 {
                        return Err(perr(line, format!("face index {i} is too large")));
                    }
                    f.push(idx as u32);
                }
                if f.len() < 3 {
                    return Err(perr(
                        line,
                        format!("face has {} vertices; a face needs at least 3", f.len()),
                    ));
                }
                faces.push(f);
                face_lines.push(line);
            }
            "vt" | "vn" | "vp" | "o" | "g" | "s" | "usemtl" | "mtllib" => {}
            other => {
                return Err(perr(
                    line,
                    format!("unsupported statement '{other}' (supported: v, f; ignored: vt vn vp o g s usemtl mtllib)"),
                ))
            }
        }
    }
    let nv = vertices.len();
    // A face given twice (same vertices, in any order) would count its area, load and stiffness
    // twice: refused, naming both lines.
    let mut seen: std::collections::HashMap<Vec<u32>, usize> =
        std::collections::HashMap::with_capacity(faces.len());
    for (f, &line) in faces.iter().zip(&face_lines) {
        for &i in f {
            if i as usize >= nv {
                return Err(perr(
                    line,
                    format!(
                        "face refers to vertex {}, but the file defines only {nv}",
                        i as u64 + 1
                    ),
                ));
            }
        }
        let mut s = f.clone();
        s.sort_unstable();
        if let Some(w) = s.windows(2).find(|w| w[0] == w[1]) {
            return Err(perr(
                line,
                format!("face uses vertex {} twice", w[0] as u64 + 1),
            ));
        }
        if let Some(first) = seen.insert(s, line) {
            return Err(perr(
                line,
                format!("face repeats the face of line {first} (the same vertices); remove one"),
            ));
        }
    }
    Ok(Mesh::new_limited(vertices, &faces, limits)?)
}

/// OBJ text of the mesh geometry (fields are not representable in OBJ and are omitted).
pub fn write_obj(mesh: &Mesh) -> String {
    use std::fmt::Write;
    let mut s = String::with_capacity(40 * mesh.vertex_count() + 20 * mesh.face_count());
    let _ = writeln!(
        s,
        "# heliform mesh: {} vertices, {} faces (metres, x east, y north, z up)",
        mesh.vertex_count(),
        mesh.face_count()
    );
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {:?} {:?} {:?}", v[0], v[1], v[2]);
    }
    for f in mesh.faces() {
        s.push('f');
        for &i in f {
            let _ = write!(s, " {}", i as u64 + 1);
        }
        s.push('\n');
    }
    s
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlyFormat {
    #[default]
    Ascii,
    BinaryLittleEndian,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlyScalar {
    Float,
    #[default]
    Double,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PlyOptions {
    pub format: PlyFormat,
    pub scalar: PlyScalar,
}

/// ASCII PLY with double properties.
pub fn write_ply(mesh: &Mesh) -> Vec<u8> {
    write_ply_with(mesh, PlyOptions::default())
}

fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "field".into()
    } else {
        s
    }
}

fn prop_names(name: &str, components: usize) -> Vec<String> {
    let n = sanitize(name);
    if components == 1 {
        vec![n]
    } else {
        (0..components).map(|k| format!("{n}_{k}")).collect()
    }
}

/// PLY with the given options; see the module docs for the layout.
pub fn write_ply_with(mesh: &Mesh, opt: PlyOptions) -> Vec<u8> {
    use std::fmt::Write;
    let ty = match opt.scalar {
        PlyScalar::Float => "float",
        PlyScalar::Double => "double",
    };
    let max_len = mesh.faces().map(|f| f.len()).max().unwrap_or(3);
    let count_ty = if max_len <= 255 { "uchar" } else { "uint" };
    let mut h = String::new();
    h.push_str("ply\n");
    h.push_str(match opt.format {
        PlyFormat::Ascii => "format ascii 1.0\n",
        PlyFormat::BinaryLittleEndian => "format binary_little_endian 1.0\n",
    });
    h.push_str("comment heliform mesh, metres, x east, y north, z up\n");
    for (name, f) in &mesh.vertex_fields {
        let _ = writeln!(
            h,
            "comment vertex field {} unit {}",
            sanitize(name),
            sanitize(&f.unit)
        );
    }
    for (name, f) in &mesh.face_fields {
        let _ = writeln!(
            h,
            "comment face field {} unit {}",
            sanitize(name),
            sanitize(&f.unit)
        );
    }
    let _ = writeln!(h, "element vertex {}", mesh.vertex_count());
    for c in ["x", "y", "z"] {
        let _ = writeln!(h, "property {ty} {c}");
    }
    for (name, f) in &mesh.vertex_fields {
        for p in prop_names(name, f.components) {
            let _ = writeln!(h, "property {ty} {p}");
        }
    }
    let _ = writeln!(h, "element face {}", mesh.face_count());
    let _ = writeln!(h, "property list {count_ty} int vertex_indices");
    for (name, f) in &mesh.face_fields {
        for p in prop_names(name, f.components) {
            let _ = writeln!(h, "property {ty} {p}");
        }
    }
    h.push_str("end_header\n");
    let mut out = h.into_bytes();
    let single = opt.scalar == PlyScalar::Float;
    let mut line = String::new();
    // Appends one scalar; in ASCII mode numbers are space-separated within `line`.
    let put = |out: &mut Vec<u8>, line: &mut String, x: f64| match opt.format {
        PlyFormat::Ascii => {
            if !line.is_empty() {
                line.push(' ');
            }
            if single {
                let _ = write!(line, "{:?}", x as f32);
            } else {
                let _ = write!(line, "{x:?}");
            }
        }
        PlyFormat::BinaryLittleEndian => {
            if single {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            } else {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    };
    let ascii = opt.format == PlyFormat::Ascii;
    for (i, v) in mesh.vertices.iter().enumerate() {
        line.clear();
        for &c in v {
            put(&mut out, &mut line, c);
        }
        for f in mesh.vertex_fields.values() {
            for k in 0..f.components {
                put(&mut out, &mut line, f.values[i * f.components + k]);
            }
        }
        if ascii {
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }
    for (fi, face) in mesh.faces().enumerate() {
        line.clear();
        if ascii {
            let _ = write!(line, "{}", face.len());
            for &i in face {
                let _ = write!(line, " {i}");
            }
        } else {
            if count_ty == "uchar" {
                out.push(face.len() as u8);
            } else {
                out.extend_from_slice(&(face.len() as u32).to_le_bytes());
            }
            for &i in face {
                out.extend_from_slice(&(i as i32).to_le_bytes());
            }
        }
        for f in mesh.face_fields.values() {
            for k in 0..f.components {
                put(&mut out, &mut line, f.values[fi * f.components + k]);
            }
        }
        if ascii {
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::geometry::mesh::Field;
    use crate::kernels::site::footprint::Footprint;
    use crate::kernels::site::topology::{mesh_footprint, Pattern, Size};

    fn lim() -> MeshLimits {
        MeshLimits::default()
    }

    #[test]
    fn parse_all_index_forms() {
        let text = "# cube corner\nmtllib a.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\n\
                    vt 0 0\nvn 0 0 1\ng grp\ns off\nusemtl m\n\
                    f 1 2/1 3//1\nf 1/1/1 -2/1/1 -1\nv 2 0 0 0.5 0.5 0.5\nf 2 5 3 # quad-ish\n";
        let m = read_obj(text, &lim()).unwrap();
        assert_eq!(m.vertex_count(), 5);
        assert_eq!(m.face_count(), 3);
        assert_eq!(m.face(0), &[0, 1, 2]);
        // -2 / -1 relative to 4 vertices defined so far -> 3rd and 4th vertex (0-based 2, 3)
        assert_eq!(m.face(1), &[0, 2, 3]);
        assert_eq!(m.face(2), &[1, 4, 2]);
        assert_eq!(m.vertices[2], [1.0, 1.0, 0.0]);
        let crlf = "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3 4 \r\n";
        assert!(read_obj(crlf, &lim()).is_err());
        let ok = "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n";
        assert_eq!(read_obj(ok, &lim()).unwrap().face_count(), 1);
    }

    #[test]
    fn a_face_given_twice_is_refused_naming_both_lines() {
        // The same triangle, the second time rotated and reversed: still the same face.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nf 3 2 1\n";
        let e = read_obj(text, &lim()).unwrap_err();
        assert_eq!(
            e,
            ObjError::Parse {
                line: 7,
                msg: "face repeats the face of line 5 (the same vertices); remove one".into()
            }
        );
    }

    fn err_line(text: &str) -> usize {
        match read_obj(text, &lim()) {
            Err(ObjError::Parse { line, .. }) | Err(ObjError::TooManyVertices { line, .. }) => line,
            other => panic!("expected a line error, got {other:?}"),
        }
    }

    #[test]
    fn error_line_numbers() {
        assert_eq!(err_line("v 0 0 0\nv 1 0\n"), 2);
        assert_eq!(err_line("v 0 0 0\nv 1 0 x\n"), 2);
        assert_eq!(err_line("v 0 0 0\n\n# c\nv 1 0 nan\n"), 4);
        assert_eq!(err_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"), 4);
        assert_eq!(err_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n"), 4);
        assert_eq!(err_line("v 0 0 0\nv 1 0 0\nf 1 2 -3\nv 0 1 0\n"), 3);
        assert_eq!(err_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n"), 4);
        assert_eq!(
            err_line("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 4\n"),
            6
        );
        assert_eq!(err_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n"), 4);
        assert_eq!(err_line("v 0 0 0\ncurv 0 1\n"), 2);
        let e = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", &lim()).unwrap_err();
        assert!(
            e.to_string().contains("line 4") && e.to_string().contains("vertex 7"),
            "{e}"
        );
        // limit counted while reading
        let small = MeshLimits { max_vertices: 2 };
        assert_eq!(
            read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", &small),
            Err(ObjError::TooManyVertices { line: 3, limit: 2 })
        );
    }

    fn sample() -> Mesh {
        let fp = Footprint::polygon(
            vec![
                [0., 0.],
                [30., 0.],
                [30., 12.],
                [13., 12.],
                [13., 25.],
                [0., 25.],
            ],
            20.0,
        )
        .unwrap();
        mesh_footprint(&fp, Pattern::Hexagon, Size::EdgeLength(3.0), &lim())
            .unwrap()
            .mesh
    }

    #[test]
    fn obj_round_trip() {
        let m = sample();
        let back = read_obj(&write_obj(&m), &lim()).unwrap();
        assert_eq!(back, m);
        let mut z = m.clone();
        for (k, v) in z.vertices.iter_mut().enumerate() {
            v[2] = (k as f64 * 0.1).sin() * 1e-7 + 1.0 / 3.0;
        }
        assert_eq!(read_obj(&write_obj(&z), &lim()).unwrap(), z);
    }

    #[test]
    fn ply_layout() {
        let mut m = Mesh::new(
            vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[vec![0, 1, 2], vec![0, 2, 3]],
        )
        .unwrap();
        m.set_vertex_field("displacement_m", Field::new(3, "m", vec![0.5; 12]))
            .unwrap();
        m.set_face_field("von mises", Field::new(1, "Pa", vec![1.0, 2.0]))
            .unwrap();
        let a = String::from_utf8(write_ply(&m)).unwrap();
        let (head, body) = a.split_once("end_header\n").unwrap();
        assert!(head.starts_with("ply\nformat ascii 1.0\n"));
        assert!(head.contains("element vertex 4\n"));
        assert!(head.contains("property double displacement_m_0\n"));
        assert!(head.contains("property double displacement_m_2\n"));
        assert!(head.contains(
            "element face 2\nproperty list uchar int vertex_indices\nproperty double von_mises\n"
        ));
        let lines: Vec<&str> = body.lines().collect();
        assert_eq!(lines.len(), 6);
        assert_eq!(lines[1], "1.0 0.0 0.0 0.5 0.5 0.5");
        assert_eq!(lines[5], "3 0 2 3 2.0");
        // binary: header + 4 vertices x 6 doubles + 2 faces x (1 + 3 x 4 + 8) bytes
        let b = write_ply_with(
            &m,
            PlyOptions {
                format: PlyFormat::BinaryLittleEndian,
                scalar: PlyScalar::Double,
            },
        );
        let pos = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(b.len() - pos, 4 * 6 * 8 + 2 * (1 + 12 + 8));
        // vertex 1 starts after 6 doubles; its x is 1.0
        assert_eq!(&b[pos + 48..pos + 56], &1.0f64.to_le_bytes()[..]);
        // first face record: count byte 3, then indices 0 1 2 as int32
        let f0 = pos + 4 * 48;
        assert_eq!(b[f0], 3);
        assert_eq!(&b[f0 + 5..f0 + 9], &1i32.to_le_bytes()[..]);
        let f = write_ply_with(
            &m,
            PlyOptions {
                format: PlyFormat::BinaryLittleEndian,
                scalar: PlyScalar::Float,
            },
        );
        let pos = f.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(f.len() - pos, 4 * 6 * 4 + 2 * (1 + 12 + 4));
    }
}
