"""Meshes with their fields to Rhino's .3dm through rhino3dm and back; to COMPAS when installed."""

import json

import numpy as np
import pytest

import heliform
from conftest import EXAMPLES

rhino3dm = pytest.importorskip("rhino3dm")
import heliform.rhino as hr


@pytest.fixture(scope="module")
def mesh():
    """The Heimberg site mesh (Topology: 24 x 36 quads)."""
    g = heliform.Graph(EXAMPLES / "heimberg_site.json")
    return g.get("mesh.mesh")


def field_mesh(mesh):
    """A copy of the mesh's arrays with two fields whose values are known: a vertex field (the
    height of a paraboloid over the footprint) and a face field (the face index)."""

    class M:
        vertices = mesh.vertices
        faces = mesh.faces
        vertex_fields = {"height_m": 0.01 * (mesh.vertices[:, 0] ** 2 + mesh.vertices[:, 1] ** 2)}
        face_fields = {"index": np.arange(len(mesh.faces), dtype=float)}
        units = {"height_m": "m", "index": ""}

    return M()


def test_the_3dm_round_trip(mesh, tmp_path):
    m = field_mesh(mesh)
    path = tmp_path / "shell.3dm"
    hr.write_3dm(path, m, colour_by="height_m", legend=(0.0, 20.0))
    model = rhino3dm.File3dm.Read(str(path))
    (obj,) = list(model.Objects)
    back = obj.Geometry
    assert isinstance(back, rhino3dm.Mesh)
    assert len(back.Vertices) == len(m.vertices)
    assert back.Faces.Count == len(m.faces)
    assert back.Faces.QuadCount == len(m.faces)
    p = back.Vertices[7]
    assert (p.X, p.Y, p.Z) == pytest.approx(tuple(m.vertices[7]), abs=1e-6)
    assert tuple(back.Faces[5])[:4] == tuple(int(i) for i in m.faces[5])
    assert back.VertexColors.Count == len(m.vertices)
    fields = hr.read_fields(back)
    assert np.allclose(fields["height_m"], m.vertex_fields["height_m"])
    assert np.array_equal(fields["index"], m.face_fields["index"])
    legend = json.loads(back.GetUserString("heliform.legend"))
    assert legend == {"field": "height_m", "low": 0.0, "high": 20.0, "unit": "m"}
    assert back.GetUserString("heliform.unit.height_m") == "m"


def test_legend_colours_span_the_ramp():
    colours = hr.legend_colours(np.array([-1.0, 0.0, 5.0, 10.0, 11.0]), 0.0, 10.0)
    # Below and at the low end: the first ramp colour; the middle: white; at and above the high
    # end: the last.
    assert colours[0].tolist() == colours[1].tolist() == hr.LEGEND_RAMP[0].tolist()
    assert colours[2].tolist() == [255, 255, 255]
    assert colours[3].tolist() == colours[4].tolist() == hr.LEGEND_RAMP[-1].tolist()
    with pytest.raises(ValueError):
        hr.legend_colours(np.array([1.0]), 1.0, 0.0)


def test_an_engine_mesh_writes_as_it_is(mesh, tmp_path):
    path = hr.write_3dm(tmp_path / "site.3dm", mesh)
    (obj,) = list(rhino3dm.File3dm.Read(path).Objects)
    assert len(obj.Geometry.Vertices) == len(mesh.vertices)
    assert obj.Geometry.VertexColors.Count == 0


def test_no_write_through_a_link(mesh, tmp_path):
    target = tmp_path / "real.3dm"
    target.write_text("keep")
    link = tmp_path / "link.3dm"
    link.symlink_to(target)
    with pytest.raises(ValueError, match="link"):
        hr.write_3dm(link, field_mesh(mesh))
    assert target.read_text() == "keep"


def test_compas_mesh(mesh):
    pytest.importorskip("compas")
    import heliform.compas as hc

    m = field_mesh(mesh)
    c = hc.to_compas(m)
    assert c.number_of_vertices() == len(m.vertices)
    assert c.number_of_faces() == len(m.faces)
    assert c.vertex_attribute(3, "height_m") == pytest.approx(m.vertex_fields["height_m"][3])


def test_the_grasshopper_code_outside_rhino(mesh):
    """The component's code path without Rhino: the encoding RhinoCommon would decode decodes
    in rhino3dm to the same mesh and fields."""
    m = field_mesh(mesh)
    encoded = hr.grasshopper_mesh(m, colour_by="index")
    back = rhino3dm.CommonObject.Decode(encoded)
    assert len(back.Vertices) == len(m.vertices)
    assert back.VertexColors.Count == len(m.vertices)
    assert np.array_equal(hr.read_fields(back)["index"], m.face_fields["index"])
