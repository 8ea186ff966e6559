//! The `heliform` binary: run graphs headless, query outputs, check and format graph files, and
//! print the node reference.
//!
//! Exit codes: 0 success; 1 a node failed or an assertion failed; 2 the file or the arguments
//! are invalid.

mod overrides;
mod reference;
mod run;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "heliform",
    version,
    about = "Form finding of thin concrete shells, with the sun as a force: a node-graph dataflow tool"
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
    /// Rewrite graph files in the canonical format.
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
            println!(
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
        Command::Fmt { files, check } => fmt(&files, check),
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

fn fmt(files: &[PathBuf], check: bool) -> Result<Outcome, UserError> {
    let mut outcome = Outcome::Success;
    for path in files {
        let err =
            |e: &dyn std::fmt::Display| UserError::invalid(format!("{}: {e}", path.display()));
        let text = std::fs::read_to_string(path).map_err(|e| err(&e))?;
        let canonical = heliform_graph::GraphFile::parse(&text)
            .map_err(|e| err(&e))?
            .to_canonical_string();
        if canonical == text {
            continue;
        }
        if check {
            println!(
                "{}: not canonical (run `heliform fmt {}`)",
                path.display(),
                path.display()
            );
            outcome = Outcome::Failed;
        } else {
            heliform_graph::write_atomic(path, canonical.as_bytes()).map_err(|e| err(&e))?;
            println!("{}: formatted", path.display());
        }
    }
    Ok(outcome)
}
