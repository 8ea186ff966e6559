//! The `heliform` binary: run graphs headless, query outputs, check and format graph files, and
//! print the node reference.
//!
//! Exit codes: 0 success; 1 a node failed or an assertion failed; 2 the file or the arguments
//! are invalid.

/// `println!` for the command's output: a full disk or a closed stream is an error for the user,
/// never a panic.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!`, with the same handling as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!($($arg)*))
    };
}

mod compare;
mod overrides;
mod reference;
mod run;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

/// Writes to standard output; when that fails (a full disk), says so and exits 1. A closed pipe
/// (`heliform get ... | head`) ends the process quietly by SIGPIPE, as Unix tools do.
pub fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(Outcome::Failed as i32);
    }
}

#[derive(Parser)]
#[command(
    name = "heliform",
    version,
    about = "Form finding of thin concrete shells, with the sun as a force: a node-graph dataflow tool",
    disable_help_subcommand = true
)]
struct Cli {
    /// With no command, the editor opens.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate a graph file.
    Run(run::RunArgs),
    /// Print one output's full value as JSON, evaluating only what it needs.
    Get(run::GetArgs),
    /// Validate a graph file without evaluating it.
    Check { file: PathBuf },
    /// The node reference, generated from the node declarations.
    Nodes {
        /// One node type (all when omitted).
        node_type: Option<String>,
        /// As JSON.
        #[arg(long, conflicts_with = "markdown")]
        json: bool,
        /// As the Markdown of docs/nodes.md.
        #[arg(long)]
        markdown: bool,
    },
    /// Open the desktop editor (builds with `--features gui`).
    Edit { file: Option<PathBuf> },
    /// Join the `--report` files of a sharded sweep (`run --shard I/N`) into one report.
    Merge {
        /// The shards' reports.
        #[arg(required = true)]
        reports: Vec<PathBuf>,
        /// The merged report to write.
        #[arg(long, short)]
        out: PathBuf,
    },
    /// Print this help, or the help of a command.
    Help {
        /// The command.
        command: Option<String>,
    },
    /// Rewrite graph files in the canonical format; a file that `check` rejects is left as it is.
    Fmt {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Change nothing; exit 1 if a file is not canonical.
        #[arg(long)]
        check: bool,
    },
}

/// How a command ended, as an exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Success = 0,
    /// A node failed, or an assertion did not hold.
    Failed = 1,
    /// The file or the arguments are invalid.
    Invalid = 2,
}

/// An error for the user: printed as `error: ...` with the exit code it implies.
#[derive(Debug)]
pub struct UserError {
    pub message: String,
    pub outcome: Outcome,
}

impl UserError {
    pub fn invalid(message: impl ToString) -> UserError {
        UserError {
            message: message.to_string(),
            outcome: Outcome::Invalid,
        }
    }
    pub fn failed(message: impl ToString) -> UserError {
        UserError {
            message: message.to_string(),
            outcome: Outcome::Failed,
        }
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    // SAFETY: restores the default action for SIGPIPE (Rust ignores it at start-up), before any
    // thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Node panics are caught by the evaluator and reported as failures of that node; the default
    // hook would print a backtrace notice on top of that.
    std::panic::set_hook(Box::new(|_| {}));
    let cli = Cli::parse();
    let result = std::panic::catch_unwind(|| dispatch(cli));
    let outcome = match result {
        Ok(Ok(outcome)) => outcome,
        Ok(Err(e)) => {
            eprintln!("error: {}", e.message);
            e.outcome
        }
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned());
            eprintln!(
                "error: internal error: {}; please report it with the graph file",
                msg.unwrap_or_default()
            );
            Outcome::Invalid
        }
    };
    ExitCode::from(outcome as u8)
}

fn dispatch(cli: Cli) -> Result<Outcome, UserError> {
    let registry = heliform_nodes::registry();
    match cli.command.unwrap_or(Command::Edit { file: None }) {
        Command::Edit { file } => edit(file),
        Command::Run(args) => run::run(args, registry),
        Command::Get(args) => run::get(args, registry),
        Command::Check { file } => {
            let graph =
                heliform_graph::Graph::load(&file, &registry).map_err(UserError::invalid)?;
            let links = graph.to_file().links.len();
            outln!(
                "{}: ok ({} nodes, {links} links)",
                file.display(),
                graph.len()
            );
            Ok(Outcome::Success)
        }
        Command::Nodes {
            node_type,
            json,
            markdown,
        } => reference::print(&registry, node_type.as_deref(), json, markdown),
        Command::Fmt { files, check } => fmt(&files, check, &registry),
        Command::Help { command } => help(command.as_deref()),
        Command::Merge { reports, out } => run::merge(&reports, &out),
    }
}

#[cfg(feature = "gui")]
fn edit(file: Option<PathBuf>) -> Result<Outcome, UserError> {
    heliform_editor::run_editor(file).map_err(UserError::failed)?;
    Ok(Outcome::Success)
}

#[cfg(not(feature = "gui"))]
fn edit(_file: Option<PathBuf>) -> Result<Outcome, UserError> {
    Err(UserError::invalid(
        "this heliform was built without the editor; build it with `cargo run --release --features gui -- edit [FILE]` \
         (or run `heliform --help` for the command-line tools)",
    ))
}

fn help(command: Option<&str>) -> Result<Outcome, UserError> {
    let mut cli = Cli::command();
    cli.build();
    let cmd = match command {
        None => &mut cli,
        Some(name) => cli.find_subcommand_mut(name).ok_or_else(|| {
            UserError::invalid(format!(
                "there is no command `{name}`; `heliform help` lists them"
            ))
        })?,
    };
    outln!("{}", cmd.render_help());
    Ok(Outcome::Success)
}

fn fmt(
    files: &[PathBuf],
    check: bool,
    registry: &heliform_graph::Registry,
) -> Result<Outcome, UserError> {
    let mut outcome = Outcome::Success;
    for path in files {
        let err =
            |e: &dyn std::fmt::Display| UserError::invalid(format!("{}: {e}", path.display()));
        let bytes = heliform_graph::read_regular(path, heliform_graph::file::MAX_FILE_BYTES as u64)
            .map_err(|e| err(&e))?;
        let text = String::from_utf8(bytes).map_err(|e| err(&e))?;
        let parsed = heliform_graph::GraphFile::parse(&text).map_err(|e| err(&e))?;
        // Only a valid graph is rewritten: formatting an invalid one could lose what is wrong.
        heliform_graph::Graph::from_file(&parsed, registry).map_err(|e| err(&e))?;
        let canonical = parsed.to_canonical_string();
        if canonical == text {
            continue;
        }
        if check {
            outln!(
                "{}: not canonical (run `heliform fmt {}`)",
                path.display(),
                path.display()
            );
            outcome = Outcome::Failed;
        } else {
            heliform_graph::write_atomic(path, canonical.as_bytes()).map_err(|e| err(&e))?;
            outln!("{}: formatted", path.display());
        }
    }
    Ok(outcome)
}
