"""Meshes with their result fields to Rhino's native .3dm format through ``rhino3dm``.

The vertex colours show one field on a legend range (blue at its low end, red at its high end);
every field travels as user strings on the mesh, so Rhino (and ``rhino3dm``) can read them back:
``heliform.field.NAME`` holds the values as JSON, ``heliform.unit.NAME`` its SI unit and
``heliform.legend`` the coloured field with its range.

Inside a Rhino 8 Grasshopper Python component (CPython 3), ``heliform.rhino.grasshopper_mesh``
decodes the same mesh into a ``Rhino.Geometry.Mesh`` (docs/python.md has the component's code).
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Optional, Sequence, Tuple

import numpy as np

# The legend's colours from its low to its high end (a blue-white-red diverging ramp).
LEGEND_RAMP = np.array([[49, 54, 149], [116, 173, 209], [255, 255, 255], [244, 109, 67], [165, 0, 38]], float)


def legend_colours(values: np.ndarray, low: float, high: float) -> np.ndarray:
    """RGB (0-255) for each value on the legend range ``[low, high]``; values outside it take
    the end colours. A range of zero width maps everything to the middle colour."""
    values = np.asarray(values, float)
    if not (np.isfinite(low) and np.isfinite(high)) or high < low:
        raise ValueError(f"legend range ({low}, {high}): give finite low <= high")
    t = np.full(values.shape, 0.5) if high == low else np.clip((values - low) / (high - low), 0, 1)
    x = t * (len(LEGEND_RAMP) - 1)
    i = np.minimum(x.astype(int), len(LEGEND_RAMP) - 2)
    f = (x - i)[:, None]
    return np.rint(LEGEND_RAMP[i] * (1 - f) + LEGEND_RAMP[i + 1] * f).astype(int)


def _vertex_scalar(mesh, name: str) -> np.ndarray:
    """A field as one number per vertex: a vertex field (its magnitude when it has several
    components), or a face field averaged over the faces around each vertex."""
    if name in mesh.vertex_fields:
        v = np.asarray(mesh.vertex_fields[name], float)
        return np.linalg.norm(v, axis=1) if v.ndim == 2 else v
    if name in mesh.face_fields:
        f = np.asarray(mesh.face_fields[name], float)
        f = np.linalg.norm(f, axis=1) if f.ndim == 2 else f
        total = np.zeros(len(mesh.vertices))
        count = np.zeros(len(mesh.vertices))
        for face, value in zip(mesh.faces, f):
            total[np.asarray(face)] += value
            count[np.asarray(face)] += 1
        return np.divide(total, count, out=np.zeros_like(total), where=count > 0)
    names = sorted([*mesh.vertex_fields, *mesh.face_fields])
    raise KeyError(f"the mesh has no field `{name}`; its fields are {', '.join(names) or 'none'}")


def to_rhino(mesh, colour_by: Optional[str] = None, legend: Optional[Tuple[float, float]] = None):
    """A ``rhino3dm.Mesh`` with the mesh's vertices and faces (triangles and quads), every field
    as user strings, and, with ``colour_by``, vertex colours from that field on ``legend``
    (default: the field's own range)."""
    import rhino3dm

    out = rhino3dm.Mesh()
    for x, y, z in np.asarray(mesh.vertices, float):
        out.Vertices.Add(float(x), float(y), float(z))
    for face in mesh.faces:
        f = [int(i) for i in face]
        if len(f) == 3:
            out.Faces.AddFace(f[0], f[1], f[2])
        elif len(f) == 4:
            out.Faces.AddFace(f[0], f[1], f[2], f[3])
        else:
            raise ValueError(f"a face with {len(f)} corners: Rhino meshes take triangles and quads")
    for kind, fields in (("vertex", mesh.vertex_fields), ("face", mesh.face_fields)):
        for name, values in fields.items():
            out.SetUserString(f"heliform.field.{name}", json.dumps(np.asarray(values).tolist()))
            out.SetUserString(f"heliform.kind.{name}", kind)
            out.SetUserString(f"heliform.unit.{name}", mesh.units.get(name, ""))
    if colour_by is not None:
        scalar = _vertex_scalar(mesh, colour_by)
        low, high = legend if legend is not None else (float(scalar.min()), float(scalar.max()))
        for r, g, b in legend_colours(scalar, low, high):
            out.VertexColors.Add(int(r), int(g), int(b))
        out.SetUserString(
            "heliform.legend",
            json.dumps({"field": colour_by, "low": low, "high": high, "unit": mesh.units.get(colour_by, "")}),
        )
    return out


def write_3dm(path, meshes: Sequence, colour_by: Optional[str] = None, legend=None, names=None) -> str:
    """Writes meshes (a :class:`heliform.Mesh` or a list of them) to a .3dm file, atomically
    (a temporary file in the same folder, then renamed) and never through a symbolic link."""
    import rhino3dm

    if not isinstance(meshes, (list, tuple)):
        meshes = [meshes]
    path = os.fspath(path)
    if os.path.islink(path):
        raise ValueError(f"{path} is a symbolic link: write to the file itself")
    model = rhino3dm.File3dm()
    for k, m in enumerate(meshes):
        attributes = rhino3dm.ObjectAttributes()
        attributes.Name = names[k] if names else f"heliform mesh {k}"
        model.Objects.AddMesh(to_rhino(m, colour_by, legend), attributes)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(suffix=".3dm", dir=folder)
    os.close(fd)
    try:
        if not model.Write(tmp, 8):
            raise OSError(f"{path}: rhino3dm could not write the file")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def grasshopper_mesh(mesh, colour_by: Optional[str] = None, legend=None):
    """The mesh as a ``Rhino.Geometry.Mesh`` inside Rhino 8, for a Grasshopper component's
    output: the rhino3dm mesh is encoded (OpenNURBS JSON) and decoded by RhinoCommon, so fields
    and colours arrive as :func:`to_rhino` made them. Outside Rhino it returns the encoded dict."""
    encoded = to_rhino(mesh, colour_by, legend).Encode()
    try:
        import Rhino  # only inside Rhino
    except ImportError:
        return encoded
    return Rhino.Runtime.CommonObject.FromJSON(encoded)


def read_fields(rhino_mesh) -> dict:
    """The fields a mesh written by :func:`to_rhino` carries, name to NumPy array."""
    strings = dict(rhino_mesh.GetUserStrings())
    prefix = "heliform.field."
    return {k[len(prefix):]: np.asarray(json.loads(v)) for k, v in strings.items() if k.startswith(prefix)}
