"""A mesh with its fields as a ``compas.datastructures.Mesh`` (COMPAS 2): vertex fields as
vertex attributes, face fields as face attributes (a field with several components as a list
per vertex or face)."""

from __future__ import annotations

import numpy as np


def to_compas(mesh):
    """The :class:`heliform.Mesh` as a COMPAS mesh with its fields as attributes."""
    from compas.datastructures import Mesh as CompasMesh

    vertices = np.asarray(mesh.vertices, float).tolist()
    faces = [[int(i) for i in f] for f in mesh.faces]
    out = CompasMesh.from_vertices_and_faces(vertices, faces)
    for name, values in mesh.vertex_fields.items():
        for key, v in zip(out.vertices(), np.asarray(values).tolist()):
            out.vertex_attribute(key, name, v)
    for name, values in mesh.face_fields.items():
        for key, v in zip(out.faces(), np.asarray(values).tolist()):
            out.face_attribute(key, name, v)
    out.attributes["units"] = dict(mesh.units)
    return out
