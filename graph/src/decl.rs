//! Node declarations: the one place where a node type states its ports, params and docs.
//!
//! The evaluator, the file validator, `heliform nodes`, the generated docs and the editor all read
//! a [`NodeDecl`]; none of them knows a node type by any other route.

use serde::Serialize;
use serde_json::Value as Json;

use crate::choice::Choice;
use crate::json::describe;
use crate::value::PortType;

/// What a node type declares about itself.
#[derive(Clone, Debug, Serialize)]
pub struct NodeDecl {
    /// The name used in graph files, e.g. `"Relax"`.
    #[serde(rename = "type")]
    pub type_name: &'static str,
    /// Bumped when the node's results change for the same inputs; part of every cache key.
    pub version: u32,
    pub category: &'static str,
    pub doc: &'static str,
    pub inputs: Vec<InputDecl>,
    pub params: Vec<ParamDecl>,
    pub outputs: Vec<OutputDecl>,
}

#[derive(Clone, Debug, Serialize)]
pub struct InputDecl {
    pub name: &'static str,
    #[serde(rename = "type", serialize_with = "ser_port_type")]
    pub ty: PortType,
    pub doc: &'static str,
    /// Several links may feed this input; the node receives them in link order.
    pub many: bool,
    /// The graph is invalid while a required input has no link.
    pub required: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct OutputDecl {
    pub name: &'static str,
    #[serde(rename = "type", serialize_with = "ser_port_type")]
    pub ty: PortType,
    pub doc: &'static str,
    /// The node may leave it out even when it is wanted (its doc says when).
    pub optional: bool,
}

fn ser_port_type<S: serde::Serializer>(t: &PortType, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(t.name())
}

/// The kind of a param, with its admissible values.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ParamKind {
    Number {
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        min: Option<i64>,
        max: Option<i64>,
    },
    Bool,
    Text,
    Choice {
        choices: &'static [&'static str],
    },
    /// A file path, resolved relative to the graph's folder and confined to it. A file the node
    /// reads (`output` false) is part of its cache key by size and modification time, so a
    /// long-lived evaluator (the editor, a sweep) sees the file change; a file it writes is not.
    Path {
        extensions: &'static [&'static str],
        output: bool,
    },
    /// A list of numbers.
    Numbers,
    /// Structured JSON; the node's [`crate::NodeType::validate`] checks its shape.
    Json,
    /// An embedded graph, a graph file's JSON object (a design loop's body); the editor opens it
    /// on a canvas of its own. The node's [`crate::NodeType::validate`] builds it.
    Graph,
}

#[derive(Clone, Debug, Serialize)]
pub struct ParamDecl {
    pub name: &'static str,
    #[serde(flatten)]
    pub kind: ParamKind,
    /// SI unit, e.g. `"m"`, `"kN/m2"`; empty when dimensionless.
    pub unit: &'static str,
    /// `None`: the param must be given in the file.
    pub default: Option<Json>,
    pub doc: &'static str,
    /// The design range a slider spans for a number or integer param, inside the validity bounds:
    /// where designs usually lie, not where the model stays valid (a weight valid to 1e9 is
    /// designed between 0 and a few).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slider: Option<[f64; 2]>,
    /// Shown on the node on the canvas, not only in the inspector: the param that is the node
    /// (a Number's value, as Grasshopper's slider). Embedded graphs always show, as a button.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub canvas: bool,
}

impl NodeDecl {
    pub fn new(
        type_name: &'static str,
        version: u32,
        category: &'static str,
        doc: &'static str,
    ) -> NodeDecl {
        NodeDecl {
            type_name,
            version,
            category,
            doc,
            inputs: vec![],
            params: vec![],
            outputs: vec![],
        }
    }

    /// A required input fed by one link.
    pub fn input(mut self, name: &'static str, ty: PortType, doc: &'static str) -> Self {
        self.inputs.push(InputDecl {
            name,
            ty,
            doc,
            many: false,
            required: true,
        });
        self
    }

    /// An input that may stay unlinked.
    pub fn optional_input(mut self, name: &'static str, ty: PortType, doc: &'static str) -> Self {
        self.inputs.push(InputDecl {
            name,
            ty,
            doc,
            many: false,
            required: false,
        });
        self
    }

    /// An input that collects any number of links (zero included).
    pub fn many_input(mut self, name: &'static str, ty: PortType, doc: &'static str) -> Self {
        self.inputs.push(InputDecl {
            name,
            ty,
            doc,
            many: true,
            required: false,
        });
        self
    }

    pub fn param(mut self, param: ParamDecl) -> Self {
        self.params.push(param);
        self
    }

    pub fn output(mut self, name: &'static str, ty: PortType, doc: &'static str) -> Self {
        self.outputs.push(OutputDecl {
            name,
            ty,
            doc,
            optional: false,
        });
        self
    }

    /// An output the node produces only in some configurations (its doc says which).
    pub fn optional_output(mut self, name: &'static str, ty: PortType, doc: &'static str) -> Self {
        self.outputs.push(OutputDecl {
            name,
            ty,
            doc,
            optional: true,
        });
        self
    }

    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|p| p.name == name)
    }

    pub fn param_decl(&self, name: &str) -> Option<&ParamDecl> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// A validity range is used whole as a slider when it spans at most this much (in the param's SI
/// unit): 0 to 1 and -50 to 50 C are, a weight from 0 to 1e9 is not.
const SLIDER_SPAN_LIMIT: f64 = 1e3;

impl ParamDecl {
    fn new(name: &'static str, kind: ParamKind, default: Option<Json>) -> ParamDecl {
        ParamDecl {
            name,
            kind,
            unit: "",
            default,
            doc: "",
            slider: None,
            canvas: false,
        }
    }

    /// Shows the param on the node on the canvas (see [`ParamDecl::canvas`]).
    pub fn on_canvas(mut self) -> Self {
        self.canvas = true;
        self
    }

    pub fn number(name: &'static str, default: f64) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Number {
                min: None,
                max: None,
            },
            Some(Json::from(default)),
        )
    }

    pub fn integer(name: &'static str, default: i64) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Integer {
                min: None,
                max: None,
            },
            Some(Json::from(default)),
        )
    }

    pub fn bool(name: &'static str, default: bool) -> ParamDecl {
        Self::new(name, ParamKind::Bool, Some(Json::from(default)))
    }

    pub fn text(name: &'static str, default: &str) -> ParamDecl {
        Self::new(name, ParamKind::Text, Some(Json::from(default)))
    }

    /// A choice among the variants of `T` (their serde names), `default` when not given; the node
    /// reads it back with [`crate::Params::choice`].
    pub fn choice<T: Choice>(name: &'static str, default: T) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Choice {
                choices: T::names(),
            },
            Some(Json::from(default.name())),
        )
    }

    /// A file the node reads, relative to the graph's folder.
    pub fn path(name: &'static str, extensions: &'static [&'static str]) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Path {
                extensions,
                output: false,
            },
            None,
        )
    }

    /// A file the node writes, relative to the output folder.
    pub fn output_path(name: &'static str, extensions: &'static [&'static str]) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Path {
                extensions,
                output: true,
            },
            None,
        )
    }

    /// A file the node may write, relative to the output folder; `null` (the default) writes none.
    pub fn optional_output_path(
        name: &'static str,
        extensions: &'static [&'static str],
    ) -> ParamDecl {
        Self::new(
            name,
            ParamKind::Path {
                extensions,
                output: true,
            },
            Some(Json::Null),
        )
    }

    pub fn numbers(name: &'static str, default: &[f64]) -> ParamDecl {
        Self::new(name, ParamKind::Numbers, Some(Json::from(default.to_vec())))
    }

    pub fn json(name: &'static str, default: Option<Json>) -> ParamDecl {
        Self::new(name, ParamKind::Json, default)
    }

    /// An embedded graph (no default: the file gives it).
    pub fn graph(name: &'static str) -> ParamDecl {
        Self::new(name, ParamKind::Graph, None)
    }

    /// Inclusive bounds for a number or integer param.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        match &mut self.kind {
            ParamKind::Number { min, max } => (*min, *max) = (Some(lo), Some(hi)),
            ParamKind::Integer { min, max } => (*min, *max) = (Some(lo as i64), Some(hi as i64)),
            _ => debug_assert!(false, "range on a param that is not a number"),
        }
        self
    }

    /// The design range of a number or integer param's slider (see [`ParamDecl::slider`]).
    pub fn slider(mut self, lo: f64, hi: f64) -> Self {
        debug_assert!(
            matches!(
                self.kind,
                ParamKind::Number { .. } | ParamKind::Integer { .. }
            ),
            "slider on a param that is not a number"
        );
        debug_assert!(lo < hi, "slider range must be increasing");
        self.slider = Some([lo, hi]);
        self
    }

    /// The range a slider for this param spans: the declared design range, else the validity
    /// bounds when they span at most [`SLIDER_SPAN_LIMIT`], else a range around
    /// the default (0 to twice it, or one unit each side of 0), cut to the validity bounds.
    /// `None` for params that are not numbers.
    pub fn slider_range(&self) -> Option<[f64; 2]> {
        let (min, max) = match self.kind {
            ParamKind::Number { min, max } => (min, max),
            ParamKind::Integer { min, max } => (min.map(|v| v as f64), max.map(|v| v as f64)),
            _ => return None,
        };
        if let Some(r) = self.slider {
            return Some(r);
        }
        if let (Some(lo), Some(hi)) = (min, max) {
            if hi - lo <= SLIDER_SPAN_LIMIT {
                return Some([lo, hi]);
            }
        }
        let d = self.default.as_ref().and_then(Json::as_f64).unwrap_or(0.0);
        let (mut lo, mut hi) = if d > 0.0 {
            (0.0, 2.0 * d)
        } else if d < 0.0 {
            (2.0 * d, 0.0)
        } else {
            (-1.0, 1.0)
        };
        if let Some(m) = min {
            lo = lo.max(m);
        }
        if let Some(m) = max {
            hi = hi.min(m);
        }
        if hi <= lo {
            hi = lo + 1.0;
        }
        Some([lo, hi])
    }

    pub fn min(mut self, lo: f64) -> Self {
        match &mut self.kind {
            ParamKind::Number { min, .. } => *min = Some(lo),
            ParamKind::Integer { min, .. } => *min = Some(lo as i64),
            _ => debug_assert!(false, "min on a param that is not a number"),
        }
        self
    }

    pub fn unit(mut self, unit: &'static str) -> Self {
        self.unit = unit;
        self
    }

    pub fn doc(mut self, doc: &'static str) -> Self {
        self.doc = doc;
        self
    }

    /// The port type of a link that may drive this param, as Grasshopper's promoted inputs: a
    /// number or integer takes a `Number`, a bool a `Bool`, a choice a `Text` naming one of its
    /// choices. Paths, lists, text and JSON are edited, not wired: `None`.
    pub fn link_type(&self) -> Option<PortType> {
        match self.kind {
            ParamKind::Number { .. } | ParamKind::Integer { .. } => Some(PortType::Number),
            ParamKind::Bool => Some(PortType::Bool),
            ParamKind::Choice { .. } => Some(PortType::Text),
            _ => None,
        }
    }

    /// A linked value as this param's JSON, checked against the declaration (an integer param
    /// takes only whole numbers).
    pub fn from_linked(&self, v: &crate::Value) -> Result<Json, String> {
        let json = match (&self.kind, v.as_number(), v.as_bool(), v.as_text()) {
            (ParamKind::Integer { .. }, Some(x), _, _) => {
                if x.fract() != 0.0 || x.abs() > 9.0e15 {
                    return Err(format!("expected a whole number, found {x}"));
                }
                Json::from(x as i64)
            }
            (ParamKind::Number { .. }, Some(x), _, _) => Json::from(x),
            (ParamKind::Bool, _, Some(b), _) => Json::Bool(b),
            (ParamKind::Choice { .. }, _, _, Some(s)) => Json::String(s.into()),
            _ => {
                return Err(format!(
                    "a {} cannot drive this param",
                    v.port_type().name()
                ))
            }
        };
        self.check(&json)?;
        Ok(json)
    }

    /// Check a JSON value against this declaration. `Err` says what is wrong and what would fix it.
    pub fn check(&self, v: &Json) -> Result<(), String> {
        let type_err = |want: &str| Err(format!("expected {want}, found {}", describe(v)));
        match &self.kind {
            ParamKind::Number { min, max } => {
                let Some(x) = v.as_f64() else {
                    return type_err("a number");
                };
                check_bounds(x, *min, *max, self.unit)
            }
            ParamKind::Integer { min, max } => {
                let Some(x) = v.as_i64() else {
                    return type_err("an integer");
                };
                check_bounds(
                    x as f64,
                    min.map(|m| m as f64),
                    max.map(|m| m as f64),
                    self.unit,
                )
            }
            ParamKind::Bool if v.is_boolean() => Ok(()),
            ParamKind::Bool => type_err("true or false"),
            ParamKind::Text if v.is_string() => Ok(()),
            ParamKind::Text => type_err("a string"),
            ParamKind::Choice { choices } => {
                let Some(s) = v.as_str() else {
                    return type_err(&format!("one of {}", list(choices)));
                };
                if choices.contains(&s) {
                    return Ok(());
                }
                let mut msg = format!("`{s}` is not one of {}", list(choices));
                if let Some(best) = crate::error::closest(s, choices.iter().copied()) {
                    msg.push_str(&format!("; did you mean `{best}`?"));
                }
                Err(msg)
            }
            ParamKind::Path { .. } if v.is_null() && self.default == Some(Json::Null) => Ok(()),
            ParamKind::Path { extensions, .. } => {
                let Some(s) = v.as_str() else {
                    return type_err("a file path (a string)");
                };
                if s.is_empty() {
                    return Err("the path is empty".into());
                }
                if crate::files::has_extension(s, extensions) {
                    Ok(())
                } else {
                    Err(format!("`{s}` does not end in {}", list(extensions)))
                }
            }
            ParamKind::Numbers => {
                let Some(items) = v.as_array() else {
                    return type_err("a list of numbers");
                };
                match items.iter().position(|x| !x.is_number()) {
                    Some(i) => Err(format!("item {i} is {}, not a number", describe(&items[i]))),
                    None => Ok(()),
                }
            }
            ParamKind::Json => Ok(()),
            ParamKind::Graph if v.is_object() => Ok(()),
            ParamKind::Graph => type_err("a graph (a graph file's JSON object)"),
        }
    }
}

fn check_bounds(x: f64, min: Option<f64>, max: Option<f64>, unit: &str) -> Result<(), String> {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    if !x.is_finite() {
        return Err(format!("{x} is not a finite number"));
    }
    if let Some(lo) = min.filter(|lo| x < *lo) {
        return Err(format!("{x}{unit} is below the minimum {lo}{unit}"));
    }
    if let Some(hi) = max.filter(|hi| x > *hi) {
        return Err(format!("{x}{unit} is above the maximum {hi}{unit}"));
    }
    Ok(())
}

pub(crate) fn list(items: &[&str]) -> String {
    items
        .iter()
        .map(|c| format!("`{c}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::{ParamDecl, ParamKind};
    use crate::{PortType, Value};
    use serde_json::json;

    #[test]
    fn a_linked_value_becomes_the_params_json_or_is_refused_with_the_reason() {
        let weight = ParamDecl::number("weight", 1.0).range(0.0, 2.0);
        assert_eq!(weight.link_type(), Some(PortType::Number));
        assert_eq!(weight.from_linked(&Value::number(0.5)), Ok(json!(0.5)));
        assert!(weight.from_linked(&Value::number(3.0)).is_err());
        let n = ParamDecl::integer("n", 3).range(0.0, 10.0);
        assert_eq!(n.from_linked(&Value::number(4.0)), Ok(json!(4)));
        assert!(n
            .from_linked(&Value::number(4.5))
            .unwrap_err()
            .contains("whole number"));
        let flag = ParamDecl::bool("invert", false);
        assert_eq!(flag.link_type(), Some(PortType::Bool));
        assert_eq!(flag.from_linked(&Value::bool(true)), Ok(json!(true)));
        let sky = ParamDecl::new(
            "sky",
            ParamKind::Choice {
                choices: &["tregenza", "reinhart_mf2"],
            },
            Some(json!("tregenza")),
        );
        assert_eq!(sky.link_type(), Some(PortType::Text));
        assert_eq!(
            sky.from_linked(&Value::text("reinhart_mf2")),
            Ok(json!("reinhart_mf2"))
        );
        let wrong = sky.from_linked(&Value::text("tregenz")).unwrap_err();
        assert!(wrong.contains("did you mean `tregenza`"), "{wrong}");
        assert!(sky
            .from_linked(&Value::number(1.0))
            .unwrap_err()
            .contains("a Number cannot"));
        for unlinkable in [
            ParamDecl::text("label", ""),
            ParamDecl::json("rules", None),
            ParamDecl::graph("body"),
        ] {
            assert_eq!(unlinkable.link_type(), None);
        }
    }

    #[test]
    fn a_slider_spans_the_design_range_not_a_huge_validity_range() {
        let declared = ParamDecl::number("weight", 1.0)
            .range(0.0, 1e9)
            .slider(0.0, 2.0);
        assert_eq!(declared.slider_range(), Some([0.0, 2.0]));
        // Undeclared: narrow validity bounds serve whole ...
        let narrow = ParamDecl::number("albedo", 0.2).range(0.0, 1.0);
        assert_eq!(narrow.slider_range(), Some([0.0, 1.0]));
        let setpoint = ParamDecl::number("t", 20.0).range(-50.0, 50.0);
        assert_eq!(setpoint.slider_range(), Some([-50.0, 50.0]));
        // ... a huge one gives way to twice the default, cut to the bounds.
        let huge = ParamDecl::number("strength", 10.0).range(0.0, 1e9);
        assert_eq!(huge.slider_range(), Some([0.0, 20.0]));
        let load = ParamDecl::number("load", 0.0).range(-1e9, 1e9);
        assert_eq!(load.slider_range(), Some([-1.0, 1.0]));
        let positive = ParamDecl::number("height", 0.0).min(0.0);
        assert_eq!(positive.slider_range(), Some([0.0, 1.0]));
        let count = ParamDecl::integer("n", 100).range(1.0, 1e6);
        assert_eq!(count.slider_range(), Some([1.0, 200.0]));
        assert_eq!(ParamDecl::bool("b", true).slider_range(), None);
    }
}
