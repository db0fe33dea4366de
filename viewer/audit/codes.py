"""Every finding code the audit can give: its severity and what it means (the README's table).

Codes are stable: a pipeline gates on them and a report compares across runs, so a code is
never renamed or reused; a new check gets a new code.
"""

from __future__ import annotations

SEVERITIES = ("error", "warning", "info")

# code -> (severity, one-line meaning)
CODES: dict[str, tuple[str, str]] = {
    # loading: the asset could not be audited at all
    "load.error": ("error", "the file does not open; the message is the viewer's one error line"),
    "load.timeout": ("error", "the audit of this asset ran past --timeout seconds and was stopped"),
    "load.memory": ("error", "the audit of this asset went over --memory MB and was stopped"),
    "load.crash": ("error", "the worker process died on this asset (a crash in a native library)"),
    "load.internal": ("error", "the audit itself failed on this asset (a viewer bug; the message says where)"),
    "load.thumbnail": ("warning", "checked, but not drawn: the renderer failed (no GL here: --thumbnails none)"),
    "load.nothing": ("info", "a valid document with nothing to draw or play"),
    # every reader warning, by kind
    "warn.texture": ("warning", "a texture or image was not loaded or not decoded; drawn untextured"),
    "warn.unsupported": ("warning", "part of the file is not supported (a primitive mode, a path, faces)"),
    "warn.units": ("info", "the file has no unit of its own and one was chosen (BVH)"),
    "warn.truncated": ("warning", "the file holds fewer or more frames / values than it declares"),
    "warn.inherit": ("warning", "nodes inherit their parent's scale in an unusual way (FBX)"),
    "warn.empty-clip": ("info", "an animation animates nothing and was skipped (Mixamo's empty Take 001)"),
    "warn.reference": ("warning", "the file names a part that does not exist (a frame, a bone); ignored"),
    "warn.names": ("info", "morph target names do not match the targets"),
    "warn.other": ("warning", "a reader warning of another kind (the message says which)"),
    # skin
    "skin.unweighted": ("warning", "skinned vertices with no weight (bound to one joint)"),
    "skin.weight-sum": ("warning", "vertices whose weights do not sum to 1 (renormalised on load)"),
    "skin.influences-4": ("info", "vertices with more than 4 influences (the eight-influence path is used)"),
    "skin.influences-8": ("warning", "vertices with more than 8 influences (the 8 largest are kept)"),
    "skin.palette": ("warning", "a skin with more joints than a 16 KiB uniform block holds (256 matrices: "
                     "WebGL2 / GLES 3 minimum); engines must use a texture palette"),
    "skin.inverse-bind": ("warning", "a singular inverse bind matrix, repaired from the rest pose"),
    "skin.joint-scale": ("error", "a joint with zero scale in the rest pose (its children collapse)"),
    "skin.joint-mirror": ("warning", "a joint with negative scale in the rest pose (mirrored; some engines flip "
                          "its normals or refuse it)"),
    # skeleton
    "skeleton.duplicate-names": ("warning", "skin joints share a name (renamed name.2, name.3 on load)"),
    "skeleton.roots": ("warning", "a skin's joints have several roots"),
    "skeleton.zero-bone": ("info", "a joint sits on its parent (a zero-length bone)"),
    "skeleton.units": ("warning", "the figure's height, read in metres, suggests the wrong unit (under 5 cm or "
                       "over 50 m)"),
    "skeleton.lying-down": ("warning", "the figure lies down: its spine is not along the up axis"),
    # clips
    "clip.duration": ("warning", "a clip of zero duration: every key at one time, a still pose"),
    "clip.keys-order": ("error", "key times out of order"),
    "clip.nan": ("error", "NaN or infinite key values"),
    "clip.quat-norm": ("warning", "rotation keys that are not unit quaternions"),
    "clip.quat-flip": ("info", "consecutive rotation keys in opposite hemispheres (dot < 0): a lerp without "
                       "a sign fix turns the long way"),
    "clip.loop-seam": ("warning", "a clip that nearly loops pops at its seam (last vs first pose)"),
    "clip.root-motion": ("info", "the clip moves its root (speed in m/s)"),
    "clip.root-drift": ("warning", "the root's height drifts over a cycle"),
    "clip.foot-skate": ("warning", "feet slide while planted (cm/s, retarget-report's measure)"),
    "clip.scale-keys": ("info", "the clip animates scale"),
    "clip.blowup": ("error", "a pose blows the mesh up (posed bounds far past the rest bounds)"),
    # materials
    "material.texture-size": ("warning", "a texture over 4096 pixels on a side"),
    "material.extension": ("error", "an extension the file requires is not supported"),
}


def severity(code: str) -> str:
    return CODES[code][0]
