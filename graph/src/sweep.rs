//! The runs of a parameter sweep: the Cartesian product of the values of several params. The
//! CLI's `--sweep` and the Python module's sweeps (one machine or a Dask cluster) number their
//! runs through this one function, so run `k` sets the same values in all of them.

use serde_json::Value as Json;

/// One param set to one value, `node.param = value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub node: String,
    pub param: String,
    pub value: Json,
}

/// A sweep over the values of one param.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub node: String,
    pub param: String,
    pub values: Vec<Json>,
}

/// The runs of a set of sweeps: their Cartesian product, first sweep outermost.
pub fn sweep_runs(sweeps: &[Sweep]) -> Vec<Vec<Setting>> {
    let mut runs: Vec<Vec<Setting>> = vec![vec![]];
    for s in sweeps {
        runs = runs
            .into_iter()
            .flat_map(|run| {
                s.values.iter().map(move |v| {
                    let mut r = run.clone();
                    r.push(Setting {
                        node: s.node.clone(),
                        param: s.param.clone(),
                        value: v.clone(),
                    });
                    r
                })
            })
            .collect();
    }
    runs
}

/// How many runs the sweeps make (the product of their value counts); none on overflow.
pub fn run_count(sweeps: &[Sweep]) -> Option<usize> {
    sweeps
        .iter()
        .try_fold(1usize, |n, s| n.checked_mul(s.values.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_first_sweep_is_outermost() {
        let sweep = |param: &str, values: Vec<Json>| Sweep {
            node: "n".into(),
            param: param.into(),
            values,
        };
        let sweeps = [
            sweep("a", vec![json!(1), json!(2)]),
            sweep("b", vec![json!(3), json!(4), json!(5)]),
        ];
        let runs = sweep_runs(&sweeps);
        assert_eq!(runs.len(), 6);
        assert_eq!(run_count(&sweeps), Some(6));
        let values: Vec<(Json, Json)> = runs
            .iter()
            .map(|r| (r[0].value.clone(), r[1].value.clone()))
            .collect();
        assert_eq!(values[1], (json!(1), json!(4)));
        assert_eq!(values[3], (json!(2), json!(3)));
        assert_eq!(sweep_runs(&[]), vec![Vec::<Setting>::new()]);
    }
}
