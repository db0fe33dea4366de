"""Write a model's skeleton, first skin and first two clips as JSON for three_bench.mjs.

    python tools/peer_bench/export_rig.py MODEL.glb rig.json

The JavaScript side then builds the same rig with three.js's own classes
(Bone, Skeleton, KeyframeTracks, AnimationMixer), so both engines animate the
same data without a browser-only loader.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from viewer.io import load  # noqa: E402
from viewer.playback.engine import Engine  # noqa: E402


def main(src, dst):
    m = load(src)
    sk = m.skeleton
    clips = m.clips[:2] if len(m.clips) > 1 else m.clips[:1] * 2
    out = {
        "names": list(sk.names), "parents": sk.parents.tolist(),
        "t": sk.rest_translation.tolist(), "r": sk.rest_rotation.tolist(), "s": sk.rest_scale.tolist(),
        "skin_joints": m.skins[0].joints.tolist(),
        "inverse_bind": [x.T.reshape(-1).tolist() for x in m.skins[0].inverse_bind],  # column-major
        "unit": Engine(m).unit, "same_clip": len(m.clips) == 1,
        "clips": [],
    }
    for c in clips:
        tracks = []
        for tr in c.tracks:
            for k, target in enumerate(tr.targets):
                a, b = tr.offsets[k], tr.offsets[k + 1]
                tracks.append({"joint": int(target), "path": tr.path, "times": tr.times[a:b].tolist(),
                               "values": tr.values[a:b].reshape(-1).tolist(), "interp": tr.interpolation})
        out["clips"].append({"name": c.name, "duration": c.duration, "tracks": tracks})
    Path(dst).write_text(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
