//! `heliform nodes`: the node reference, generated from the declarations (also docs/nodes.md).

use std::fmt::Write;

use heliform_graph::{NodeDecl, ParamDecl, ParamKind, Registry};

use crate::{Outcome, UserError};

pub fn print(
    registry: &Registry,
    node_type: Option<&str>,
    json: bool,
    markdown: bool,
) -> Result<Outcome, UserError> {
    let decls: Vec<&NodeDecl> = match node_type {
        Some(name) => {
            let kind = registry.lookup(name).map_err(|message| {
                UserError::invalid(format!("{message} (`heliform nodes` lists them)"))
            })?;
            vec![&*kind.decl]
        }
        None => registry.kinds().map(|k| &*k.decl).collect(),
    };
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&decls).expect("declarations are plain JSON")
        );
    } else if markdown || node_type.is_some() {
        out!("{}", markdown_reference(&decls, node_type.is_none()));
    } else {
        let mut categories: Vec<&str> = decls.iter().map(|d| d.category).collect();
        categories.dedup();
        categories.sort();
        categories.dedup();
        for c in categories {
            outln!("{c}");
            for d in decls.iter().filter(|d| d.category == c) {
                outln!("  {:<18} {}", d.type_name, first_sentence(d.doc));
            }
        }
        outln!("\n`heliform nodes TYPE` shows one node's ports and params.");
    }
    Ok(Outcome::Success)
}

fn first_sentence(doc: &str) -> &str {
    match doc.find(". ") {
        Some(i) => &doc[..=i],
        None => doc,
    }
}

fn param_range(p: &ParamDecl) -> String {
    let bound = |lo: Option<String>, hi: Option<String>| match (lo, hi) {
        (Some(lo), Some(hi)) => format!("{lo} to {hi}"),
        (Some(lo), None) => format!(">= {lo}"),
        (None, Some(hi)) => format!("<= {hi}"),
        (None, None) => String::new(),
    };
    // A declared design range is what a designer should start from; the validity bounds stay.
    let design = |valid: String| match p.slider {
        Some([lo, hi]) => format!("{valid} (slider {lo} to {hi})"),
        None => valid,
    };
    match &p.kind {
        ParamKind::Number { min, max } => design(bound(
            min.map(|v| v.to_string()),
            max.map(|v| v.to_string()),
        )),
        ParamKind::Integer { min, max } => design(bound(
            min.map(|v| v.to_string()),
            max.map(|v| v.to_string()),
        )),
        ParamKind::Choice { choices } => choices
            .iter()
            .map(|c| format!("`{c}`"))
            .collect::<Vec<_>>()
            .join(", "),
        ParamKind::Path { extensions, .. } => extensions
            .iter()
            .map(|e| format!("`.{e}`"))
            .collect::<Vec<_>>()
            .join(", "),
        _ => String::new(),
    }
}

fn kind_name(k: &ParamKind) -> &'static str {
    match k {
        ParamKind::Number { .. } => "number",
        ParamKind::Integer { .. } => "integer",
        ParamKind::Bool => "bool",
        ParamKind::Text => "text",
        ParamKind::Choice { .. } => "choice",
        ParamKind::Path { .. } => "path",
        ParamKind::Numbers => "numbers",
        ParamKind::Json => "json",
        ParamKind::Graph => "graph",
    }
}

/// The Markdown reference; `whole` adds the title and index of docs/nodes.md.
pub fn markdown_reference(decls: &[&NodeDecl], whole: bool) -> String {
    let mut out = String::new();
    if whole {
        out.push_str("# Node reference\n\nGenerated from the node declarations by `heliform nodes --markdown`; do not edit by hand.\n\n");
        for d in decls {
            let _ = writeln!(
                out,
                "- [`{}`](#{}) ({}): {}",
                d.type_name,
                d.type_name.to_lowercase(),
                d.category,
                first_sentence(d.doc)
            );
        }
        out.push('\n');
    }
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    for d in decls {
        let _ = writeln!(
            out,
            "## {}\n\nCategory: {}. Version {}.\n\n{}\n",
            d.type_name, d.category, d.version, d.doc
        );
        if !d.inputs.is_empty() {
            out.push_str("| input | type | links | doc |\n|---|---|---|---|\n");
            for p in &d.inputs {
                let links = if p.many {
                    "many"
                } else if p.required {
                    "one (required)"
                } else {
                    "one (optional)"
                };
                let _ = writeln!(
                    out,
                    "| `{}` | {} | {links} | {} |",
                    p.name,
                    p.ty,
                    cell(p.doc)
                );
            }
            out.push('\n');
        }
        if !d.params.is_empty() {
            out.push_str(
                "| param | kind | unit | default | range | doc |\n|---|---|---|---|---|---|\n",
            );
            for p in &d.params {
                let default = p
                    .default
                    .as_ref()
                    .map(|v| format!("`{v}`"))
                    .unwrap_or_else(|| "required".into());
                let _ = writeln!(
                    out,
                    "| `{}` | {} | {} | {} | {} | {} |",
                    p.name,
                    kind_name(&p.kind),
                    p.unit,
                    cell(&default),
                    cell(&param_range(p)),
                    cell(p.doc)
                );
            }
            out.push('\n');
        }
        if !d.outputs.is_empty() {
            out.push_str("| output | type | doc |\n|---|---|---|\n");
            for p in &d.outputs {
                let _ = writeln!(out, "| `{}` | {} | {} |", p.name, p.ty, cell(p.doc));
            }
            out.push('\n');
        }
    }
    out
}
