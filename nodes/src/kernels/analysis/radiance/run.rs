//! Finding Radiance and running its programs one after the other in one temporary folder, with
//! one time limit for the whole pipeline.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use super::RadianceError;
use crate::kernels::analysis::external::{
    find_on_path, is_executable, log_tail, python_output, RunFailure, Streams, ToolFolder,
};
use crate::kernels::monitor::Monitor;

/// The environment variable naming the folder that holds Radiance's programs (else the folder
/// of `rtrace` on `PATH`, else the `pyradiance` wheel's `bin`).
pub const RADIANCE_ENV: &str = "HELIFORM_RADIANCE";

/// The programs the engine runs.
pub const PROGRAMS: [&str; 5] = ["oconv", "rtrace", "rcontrib", "gendaymtx", "gensky"];

/// Where Radiance's programs are, and the library path (`RAYPATH`) they need for their `.cal`
/// files when it is not the one compiled in.
#[derive(Debug, Clone, PartialEq)]
pub struct RadianceTools {
    pub bin: PathBuf,
    pub raypath: Option<String>,
}

impl RadianceTools {
    /// The tools in `bin`, all of [`PROGRAMS`] executable there; `RAYPATH` set to `bin/../lib`
    /// when that holds Radiance's library (as the wheel lays it out).
    pub fn in_folder(bin: &Path) -> Result<RadianceTools, String> {
        if let Some(missing) = PROGRAMS.iter().find(|p| !is_executable(&bin.join(p))) {
            return Err(format!("{} holds no executable `{missing}`", bin.display()));
        }
        let lib = bin.parent().map(|p| p.join("lib"));
        let raypath = lib.filter(|l| l.join("rayinit.cal").is_file()).map(|l| {
            let mut path = format!(".:{}", l.display());
            if let Some(old) = std::env::var_os("RAYPATH").filter(|v| !v.is_empty()) {
                path = format!("{path}:{}", old.to_string_lossy());
            }
            path
        });
        Ok(RadianceTools {
            bin: bin.to_path_buf(),
            raypath,
        })
    }

    pub fn program(&self, name: &str) -> PathBuf {
        self.bin.join(name)
    }
}

/// The `bin` folder of the `pyradiance` package of the `python3` on `PATH`, looked up once per
/// process.
fn wheel_bin() -> Option<PathBuf> {
    static FOUND: OnceLock<Option<PathBuf>> = OnceLock::new();
    FOUND
        .get_or_init(|| {
            let code = "import pyradiance, os; print(os.path.dirname(pyradiance.__file__))";
            let bin = PathBuf::from(python_output(code)?).join("bin");
            bin.is_dir().then_some(bin)
        })
        .clone()
}

/// Radiance's programs: the folder `HELIFORM_RADIANCE` names if set, else the folder of
/// `rtrace` on `PATH`, else the `pyradiance` wheel's.
pub fn find_radiance() -> Result<RadianceTools, RadianceError> {
    let not_found = |detail: String| RadianceError::NotFound { detail };
    if let Some(v) = std::env::var_os(RADIANCE_ENV).filter(|v| !v.is_empty()) {
        return RadianceTools::in_folder(Path::new(&v))
            .map_err(|e| not_found(format!(" ({RADIANCE_ENV}: {e})")));
    }
    if let Some(rtrace) = find_on_path("rtrace") {
        let bin = rtrace.parent().unwrap_or(Path::new("/"));
        return RadianceTools::in_folder(bin).map_err(|e| not_found(format!(" ({e})")));
    }
    match wheel_bin() {
        Some(bin) => RadianceTools::in_folder(&bin).map_err(|e| not_found(format!(" ({e})"))),
        None => Err(not_found(
            " (no `rtrace` on PATH, and no Python package `pyradiance`)".into(),
        )),
    }
}

/// Radiance's programs run one after the other in one temporary folder, under one time limit.
pub(super) struct Pipeline<'a> {
    tools: &'a RadianceTools,
    pub folder: ToolFolder,
    start: Instant,
    limit_s: f64,
    monitor: &'a dyn Monitor,
}

impl<'a> Pipeline<'a> {
    /// A folder holding `files`, the pipeline allowed `limit_s` seconds in all.
    pub fn new(
        tools: &'a RadianceTools,
        files: &[(&str, &str)],
        limit_s: f64,
        monitor: &'a dyn Monitor,
    ) -> Result<Pipeline<'a>, RadianceError> {
        let folder = ToolFolder::new("heliform_radiance_", files).map_err(|e| match e {
            RunFailure::Io(e) | RunFailure::Start(e) => RadianceError::Io(e),
            RunFailure::Timeout | RunFailure::Cancelled => RadianceError::Cancelled,
        })?;
        Ok(Pipeline {
            tools,
            folder,
            start: Instant::now(),
            limit_s,
            monitor,
        })
    }

    /// Runs `program` with `args`, its input from the file `stdin`, its output to the file
    /// `stdout`; Radiance's own message (its `fatal` and `error` lines, else the last lines it
    /// wrote) when it fails.
    pub fn step(
        &self,
        program: &str,
        args: &[&str],
        stdin: Option<&str>,
        stdout: &str,
    ) -> Result<(), RadianceError> {
        let left = self.limit_s - self.start.elapsed().as_secs_f64();
        let timeout = || RadianceError::Timeout {
            tool: program.to_string(),
            limit_s: self.limit_s,
        };
        if left <= 0.0 {
            return Err(timeout());
        }
        let env: Vec<(&str, &str)> = self
            .tools
            .raypath
            .as_deref()
            .map(|p| ("RAYPATH", p))
            .into_iter()
            .collect();
        let streams = Streams {
            stdin,
            stdout: Some(stdout),
        };
        let step = self
            .folder
            .run(
                &self.tools.program(program),
                args,
                &env,
                streams,
                left,
                self.monitor,
            )
            .map_err(|e| match e {
                RunFailure::Io(e) => RadianceError::Io(e),
                RunFailure::Start(e) => RadianceError::ToolFailed {
                    tool: program.to_string(),
                    message: format!("could not start it: {e}"),
                },
                RunFailure::Timeout => timeout(),
                RunFailure::Cancelled => RadianceError::Cancelled,
            })?;
        if step.status.success() {
            return Ok(());
        }
        let errors: Vec<&str> = step
            .log
            .lines()
            .filter(|l| l.contains("fatal") || l.contains("error"))
            .collect();
        let message = if errors.is_empty() {
            format!(
                "exit status {}; its last lines: {}",
                step.status,
                log_tail(&step.log, 5)
            )
        } else {
            errors.join("; ")
        };
        Err(RadianceError::ToolFailed {
            tool: program.to_string(),
            message,
        })
    }

    /// The text of a file a step wrote.
    pub fn text(&self, name: &str) -> Result<String, RadianceError> {
        String::from_utf8(self.bytes(name)?)
            .map_err(|_| RadianceError::Parse(format!("{name} is not text")))
    }

    pub fn bytes(&self, name: &str) -> Result<Vec<u8>, RadianceError> {
        self.folder.read(name).map_err(|e| match e {
            RunFailure::Io(e) | RunFailure::Start(e) => RadianceError::Parse(e),
            RunFailure::Timeout | RunFailure::Cancelled => RadianceError::Cancelled,
        })
    }

    /// Writes a file for the next steps.
    pub fn write(&self, name: &str, text: &str) -> Result<(), RadianceError> {
        self.folder
            .write(name, text.as_bytes())
            .map_err(|e| match e {
                RunFailure::Io(e) | RunFailure::Start(e) => RadianceError::Io(e),
                RunFailure::Timeout | RunFailure::Cancelled => RadianceError::Cancelled,
            })
    }
}
