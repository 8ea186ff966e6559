//! # Heliform's desktop editor
//!
//! A node editor over the engine: the engine [`heliform_graph::Graph`] is the source of truth, the
//! canvas (egui-snarl) mirrors it, and a background thread evaluates every edit incrementally.
//! Entry point: [`run_editor`].
//!
//! Modules: `document` (the graph, its file, history, autosave, clipboard), `state` (the
//! editor's model: document, evaluation state and UI state, with the canvas kept in step; edits,
//! files, undo), `worker` (background evaluation), `canvas` (node bodies from declarations),
//! `viewport` (3D mesh view), `alternatives` (the Loop's parallel-coordinates plot), `app` (the
//! window).
//! Inside modules, items are reached through `super::` so this folder can move as a whole into
//! another crate.

pub mod alternatives;
pub mod app;
pub mod canvas;
pub mod document;
pub mod export;
pub mod state;
pub mod viewport;
pub mod worker;

#[cfg(test)]
mod snapshots;
#[cfg(test)]
mod tests;

use std::path::PathBuf;
use std::sync::Arc;

pub use app::EditorApp;

/// Opens the editor window, with `file` loaded if given. Blocks until the window closes.
pub fn run_editor(file: Option<PathBuf>) -> Result<(), String> {
    let registry = Arc::new(heliform_nodes::registry());
    let mut app = EditorApp::new(registry);
    if let Some(f) = file {
        // A file that fails to load leaves an empty graph and shows the engine's message.
        // Absolute, so the graph's relative data paths (weather files) resolve from its folder
        // whatever the working directory.
        let _ = app.open(std::fs::canonicalize(&f).unwrap_or(f));
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Heliform")
            .with_inner_size([1400.0, 850.0]),
        ..Default::default()
    };
    eframe::run_native("Heliform", options, Box::new(|_cc| Ok(Box::new(app))))
        .map_err(|e| format!("cannot start the editor window: {e}"))
}
