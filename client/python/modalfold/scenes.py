"""Scenes for CreateSession from what a script has at hand: a scene file (proto3 JSON, as in
examples/scenes/), a dict of the same JSON, a Scene message, or vertex and face arrays.

A mesh given by path is read here and sent inline, as the C++ client does: a remote server
does not read this machine's files. Relative mesh paths resolve against the scene file's
folder (against the working directory for a dict)."""

import json
import os

import grpc
import numpy as np
from google.protobuf import json_format

from modalfold.errors import ModalfoldError
from modalfold.v1 import scene_pb2

# core's IsotropicMaterial defaults (the paper's values), which the CLI also fills in for a
# bare mesh: Young's modulus [Pa], Poisson ratio, thickness [m], density [kg/m^3].
DEFAULT_MATERIAL = {"youngsModulus": 4e6, "poissonRatio": 0.2, "thickness": 0.001,
                    "density": 500.0}


def scene_message(scene=None, vertices=None, faces=None):
    """A modalfold.v1.Scene from a file path, dict or Scene (optional when arrays are given),
    with `vertices` (n, 3) and `faces` (m, 3) arrays replacing its mesh when given."""
    if scene is None and vertices is None:
        raise ModalfoldError.invalid("scene", "must be given (a file, a dict, a Scene or arrays)")
    if isinstance(scene, scene_pb2.Scene):
        message, base_dir = _copy(scene), os.getcwd()
    elif isinstance(scene, dict):
        message, base_dir = _parse(scene, "scene dict"), os.getcwd()
    elif isinstance(scene, (str, os.PathLike)):
        message, base_dir = _read_file(os.fspath(scene))
    elif scene is None:
        message, base_dir = scene_pb2.Scene(), os.getcwd()
    else:
        raise ModalfoldError.invalid(
            "scene", f"expected a path, dict or Scene, got {type(scene).__name__}")

    if vertices is not None or faces is not None:
        _set_inline_mesh(message, vertices, faces)
    elif message.mesh.WhichOneof("source") == "path":
        path = message.mesh.path
        if not os.path.isabs(path):
            path = os.path.normpath(os.path.join(base_dir, path))
        vertices, faces = read_obj(path)
        _set_inline_mesh(message, vertices, faces)
    if not message.HasField("material"):
        json_format.ParseDict({"isotropic": DEFAULT_MATERIAL}, message.material)
    return message


def read_obj(path):
    """Vertices (n, 3) and triangles (m, 3) of an OBJ file; polygons are fanned from their
    first corner and "v/vt/vn" indices keep the vertex, as core's reader does."""
    if not path.lower().endswith(".obj"):
        raise ModalfoldError.invalid(
            "mesh.path", f"'{path}': the Python client reads OBJ meshes only; give PLY meshes as arrays")
    try:
        with open(path, encoding="utf-8") as stream:
            lines = stream.readlines()
    except OSError as error:
        raise ModalfoldError(grpc.StatusCode.NOT_FOUND, f"mesh.path: '{path}': {error.strerror}",
                             "mesh.path") from None
    vertices, faces = [], []
    for number, line in enumerate(lines, start=1):
        tokens = line.split()
        if not tokens:
            continue
        try:
            if tokens[0] == "v":
                vertices.append([float(t) for t in tokens[1:4]])
            elif tokens[0] == "f":
                corners = [_obj_index(t, len(vertices)) for t in tokens[1:]]
                if len(corners) < 3:
                    raise ValueError("a face needs at least 3 corners")
                faces.extend([corners[0], corners[k], corners[k + 1]] for k in range(1, len(corners) - 1))
        except ValueError as error:
            raise ModalfoldError.invalid("mesh.path", f"'{path}' line {number}: {error}") from None
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), np.array(faces, dtype=np.int32).reshape(-1, 3)


def _obj_index(token, vertex_count):
    index = int(token.split("/")[0])
    resolved = index - 1 if index > 0 else vertex_count + index
    if index == 0 or not 0 <= resolved < vertex_count:
        raise ValueError(f"face index {index} refers to no vertex ({vertex_count} so far)")
    return resolved


def _copy(scene):
    message = scene_pb2.Scene()
    message.CopyFrom(scene)
    return message


def _parse(document, what):
    try:
        return json_format.ParseDict(document, scene_pb2.Scene())
    except json_format.ParseError as error:
        raise ModalfoldError.invalid(None, f"{what}: {error}") from None


def _read_file(path):
    base_dir = os.path.dirname(os.path.abspath(path))
    name = os.path.splitext(os.path.basename(path))[0]
    if path.lower().endswith(".obj"):  # a bare mesh, as the CLI takes one
        message = scene_pb2.Scene(name=name)
        message.mesh.path = os.path.abspath(path)
        return message, base_dir
    try:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except OSError as error:
        raise ModalfoldError(grpc.StatusCode.NOT_FOUND, f"scene file '{path}': {error.strerror}") from None
    except ValueError as error:
        raise ModalfoldError.invalid(None, f"scene file '{path}': {error}") from None
    message = _parse(document, f"scene file '{path}'")
    if not message.name:
        message.name = name
    return message, base_dir


def _set_inline_mesh(message, vertices, faces):
    if vertices is None or faces is None:
        raise ModalfoldError.invalid("mesh.inline_mesh", "give both vertices and faces")
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ModalfoldError.invalid("mesh.inline_mesh.vertices",
                                     f"must be an (n, 3) array, got shape {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        raise ModalfoldError.invalid("mesh.inline_mesh.faces",
                                     f"must be an (m, 3) integer array, got shape {faces.shape} of {faces.dtype}")
    inline = message.mesh.inline_mesh  # replaces any other mesh source (a oneof)
    del inline.vertices[:]
    del inline.faces[:]
    inline.vertices.extend(vertices.ravel().tolist())
    inline.faces.extend(faces.astype(np.int64).ravel().tolist())
