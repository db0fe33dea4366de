"""A crowd's palettes: each instance's clip at its own time and shake, placed in the world;
the compiled kernel and the numpy reference give the same crowd."""

import numpy as np
import pytest

from viewer import resources
from viewer.anim.crowd import CrowdPipeline
from viewer.anim.crowd_layout import CrowdLayout
from viewer.anim.crowd_scene import CrowdAnimation, CrowdShake
from viewer.anim.procedural import shake_modifiers
from viewer.io import load


def crowd(backend, n=40):
    model = load(resources.bundled_character())
    sk, skin = model.skeleton, model.skins[0]
    clips = [model.clip("walk"), model.clip("wave"), model.clip("ride")]
    shake = CrowdShake(modifiers=shake_modifiers(sk, None, 0.3), trans=(0, 1, 0), rot=(0, 0.1, 0), speed=40.0,
                       amplitude=0.3)
    layout = CrowdLayout.seeded(n, len(clips), 1.5, seed=2)
    return model, CrowdAnimation(sk, skin, clips, layout, shake, 0.017, backend=backend)


def test_each_instance_is_its_clip_at_its_time_placed():
    model, anim = crowd("numpy")
    index = np.array([3, 0, 17, 39, 8])
    got = anim.palettes(1.25, index)
    times, shake = anim.clip_times(1.25, index), anim.shake_factors(1.25, index)
    place = anim.layout.matrices(index)
    for k, i in enumerate(index):  # one instance at a time through the single-clip pipeline
        clip = anim.clips[anim.layout.clip[i]]
        pipe = CrowdPipeline(model.skeleton, model.skins[0], clip, clip, anim.shake.modifiers, anim.shake.trans,
                             anim.shake.rot, 0.017, backend="numpy")
        want = place[k] @ pipe.evaluate(times[k:k + 1], times[k:k + 1], [0.0], shake[k:k + 1])[0]
        np.testing.assert_allclose(got[k], want, atol=1e-5)
    assert np.all((times >= 0) & (times <= max(c.duration for c in anim.clips)))
    assert len(set(np.round(shake, 6))) == len(index)  # each its own shake


def test_kernel_crowd_equals_reference_crowd():
    pytest.importorskip("numba")
    _, ref = crowd("numpy")
    _, fast = crowd("numba")
    index = np.arange(0, 40, 3)
    np.testing.assert_allclose(fast.palettes(2.0, index), ref.palettes(2.0, index), atol=2e-5)
