"""Print the automatic humanoid bone map from a motion file's skeleton to a character's, with confidences."""

from __future__ import annotations

import json

from ..errors import ModelError
from .common import add_load_arguments, load_model


def add_arguments(p):
    p.add_argument("source", help="the file the motion comes from")
    p.add_argument("target", help="the character it plays on")
    p.add_argument("--bone-map", default=None, metavar="FILE.json",
                   help="overrides: {\"target joint\": \"source joint\" | null}")
    p.add_argument("--json", action="store_true", help="the map as JSON (a valid --bone-map file under 'map')")
    add_load_arguments(p)


def run(args) -> int:
    from ..playback.bone_map import SLOTS
    from ..playback.motion import bone_map_for, read_overrides
    from ..playback.state import EngineError

    source = load_model(args.source, args)
    target = load_model(args.target, args)
    try:
        bm = bone_map_for(source, target, read_overrides(args.bone_map))
    except EngineError as e:
        raise ModelError(target.path, str(e)) from None
    sn, tn = source.skeleton.names, target.skeleton.names
    rows = [{"target": tn[t], "source": sn[s], "slot": bm.slot[t], "confidence": round(bm.confidence[t], 2)}
            for t, s in sorted(bm.pairs.items())]
    missing = [s for s in SLOTS if s not in bm.target.joints or bm.target.joints[s] not in bm.pairs]
    if args.json:
        print(json.dumps({"source": source.path.name, "target": target.path.name, "coverage": bm.coverage(),
                          "pairs": rows, "unmapped_slots": missing,
                          "map": {r["target"]: r["source"] for r in rows}}, indent=2))
        return 0
    print(f"{source.path.name} -> {target.path.name}: {len(rows)} joints mapped, "
          f"humanoid coverage {bm.coverage():.0%}")
    width = max((len(r["target"]) for r in rows), default=6)
    for r in rows:
        print(f"  {r['target']:<{width}}  <- {r['source']:<28} {r['slot']:<16} {r['confidence']:.2f}")
    if missing:
        print(f"  unmapped slots: {', '.join(missing)}")
    return 0
