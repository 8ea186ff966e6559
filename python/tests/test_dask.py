"""The Dask sweep on a LocalCluster with 2 workers equals the CLI's sweep, and a Loop's table
sharded over the workers equals the CLI's unsharded table."""

import json

import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pandas")

from dask.distributed import Client, LocalCluster

import heliform
import heliform.dask
from conftest import EXAMPLES


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with Client(cluster) as c:
        yield c
    cluster.close()


def test_the_sweep_equals_the_cli_sweep(client, cli_report):
    path = EXAMPLES / "sum.json"
    variables = {"a.value": [1.0, 2.5, -4.0], "b.value": [10.0, 20.0]}
    table = heliform.dask.sweep(path, variables, client, metrics=["sum.value"])
    report = cli_report(path, "--sweep", "a.value=1.0,2.5,-4.0", "--sweep", "b.value=10.0,20.0")
    runs = sorted(report["runs"], key=lambda r: r["run"])
    assert list(table.columns) == ["run", "a.value", "b.value", "sum.value", "ok"]
    assert len(table) == len(runs) == 6
    for (_, row), run in zip(table.iterrows(), runs):
        assert row["run"] == run["run"]
        assert row["a.value"] == run["set"]["a.value"]
        assert row["b.value"] == run["set"]["b.value"]
        assert row["sum.value"] == run["nodes"]["sum"]["outputs"]["value"]
        assert row["ok"] == run["ok"]
    # Each run's sum is a + b: the first sweep is outermost.
    assert list(table["sum.value"]) == [11.0, 21.0, 12.5, 22.5, 6.0, 16.0]
    # The local sweep (one warm evaluator) gives the same table.
    local = heliform.sweep(heliform.Graph(path), variables, ["sum.value"])
    assert local.equals(table)


def test_a_bad_variable_fails_before_the_cluster_runs(client):
    with pytest.raises(heliform.GraphError) as e:
        heliform.dask.sweep(EXAMPLES / "sum.json", {"a.nothing": [1]}, client, metrics=["sum.value"])
    assert e.value.param == "nothing"


def loop_graph():
    body = json.loads((EXAMPLES / "sum.json").read_text())
    return {
        "heliform": 1,
        "nodes": {
            "loop": {
                "type": "Loop",
                "params": {
                    "body": body,
                    "mode": "sweep",
                    "variable": "a.value",
                    "base": 0.0,
                    "values": [1.0, 2.0, 3.0, 4.0, 5.0],
                    "metrics": ["sum.value"],
                    "rank_by": "sum.value",
                    "rank_order": "min",
                },
            }
        },
    }


def test_the_loop_table_sharded_equals_the_cli_table(client, cli_report, tmp_path):
    path = tmp_path / "loop.json"
    path.write_text(json.dumps(loop_graph()))
    frame, table = heliform.dask.sweep_loop(path, "loop", client, shards=2)
    (run,) = cli_report(path)["runs"]
    expected = run["nodes"]["loop"]["outputs"]["alternatives"]
    assert table == expected
    assert list(frame.columns) == ["run", "a.value", "sum.value", "targets_met", "rank", "best"]
    assert list(frame["run"]) == ["base", 1, 2, 3, 4, 5]
    # b = 3 in the body: each alternative's sum is its a + 3; the smallest non-base one is best.
    assert list(frame["sum.value"]) == [3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    assert list(frame["best"]) == [False, True, False, False, False, False]


def test_warm_evaluates_the_first_run_once_on_every_worker(client):
    # The first run of a = [1, 2], b = [10]: 1 + 10 = 11, on each of the two workers, whatever
    # the workers' graphs were last set to.
    variables = {"a.value": [1.0, 2.0], "b.value": [10.0]}
    rows = heliform.dask.warm(EXAMPLES / "sum.json", variables, client, metrics=["sum.value"])
    assert len(rows) == 2
    for worker_rows in rows.values():
        assert len(worker_rows) == 1
        assert worker_rows[0]["metrics"]["sum.value"] == 11.0
        assert worker_rows[0]["ok"]
