"""tiny.x posed by this reader against assimp, an independent .x implementation.

assimp (Debian's assimp-utils; `make test` installs it) exports its scene of
tiny.x as JSON: its node hierarchy, bone offset matrices and SRT keys (it
decomposes the matrix keys itself). This test poses that data with its own
few lines of textbook interpolation and skinning, and compares the skinned
vertices with `viewer pose` at several times. Skipped where assimp is absent.
"""

import json
import shutil
import subprocess

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer.cli.pose import pose_arrays
from viewer.io import load

pytestmark = [pytest.mark.oracle,
              pytest.mark.skipif(shutil.which("assimp") is None, reason="assimp (assimp-utils) is not installed")]


def assimp_scene(tmp_path, model):
    for f in model.parent.iterdir():
        (tmp_path / f.name).symlink_to(f)
    out = tmp_path / "scene.json"
    subprocess.run(["assimp", "export", str(tmp_path / model.name), str(out), "-fassjson"], check=True,
                   capture_output=True, timeout=120)
    return json.loads(out.read_text())


class AssimpPose:
    def __init__(self, scene):
        self.nodes = {}

        def walk(n, parent):
            self.nodes[n["name"]] = (parent, np.array(n["transformation"], float).reshape(4, 4))
            for c in n.get("children", []):
                walk(c, n["name"])

        walk(scene["rootnode"], None)
        self.channels = {c["name"]: c for c in scene["animations"][0]["channels"]}
        self.mesh = scene["meshes"][0]
        self.vertices = np.array(self.mesh["vertices"], float).reshape(-1, 3)

    @staticmethod
    def interpolate(keys, tick, rotation=False):
        times = np.array([k[0] for k in keys], float)
        values = np.array([k[1] for k in keys], float)
        if tick <= times[0]:
            return values[0]
        if tick >= times[-1]:
            return values[-1]
        i = int(np.searchsorted(times, tick, "right") - 1)
        u = (tick - times[i]) / (times[i + 1] - times[i])
        a, b = values[i], values[i + 1]
        if not rotation:
            return a + (b - a) * u
        if np.dot(a, b) < 0:
            b = -b
        th = np.arccos(min(1.0, np.dot(a, b)))
        q = a + (b - a) * u if th < 1e-6 else (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)
        return q / np.linalg.norm(q)

    def local(self, name, tick):
        parent, rest = self.nodes[name]
        c = self.channels.get(name)
        if c is None:
            return rest
        w, x, y, z = self.interpolate(c["rotationkeys"], tick, True)
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        m = np.eye(4)
        m[:3, :3] = r @ np.diag(self.interpolate(c["scalingkeys"], tick))
        m[:3, 3] = self.interpolate(c["positionkeys"], tick)
        return m

    def world(self, name, tick):
        m = self.local(name, tick)
        parent = self.nodes[name][0]
        while parent is not None:
            m = self.local(parent, tick) @ m
            parent = self.nodes[parent][0]
        return m

    def skinned(self, tick):
        out = np.zeros_like(self.vertices)
        for bone in self.mesh["bones"]:
            m = self.world(bone["name"], tick) @ np.array(bone["offsetmatrix"], float).reshape(4, 4)
            for v, w in bone["weights"]:
                out[v] += w * (m[:3, :3] @ self.vertices[v] + m[:3, 3])
        return out


def test_tiny_x_agrees_with_assimp(tmp_path):
    path = shared_model("x/tiny.x")
    ref = AssimpPose(assimp_scene(tmp_path, path))
    model = load(path)
    bind = np.concatenate([p.positions for p in model.meshes[0].primitives]).astype(np.float64)
    # our split vertices <-> assimp's per-corner vertices, by bind position (both right-handed)
    match = np.concatenate([np.argmin(((chunk[:, None] - ref.vertices[None]) ** 2).sum(-1), axis=1)
                            for chunk in np.array_split(bind, 32)])
    assert np.linalg.norm(ref.vertices[match] - bind, axis=1).max() < 1e-3
    for t in (0.0, 0.37, 0.81):
        ours = pose_arrays(model, model.clips[0], t)["positions"]
        theirs = ref.skinned(t * 4800.0)  # assimp keeps ticks; D3DX's 4800 per second
        size = np.linalg.norm(theirs.max(0) - theirs.min(0))
        assert np.abs(ours - theirs[match]).max() <= 1e-4 * size
