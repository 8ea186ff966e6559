//! Every graph in examples/ runs as shipped, is canonical, and its targets hold.

use std::path::{Path, PathBuf};
use std::process::Command;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no examples in {}", dir.display());
    files
}

#[test]
fn every_example_is_canonical() {
    for f in examples() {
        let o = Command::new(env!("CARGO_BIN_EXE_heliform"))
            .args(["fmt", "--check"])
            .arg(&f)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

#[test]
fn every_example_runs() {
    for f in examples() {
        let out = std::env::temp_dir().join(format!("heliform-example-{}", std::process::id()));
        let o = Command::new(env!("CARGO_BIN_EXE_heliform"))
            .arg("run")
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
