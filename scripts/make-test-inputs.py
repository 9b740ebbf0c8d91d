#!/usr/bin/env python3
"""Writes the small files of tests/bad-input/ and tests/odd-input/.

The files are committed; this script documents how the binary ones were made and
regenerates them (run from the repository root). The expected outcomes live in
tests/bad-input/expected.toml and tests/odd-input/expected.toml, written by hand.
"""
import os
import struct

BAD = "tests/bad-input"
ODD = "tests/odd-input"


def put(d, name, data):
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


TRI_V = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

# ---------------------------------------------------------------- OBJ / MTL
put(BAD, "obj-index-zero.obj", TRI_V + "f 0 1 2\n")
put(BAD, "obj-index-out-of-range.obj", TRI_V + "f 1 2 9\n")
put(BAD, "obj-negative-index-out-of-range.obj", TRI_V + "f -1 -2 -7\n")
put(BAD, "obj-huge-index.obj", TRI_V + "f 1 2 99999999999999999999\n")
put(BAD, "obj-text-for-number.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n")
put(BAD, "obj-missing-coordinate.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n")
put(BAD, "obj-normal-out-of-range.obj", TRI_V + "vn 0 0 1\nf 1//1 2//1 3//4\n")
put(BAD, "obj-texcoord-out-of-range.obj", TRI_V + "vt 0 0\nf 1/1 2/1 3/3\n")
put(BAD, "obj-face-bad-index-text.obj", TRI_V + "f 1 2 three\n")
put(BAD, "obj-mtl-bad-color.obj", "mtllib obj-mtl-bad-color.mtl\nusemtl red\n" + TRI_V + "f 1 2 3\n")
put(BAD, "obj-mtl-bad-color.mtl", "newmtl red\nKa 0.1 0.1 0.1\nKd 0.8 red 0.1\n")
put(BAD, "obj-mtl-bad-shininess.obj", "mtllib obj-mtl-bad-shininess.mtl\nusemtl m\n" + TRI_V + "f 1 2 3\n")
put(BAD, "obj-mtl-bad-shininess.mtl", "newmtl m\nKd 0.5 0.5 0.5\nNs shiny\n")
put(BAD, "empty.obj", b"")

# ---------------------------------------------------------------- PLY
def ply_header(fmt, elements):
    h = "ply\nformat %s 1.0\n" % fmt
    for name, count, props in elements:
        h += "element %s %d\n" % (name, count)
        for p in props:
            h += "property %s\n" % p
    return h + "end_header\n"


XYZ = ["float x", "float y", "float z"]
FACE = ["list uchar int vertex_indices"]
put(BAD, "ply-ascii-vertex-count-lies.ply",
    ply_header("ascii", [("vertex", 8, XYZ), ("face", 1, FACE)]) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put(BAD, "ply-ascii-face-count-lies.ply",
    ply_header("ascii", [("vertex", 3, XYZ), ("face", 5, FACE)]) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put(BAD, "ply-ascii-index-out-of-range.ply",
    ply_header("ascii", [("vertex", 3, XYZ), ("face", 1, FACE)]) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
put(BAD, "ply-ascii-text-for-number.ply",
    ply_header("ascii", [("vertex", 3, XYZ), ("face", 1, FACE)]) + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n")
put(BAD, "ply-ascii-negative-list-length.ply",
    ply_header("ascii", [("vertex", 3, XYZ), ("face", 1, ["list int int vertex_indices"])]) + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n")
put(BAD, "ply-no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
put(BAD, "ply-bad-format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n")
put(BAD, "ply-bad-magic.ply", "plx\nformat ascii 1.0\nend_header\n")
put(BAD, "ply-unknown-property-type.ply",
    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n0\n")
tri = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
put(BAD, "ply-binary-truncated.ply",
    ply_header("binary_little_endian", [("vertex", 3, XYZ), ("face", 1, FACE)]).encode() + tri[:20])
put(BAD, "ply-binary-vertex-count-absurd.ply",
    ply_header("binary_little_endian", [("vertex", 4000000000, XYZ), ("face", 1, FACE)]).encode() + tri)
put(BAD, "ply-binary-face-count-absurd.ply",
    ply_header("binary_big_endian", [("vertex", 3, XYZ), ("face", 2000000000, FACE)]).encode()
    + struct.pack(">9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack(">Biii", 3, 0, 1, 2))
put(BAD, "ply-binary-list-length-absurd.ply",
    ply_header("binary_little_endian", [("vertex", 3, XYZ), ("face", 1, ["list uint int vertex_indices"])]).encode()
    + tri + struct.pack("<I", 0xFFFFFFFF) + struct.pack("<3i", 0, 1, 2))
put(BAD, "ply-tristrips-absurd-length.ply",
    ply_header("binary_little_endian", [("vertex", 3, XYZ), ("tristrips", 1, ["list int int vertex_indices"])]).encode()
    + tri + struct.pack("<i", 0x7FFFFFFF) + struct.pack("<3i", 0, 1, 2))
put(BAD, "ply-ascii-tristrips-absurd-length.ply",
    ply_header("ascii", [("vertex", 3, XYZ), ("tristrips", 1, ["list int int vertex_indices"])])
    + "0 0 0\n1 0 0\n0 1 0\n2147483647 0 1 2\n")
put(BAD, "empty.ply", b"")

# ---------------------------------------------------------------- STL
def stl_binary(tris, count=None):
    out = b"binary stl from make-test-inputs".ljust(80, b" ")
    out += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<12fH", 0, 0, 1, *t, 0)
    return out


T1 = (0, 0, 0, 1, 0, 0, 0, 1, 0)
T2 = (1, 0, 0, 1, 1, 0, 0, 1, 0)
put(BAD, "stl-binary-count-lies.stl", stl_binary([T1, T2], count=1000))
put(BAD, "stl-binary-count-absurd.stl", stl_binary([T1], count=0xFFFFFFFF))
put(BAD, "stl-binary-truncated-header.stl", b"\x00\x01\x02binary header cut short".ljust(60, b"\x00"))
put(ODD, "stl-binary-trailing-bytes.stl", stl_binary([T1, T2], count=1))
ASCII_FACET = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
put(BAD, "stl-ascii-text-for-number.stl",
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 one 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
put(BAD, "stl-ascii-truncated.stl", "solid t\n" + ASCII_FACET + "facet normal 0 0 1\nouter loop\nvertex 0 0 0\n")
put(ODD, "stl-ascii-four-vertices.stl",
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid t\n")
put(BAD, "empty.stl", b"")

# ---------------------------------------------------------------- glTF / GLB
import base64
import json

POS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
IDX = struct.pack("<3H", 0, 1, 2) + b"\0\0"


def gltf_doc(buffer_uri, buffer_len, pos_count=3, idx_count=3, view_len=None, max_index=2, extra_idx_offset=0):
    return {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"uri": buffer_uri, "byteLength": buffer_len} if buffer_uri else {"byteLength": buffer_len}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36 if view_len is None else view_len},
            {"buffer": 0, "byteOffset": 36, "byteLength": 8},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": pos_count, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "byteOffset": extra_idx_offset, "componentType": 5123, "count": idx_count, "type": "SCALAR"},
        ],
    }


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


BUF = POS + IDX
put(BAD, "gltf-accessor-beyond-buffer.gltf", json.dumps(gltf_doc(data_uri(BUF), len(BUF), pos_count=100), indent=1))
put(BAD, "gltf-accessor-count-absurd.gltf", json.dumps(gltf_doc(data_uri(BUF), len(BUF), pos_count=4000000000), indent=1))
put(BAD, "gltf-bufferview-beyond-buffer.gltf", json.dumps(gltf_doc(data_uri(BUF), len(BUF), view_len=4000), indent=1))
put(BAD, "gltf-index-out-of-range.gltf",
    json.dumps(gltf_doc(data_uri(POS + struct.pack("<3H", 0, 1, 9) + b"\0\0"), len(BUF)), indent=1))
put(BAD, "gltf-missing-bin.gltf", json.dumps(gltf_doc("gltf-missing-bin.bin", len(BUF)), indent=1))
put(BAD, "gltf-bad-base64.gltf", json.dumps(gltf_doc("data:application/octet-stream;base64,@@@not*base64", len(BUF)), indent=1))
put(BAD, "gltf-bad-json.gltf", '{"asset": {"version": "2.0"}, "meshes": [ {"primitives": [}\n')
put(BAD, "gltf-not-an-object.gltf", '[1, 2, 3]\n')
put(ODD, "gltf-buffer-length-lies.gltf", json.dumps(gltf_doc(data_uri(BUF), 4000), indent=1))


def glb(doc, binary, json_len=None, total=None):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    b = binary + b"\0" * (-len(binary) % 4)
    body = struct.pack("<I4s", len(j) if json_len is None else json_len, b"JSON") + j
    body += struct.pack("<I4s", len(b), b"BIN\0") + b
    length = 12 + len(body) if total is None else total
    return struct.pack("<4sII", b"glTF", 2, length) + body


good_glb = glb(gltf_doc(None, len(BUF)), BUF)
put(BAD, "glb-truncated.glb", good_glb[: len(good_glb) - 20])
put(BAD, "glb-bad-magic.glb", b"glTX" + good_glb[4:])
put(BAD, "glb-json-chunk-length-lies.glb", glb(gltf_doc(None, len(BUF)), BUF, json_len=0x7FFFFFF0))
put(BAD, "glb-accessor-beyond-buffer.glb", glb(gltf_doc(None, len(BUF), pos_count=50), BUF))
put(BAD, "empty.glb", b"")
draco = gltf_doc(data_uri(BUF), len(BUF))
draco["extensionsUsed"] = ["KHR_draco_mesh_compression"]
draco["extensionsRequired"] = ["KHR_draco_mesh_compression"]
put(BAD, "gltf-draco-required.gltf", json.dumps(draco, indent=1))
put(BAD, "gltf-version-1.gltf", json.dumps(
    {"asset": {"version": "1.0"}, "meshes": {"box": {"primitives": []}}, "scene": "default"}, indent=1))

# ---------------------------------------------------------------- scene TOML
LIGHT = "[[lights]]\ndirection = [0, 0, 1]\n"
OBJ = '[[objects]]\ngenerate = { uv_sphere = { slices = 8, stacks = 4 } }\n'
put(BAD, "scene-syntax-error.toml", "[image\nsize = [64, 64]\n")
put(BAD, "scene-unknown-key.toml", "[image]\nsize = [64, 64]\ncolour = [1, 0, 0]\n" + OBJ)
put(BAD, "scene-wrong-type.toml", '[image]\nsize = ["64", 64]\n' + OBJ)
put(BAD, "scene-spot-cutoff-120.toml",
    '[[lights]]\ntype = "spot"\nposition = [0, 2, 0]\nspot_direction = [0, -1, 0]\nspot_cutoff = 120\n' + OBJ)
put(BAD, "scene-shininess-200.toml", LIGHT + OBJ + "material = { diffuse = [1, 0, 0], shininess = 200 }\n")
put(BAD, "scene-negative-attenuation.toml",
    '[[lights]]\ntype = "point"\nposition = [0, 2, 2]\nattenuation = [1, -0.5, 0]\n' + OBJ)
put(BAD, "scene-size-zero.toml", "[image]\nsize = [0, 64]\n" + OBJ)
put(BAD, "scene-size-too-large.toml", "[image]\nsize = [20000, 20000]\n" + OBJ)
put(BAD, "scene-unknown-material.toml", LIGHT + OBJ + 'material = "red_plastik"\n')
put(BAD, "scene-missing-mesh-file.toml", LIGHT + '[[objects]]\nmesh = "no-such-mesh.obj"\n')
put(BAD, "scene-bad-mesh-file.toml", LIGHT + '[[objects]]\nmesh = "stl-binary-count-lies.stl"\n')
put(BAD, "scene-generate-too-large.toml",
    LIGHT + '[[objects]]\ngenerate = { uv_sphere = { slices = 4000000000, stacks = 4000000000 } }\n')
put(BAD, "scene-nan.toml", "[[lights]]\ndirection = [0, nan, 1]\n" + OBJ)
put(BAD, "scene-duplicate-key.toml", "[image]\nsize = [64, 64]\nsize = [32, 32]\n" + OBJ)
put(BAD, "scene-mesh-and-generate.toml", LIGHT + '[[objects]]\nmesh = "x.obj"\ngenerate = { cube = { divisions = 1 } }\n')

# ---------------------------------------------------------------- case JSON
CASE = {
    "name": "bad", "size": [16, 16], "clear_color": [0, 0, 0, 0],
    "mesh": {"generate": {"uv_sphere": {"slices": 8, "stacks": 4}}},
    "projection": {"perspective": {"fovy_deg": 40, "near": 0.5, "far": 20}},
    "view": {"eye": [0, 0, 4], "center": [0, 0, 0], "up": [0, 1, 0]},
    "model": [], "shading": "gouraud", "normalize": True, "cull": "none",
    "light_model": {"ambient": [0.2, 0.2, 0.2, 1], "local_viewer": False, "two_side": False, "separate_specular": False},
    "material": {"ambient": [0.2, 0.2, 0.2, 1], "diffuse": [0.8, 0.1, 0.1, 1], "specular": [1, 1, 1, 1],
                 "emission": [0, 0, 0, 1], "shininess": 32},
    "lights": [{"position": [1, 1, 1, 0], "ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1], "specular": [1, 1, 1, 1],
                "spot_direction": [0, 0, -1], "spot_exponent": 0, "spot_cutoff": 180, "attenuation": [1, 0, 0]}],
}


def case(**changes):
    c = json.loads(json.dumps(CASE))
    for k, v in changes.items():
        if v is None:
            del c[k]
        else:
            c[k] = v
    return json.dumps(c, indent=1)


put(BAD, "case-syntax-error.json", case()[:-10] + ",,}\n")
put(BAD, "case-missing-field.json", case(view=None))
put(BAD, "case-unknown-field.json", case(colour=[1, 0, 0]))
put(BAD, "case-shininess-out-of-range.json", case(material=dict(CASE["material"], shininess=200)))
put(BAD, "case-spot-cutoff-120.json", case(lights=[dict(CASE["lights"][0], spot_cutoff=120)]))
put(BAD, "case-size-zero.json", case(size=[0, 16]))
put(BAD, "case-mesh-absolute.json", case(mesh="/etc/passwd"))
put(BAD, "case-missing-mesh.json", case(mesh="meshes/no-such-mesh.obj"))
put(BAD, "case-bad-mesh.json", case(mesh="bad-input/obj-index-zero.obj"))
put(BAD, "case-too-many-lights.json", case(lights=CASE["lights"] * 9))
put(BAD, "case-wrong-type.json", case(size="16x16"))
put(BAD, "empty.json", b"")

# ---------------------------------------------------------------- other
put(BAD, "unknown-extension.xyz", "v 0 0 0\n")
put(os.path.join(BAD, "a-directory.obj"), ".keep", b"")

# ================================================================ odd but legal
put(ODD, "nan-coordinates.obj",
    TRI_V + "v 1 1 0\nv nan 0 0\nv 2 inf 0\nf 1 2 3\nf 2 4 3\nf 1 5 2\nf 2 6 4\n")
put(ODD, "infinite-normals.obj",
    TRI_V + "v 1 1 0\nvn 0 0 1\nvn inf 0 1\nf 1//1 2//1 3//1\nf 2//2 4//1 3//1\n")
put(ODD, "zero-length-normals.obj", TRI_V + "v 1 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\nf 2//1 4//1 3//1\n")
put(ODD, "zero-area.stl",
    "solid z\n" + ASCII_FACET
    + "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 0 0 0\nendloop\nendfacet\n"
    + "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 2 2 0\nendloop\nendfacet\nendsolid z\n")
put(ODD, "huge-coordinates.ply",
    ply_header("ascii", [("vertex", 4, XYZ), ("face", 2, FACE)])
    + "-1e30 -1e30 0\n1e30 -1e30 0\n1e30 1e30 0\n-1e30 1e30 1e30\n3 0 1 2\n3 0 2 3\n")
put(ODD, "no-faces.obj", TRI_V + "vn 0 0 1\n")
put(ODD, "points-and-lines.obj", TRI_V + "l 1 2 3\np 1\n")
put(ODD, "binary-zero-triangles.stl", stl_binary([]))
put(ODD, "gltf-no-nodes.gltf", json.dumps({"asset": {"version": "2.0"}}, indent=1))
put(ODD, "obj-utf16.obj", "\ufeff# saved as Unicode\r\n".encode("utf-16-le")
    + (TRI_V + "f 1 2 3\n").replace("\n", "\r\n").encode("utf-16-le"))
put(ODD, "ply-upper-case-crlf.ply", ("PLY\nFORMAT ASCII 1.0\nELEMENT VERTEX 3\nPROPERTY FLOAT X\n"
    "PROPERTY FLOAT Y\nPROPERTY FLOAT Z\nELEMENT FACE 1\nPROPERTY LIST UCHAR INT VERTEX_INDICES\n"
    "END_HEADER\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").replace("\n", "\r\n"))
put(ODD, "all-degenerate.obj", TRI_V + "v 2 0 0\nf 1 2 4\nf 1 1 3\n")
put(ODD, "near-plane.json", case(
    name="near_plane", size=[48, 32],
    projection={"perspective": {"fovy_deg": 60, "near": 1.5, "far": 20}},
    view={"eye": [0, 0, 2], "center": [0, 0, 0], "up": [0, 1, 0]},
    model=[{"translate": [0.3, 0, 0.8]}]))
put(ODD, "behind-the-eye.toml",
    "[image]\nsize = [40, 30]\n\n[camera]\neye = [0, 0, 0]\ncenter = [0, 0, -1]\nnear = 0.5\nfar = 50\n\n" + LIGHT
    + "\n# in front of, around and behind the eye\n"
    + OBJ + "transform = [{ translate = [0, 0, -4] }]\n"
    + OBJ + "transform = [{ scale = 3 }]\n"
    + OBJ + "transform = [{ translate = [0, 0, 5] }]\n")
