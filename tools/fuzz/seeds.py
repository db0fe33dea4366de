"""Each fuzz target's seeds, gathered at run time into a scratch folder (never into the repo).

The seeds: the target's files under ../shared/models and ../shared/fuzz-found (regular files
under MAX_SEED bytes: libFuzzer's speed falls with the input's size), plus the small files the
tests generate (tests/io/synthetic.py, xwriter.py, fbx_ascii.py). The files a glTF or .x names
beside itself (.bin buffers, textures) are copied into the folder the inputs are written to,
so a mutated document still reaches its accessors and images.
"""

from __future__ import annotations

import hashlib
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHARED = (ROOT / ".." / "shared").resolve()
MAX_SEED = 1 << 20
SIDECAR_SUFFIXES = {".bin", ".png", ".jpg", ".jpeg", ".dds", ".bmp", ".tga", ".ktx2"}


@dataclass(frozen=True)
class Target:
    suffix: str  # what the input is named, so that viewer.io picks the reader
    globs: tuple[str, ...]  # relative to ../shared
    synthetic: Callable[[], list[bytes]] = field(default=lambda: [])
    timeout_s: int = 10  # libFuzzer's -timeout for one input


def _gltf_synthetic() -> list[bytes]:
    import tempfile

    from tests.io.synthetic import two_joint_skin

    with tempfile.TemporaryDirectory() as tmp:
        two_joint_skin().save_gltf(f"{tmp}/m.gltf", embed=True)
        return [Path(tmp, "m.gltf").read_bytes()]


def _glb_synthetic() -> list[bytes]:
    from tests.io.synthetic import two_joint_skin

    return [two_joint_skin().glb_bytes()]


def _x_synthetic() -> list[bytes]:
    from tests.io.xwriter import ARM, binary_file, compressed_binary, compressed_text, text_file

    return [text_file(ARM), binary_file(ARM), binary_file(ARM, 8), compressed_text(ARM), compressed_binary(ARM)]


def _fbx_synthetic() -> list[bytes]:
    from tests.io.fbx_ascii import fbx61_triangle, fbx74_blend_shape, fbx74_rotating_chain

    return [t.encode() for t in (fbx61_triangle(), fbx74_blend_shape(), fbx74_rotating_chain(3))]


def _bvh_synthetic() -> list[bytes]:
    """01_01.bvh cut to its first 20 frames (2 MB is slow to mutate), and a three-joint file."""
    seeds = [(ROOT / "tools" / "fuzz" / "three_joints.bvh").read_bytes()]
    full = SHARED / "models" / "bvh" / "01_01.bvh"
    if full.is_file():
        head, _, motion = full.read_bytes().partition(b"MOTION")
        lines = motion.strip().splitlines()
        frames = [ln for ln in lines[2:] if ln.strip()][:20]
        seeds.append(head + b"MOTION\nFrames: 20\n" + lines[1] + b"\n" + b"\n".join(frames) + b"\n")
    return seeds


TARGETS = {
    "gltf": Target(".gltf", ("models/**/*.gltf", "fuzz-found/*/model.gltf"), _gltf_synthetic),
    "glb": Target(".glb", ("models/**/*.glb", "fuzz-found/*/model.glb"), _glb_synthetic),
    "x": Target(".x", ("models/**/*.x", "fuzz-found/*/model.x"), _x_synthetic),
    "fbx": Target(".fbx", ("models/**/*.fbx", "fuzz-found/*/model.fbx"), _fbx_synthetic, timeout_s=30),
    "bvh": Target(".bvh", ("models/**/*.bvh", "fuzz-found/*/model.bvh"), _bvh_synthetic),
}


def shared_files(target: Target) -> list[Path]:
    """The target's regular files under ../shared (no links: one of them points at /dev/zero)."""
    found = set()
    for pattern in target.globs:
        for p in SHARED.glob(pattern):
            if not p.is_symlink() and p.is_file() and 0 < p.stat().st_size <= MAX_SEED:
                found.add(p)
    return sorted(found)


def write_seeds(target: Target, folder: Path) -> int:
    """The seeds as files named by their hash in ``folder``; how many."""
    folder.mkdir(parents=True, exist_ok=True)
    datas = [p.read_bytes() for p in shared_files(target)] + target.synthetic()
    for data in datas:
        (folder / hashlib.sha1(data).hexdigest()).write_bytes(data)
    return len(datas)


def copy_sidecars(target: Target, work: Path) -> None:
    """The buffers and textures beside the shared models, into the folder the inputs are read in."""
    for seed in shared_files(target):
        if not seed.is_relative_to(SHARED / "models"):
            continue  # fuzz-found's side files are hostile themselves (FIFOs, a 268 MB buffer)
        for p in seed.parent.rglob("*"):
            if p.suffix.lower() in SIDECAR_SUFFIXES and p.is_file() and not p.is_symlink():
                dest = work / p.relative_to(seed.parent)
                if not dest.exists() and p.stat().st_size <= 4 * MAX_SEED:
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(p, dest)
