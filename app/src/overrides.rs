//! Command-line overrides: `--set ID.PARAM=VALUE`, `--sweep ID.PARAM=V1,V2,...` and
//! `--assert "ID.PORT OP NUMBER"`.

use heliform_graph::PortRef;
use serde_json::Value as Json;

use crate::UserError;

pub use heliform_graph::sweep::{sweep_runs, Setting, Sweep};

fn split_target(arg: &str, flag: &str) -> Result<(String, String, String), UserError> {
    let usage = || {
        UserError::invalid(format!(
            "{flag} `{arg}`: write {flag} ID.PARAM=VALUE, e.g. {flag} span.value=48"
        ))
    };
    let (target, value) = arg.split_once('=').ok_or_else(usage)?;
    let (node, param) = PortRef::split(target.trim()).map_err(|_| usage())?;
    Ok((
        node.to_string(),
        param.to_string(),
        value.trim().to_string(),
    ))
}

/// A JSON literal, or the text itself as a string.
pub fn literal(text: &str) -> Json {
    serde_json::from_str(text).unwrap_or_else(|_| Json::String(text.to_string()))
}

pub fn parse_set(arg: &str) -> Result<Setting, UserError> {
    let (node, param, value) = split_target(arg, "--set")?;
    Ok(Setting {
        node,
        param,
        value: literal(&value),
    })
}

/// `ID.PARAM=V1,V2,...`; a JSON list (`ID.PARAM=[[1,2],[3,4]]`) sweeps its items, so values
/// that contain commas can be swept too.
pub fn parse_sweep(arg: &str) -> Result<Sweep, UserError> {
    let (node, param, text) = split_target(arg, "--sweep")?;
    let values = match serde_json::from_str::<Json>(&text) {
        Ok(Json::Array(items)) => items,
        _ => text.split(',').map(|v| literal(v.trim())).collect(),
    };
    if values.is_empty() || text.is_empty() {
        return Err(UserError::invalid(format!(
            "--sweep `{arg}`: give at least one value"
        )));
    }
    Ok(Sweep {
        node,
        param,
        values,
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
}

impl Op {
    pub fn symbol(self) -> &'static str {
        match self {
            Op::Lt => "<",
            Op::Le => "<=",
            Op::Gt => ">",
            Op::Ge => ">=",
            Op::Eq => "==",
        }
    }

    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Op::Lt => a < b,
            Op::Le => a <= b,
            Op::Gt => a > b,
            Op::Ge => a >= b,
            Op::Eq => a == b,
        }
    }
}

/// `ID.PORT OP NUMBER`, a design target that fails the run when missed.
#[derive(Clone, Debug, PartialEq)]
pub struct Assertion {
    pub text: String,
    pub port: String,
    pub op: Op,
    pub bound: f64,
}

pub fn parse_assert(arg: &str) -> Result<Assertion, UserError> {
    let usage = |why: &str| {
        UserError::invalid(format!("--assert `{arg}`: {why}; write \"ID.PORT OP NUMBER\" with OP one of < <= > >= ==, e.g. \"fe.max_displacement_m < 0.05\""))
    };
    // Two-character operators first, so `<=` is not read as `<`.
    let ops = [
        ("<=", Op::Le),
        (">=", Op::Ge),
        ("==", Op::Eq),
        ("<", Op::Lt),
        (">", Op::Gt),
    ];
    let (pos, sym, op) = ops
        .iter()
        .filter_map(|(s, op)| arg.find(s).map(|p| (p, *s, *op)))
        .min_by_key(|(p, s, _)| (*p, std::cmp::Reverse(s.len())))
        .ok_or_else(|| usage("no comparison operator"))?;
    let port = arg[..pos].trim();
    let bound_text = arg[pos + sym.len()..].trim();
    if PortRef::split(port).is_err() {
        return Err(usage("the left side must be an output, `node.port`"));
    }
    let bound: f64 = bound_text
        .parse()
        .map_err(|_| usage(&format!("`{bound_text}` is not a number")))?;
    if !bound.is_finite() {
        return Err(usage("the bound must be a finite number"));
    }
    Ok(Assertion {
        text: arg.trim().to_string(),
        port: port.to_string(),
        op,
        bound,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_values_are_json_literals_or_bare_strings() {
        assert_eq!(parse_set("a.value=2.5").unwrap().value, Json::from(2.5));
        assert_eq!(
            parse_set("t.pattern=quad").unwrap().value,
            Json::from("quad")
        );
        assert_eq!(
            parse_set("t.size=[1, 2]").unwrap().value,
            serde_json::json!([1, 2])
        );
        assert!(parse_set("novalue").is_err());
        assert!(parse_set(".x=1").is_err());
    }

    #[test]
    fn sweeps_split_on_commas_or_take_a_json_list() {
        assert_eq!(
            parse_sweep("a.value=1,2,3").unwrap().values,
            vec![Json::from(1), Json::from(2), Json::from(3)]
        );
        assert_eq!(
            parse_sweep("f.c=[[0,0],[1,1]]").unwrap().values,
            vec![serde_json::json!([0, 0]), serde_json::json!([1, 1])]
        );
        let runs = sweep_runs(&[
            parse_sweep("a.v=1,2").unwrap(),
            parse_sweep("b.v=3,4,5").unwrap(),
        ]);
        assert_eq!(runs.len(), 6);
        assert_eq!(runs[1][1].value, Json::from(4));
    }

    #[test]
    fn assertions_parse_all_operators() {
        let a = parse_assert("fe.max_displacement_m <= 0.05").unwrap();
        assert_eq!(
            (a.port.as_str(), a.op, a.bound),
            ("fe.max_displacement_m", Op::Le, 0.05)
        );
        assert_eq!(parse_assert("x.v>=1e3").unwrap().op, Op::Ge);
        assert_eq!(parse_assert("x.v == -2").unwrap().bound, -2.0);
        assert_eq!(parse_assert("x.v < 3").unwrap().op, Op::Lt);
        assert!(parse_assert("x.v ~ 3").is_err());
        assert!(parse_assert("x < 3").is_err());
        assert!(parse_assert("x.v < abc").is_err());
        assert!(Op::Le.holds(1.0, 1.0) && !Op::Lt.holds(1.0, 1.0));
    }
}
