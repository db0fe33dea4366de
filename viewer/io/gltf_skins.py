"""glTF skins: joints as skeleton indices and their inverse bind matrices (identities when absent)."""

from __future__ import annotations

import numpy as np

from ..anim.mesh import Skin


def read_skin(ctx, index: int, skin) -> Skin:
    joints = list(skin.joints or [])
    if not joints:
        ctx.fail(f"skin {index} has no joints")
    for j in joints:
        if not isinstance(j, int) or not 0 <= j < len(ctx.nodes):
            ctx.fail(f"skin {index} names joint node {j!r}, which does not exist")
    if skin.inverseBindMatrices is None:
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    else:
        what = f"skin {index} inverseBindMatrices"
        a = ctx.acc.read(skin.inverseBindMatrices, what=what)
        if a.shape[1:] != (4, 4):
            ctx.fail(f"{what}: accessor {skin.inverseBindMatrices} is not MAT4")
        if len(a) < len(joints):
            ctx.fail(f"{what}: {len(a)} matrices for {len(joints)} joints")
        ibm = a[: len(joints)].astype(np.float64)
    return Skin(name=skin.name or f"skin{index}",
                joints=ctx.joint_of[np.asarray(joints)].astype(np.int32),
                inverse_bind=ibm)
