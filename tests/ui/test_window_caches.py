"""The window's caches keep nothing of the models it closed: the motion paths' poses hold the last
two models, the timebase's per-clip figures hold their clips weakly (tools/soak.py --window: the
clips of dozens of closed models stayed alive, +90 MB over 500 opens)."""

from __future__ import annotations

import gc
import weakref

from tests.render.models import chain_model
from viewer.io import load
from viewer.ui import motion_paths, timebase


def test_old_models_leave_the_cache(tmp_path):
    chain_model(4, twist=1.0, path=tmp_path / "chain.glb")
    models = [load(tmp_path / "chain.glb") for _ in range(4)]
    motion_paths._cache.clear()  # what the tests before left in it (one model) would shift the count
    first = weakref.ref(models[0])
    for m in models:
        motion_paths.clip_worlds(m, m.clips[0])
    motion_paths.clip_worlds(models[3], models[3].clips[0])  # a hit
    del models[:3], m
    gc.collect()
    assert first() is None
    cached = {id(m) for m, _, _ in motion_paths._cache.values()}
    assert id(models[0]) in cached and len(cached) == 2  # the last two (the third cleared the two before it)


def test_two_models_in_turn_stay_cached(tmp_path):
    chain_model(4, twist=1.0, path=tmp_path / "chain.glb")
    a, b = load(tmp_path / "chain.glb"), load(tmp_path / "chain.glb")
    motion_paths._cache.clear()
    first = motion_paths.clip_worlds(a, a.clips[0])
    motion_paths.clip_worlds(b, b.clips[0])
    assert motion_paths.clip_worlds(a, a.clips[0]) is first  # not made again


def test_the_timebase_keeps_no_clip_alive(tmp_path):
    chain_model(4, twist=1.0, path=tmp_path / "chain.glb")
    model = load(tmp_path / "chain.glb")
    clip = model.clips[0]
    rate, keys = timebase.clip_rate(clip), timebase.joint_key_times(clip, 1)
    assert timebase.clip_rate(clip) == rate and timebase.joint_key_times(clip, 1) is keys  # cached
    gone = weakref.ref(clip)
    del model, clip
    gc.collect()
    assert gone() is None
