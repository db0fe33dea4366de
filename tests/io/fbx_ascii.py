"""Small ASCII FBX files written by hand (7.4 and 6.1), for testing the reader on exact transforms."""

from __future__ import annotations

import base64

KTIME = 46186158000  # FBX time units per second

HEADER_7 = """; FBX 7.4.0 project file
FBXHeaderExtension:  {{
\tFBXHeaderVersion: 1003
\tFBXVersion: 7400
}}
GlobalSettings:  {{
\tVersion: 1000
\tProperties70:  {{
\t\tP: "UpAxis", "int", "Integer", "",{up}
\t\tP: "UpAxisSign", "int", "Integer", "",{up_sign}
\t\tP: "FrontAxis", "int", "Integer", "",{front}
\t\tP: "FrontAxisSign", "int", "Integer", "",{front_sign}
\t\tP: "CoordAxis", "int", "Integer", "",0
\t\tP: "CoordAxisSign", "int", "Integer", "",1
\t\tP: "UnitScaleFactor", "double", "Number", "",{unit}
\t\tP: "TimeMode", "enum", "", "",6
\t}}
}}
"""


def _props(p: dict) -> str:
    rows = []
    kinds = {"Lcl Translation": '"Lcl Translation", "", "A"', "Lcl Rotation": '"Lcl Rotation", "", "A"',
             "Lcl Scaling": '"Lcl Scaling", "", "A"', "RotationOrder": '"enum", "", ""',
             "InheritType": '"enum", "", ""', "RotationActive": '"bool", "", ""'}
    for name, value in p.items():
        kind = kinds.get(name, '"Vector3D", "Vector", ""')
        vals = ",".join(f"{v:.17g}" for v in (value if isinstance(value, (list, tuple)) else [value]))
        rows.append(f'\t\t\tP: "{name}", {kind},{vals}')
    return "\n".join(rows)


Y_UP = {"up": 1, "up_sign": 1, "front": 2, "front_sign": 1}
Z_UP = {"up": 2, "up_sign": 1, "front": 1, "front_sign": -1}  # Blender's / 3ds Max's axes


def fbx74(nodes: list[dict], unit_cm: float = 100.0, rotation_curve: dict | None = None, axes: dict = Y_UP,
          texture: str | None = None, embedded: bytes | None = None) -> str:
    """nodes: {"id", "name", "parent" (id or 0), "props" {FBX property: value}, "mesh" bool}; a mesh
    node gets a triangle. rotation_curve: {"node": id, "axis": "Y", "times": [...], "degrees": [...]},
    linear keys on one Euler channel. texture: a file name for the first mesh's material (with a
    uv per corner, v = x of the corner); embedded: that texture's bytes, inside the file."""
    objects, conns = [], []
    for n in nodes:
        kind = "Mesh" if n.get("mesh") else "Null"
        objects.append(f'\tModel: {n["id"]}, "Model::{n["name"]}", "{kind}" {{\n\t\tVersion: 232\n'
                       f'\t\tProperties70:  {{\n{_props(n.get("props", {}))}\n\t\t}}\n\t}}')
        conns.append(f'\tC: "OO",{n["id"]},{n.get("parent", 0)}')
        if n.get("mesh"):
            gid = n["id"] + 1000
            uv = ('\t\tLayerElementUV: 0 {\n\t\t\tVersion: 101\n\t\t\tName: "UVMap"\n'
                  '\t\t\tMappingInformationType: "ByPolygonVertex"\n\t\t\tReferenceInformationType: "IndexToDirect"\n'
                  '\t\t\tUV: *6 {\n\t\t\t\ta: 0,0.25,1,0.25,0,0.75\n\t\t\t}\n'
                  '\t\t\tUVIndex: *3 {\n\t\t\t\ta: 0,1,2\n\t\t\t}\n\t\t}\n'
                  '\t\tLayer: 0 {\n\t\t\tVersion: 100\n\t\t\tLayerElement:  {\n\t\t\t\tType: "LayerElementUV"\n'
                  '\t\t\t\tTypedIndex: 0\n\t\t\t}\n\t\t}\n') if texture else ""
            objects.append(f'\tGeometry: {gid}, "Geometry::{n["name"]}", "Mesh" {{\n'
                           '\t\tVertices: *9 {\n\t\t\ta: 0,0,0,1,0,0,0,1,0\n\t\t}\n'
                           '\t\tPolygonVertexIndex: *3 {\n\t\t\ta: 0,1,-3\n\t\t}\n\t\tGeometryVersion: 124\n'
                           + uv + '\t}')
            conns.append(f'\tC: "OO",{gid},{n["id"]}')
            if texture and not any("Material::" in o for o in objects):
                objects.append('\tMaterial: 700, "Material::Painted", "" {\n\t\tVersion: 102\n'
                               '\t\tShadingModel: "phong"\n\t\tProperties70:  {\n'
                               '\t\t\tP: "DiffuseColor", "Color", "", "A",1,0.5,0.25\n\t\t}\n\t}')
                objects.append(f'\tTexture: 701, "Texture::Paint", "" {{\n\t\tType: "TextureVideoClip"\n'
                               f'\t\tFileName: "C:\\\\elsewhere\\\\{texture}"\n\t\tRelativeFilename: "{texture}"\n\t}}')
                conns += [f'\tC: "OO",700,{n["id"]}', '\tC: "OP",701,700, "DiffuseColor"']
                if embedded is not None:
                    objects.append(f'\tVideo: 800, "Video::Paint", "Clip" {{\n\t\tType: "Clip"\n'
                                   f'\t\tRelativeFilename: "{texture}"\n'
                                   f'\t\tContent: , "{base64.b64encode(embedded).decode()}"\n\t}}')
                    conns.append('\tC: "OO",800,701')
    if rotation_curve:
        c = rotation_curve
        k = len(c["times"])
        times = ",".join(str(int(round(t * KTIME))) for t in c["times"])
        values = ",".join(f"{v:.9g}" for v in c["degrees"])
        objects += ['\tAnimationStack: 900, "AnimStack::Take", "" {\n\t}',
                    '\tAnimationLayer: 901, "AnimLayer::Base", "" {\n\t}',
                    '\tAnimationCurveNode: 902, "AnimCurveNode::R", "" {\n\t\tProperties70:  {\n'
                    '\t\t\tP: "d|X", "Number", "", "A",0\n\t\t\tP: "d|Y", "Number", "", "A",0\n'
                    '\t\t\tP: "d|Z", "Number", "", "A",0\n\t\t}\n\t}',
                    f'\tAnimationCurve: 903, "AnimCurve::", "" {{\n\t\tDefault: 0\n\t\tKeyVer: 4009\n'
                    f'\t\tKeyTime: *{k} {{\n\t\t\ta: {times}\n\t\t}}\n'
                    f'\t\tKeyValueFloat: *{k} {{\n\t\t\ta: {values}\n\t\t}}\n'
                    '\t\tKeyAttrFlags: *1 {\n\t\t\ta: 260\n\t\t}\n'
                    '\t\tKeyAttrDataFloat: *4 {\n\t\t\ta: 0,0,218434821,0\n\t\t}\n'
                    f'\t\tKeyAttrRefCount: *1 {{\n\t\t\ta: {k}\n\t\t}}\n\t}}']
        conns += ['\tC: "OO",901,900', '\tC: "OO",902,901', f'\tC: "OP",902,{c["node"]}, "Lcl Rotation"',
                  f'\tC: "OP",903,902, "d|{c["axis"]}"']
    return (HEADER_7.format(unit=unit_cm, **axes) + "Objects:  {\n" + "\n".join(objects) + "\n}\n"
            + "Connections:  {\n" + "\n".join(conns) + "\n}\n")


def fbx61_triangle(translation=(1.0, 2.0, 3.0)) -> str:
    t = ",".join(map(str, translation))
    return f"""; FBX 6.1.0 project file
FBXHeaderExtension:  {{
\tFBXHeaderVersion: 1003
\tFBXVersion: 6100
}}
Objects:  {{
\tModel: "Model::Tri", "Mesh" {{
\t\tVersion: 232
\t\tProperties60:  {{
\t\t\tProperty: "Lcl Translation", "Lcl Translation", "A",{t}
\t\t\tProperty: "Lcl Rotation", "Lcl Rotation", "A",0,0,0
\t\t\tProperty: "Lcl Scaling", "Lcl Scaling", "A",1,1,1
\t\t}}
\t\tVertices: 0,0,0,1,0,0,0,1,0
\t\tPolygonVertexIndex: 0,1,-3
\t}}
}}
Connections:  {{
\tConnect: "OO", "Model::Tri", "Model::Scene"
}}
"""


def fbx74_blend_shape(percent_times=(0.0, 1.0), percents=(0.0, 100.0), rest_percent: float = 0.0,
                      unit_cm: float = 100.0) -> str:
    """A triangle with one blend shape (its third corner lifted by 1 unit along Z) and, when given, a
    linear DeformPercent curve on the channel (no curve: an empty ``percent_times``); the channel's
    DeformPercent at rest ``rest_percent``."""
    k = len(percent_times)
    times = ",".join(str(int(round(t * KTIME))) for t in percent_times)
    values = ",".join(f"{v:.9g}" for v in percents)
    objects = [
        '\tModel: 10, "Model::Tri", "Mesh" {\n\t\tVersion: 232\n\t\tProperties70:  {\n\t\t}\n\t}',
        '\tGeometry: 1010, "Geometry::Tri", "Mesh" {\n\t\tVertices: *9 {\n\t\t\ta: 0,0,0,1,0,0,0,1,0\n\t\t}\n'
        '\t\tPolygonVertexIndex: *3 {\n\t\t\ta: 0,1,-3\n\t\t}\n\t\tGeometryVersion: 124\n\t}',
        '\tGeometry: 300, "Geometry::Lift", "Shape" {\n\t\tVersion: 100\n\t\tIndexes: *1 {\n\t\t\ta: 2\n\t\t}\n'
        '\t\tNormals: *3 {\n\t\t\ta: 0,0,0\n\t\t}\n\t\tVertices: *3 {\n\t\t\ta: 0,0,1\n\t\t}\n\t}',
        '\tDeformer: 400, "Deformer::Morph", "BlendShape" {\n\t\tVersion: 100\n\t}',
        f'\tDeformer: 401, "SubDeformer::Lift", "BlendShapeChannel" {{\n\t\tVersion: 100\n'
        f'\t\tDeformPercent: {rest_percent:.9g}\n\t\tFullWeights: *1 {{\n\t\t\ta: 100\n\t\t}}\n\t}}']
    conns = ['\tC: "OO",10,0', '\tC: "OO",1010,10', '\tC: "OO",400,1010', '\tC: "OO",401,400', '\tC: "OO",300,401']
    if k:
        objects += _deform_percent_curve(k, times, values)
        conns += ['\tC: "OO",901,900', '\tC: "OO",902,901', '\tC: "OP",902,401, "DeformPercent"',
                  '\tC: "OP",903,902, "d|DeformPercent"']
    return (HEADER_7.format(unit=unit_cm, **Y_UP) + "Objects:  {\n" + "\n".join(objects) + "\n}\n"
            + "Connections:  {\n" + "\n".join(conns) + "\n}\n")


def _deform_percent_curve(k: int, times: str, values: str) -> list[str]:
    return [
        '\tAnimationStack: 900, "AnimStack::Take", "" {\n\t}',
        '\tAnimationLayer: 901, "AnimLayer::Base", "" {\n\t}',
        '\tAnimationCurveNode: 902, "AnimCurveNode::DeformPercent", "" {\n\t\tProperties70:  {\n'
        '\t\t\tP: "d|DeformPercent", "Number", "", "A",0\n\t\t}\n\t}',
        f'\tAnimationCurve: 903, "AnimCurve::", "" {{\n\t\tDefault: 0\n\t\tKeyVer: 4009\n'
        f'\t\tKeyTime: *{k} {{\n\t\t\ta: {times}\n\t\t}}\n'
        f'\t\tKeyValueFloat: *{k} {{\n\t\t\ta: {values}\n\t\t}}\n'
        '\t\tKeyAttrFlags: *1 {\n\t\t\ta: 260\n\t\t}\n'
        '\t\tKeyAttrDataFloat: *4 {\n\t\t\ta: 0,0,218434821,0\n\t\t}\n'
        f'\t\tKeyAttrRefCount: *1 {{\n\t\t\ta: {k}\n\t\t}}\n\t}}']


def fbx74_rotating_chain(depth: int, step: float = 10.0) -> str:
    """A chain of ``depth`` nodes ``step`` cm apart (with rotation and scaling pivots), the last one
    a triangle, every node turning about X over 2 s: the reader bakes translation, rotation and
    scale keys for each (an FBX rig's shape, deep where its pivots are nodes of their own)."""
    nodes = [{"id": 100 + k, "name": f"n{k}", "parent": 100 + k - 1 if k else 0,
              "props": {"Lcl Translation": (0, step, 0), "RotationPivot": (0, step / 2, 0),
                        "ScalingPivot": (0, step / 2, 0)}, "mesh": k == depth - 1} for k in range(depth)]
    text = fbx74(nodes, rotation_curve={"node": 100, "axis": "X", "times": [0, 1, 2], "degrees": [0, 90, 180]})
    objects, conns = [], []
    for k in range(1, depth):  # one more curve per node, on the first's layer (901)
        node, curve = 5000 + 2 * k, 5001 + 2 * k
        objects += [f'\tAnimationCurveNode: {node}, "AnimCurveNode::R", "" {{\n\t\tProperties70:  {{\n'
                    '\t\t\tP: "d|X", "Number", "", "A",0\n\t\t\tP: "d|Y", "Number", "", "A",0\n'
                    '\t\t\tP: "d|Z", "Number", "", "A",0\n\t\t}\n\t}',
                    f'\tAnimationCurve: {curve}, "AnimCurve::", "" {{\n\t\tDefault: 0\n\t\tKeyVer: 4009\n'
                    f'\t\tKeyTime: *3 {{\n\t\t\ta: 0,{KTIME},{2 * KTIME}\n\t\t}}\n'
                    '\t\tKeyValueFloat: *3 {\n\t\t\ta: 0,20,40\n\t\t}\n'
                    '\t\tKeyAttrFlags: *1 {\n\t\t\ta: 260\n\t\t}\n'
                    '\t\tKeyAttrDataFloat: *4 {\n\t\t\ta: 0,0,218434821,0\n\t\t}\n'
                    '\t\tKeyAttrRefCount: *1 {\n\t\t\ta: 3\n\t\t}\n\t}']
        conns += [f'\tC: "OO",{node},901', f'\tC: "OP",{node},{100 + k}, "Lcl Rotation"',
                  f'\tC: "OP",{curve},{node}, "d|X"']
    head, sep, tail = text.partition("\n}\nConnections:  {\n")
    return head + "\n" + "\n".join(objects) + sep + tail.rstrip()[:-1] + "\n".join(conns) + "\n}\n"


def fbx74_skinned_triangle(influences: list[list[tuple[int, float]]], bones: int) -> str:
    """A triangle skinned to ``bones`` LimbNodes (children of the mesh's root, at the origin, identity
    bind); influences[v]: the (bone, weight) pairs of vertex v (0..2), one cluster per bone."""
    objects = ['\tModel: 10, "Model::Tri", "Mesh" {\n\t\tVersion: 232\n\t\tProperties70:  {\n\t\t}\n\t}',
               '\tGeometry: 1010, "Geometry::Tri", "Mesh" {\n\t\tVertices: *9 {\n\t\t\ta: 0,0,0,1,0,0,0,1,0\n\t\t}\n'
               '\t\tPolygonVertexIndex: *3 {\n\t\t\ta: 0,1,-3\n\t\t}\n\t\tGeometryVersion: 124\n\t}',
               '\tDeformer: 500, "Deformer::Skin", "Skin" {\n\t\tVersion: 101\n\t\tLink_DeformAcuracy: 50\n\t}']
    conns = ['\tC: "OO",10,0', '\tC: "OO",1010,10', '\tC: "OO",500,1010']
    identity = ",".join("1" if i % 5 == 0 else "0" for i in range(16))
    for b in range(bones):
        rows = [(v, w) for v, pairs in enumerate(influences) for bone, w in pairs if bone == b]
        objects.append(f'\tModel: {100 + b}, "Model::b{b}", "LimbNode" {{\n\t\tVersion: 232\n'
                       '\t\tProperties70:  {\n\t\t}\n\t}')
        objects.append(f'\tDeformer: {600 + b}, "SubDeformer::b{b}", "Cluster" {{\n\t\tVersion: 100\n'
                       f'\t\tIndexes: *{len(rows)} {{\n\t\t\ta: {",".join(str(v) for v, _ in rows)}\n\t\t}}\n'
                       f'\t\tWeights: *{len(rows)} {{\n\t\t\ta: {",".join(f"{w:.9g}" for _, w in rows)}\n\t\t}}\n'
                       f'\t\tTransform: *16 {{\n\t\t\ta: {identity}\n\t\t}}\n'
                       f'\t\tTransformLink: *16 {{\n\t\t\ta: {identity}\n\t\t}}\n\t}}')
        conns += [f'\tC: "OO",{100 + b},0', f'\tC: "OO",{600 + b},500', f'\tC: "OO",{100 + b},{600 + b}']
    return (HEADER_7.format(unit=100.0, **Y_UP) + "Objects:  {\n" + "\n".join(objects) + "\n}\n"
            + "Connections:  {\n" + "\n".join(conns) + "\n}\n")
