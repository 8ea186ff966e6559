//! Finding `ccx` and running it on a deck in a temporary folder, with a time limit.

use super::CalculixError;
use crate::kernels::analysis::external::{find_executable, run_tool, NotFound, RunFailure};
use crate::kernels::monitor::Monitor;
use std::path::{Path, PathBuf};

/// The environment variable naming the CalculiX binary (else `ccx` on `PATH`). The tool's path
/// is never read from a graph file: graph files are not trusted to name programs to run.
pub const CALCULIX_ENV: &str = "HELIFORM_CALCULIX";

/// The job name of the deck in its folder (`model.inp` → `model.dat`).
const JOB: &str = "model";

/// The CalculiX binary: `HELIFORM_CALCULIX` if set, else the first `ccx` on `PATH`.
pub fn find_calculix() -> Result<PathBuf, CalculixError> {
    find_executable(CALCULIX_ENV, "ccx").map_err(|e| CalculixError::NotFound {
        detail: match e {
            NotFound::EnvNotExecutable { env, path } => format!(
                " to an executable ({env} = {} is not an executable file)",
                path.display()
            ),
            NotFound::NotOnPath { name } => format!(" (no `{name}` on PATH)"),
        },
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
/// returns the `.dat` text. Stopped (killed) after `limit_s` seconds or when `monitor` cancels.
pub(super) fn run_ccx(
    tool: &Path,
    deck: &str,
    limit_s: f64,
    monitor: &dyn Monitor,
) -> Result<String, CalculixError> {
    let tool_name = tool.display().to_string();
    let inp = format!("{JOB}.inp");
    let run = run_tool(
        "heliform_ccx_",
        tool,
        &[JOB],
        &[
            ("OMP_NUM_THREADS", "1"),
            ("CCX_NPROC_STIFFNESS", "1"),
            ("CCX_NPROC_EQUATION_SOLVER", "1"),
        ],
        &[(&inp, deck)],
        limit_s,
        monitor,
    )
    .map_err(|e| match e {
        RunFailure::Io(e) => CalculixError::Io(e),
        RunFailure::Start(e) => CalculixError::ToolFailed {
            tool: tool_name.clone(),
            message: format!("could not start it: {e}"),
        },
        RunFailure::Timeout => CalculixError::Timeout {
            tool: tool_name.clone(),
            limit_s,
        },
        RunFailure::Cancelled => CalculixError::Cancelled,
    })?;
    let errors = error_lines(&run.log);
    if !errors.is_empty() {
        return Err(CalculixError::ToolFailed {
            tool: tool_name,
            message: errors.join("; "),
        });
    }
    if !run.status.success() {
        return Err(CalculixError::ToolFailed {
            tool: tool_name,
            message: format!(
                "exit status {}; its last lines: {}",
                run.status,
                run.log_tail(5)
            ),
        });
    }
    std::fs::read_to_string(run.dir.path().join(format!("{JOB}.dat"))).map_err(|e| {
        CalculixError::ToolFailed {
            tool: tool_name,
            message: format!("it wrote no results ({JOB}.dat: {e})"),
        }
    })
}
