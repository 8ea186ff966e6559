//! Opens the editor on a graph file (default: the Heimberg site example).
//! `smoke --nodes N` opens a generated graph of N nodes instead (a chain of Number -> Add),
//! for frame-time measurement with `HELIFORM_FRAME_STATS=1`.
use std::fmt::Write;

fn generated(n: usize) -> std::path::PathBuf {
    let mut nodes = String::new();
    let mut links = vec![];
    let mut view = String::new();
    for i in 0..n {
        let (ty, extra) = if i % 2 == 0 {
            ("Number", format!(r#","params":{{"value":{i}}}"#))
        } else {
            ("Add", String::new())
        };
        write!(
            nodes,
            r#"{}"n{i}":{{"type":"{ty}"{extra}}}"#,
            if i > 0 { "," } else { "" }
        )
        .unwrap();
        write!(
            view,
            r#"{}"n{i}":{{"x":{},"y":{}}}"#,
            if i > 0 { "," } else { "" },
            (i % 20) * 260,
            (i / 20) * 220
        )
        .unwrap();
        if i % 2 == 1 {
            links.push(format!(r#"["n{}.value","n{i}.a"]"#, i - 1));
            let b = if i >= 3 { i - 2 } else { i - 1 };
            links.push(format!(r#"["n{b}.value","n{i}.b"]"#));
        }
    }
    let text = format!(
        r#"{{"heliform":1,"nodes":{{{nodes}}},"links":[{}],"view":{{{view}}}}}"#,
        links.join(",")
    );
    let path = std::env::temp_dir().join(format!("heliform_{n}_nodes.json"));
    std::fs::write(&path, text).expect("cannot write the generated graph");
    path
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = match args.as_slice() {
        [flag, n] if flag == "--nodes" => generated(n.parse().expect("--nodes takes a count")),
        [f] => f.into(),
        _ => concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/heimberg_site.json"
        )
        .into(),
    };
    if let Err(e) = heliform_editor::run_editor(Some(file)) {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
