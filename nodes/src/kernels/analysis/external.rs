//! Running a reference tool (EnergyPlus, ...) as a child process: finding its executable (an
//! environment variable, else `PATH`) and running it in a folder with a time limit. The tool's
//! path is never read from a graph file: graph files are not trusted to name programs to run.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::kernels::monitor::Monitor;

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

/// Time allowed to a Python interpreter asked where a wheel's tool is, s.
const PYTHON_LIMIT_S: f64 = 20.0;

/// What `python3` (the first on `PATH`) prints for `code`, trimmed; `None` when there is no
/// Python, or it fails (the package is not installed).
pub fn python_output(code: &str) -> Option<String> {
    let python = find_on_path("python3")?;
    let run = run_tool(
        "heliform_python_",
        &python,
        &["-c", code],
        &[],
        &[],
        PYTHON_LIMIT_S,
        &crate::kernels::monitor::Unmonitored,
    )
    .ok()?;
    run.status.success().then(|| run.log.trim().to_string())
}

/// How a tool run ended short of its results.
#[derive(Debug, Clone, PartialEq)]
pub enum RunFailure {
    /// The temporary folder or a file in it could not be made or read.
    Io(String),
    /// The tool could not be started.
    Start(String),
    /// It ran past its time limit and was killed.
    Timeout,
    /// The caller cancelled and it was killed.
    Cancelled,
}

/// A finished run of a tool: its folder (removed when this is dropped), exit status and the
/// text it wrote to stdout and stderr.
pub struct ToolRun {
    pub dir: tempfile::TempDir,
    pub status: ExitStatus,
    pub log: String,
}

impl ToolRun {
    /// The text of a file the tool wrote in its folder ("" when it wrote none).
    pub fn read(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir.path().join(name)).unwrap_or_default()
    }

    /// The last `n` lines of the log, joined, for a message about a failed run.
    pub fn log_tail(&self, n: usize) -> String {
        log_tail(&self.log, n)
    }
}

/// The last `n` lines of `log`, joined by " | ".
pub fn log_tail(log: &str, n: usize) -> String {
    let tail: Vec<&str> = log.lines().rev().take(n).collect();
    tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
}

/// Runs `tool` with `args` in a fresh temporary folder (prefix `prefix`) holding `files`
/// (name, text), with the environment additions `env`, its output to a log. Killed after
/// `limit_s` seconds, or as soon as `monitor` asks (polled every 10 ms).
pub fn run_tool(
    prefix: &str,
    tool: &Path,
    args: &[&str],
    env: &[(&str, &str)],
    files: &[(&str, &str)],
    limit_s: f64,
    monitor: &dyn Monitor,
) -> Result<ToolRun, RunFailure> {
    let folder = ToolFolder::new(prefix, files)?;
    let step = folder.run(tool, args, env, Streams::default(), limit_s, monitor)?;
    Ok(ToolRun {
        dir: folder.dir,
        status: step.status,
        log: step.log,
    })
}

/// Where a step's standard streams go: files in its folder, by name (`None`: no input; the
/// output to the log).
#[derive(Clone, Copy, Debug, Default)]
pub struct Streams<'a> {
    pub stdin: Option<&'a str>,
    pub stdout: Option<&'a str>,
}

/// One step of a [`ToolFolder`]: its exit status and what it wrote to stderr (and to stdout
/// when that was not sent to a file).
pub struct Step {
    pub status: ExitStatus,
    pub log: String,
}

/// A temporary folder (removed when this is dropped) in which several tools run one after the
/// other on each other's files, as a Radiance pipeline does.
pub struct ToolFolder {
    pub dir: tempfile::TempDir,
}

impl ToolFolder {
    /// A fresh folder (prefix `prefix`) holding `files` (name, text).
    pub fn new(prefix: &str, files: &[(&str, &str)]) -> Result<ToolFolder, RunFailure> {
        let dir = tempfile::Builder::new()
            .prefix(prefix)
            .tempdir()
            .map_err(io)?;
        let folder = ToolFolder { dir };
        for (name, text) in files {
            folder.write(name, text.as_bytes())?;
        }
        Ok(folder)
    }

    /// Writes `bytes` to the file `name` in the folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), RunFailure> {
        std::fs::write(self.dir.path().join(name), bytes).map_err(io)
    }

    /// The bytes of the file `name` in the folder.
    pub fn read(&self, name: &str) -> Result<Vec<u8>, RunFailure> {
        std::fs::read(self.dir.path().join(name))
            .map_err(|e| RunFailure::Io(format!("{name}: {e}")))
    }

    /// Runs `tool` with `args` in the folder, with the environment additions `env` and the
    /// streams `streams`. Killed after `limit_s` seconds, or as soon as `monitor` asks (polled
    /// every 10 ms).
    pub fn run(
        &self,
        tool: &Path,
        args: &[&str],
        env: &[(&str, &str)],
        streams: Streams,
        limit_s: f64,
        monitor: &dyn Monitor,
    ) -> Result<Step, RunFailure> {
        let dir = self.dir.path();
        let log_path = dir.join("tool.log");
        let log = std::fs::File::create(&log_path).map_err(io)?;
        let mut command = Command::new(tool);
        command
            .args(args)
            .current_dir(dir)
            .stderr(log.try_clone().map_err(io)?);
        match streams.stdin {
            Some(name) => command.stdin(std::fs::File::open(dir.join(name)).map_err(io)?),
            None => command.stdin(Stdio::null()),
        };
        match streams.stdout {
            Some(name) => command.stdout(std::fs::File::create(dir.join(name)).map_err(io)?),
            None => command.stdout(log),
        };
        for (k, v) in env {
            command.env(k, v);
        }
        let mut child = command
            .spawn()
            .map_err(|e| RunFailure::Start(e.to_string()))?;
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().map_err(io)? {
                break s;
            }
            let stop = if monitor.cancelled() {
                Some(RunFailure::Cancelled)
            } else if start.elapsed().as_secs_f64() > limit_s {
                Some(RunFailure::Timeout)
            } else {
                None
            };
            if let Some(why) = stop {
                let _ = child.kill();
                let _ = child.wait();
                return Err(why);
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let log = std::fs::read_to_string(&log_path).unwrap_or_default();
        Ok(Step { status, log })
    }
}

fn io(e: std::io::Error) -> RunFailure {
    RunFailure::Io(e.to_string())
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use crate::kernels::monitor::Unmonitored;
    use std::cell::Cell;

    fn sh() -> PathBuf {
        find_on_path("sh").expect("a POSIX shell on PATH")
    }

    #[test]
    fn a_tool_runs_in_its_folder_with_its_files_and_environment() {
        let run = run_tool(
            "heliform_test_",
            &sh(),
            &["-c", "cat in.txt > out.txt; echo \"$GREETING\""],
            &[("GREETING", "hello")],
            &[("in.txt", "a file")],
            30.0,
            &Unmonitored,
        )
        .unwrap();
        assert!(run.status.success());
        assert_eq!(run.read("out.txt"), "a file");
        assert_eq!(run.log.trim(), "hello");
        assert_eq!(run.log_tail(1), "hello");
    }

    #[test]
    fn steps_in_one_folder_read_and_write_each_others_files() {
        let folder = ToolFolder::new("heliform_test_", &[("in.txt", "one\ntwo\n")]).unwrap();
        let sh = sh();
        let io = Streams {
            stdin: Some("in.txt"),
            stdout: Some("mid.txt"),
        };
        let step = folder
            .run(
                &sh,
                &["-c", "tr a-z A-Z; echo note >&2"],
                &[],
                io,
                30.0,
                &Unmonitored,
            )
            .unwrap();
        assert!(step.status.success());
        assert_eq!(step.log.trim(), "note");
        let io = Streams {
            stdin: Some("mid.txt"),
            stdout: Some("out.txt"),
        };
        folder
            .run(&sh, &["-c", "wc -l"], &[], io, 30.0, &Unmonitored)
            .unwrap();
        assert_eq!(folder.read("mid.txt").unwrap(), b"ONE\nTWO\n");
        assert_eq!(
            String::from_utf8(folder.read("out.txt").unwrap())
                .unwrap()
                .trim(),
            "2"
        );
        assert!(folder.read("missing.txt").is_err());
    }

    #[test]
    fn a_tool_is_killed_when_cancelled_or_past_its_limit() {
        // Cancelled at the third poll (polls are 10 ms apart): long before `sleep 30` ends.
        struct Third(Cell<usize>);
        impl Monitor for Third {
            fn cancelled(&self) -> bool {
                self.0.set(self.0.get() + 1);
                self.0.get() >= 3
            }
        }
        let third = Third(Cell::new(0));
        let r = run_tool(
            "heliform_test_",
            &sh(),
            &["-c", "sleep 30"],
            &[],
            &[],
            60.0,
            &third,
        );
        assert_eq!(r.err(), Some(RunFailure::Cancelled));
        assert_eq!(third.0.get(), 3);
        let r = run_tool(
            "heliform_test_",
            &sh(),
            &["-c", "sleep 30"],
            &[],
            &[],
            0.05,
            &Unmonitored,
        );
        assert_eq!(r.err(), Some(RunFailure::Timeout));
        let missing = Path::new("/nonexistent/heliform-tool");
        assert!(matches!(
            run_tool("heliform_test_", missing, &[], &[], &[], 1.0, &Unmonitored).err(),
            Some(RunFailure::Start(_))
        ));
    }
}
