// three.js's BVHLoader as an independent BVH implementation: every bone's world position at given times.
//   node bvh_pose.mjs MODEL.bvh OUT_PREFIX T0 [T1 ...]
// Writes OUT_PREFIX.json (bone names, depth-first as in the file; End Sites are "ENDSITE") and
// OUT_PREFIX.bin: float32 world positions, bones x 3 per time, in the file's units.
import fs from 'node:fs';
import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';

const [model, prefix, ...times] = process.argv.slice(2);
const result = new BVHLoader().parse(fs.readFileSync(model, 'utf8'));
const bones = result.skeleton.bones;
const root = new THREE.Object3D();
root.add(bones[0]);
const mixer = new THREE.AnimationMixer(bones[0]);
mixer.clipAction(result.clip).play();
const out = new Float32Array(times.length * bones.length * 3);
const v = new THREE.Vector3();
times.map(Number).forEach((t, k) => {
  mixer.setTime(t);
  root.updateMatrixWorld(true);
  bones.forEach((b, i) => { v.setFromMatrixPosition(b.matrixWorld); out.set([v.x, v.y, v.z], 3 * (k * bones.length + i)); });
});
fs.writeFileSync(prefix + '.json', JSON.stringify({ names: bones.map((b) => b.name), times: times.map(Number) }));
fs.writeFileSync(prefix + '.bin', Buffer.from(out.buffer));
