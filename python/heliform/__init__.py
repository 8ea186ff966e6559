"""Heliform from Python: the engine, not the command line.

A :class:`Graph` holds a graph, its incremental evaluator and its session::

    import heliform
    g = heliform.Graph("examples/sum.json")
    g.set("a.value", 5.0)
    g.get("sum.value")        # 8.0; only `a` and `sum` recompute
    g.report.computed()       # ['a', 'sum']

Values come back as Python and NumPy values: numbers as floats, lists of numbers as arrays,
meshes as :class:`Mesh` (``vertices`` n x 3, ``faces``, ``vertex_fields``, ``face_fields``),
weather and sun paths as dicts of arrays. Errors raise :class:`GraphError` (loading, editing) or
:class:`NodeError` (evaluation), each with ``node``, ``param`` and ``message``.

:func:`heliform.dask.sweep` maps a sweep over a Dask cluster; :mod:`heliform.rhino` writes
meshes with their fields to Rhino's .3dm; :mod:`heliform.compas` converts to COMPAS meshes.
"""

from ._heliform import (
    Graph,
    GraphError,
    HeliformError,
    Mesh,
    NodeError,
    Report,
    __version__,
    join_tables,
    nodes,
)
from ._table import alternatives_frame, sweep, sweep_frame, sweep_runs

__all__ = [
    "Graph",
    "GraphError",
    "HeliformError",
    "Mesh",
    "NodeError",
    "Report",
    "__version__",
    "alternatives_frame",
    "describe",
    "join_tables",
    "nodes",
    "sweep",
    "sweep_frame",
    "sweep_runs",
]


def describe(type_name: str) -> str:
    """A node type's documentation from its declaration: what it does, its inputs, params and
    outputs, as ``heliform nodes TYPE`` shows them."""
    (decl,) = nodes(type_name)
    lines = [f"{decl['type']} ({decl['category']})", "", decl["doc"], ""]
    for title, key in (("Inputs", "inputs"), ("Params", "params"), ("Outputs", "outputs")):
        items = decl.get(key) or []
        if not items:
            continue
        lines.append(f"{title}:")
        for item in items:
            kind = item.get("type") or item.get("kind")
            unit = f", {item['unit']}" if item.get("unit") else ""
            default = f" = {item['default']!r}" if item.get("default") is not None else ""
            lines.append(f"  {item['name']} ({kind}{unit}){default}: {item.get('doc', '')}")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
