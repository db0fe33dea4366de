// three.js's FBXLoader as an independent FBX implementation: skinned world positions at given times.
//   node fbx_pose.mjs MODEL.fbx OUT_PREFIX CLIP_NAME T0 [T1 ...]
// Writes OUT_PREFIX.json (meshes, corner counts, the file's unit) and OUT_PREFIX.bin: per mesh, the
// bind positions (the geometry as loaded, three.js's own units) then the world positions at each time,
// float32, one row per triangle corner as FBXLoader emits them. No axis or unit conversion is
// applied here (FBXLoader applies none); the test does that from the file's declared settings.
import fs from 'node:fs';
import * as THREE from 'three';
import { FBXLoader } from 'three/addons/loaders/FBXLoader.js';

// Headless: no images are decoded (positions only), no DOM.
globalThis.window = { URL: { createObjectURL: () => '' }, innerWidth: 1, innerHeight: 1 };
THREE.TextureLoader.prototype.load = function () { return new THREE.Texture(); };

const [model, prefix, clipName, ...times] = process.argv.slice(2);
const data = fs.readFileSync(model);
const root = new FBXLoader().parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), '');
const clip = root.animations.find((c) => c.name === clipName) ?? null;
const mixer = new THREE.AnimationMixer(root);
if (clip) mixer.clipAction(clip).play();

const meshes = [];
root.traverse((o) => { if (o.isMesh) meshes.push(o); });
const chunks = [];
const info = { unitScaleFactor: root.userData.unitScaleFactor ?? 1, clips: root.animations.map((c) => c.name), meshes: [] };
const v = new THREE.Vector3();
for (const mesh of meshes) {
  const pos = mesh.geometry.getAttribute('position');
  info.meshes.push({ name: mesh.name, skinned: !!mesh.isSkinnedMesh, corners: pos.count });
  chunks.push(Float32Array.from(pos.array));
}
for (const t of times.map(Number)) {
  mixer.setTime(t);
  root.updateMatrixWorld(true);
  for (const mesh of meshes) {
    const pos = mesh.geometry.getAttribute('position');
    const out = new Float32Array(pos.count * 3);
    for (let i = 0; i < pos.count; i++) {
      mesh.getVertexPosition(i, v); // skinned (bones and bind matrix) in the mesh's space
      v.applyMatrix4(mesh.matrixWorld);
      out[3 * i] = v.x; out[3 * i + 1] = v.y; out[3 * i + 2] = v.z;
    }
    chunks.push(out);
  }
}
info.times = times.map(Number);
fs.writeFileSync(prefix + '.json', JSON.stringify(info));
fs.writeFileSync(prefix + '.bin', Buffer.concat(chunks.map((c) => Buffer.from(c.buffer))));
