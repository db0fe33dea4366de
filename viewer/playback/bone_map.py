"""Automatic humanoid bone mapping: which joint of a skeleton is the hips, the left forearm, ...

Structure comes from the rest pose's geometry and topology, names confirm it:
  feet   the lowest leaf on each side; hips: where the two feet's paths meet;
  hands  the most lateral leaf on each side; chest: where the two hands' paths meet;
  head   the highest joint; spine: hips -> chest, neck / head: chest -> head;
  a leg  upper / lower leg are the two consecutive longest segments below the hips, then foot, toes;
  an arm the hand is the first joint that branches (fingers) or the chain's end, then forearm,
         upper arm and shoulder (clavicle) above it.
Sides come from the names (Left / L / .L / _l ...) where they say, else from x (glTF: a
character faces +Z, its left is +X). A joint's confidence is 1.0 where its name agrees with the
slot geometry gave it, 0.7 where the name says nothing, 0.4 where it says something else.
Joints outside the humanoid slots (fingers, twist bones, eyes) are paired by their name once
namespaces, prefixes and separators are stripped (``mixamorig:LeftHandIndex1`` == ``LeftHandIndex1``).

Names need ``re``, which viewer/anim (numpy only) does not take: so this lives in playback.
Analysis runs once per skeleton at load time (a few Python passes over joints, not per frame).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..anim.retarget import rest_world
from ..anim.skeleton import Skeleton

CENTRE = ("hips", "spine", "chest", "neck", "head")
LIMB = ("shoulder", "upperarm", "lowerarm", "hand", "upperleg", "lowerleg", "foot", "toes")
SLOTS = CENTRE + tuple(f"{side}_{part}" for side in ("left", "right") for part in LIMB)

# What a (side-stripped, normalised) name says about its slot; first match wins.
_NAME_SLOTS = [
    ("toes", r"toe|ball"),
    ("foot", r"foot|ankle"),
    ("lowerarm", r"forearm|lowerarm|elbow|lowarm"),
    ("upperarm", r"upperarm|uparm|humerus"),
    ("upperleg", r"thigh|upleg|upperleg|femur"),
    ("lowerleg", r"shin|calf|knee|lowerleg|lowleg|^leg$"),
    ("hand", r"hand|wrist|palm"),
    ("shoulder", r"clavicle|shoulder|collar"),
    ("upperarm", r"^arm"),
    ("head", r"head"),
    ("neck", r"neck"),
    ("hips", r"hips|pelvis|^hip$"),
    ("chest", r"chest|thorax|spine2|spine3"),
    ("spine", r"spine|torso|abdomen|back"),
]
_FAMILY = {"hips": "trunk", "spine": "trunk", "chest": "trunk", "neck": "head", "head": "head",
           "shoulder": "arm", "upperarm": "arm", "lowerarm": "arm", "hand": "arm",
           "upperleg": "leg", "lowerleg": "leg", "foot": "leg", "toes": "leg"}
_PREFIXES = re.compile(r"^(skeleton|bip0?1|def|jbip[clr]?|bn|b|mixamorig|armature|rig|j)[_\s.\-]+", re.I)


def normalise(name: str) -> str:
    """Lower case, namespace ("mixamorig:") and usual prefixes dropped, separators removed."""
    base = name.rsplit(":", 1)[-1].rsplit("|", 1)[-1]
    prev = None
    while prev != base:
        prev, base = base, _PREFIXES.sub("", base)
    return re.sub(r"[^a-z0-9]", "", base.lower())


def name_side(name: str) -> str | None:
    """"left" / "right" / None from the usual spellings (Left, L_, _L, .L, _l, LThumb...)."""
    base = name.rsplit(":", 1)[-1]
    low = base.lower()
    if "left" in low:
        return "left"
    if "right" in low:
        return "right"
    for side, ch in (("left", "l"), ("right", "r")):
        upper = ch.upper()
        if re.search(rf"(^|[_\s.\-]){ch}([_\s.\-]|$)", low) or re.match(rf"^{upper}[A-Z]", base) \
                or re.search(rf"[a-z]{upper}$", base) or re.search(rf"_{upper}_", base):
            return side
    return None


def name_slot(name: str) -> str | None:
    """The limb part or centre slot a name spells, side not included (None: it says nothing)."""
    base = name.rsplit(":", 1)[-1]
    stripped = re.sub(r"(left|right)", "", base, flags=re.I)
    stripped = re.sub(r"(^|[_\s.\-])[lrLR](?=[_\s.\-]|$)", "", stripped)
    stripped = re.sub(r"^[LR](?=[A-Z])", "", stripped)
    norm = normalise(stripped)
    for slot, pattern in _NAME_SLOTS:
        if re.search(pattern, norm):
            return slot
    return None


@dataclass
class Humanoid:
    """One skeleton's humanoid slots: slot -> joint index, with a confidence each."""

    joints: dict[str, int] = field(default_factory=dict)
    confidence: dict[str, float] = field(default_factory=dict)
    forward: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    leg_length: float = 1.0
    soles: tuple[int, ...] = ()  # the lowest chain end of each leg: what stands on the floor
    clearance: float = 0.0  # how far above the floor the soles stand in the rest (see _clearance)
    problems: list[str] = field(default_factory=list)


def _children(parents: np.ndarray, keep: np.ndarray) -> list[list[int]]:
    kids: list[list[int]] = [[] for _ in parents]
    for j, p in enumerate(parents):
        if p >= 0 and keep[j] and keep[p]:
            kids[p].append(j)
    return kids


def _path(parents: np.ndarray, j: int) -> list[int]:
    """Root ... j."""
    out = []
    while j >= 0:
        out.append(j)
        j = int(parents[j])
    return out[::-1]


def _meet(parents: np.ndarray, a: int, b: int) -> int:
    pa, pb = _path(parents, a), _path(parents, b)
    common = -1
    for x, y in zip(pa, pb, strict=False):
        if x != y:
            break
        common = x
    return common


def analyse(skeleton: Skeleton, keep: np.ndarray | None = None) -> Humanoid:
    """Find the humanoid slots of ``skeleton`` among the joints in ``keep`` (default: all)."""
    parents = skeleton.parents
    keep = np.ones(len(parents), bool) if keep is None else np.asarray(keep, bool)
    pos = rest_world(skeleton)[:, :3, 3]
    kids = _children(parents, keep)
    leaves = [j for j in range(len(parents)) if keep[j] and not kids[j]]
    out = Humanoid()
    if len(leaves) < 5:
        out.problems.append(f"only {len(leaves)} chain ends: not a humanoid")
        return out
    height = float(np.ptp(pos[keep, 1])) or 1.0
    ground = float(pos[keep, 1].min())
    centre = np.median(pos[keep], axis=0)
    named = _named_sides(skeleton, leaves)
    hands = _hands(parents, pos, leaves, named, centre, ground + 0.5 * height)
    if None in hands.values():
        out.problems.append("no two hands found")
        return out
    side_of = _sides(named, pos, centre, hands["left"])
    chest = _meet(parents, hands["left"], hands["right"])
    hips, feet = _hips_and_feet(parents, kids, pos, leaves, side_of, chest, 0.15 * height)
    if hips is None:
        out.problems.append("no two legs branch below the arms")
        return out
    top = max((j for j in range(len(parents)) if keep[j] and chest in _path(parents, j)
               and not any(h in _path(parents, j) for h in _arm_roots(parents, chest, hands))),
              key=lambda j: pos[j, 1])
    _centre(out, skeleton, parents, hips, chest, top)
    for s in ("left", "right"):
        _leg(out, skeleton, pos, _path(parents, feet[s])[len(_path(parents, hips)):], s)
        _arm(out, skeleton, kids, _path(parents, hands[s])[len(_path(parents, chest)):], s)
    if all(named[j] is None for j in leaves):
        _facing_check(out, pos)
    _confidence(out, skeleton)
    _frame(out, pos)
    out.soles = tuple(sorted(feet.values()))
    out.clearance = _clearance(float(pos[list(out.soles), 1].min()))
    return out


def _clearance(lowest: float) -> float:
    """The rest's soles' height above y = 0, the floor a clip's world puts the feet on (glTF, FBX, a
    BVH's motion); 0 for a rest that reaches below it. A BVH's rest is its OFFSETs, the root's
    usually 0 0 0: it hangs about the origin while its motion stands on the floor."""
    return max(0.0, lowest)


def _hands(parents, pos, leaves, named: dict, centre: np.ndarray, shoulder_height: float) -> dict:
    """The chain ends farthest out from the body's vertical centre line that hang from above
    ``shoulder_height`` (arms, not a knee pad, an IK pole or a foot control at the root): per named
    side, or, where names are silent, the farthest one and the farthest on the opposite half
    (called left and right for now: ``_facing_check`` settles which is which)."""
    cands = [j for j in leaves if max(pos[k, 1] for k in _path(parents, j)) > shoulder_height]
    reach = {j: float(np.linalg.norm(_flat(pos[j] - centre))) for j in cands}
    if any(named[j] is not None for j in cands):
        return {s: max((j for j in cands if named[j] == s), key=reach.get, default=None) for s in ("left", "right")}
    first = max(cands, key=reach.get, default=None)
    if first is None:
        return {"left": None, "right": None}
    axis = _flat(pos[first] - centre)
    other = max((j for j in cands if _flat(pos[j] - centre) @ axis < 0), key=reach.get, default=None)
    return {"left": first, "right": other}


def _hips_and_feet(parents, kids, pos, leaves, side_of, chest: int, drop: float):
    """The nearest joint below the chest from which a branch on each side reaches at least ``drop``
    lower (the legs), and the lowest chain end of each of those branches (the feet)."""
    spine = _path(parents, chest)
    for depth in range(len(spine) - 2, -1, -1):  # from just below the chest down to the root
        joint, above = spine[depth], spine[depth + 1]
        feet = {}
        for branch in kids[joint]:
            if branch == above:
                continue
            ends = [j for j in leaves if branch in _path(parents, j)]
            low = min(ends, key=lambda j: pos[j, 1], default=None)
            if low is not None and pos[low, 1] < pos[joint, 1] - drop:
                side = side_of[low]
                if side not in feet or pos[low, 1] < pos[feet[side], 1]:
                    feet[side] = low
        if len(feet) == 2:
            return joint, feet
    return None, {}


def _arm_roots(parents, chest, hands) -> list[int]:
    depth = len(_path(parents, chest))
    return [_path(parents, h)[depth] for h in hands.values()]


def _named_sides(skeleton: Skeleton, leaves: list[int]) -> dict[int, str | None]:
    """Each leaf's side as the names on its path say (the nearest that says one), or None."""
    out: dict[int, str | None] = {}
    for j in leaves:
        out[j] = next((side for k in reversed(_path(skeleton.parents, j))
                       if (side := name_side(skeleton.names[k])) is not None), None)
    return out


def _flat(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, np.float64) * np.array([1.0, 0.0, 1.0])


def _sides(named: dict, pos: np.ndarray, centre: np.ndarray, left_hand: int) -> dict[int, str]:
    """Named sides where names say; otherwise the side of the left hand's half (about the centre line)."""
    axis = _flat(pos[left_hand] - centre)
    return {j: s if s is not None else ("left" if _flat(pos[j] - centre) @ axis > 0 else "right")
            for j, s in named.items()}


def _facing_check(out: Humanoid, pos: np.ndarray) -> None:
    """Without side names: the toes point forward, so left is where (toes - ankle) x up points;
    swap the provisional sides where they disagree (nothing to go by without toes: +Z is assumed)."""
    j = out.joints
    toes = [(j[f"{s}_foot"], j[f"{s}_toes"]) for s in ("left", "right") if f"{s}_toes" in j and f"{s}_foot" in j]
    if toes and "left_upperleg" in j and "right_upperleg" in j:
        forward = _flat(sum(pos[t] - pos[f] for f, t in toes))
        left = np.cross([0.0, 1.0, 0.0], forward)  # up x forward: the character's left
        across = _flat(pos[j["left_upperleg"]] - pos[j["right_upperleg"]])
    elif "left_upperleg" in j and "right_upperleg" in j:
        left = np.array([1.0, 0.0, 0.0])  # glTF's convention: facing +Z, left is +X
        across = _flat(pos[j["left_upperleg"]] - pos[j["right_upperleg"]])
    else:
        return
    if across @ left < 0:
        out.joints = {(k.replace("left_", "@").replace("right_", "left_").replace("@", "right_")): v
                      for k, v in j.items()}


def _centre(out: Humanoid, skeleton: Skeleton, parents, hips: int, chest: int, top: int) -> None:
    spine = _path(parents, chest)[len(_path(parents, hips)):]  # after hips, up to chest
    out.joints["hips"] = hips
    if len(spine) >= 2:
        out.joints["spine"] = spine[0]
    out.joints["chest"] = chest
    upper = _path(parents, top)[len(_path(parents, chest)):]
    if not upper:
        return
    named = [j for j in upper if name_slot(skeleton.names[j]) == "head"]
    head = named[0] if named else (upper[-2] if len(upper) >= 3 else upper[-1])
    out.joints["head"] = head
    neck = upper[0]
    if neck != head:
        out.joints["neck"] = neck


def _leg(out: Humanoid, skeleton: Skeleton, pos: np.ndarray, chain: list[int], side: str) -> None:
    if len(chain) == 2:  # thigh and shin only (the foot is elsewhere, an IK control, or absent)
        out.joints[f"{side}_upperleg"], out.joints[f"{side}_lowerleg"] = chain
        return
    if len(chain) < 3:
        return
    seg = np.linalg.norm(np.diff(pos[chain], axis=0), axis=1)
    pair = seg[:-1] + seg[1:]
    i = int(np.argmax(pair[: max(1, len(chain) - 2)]))
    parts = ("upperleg", "lowerleg", "foot", "toes")
    for k, part in enumerate(parts):
        if i + k < len(chain):
            if part == "toes" and i + k == len(chain) - 1 and _end_site(skeleton.names[chain[i + k]]):
                continue  # a bare chain end (End Site) is no toe joint
            out.joints[f"{side}_{part}"] = chain[i + k]


def _end_site(name: str) -> bool:
    return bool(re.search(r"(^end_?site|_end$|end$)", name, re.I))


def _arm(out: Humanoid, skeleton: Skeleton, kids, chain: list[int], side: str) -> None:
    if len(chain) < 2:
        return
    h = next((k for k, j in enumerate(chain) if len(kids[j]) >= 2), len(chain) - 1)
    names = [name_slot(skeleton.names[j]) for j in chain]
    if "hand" in names[: h + 1] and names[h] != "hand":  # a named wrist above a branching palm
        h = names.index("hand")
    for k, part in ((h, "hand"), (h - 1, "lowerarm"), (h - 2, "upperarm"), (h - 3, "shoulder")):
        if k >= 0:
            out.joints[f"{side}_{part}"] = chain[k]


def _confidence(out: Humanoid, skeleton: Skeleton) -> None:
    for slot, j in out.joints.items():
        part = slot.split("_", 1)[-1]
        said = name_slot(skeleton.names[j])
        if said == part:
            out.confidence[slot] = 1.0
        elif said is None or _FAMILY[said] == _FAMILY[part]:
            out.confidence[slot] = 0.7  # silent, or a generic word (torso, leg, arm)
        else:
            out.confidence[slot] = 0.4


def _frame(out: Humanoid, pos: np.ndarray) -> None:
    """The character's facing (horizontal, from its hips' left-right axis) and leg length."""
    j = out.joints
    pairs = [(j[f"left_{p}"], j[f"right_{p}"]) for p in ("upperleg", "upperarm", "hand", "foot")
             if f"left_{p}" in j and f"right_{p}" in j]
    across = pos[pairs[0][0]] - pos[pairs[0][1]] if pairs else np.array([1.0, 0.0, 0.0])
    across[1] = 0.0
    fwd = np.cross(across, [0.0, 1.0, 0.0])  # left x up = forward (right-handed, Y up)
    n = np.linalg.norm(fwd)
    out.forward = fwd / n if n > 1e-9 else np.array([0.0, 0.0, 1.0])
    legs = []
    for s in ("left", "right"):
        chain = [j.get(f"{s}_{p}") for p in ("upperleg", "lowerleg", "foot")]
        if None not in chain:
            legs.append(sum(np.linalg.norm(pos[a] - pos[b]) for a, b in zip(chain, chain[1:], strict=False)))
    hips_height = float(pos[j["hips"], 1] - pos[:, 1].min()) if "hips" in j else 0.0
    out.leg_length = float(np.mean(legs)) if legs else (hips_height or float(np.ptp(pos[:, 1])) * 0.5 or 1.0)


@dataclass
class BoneMap:
    """Target joint -> source joint, with a confidence per pair and where it came from."""

    pairs: dict[int, int]
    confidence: dict[int, float]
    slot: dict[int, str]  # target joint -> humanoid slot or "name" (paired by name) or "file"
    source: Humanoid
    target: Humanoid

    def coverage(self) -> float:
        """The share of the target's humanoid slots that have a source joint."""
        slots = [j for j in self.target.joints.values()]
        return sum(1 for j in slots if j in self.pairs) / max(len(SLOTS), 1)


def build_map(source: Skeleton, target: Skeleton, source_keep=None, target_keep=None,
              overrides: dict[str, str | None] | None = None) -> BoneMap:
    """Pair the target's joints with the source's: humanoid slots, then equal names, then ``overrides``
    (target joint name -> source joint name, or None to leave the target joint at rest)."""
    hs, ht = analyse(source, source_keep), analyse(target, target_keep)
    pairs, conf, slot = {}, {}, {}
    for name, tj in ht.joints.items():
        sj = hs.joints.get(name)
        if sj is not None:
            pairs[tj], slot[tj] = sj, name
            conf[tj] = min(hs.confidence.get(name, 0.5), ht.confidence.get(name, 0.5))
    _pair_by_name(source, target, source_keep, target_keep, pairs, conf, slot)
    for tname, sname in (overrides or {}).items():
        tj = _index(target, tname, "target")
        if sname is None:
            for d in (pairs, conf, slot):
                d.pop(tj, None)
            continue
        pairs[tj], conf[tj], slot[tj] = _index(source, sname, "source"), 1.0, "file"
    return BoneMap(pairs, conf, slot, hs, ht)


def _pair_by_name(source, target, source_keep, target_keep, pairs, conf, slot) -> None:
    used = set(pairs.values())
    by_name: dict[str, int] = {}
    for j, n in enumerate(source.names):
        if source_keep is None or source_keep[j]:
            by_name.setdefault(normalise(n), j)
    for j, n in enumerate(target.names):
        if j in pairs or (target_keep is not None and not target_keep[j]):
            continue
        sj = by_name.get(normalise(n))
        if sj is not None and sj not in used and _mapped_ancestor(target, j, pairs):
            pairs[j], conf[j], slot[j] = sj, 0.9, "name"


def _mapped_ancestor(skeleton: Skeleton, j: int, pairs: dict[int, int]) -> bool:
    """Only joints below a mapped humanoid joint pair by name (fingers, eyes, twist bones)."""
    p = int(skeleton.parents[j])
    while p >= 0:
        if p in pairs:
            return True
        p = int(skeleton.parents[p])
    return False


def _index(skeleton: Skeleton, name: str, which: str) -> int:
    try:
        return skeleton.names.index(name)
    except ValueError:
        raise KeyError(f"bone map: no {which} joint named {name!r}") from None
