"""The panel's tooltips: what every parameter does, in its units. One entry per widget label
(tests/ui/test_tips.py checks that every widget drawn has one)."""

from __future__ import annotations

TIPS = {
    # the look
    "look pbr": "glTF's metallic-roughness BRDF lit by a generated studio (image-based light), tone mapped, "
                "with a soft ground shadow",
    "look fast": "the fast look: a key, a fill and a hemisphere light on the base colour (no IBL, no shadow)",
    "tone map": "HDR to the screen: Khronos PBR Neutral (keeps base colours) or ACES (filmic contrast)",
    "exposure": "exposure in EV (stops): +1 doubles the light, -1 halves it",
    # the model
    "up axis": "the model's up axis: auto reads the file's axis metadata, else a standing figure is taller "
               "than deep; y / z / x name it and reload the model turned Y up",
    # playback
    "clip": "the clip that plays (alone, from the current time); layers stay",
    "playback speed": "playback rate: 1 = real time, negative plays backwards (also slows / speeds the shake)",
    "time": "the clip's own time in seconds; drag to scrub (the timeline scrubs in frames)",
    "loop": "wrap round at the clip's end", "once": "stop on the last frame", "pingpong": "play back and forth",
    "interp auto": "each track as the file says (step, linear or cubic spline)",
    "interp nearest": "hold each key until the next (step)", "interp linear": "straight lines between keys "
    "(quaternions slerped)", "interp cubic": "Catmull-Rom through the keys (the file's tangents for glTF cubic)",
    # transitions and layers
    "target": "the clip to cross-fade to, follow with or blend in",
    "duration": "the cross-fade's length in seconds",
    "phase sync (warp)": "time-warp the target during the fade so footsteps line up",
    "blend weight": "the target's weight when blended in: 0 = current clip only, 1 = target only",
    "layer clip": "the clip a new layer plays",
    "layer weight": "the layer's weight: 0 = no effect, 1 = full override (or full additive delta)",
    "additive": "add the clip's motion relative to its first frame instead of overriding the bones",
    # the shake
    "shake": "the procedural shake: factor = cos(t * speed) * amplitude, per bone",
    "type": "start from a preset (arm-shake, shiver, head-bob, hit-react); any edit makes it custom",
    "shake speed": "angular frequency in rad/s: the factor is cos(t * speed); 2*pi rad/s = one shake a second",
    "amplitude": "the factor's peak (unitless): trans and rot are multiplied by it",
    "attenuation": "per level below the bone: a modifier above 0.1 gains this much (1 at the subtree root; "
                   "negative values fade the shake down the chain, positive grow it; clamped at 0)",
    "trans": "translation per unit of factor, x y z, in units of 1% of the bind-pose height",
    "rot (rad)": "rotation per unit of factor about z, y, x (applied in that order), radians",
    "fade": "0 = full effect, 1 = none (the triggers drive this)",
    "bone": "the subtree the shake acts on (its root gets modifier 1)",
    "trigger shake": "what a trigger fires: the shake tuned above or a built-in preset",
    "strength": "a trigger's peak strength: the factor is scaled by it",
    "length": "a trigger's length in seconds (fade in, hold, fade out)",
    "preset file": "a JSON shake preset, relative to the working folder",
    # noise and springs
    "noise shake": "band-limited random rotation on top of the clip",
    "noise amplitude": "peak rotation at modifier 1, radians",
    "noise frequency": "the noise band's centre, Hz",
    "noise attenuation": "as the shake's: gained per level below the noise bone",
    "noise seed": "the random sequence (same seed, same noise)",
    "noise bone": "the subtree the noise acts on",
    "spring": "a damped spring chain (ponytail, tail) simulated in world space",
    "chain root": "the first joint of the spring chain",
    "stiffness": "spring stiffness, 1/s^2: higher snaps back faster",
    "damping": "spring damping, 1/s: higher settles with less wobble",
    "gravity": "pull down on the chain, m/s^2 (in model units)",
    # view
    "lbs": "linear blend skinning (what most engines do)", "dqs": "dual-quaternion skinning (keeps volume at "
    "twisting joints)",
    "CPU skinning": "skin on the CPU with numpy instead of the vertex shader (a reference to compare)",
    "influences": "bones per vertex used, 1..8 (the heaviest kept, renormalised)",
    "skeleton": "draw the bones; hover a joint for its name, click to select it",
    "joint names": "name the joint under the mouse",
    "wireframe": "draw the mesh's edges", "grid": "the ground grid", "bind pose": "the mesh as authored, no skinning",
    "weight heat map (selected bone)": "colour each vertex by its weight for the selected bone",
    "compare: baked | shake only | both": "three views on one clock: the clip, the procedural layers over the rest "
                                          "pose, both",
    "anti-aliasing": "samples per pixel (MSAA) for the scene, as `viewer shot --msaa`",
    "4x MSAA on a still frame": "with anti-aliasing off, a frame that shows what the last two showed (paused, "
                                "nothing moving) is drawn with 4 samples per pixel",
}
