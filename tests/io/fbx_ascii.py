"""Small ASCII FBX files written by hand (7.4 and 6.1), for testing the reader on exact transforms."""

from __future__ import annotations

KTIME = 46186158000  # FBX time units per second

HEADER_7 = """; FBX 7.4.0 project file
FBXHeaderExtension:  {{
\tFBXHeaderVersion: 1003
\tFBXVersion: 7400
}}
GlobalSettings:  {{
\tVersion: 1000
\tProperties70:  {{
\t\tP: "UpAxis", "int", "Integer", "",1
\t\tP: "UpAxisSign", "int", "Integer", "",1
\t\tP: "FrontAxis", "int", "Integer", "",2
\t\tP: "FrontAxisSign", "int", "Integer", "",1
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


def fbx74(nodes: list[dict], unit_cm: float = 100.0, rotation_curve: dict | None = None) -> str:
    """nodes: {"id", "name", "parent" (id or 0), "props" {FBX property: value}, "mesh" bool}; a mesh
    node gets a triangle. rotation_curve: {"node": id, "axis": "Y", "times": [...], "degrees": [...]},
    linear keys on one Euler channel."""
    objects, conns = [], []
    for n in nodes:
        kind = "Mesh" if n.get("mesh") else "Null"
        objects.append(f'\tModel: {n["id"]}, "Model::{n["name"]}", "{kind}" {{\n\t\tVersion: 232\n'
                       f'\t\tProperties70:  {{\n{_props(n.get("props", {}))}\n\t\t}}\n\t}}')
        conns.append(f'\tC: "OO",{n["id"]},{n.get("parent", 0)}')
        if n.get("mesh"):
            gid = n["id"] + 1000
            objects.append(f'\tGeometry: {gid}, "Geometry::{n["name"]}", "Mesh" {{\n'
                           '\t\tVertices: *9 {\n\t\t\ta: 0,0,0,1,0,0,0,1,0\n\t\t}\n'
                           '\t\tPolygonVertexIndex: *3 {\n\t\t\ta: 0,1,-3\n\t\t}\n\t\tGeometryVersion: 124\n\t}')
            conns.append(f'\tC: "OO",{gid},{n["id"]}')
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
    return (HEADER_7.format(unit=unit_cm) + "Objects:  {\n" + "\n".join(objects) + "\n}\n"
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
