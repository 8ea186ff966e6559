//! Running a reference tool (EnergyPlus, ...) as a child process: finding its executable (an
//! environment variable, else `PATH`) and running it in a folder with a time limit. The tool's
//! path is never read from a graph file: graph files are not trusted to name programs to run.

use std::path::{Path, PathBuf};
use std::process::{Child, ExitStatus};
use std::time::{Duration, Instant};

#[cfg(unix)]
pub fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

#[cfg(not(unix))]
pub fn is_executable(p: &Path) -> bool {
    p.is_file()
}

/// Where a tool was looked for and not found, for the message that follows "install it ...".
#[derive(Debug, Clone, PartialEq)]
pub enum NotFound {
    /// The environment variable names something that is not an executable file.
    EnvNotExecutable { env: &'static str, path: PathBuf },
    /// The variable is unset and no `name` is on `PATH`.
    NotOnPath { name: &'static str },
}

impl std::fmt::Display for NotFound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotFound::EnvNotExecutable { env, path } => {
                write!(f, "{env} = {} is not an executable file", path.display())
            }
            NotFound::NotOnPath { name } => write!(f, "no `{name}` on PATH"),
        }
    }
}

/// The executable named by the environment variable `env` if set (it must be an executable
/// file), else the first `name` on `PATH`.
pub fn find_executable(env: &'static str, name: &'static str) -> Result<PathBuf, NotFound> {
    if let Some(v) = std::env::var_os(env).filter(|v| !v.is_empty()) {
        let path = PathBuf::from(&v);
        return if is_executable(&path) {
            Ok(path)
        } else {
            Err(NotFound::EnvNotExecutable { env, path })
        };
    }
    find_on_path(name).ok_or(NotFound::NotOnPath { name })
}

/// The first executable `name` on `PATH`.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|path| {
        std::env::split_paths(&path)
            .map(|d| d.join(name))
            .find(|p| is_executable(p))
    })
}

/// Waits for `child`, killing it after `limit_s` seconds: `None` when it was stopped.
pub fn wait_with_limit(child: &mut Child, limit_s: f64) -> std::io::Result<Option<ExitStatus>> {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait()? {
            return Ok(Some(s));
        }
        if start.elapsed().as_secs_f64() > limit_s {
            let _ = child.kill();
            let _ = child.wait();
            return Ok(None);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}
