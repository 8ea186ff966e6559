"""The engine from Python: values equal to the CLI's, incremental re-evaluation, errors as
exceptions, the node reference, Ctrl-C."""

import json
import threading
import _thread
import time

import numpy as np
import pytest

import heliform
from conftest import EXAMPLES


def test_sum_equals_the_cli_get(cli):
    g = heliform.Graph(EXAMPLES / "sum.json")
    expected = json.loads(cli("get", EXAMPLES / "sum.json", "sum.value").stdout)
    assert g.get("sum.value") == expected
    # 2 + 3 in the file; the CLI's --set and Graph.set agree on a changed value too.
    g.set("a.value", 40.5)
    expected = json.loads(cli("get", EXAMPLES / "sum.json", "sum.value", "--set", "a.value=40.5").stdout)
    assert g.get("sum.value") == expected == 43.5


def test_only_the_changed_branch_recomputes():
    g = heliform.Graph(EXAMPLES / "sum.json")
    report = g.run()
    assert report.ok
    assert report.computed() == ["a", "b", "sum"]
    g.set("a.value", 7.0)
    assert g.get("sum.value") == 10.0
    assert g.report.computed() == ["a", "sum"]
    assert g.report.cached() == ["b"]
    # Nothing changed: nothing recomputes.
    assert g.run().computed() == []


def test_a_graph_from_a_dict_and_back():
    d = json.loads((EXAMPLES / "sum.json").read_text())
    g = heliform.Graph(d)
    assert g.get("sum.value") == 5.0
    assert set(g.node_ids) == {"a", "b", "sum"}
    g.set("b.value", -1.0)
    assert g.to_dict()["nodes"]["b"]["params"]["value"] == -1.0
    assert heliform.Graph(g.to_dict()).get("sum.value") == 1.0
    assert g.param("b.value") == -1.0


def test_site_values_equal_the_cli_report(cli_report):
    """Every output of the Heimberg site graph (mesh, supports, weather, sun path) has the
    summary `heliform run --report` records."""
    path = EXAMPLES / "heimberg_site.json"
    report = cli_report(path)
    (run,) = report["runs"]
    g = heliform.Graph(path)
    assert g.run().ok
    for node, entry in run["nodes"].items():
        for port, summary in entry["outputs"].items():
            assert g.summary(f"{node}.{port}") == summary, f"{node}.{port}"


def test_values_come_back_as_numpy():
    g = heliform.Graph(EXAMPLES / "heimberg_site.json")
    mesh = g.get("mesh.mesh")
    assert isinstance(mesh, heliform.Mesh)
    # 48 x 72 m at 2 m: 24 x 36 quads on 25 x 37 vertices (the Topology node's exact grid).
    assert mesh.vertices.shape == (25 * 37, 3)
    assert mesh.faces.shape == (24 * 36, 4)
    assert np.allclose(mesh.vertices[:, 2], 0.0)
    assert np.ptp(mesh.vertices[:, 0]) * np.ptp(mesh.vertices[:, 1]) == pytest.approx(48.0 * 72.0)
    assert g.get("mesh.vertex_count") == 25 * 37
    sun = g.get("sun.sun")
    assert isinstance(sun, dict)
    assert sun["direction"].shape[1] == 3
    # Unit vectors towards the sun.
    assert np.allclose(np.linalg.norm(sun["direction"], axis=1), 1.0)
    weather = g.get("weather.weather")
    assert isinstance(weather, dict)


def test_graph_errors_name_node_and_param(tmp_path):
    g = heliform.Graph(EXAMPLES / "sum.json")
    with pytest.raises(heliform.GraphError) as e:
        g.set("nosuch.value", 1.0)
    assert e.value.node == "nosuch"
    with pytest.raises(heliform.GraphError) as e:
        g.set("a.colour", 1.0)
    assert (e.value.node, e.value.param) == ("a", "colour")
    with pytest.raises(heliform.GraphError) as e:
        g.set("a.value", "two")
    assert (e.value.node, e.value.param) == ("a", "value")
    assert "value" in e.value.message
    with pytest.raises(heliform.GraphError) as e:
        heliform.Graph(tmp_path / "missing.json")
    assert "cannot read" in str(e.value)
    with pytest.raises(heliform.GraphError) as e:
        heliform.Graph({"heliform": 1, "nodes": {"a": {"type": "Numbr"}}})
    assert e.value.node == "a" and "Number" in e.value.message


def test_node_errors_name_the_failing_node(tmp_path):
    site = json.loads((EXAMPLES / "heimberg_site.json").read_text())
    site["nodes"]["weather"]["params"]["path"] = "nowhere.epw"
    g = heliform.Graph(site)
    with pytest.raises(heliform.NodeError) as e:
        g.get("sun.sun")
    assert e.value.node == "weather"
    assert e.value.param == "path"
    assert g.report.status("sun") == "blocked"
    report = g.run(check=False)
    assert not report.ok
    assert report.status("weather") == "failed"


def test_the_node_reference():
    decls = heliform.nodes()
    names = {d["type"] for d in decls}
    assert {"Add", "Loop", "Relax", "Topology", "Weather"} <= names
    (topology,) = heliform.nodes("Topology")
    assert [p["name"] for p in topology["params"]][:2] == ["pattern", "edge_length_m"]
    text = heliform.describe("Topology")
    assert "edge_length_m" in text and topology["doc"] in text
    with pytest.raises(ValueError, match="Topology"):
        heliform.nodes("Topolgy")


def test_ctrl_c_cancels_an_evaluation():
    """A keyboard interrupt during a long evaluation stops it within a short time and raises
    KeyboardInterrupt; the graph stays usable."""
    g = heliform.Graph(EXAMPLES / "heimberg_form.json", threads=1)
    # a 1 m mesh relaxed by dynamic relaxation: seconds, well beyond the interrupt
    g.set("mesh.edge_length_m", 1.0)
    g.set("form.method", "dynamic_relaxation")
    g.set("form_base.method", "dynamic_relaxation")
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        g.run()
    elapsed = time.monotonic() - start
    timer.cancel()
    statuses = {d["status"] for d in g.report.nodes.values()}
    assert "cancelled" in statuses
    assert elapsed < 30
    # The next evaluation is not cancelled by the earlier interrupt.
    assert g.get("footprint.area_m2") == pytest.approx(48.0 * 72.0)
