//! Finding `ccx` and running it on a deck in a temporary folder, with a time limit.

use super::CalculixError;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The environment variable naming the CalculiX binary (else `ccx` on `PATH`). The tool's path
/// is never read from a graph file: graph files are not trusted to name programs to run.
pub const CALCULIX_ENV: &str = "HELIFORM_CALCULIX";

/// The job name of the deck in its folder (`model.inp` → `model.dat`).
const JOB: &str = "model";

#[cfg(unix)]
fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

#[cfg(not(unix))]
fn is_executable(p: &Path) -> bool {
    p.is_file()
}

/// The CalculiX binary: `HELIFORM_CALCULIX` if set, else the first `ccx` on `PATH`.
pub fn find_calculix() -> Result<PathBuf, CalculixError> {
    if let Some(v) = std::env::var_os(CALCULIX_ENV).filter(|v| !v.is_empty()) {
        let p = PathBuf::from(&v);
        return if is_executable(&p) {
            Ok(p)
        } else {
            Err(CalculixError::NotFound {
                detail: format!(
                    " to an executable ({CALCULIX_ENV} = {} is not an executable file)",
                    p.display()
                ),
            })
        };
    }
    std::env::var_os("PATH")
        .and_then(|path| {
            std::env::split_paths(&path)
                .map(|d| d.join("ccx"))
                .find(|p| is_executable(p))
        })
        .ok_or_else(|| CalculixError::NotFound {
            detail: " (no `ccx` on PATH)".into(),
        })
}

/// CalculiX's own error messages: each `*ERROR` line with the lines that continue it.
pub(super) fn error_lines(output: &str) -> Vec<String> {
    let lines: Vec<&str> = output.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if l.trim_start().starts_with("*ERROR") {
            let mut msg = l.trim().to_string();
            for next in lines.iter().skip(i + 1).take(3) {
                let t = next.trim();
                if t.is_empty() || t.starts_with('*') {
                    break;
                }
                msg.push(' ');
                msg.push_str(t);
            }
            out.push(msg);
        }
    }
    out
}

/// Runs `tool` on `deck` in a fresh temporary folder (removed afterwards) with one thread, and
/// returns the `.dat` text. Stopped (killed) after `limit_s` seconds.
pub(super) fn run_ccx(tool: &Path, deck: &str, limit_s: f64) -> Result<String, CalculixError> {
    let io = |e: std::io::Error| CalculixError::Io(e.to_string());
    let dir = tempfile::Builder::new()
        .prefix("heliform_ccx_")
        .tempdir()
        .map_err(io)?;
    std::fs::write(dir.path().join(format!("{JOB}.inp")), deck).map_err(io)?;
    let log_path = dir.path().join("ccx.log");
    let log = std::fs::File::create(&log_path).map_err(io)?;
    let tool_name = tool.display().to_string();
    let mut child = Command::new(tool)
        .arg(JOB)
        .current_dir(dir.path())
        .env("OMP_NUM_THREADS", "1")
        .env("CCX_NPROC_STIFFNESS", "1")
        .env("CCX_NPROC_EQUATION_SOLVER", "1")
        .stdin(Stdio::null())
        .stdout(log.try_clone().map_err(io)?)
        .stderr(log)
        .spawn()
        .map_err(|e| CalculixError::ToolFailed {
            tool: tool_name.clone(),
            message: format!("could not start it: {e}"),
        })?;
    let start = Instant::now();
    let status = loop {
        match child.try_wait().map_err(io)? {
            Some(s) => break s,
            None if start.elapsed().as_secs_f64() > limit_s => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(CalculixError::Timeout {
                    tool: tool_name,
                    limit_s,
                });
            }
            None => std::thread::sleep(Duration::from_millis(10)),
        }
    };
    let output = std::fs::read_to_string(&log_path).unwrap_or_default();
    let errors = error_lines(&output);
    if !errors.is_empty() {
        return Err(CalculixError::ToolFailed {
            tool: tool_name,
            message: errors.join("; "),
        });
    }
    if !status.success() {
        let tail: Vec<&str> = output.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(CalculixError::ToolFailed {
            tool: tool_name,
            message: format!("exit status {status}; its last lines: {}", tail.join(" | ")),
        });
    }
    std::fs::read_to_string(dir.path().join(format!("{JOB}.dat"))).map_err(|e| {
        CalculixError::ToolFailed {
            tool: tool_name,
            message: format!("it wrote no results ({JOB}.dat: {e})"),
        }
    })
}
