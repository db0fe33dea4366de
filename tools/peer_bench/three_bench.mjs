// three.js on the same task as `viewer bench`: N instances, each cross-fading two actions at its
// own staggered time, the arm-shake layered on every bone, world matrices and bone palettes.
//
//   node tools/peer_bench/three_bench.mjs rig.json INSTANCES FRAMES
//
// rig.json comes from export_rig.py; `three` is installed with npm beside this script's caller
// (see README.md). Only three.js's own classes animate: AnimationMixer, Skeleton.update().
import fs from "node:fs";
import * as THREE from "three";

const [rigPath, nArg, fArg] = process.argv.slice(2);
const rig = JSON.parse(fs.readFileSync(rigPath, "utf8"));
const N = parseInt(nArg || "1"), FRAMES = parseInt(fArg || "100");
const PATH = { translation: "position", rotation: "quaternion", scale: "scale" };

function makeClip(c) {
  const tracks = c.tracks.map((t) => {
    const name = `j${t.joint}.${PATH[t.path]}`;
    const Track = t.path === "rotation" ? THREE.QuaternionKeyframeTrack : THREE.VectorKeyframeTrack;
    const interp = t.interp === "STEP" ? THREE.InterpolateDiscrete : THREE.InterpolateLinear;
    return new Track(name, t.times, t.values, interp);
  });
  return new THREE.AnimationClip(c.name, c.duration, tracks);
}
const clips = rig.clips.map(makeClip);
const shake = { speed: 40, amplitude: 0.3, attenuation: 0.3, trans: [0, 1, 0], rot: [0, 0.1, 0] };

// per-joint shake modifiers, the paper's rule over the whole skeleton
const mod = new Float64Array(rig.parents.length);
rig.parents.forEach((p, i) => {
  if (p < 0) mod[i] = 1.0;
  else { const m = mod[p] > 0.1 ? mod[p] + shake.attenuation : mod[p]; mod[i] = Math.max(m, 0); }
});

function instance() {
  const bones = rig.names.map((_, i) => {
    const b = new THREE.Bone();
    b.name = `j${i}`;
    b.position.fromArray(rig.t[i]); b.quaternion.fromArray(rig.r[i]); b.scale.fromArray(rig.s[i]);
    return b;
  });
  const root = new THREE.Group();
  rig.parents.forEach((p, i) => (p < 0 ? root : bones[p]).add(bones[i]));
  const inverses = rig.inverse_bind.map((m) => new THREE.Matrix4().fromArray(m));
  const skeleton = new THREE.Skeleton(rig.skin_joints.map((j) => bones[j]), inverses);
  const mixer = new THREE.AnimationMixer(root);
  const a = mixer.clipAction(clips[0]), b = mixer.clipAction(clips[1]);
  a.play(); b.play();
  return { root, bones, skeleton, mixer, a, b };
}

const crowd = Array.from({ length: N }, instance);
const lenA = clips[0].duration, lenB = clips[1].duration, offB = rig.same_clip ? 0.5 * lenB : 0;
const q = new THREE.Quaternion(), e = new THREE.Euler(0, 0, 0, "ZYX"), v = new THREE.Vector3();
const times = [];
for (let k = 0; k < FRAMES + 5; k++) {
  const start = process.hrtime.bigint();
  for (let i = 0; i < N; i++) {
    const c = crowd[i], t = k / 30 + i * 0.137;
    const w = 0.5 + 0.5 * Math.sin(0.8 * t + i);
    c.a.time = t % lenA; c.b.time = (t + offB) % lenB;
    c.a.setEffectiveWeight(1 - w); c.b.setEffectiveWeight(w);
    c.mixer.update(0);
    const f = Math.cos(t * shake.speed) * shake.amplitude;
    for (let j = 0; j < c.bones.length; j++) {
      const fj = f * mod[j];
      if (fj === 0) continue;
      const bone = c.bones[j];
      // local @ T(trans f u) @ Rz Ry Rx: the offset is in the bone's own frame
      v.set(shake.trans[0], shake.trans[1], shake.trans[2]).multiplyScalar(fj * rig.unit)
        .multiply(bone.scale).applyQuaternion(bone.quaternion);
      bone.position.add(v);
      e.set(shake.rot[0] * fj, shake.rot[1] * fj, shake.rot[2] * fj, "ZYX");
      bone.quaternion.multiply(q.setFromEuler(e));
    }
    c.root.updateMatrixWorld(true);
    c.skeleton.update();
  }
  if (k >= 5) times.push(Number(process.hrtime.bigint() - start) / 1e6);
}
times.sort((x, y) => x - y);
const median = times[Math.floor(times.length / 2)];
const joints = rig.skin_joints.length;
console.log(JSON.stringify({ engine: `three.js ${THREE.REVISION}`, instances: N, joints,
  ms_per_frame_median: +median.toFixed(4), ns_per_joint: +(median * 1e6 / (N * joints)).toFixed(1) }));
