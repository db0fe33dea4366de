// three.js's GLTFLoader as an independent glTF implementation: morphed, skinned world positions.
//   node gltf_pose.mjs MODEL.(glb|gltf) OUT_PREFIX CLIP_NAME T0 [T1 ...] [w:NODE:TARGET:WEIGHT ...]
// (w: sets a morph weight of the meshes of glTF node NODE by hand, after the mixer, each frame)
// Writes OUT_PREFIX.json ({times, clips, meshes: [{node, mesh, primitive, vertices}]}) and
// OUT_PREFIX.bin: for each time, for each three.js mesh in traversal order, its vertices' world
// positions as float32 (SkinnedMesh.getVertexPosition: morph targets, then the bones, then the
// object's world matrix), with three's AnimationMixer playing the clip and setTime(t).
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// FileLoader reports progress while it fetches the inlined buffers; node has no ProgressEvent.
globalThis.ProgressEvent ??= class extends Event {
  constructor(type, init = {}) { super(type); Object.assign(this, init); }
};

// Positions only: images, textures and samplers are removed before parsing (no DOM in node).
function stripTextures(json) {
  delete json.images; delete json.textures; delete json.samplers;
  for (const m of json.materials ?? []) {
    delete m.normalTexture; delete m.occlusionTexture; delete m.emissiveTexture; delete m.extensions;
    if (m.pbrMetallicRoughness) {
      delete m.pbrMetallicRoughness.baseColorTexture; delete m.pbrMetallicRoughness.metallicRoughnessTexture;
    }
  }
  return json;
}

// The document as JSON with every buffer inlined (node's fetch reads no file: URLs).
function readDocument(file) {
  const data = fs.readFileSync(file);
  let json, bin = null;
  if (data.readUInt32LE(0) === 0x46546c67) { // 'glTF'
    const jsonLength = data.readUInt32LE(12);
    json = JSON.parse(data.subarray(20, 20 + jsonLength).toString('utf8'));
    const at = 20 + jsonLength;
    if (at < data.length) bin = data.subarray(at + 8, at + 8 + data.readUInt32LE(at));
  } else {
    json = JSON.parse(data.toString('utf8'));
  }
  for (const b of json.buffers ?? []) {
    const bytes = b.uri === undefined ? bin
      : b.uri.startsWith('data:') ? null : fs.readFileSync(path.join(path.dirname(file), decodeURI(b.uri)));
    if (bytes) b.uri = 'data:application/octet-stream;base64,' + bytes.toString('base64');
  }
  return stripTextures(json);
}

const [model, prefix, clipName, ...rest] = process.argv.slice(2);
const times = rest.filter((a) => !a.startsWith('w:'));
const overrides = rest.filter((a) => a.startsWith('w:')).map((a) => a.slice(2).split(':').map(Number));
const gltf = await new GLTFLoader().parseAsync(JSON.stringify(readDocument(model)), '');
const root = gltf.scene;
// CLIP_NAME: a name, or #i for the i-th animation (names differ between loaders when absent)
const clip = clipName.startsWith('#') ? gltf.animations[Number(clipName.slice(1))] ?? null
  : gltf.animations.find((c) => c.name === clipName) ?? null;
const mixer = new THREE.AnimationMixer(root);
if (clip) mixer.clipAction(clip).play();

const assoc = gltf.parser.associations;
const meshes = [];
root.traverse((o) => { if (o.isMesh) meshes.push(o); });
const info = { times: times.map(Number), clips: gltf.animations.map((c) => c.name), meshes: [] };
for (const mesh of meshes) {
  const a = assoc.get(mesh) ?? {};
  let node = a.nodes, up = mesh.parent;
  while (node === undefined && up) { node = assoc.get(up)?.nodes; up = up.parent; }
  info.meshes.push({ node, mesh: a.meshes, primitive: a.primitives ?? 0,
                     vertices: mesh.geometry.getAttribute('position').count, skinned: !!mesh.isSkinnedMesh });
}
const chunks = [];
const v = new THREE.Vector3();
for (const t of info.times) {
  mixer.setTime(t);
  for (const [node, target, weight] of overrides) {
    meshes.forEach((m, i) => { if (info.meshes[i].node === node) m.morphTargetInfluences[target] = weight; });
  }
  root.updateMatrixWorld(true);
  for (const mesh of meshes) {
    if (mesh.isSkinnedMesh) mesh.skeleton.update();
    const count = mesh.geometry.getAttribute('position').count;
    const out = new Float32Array(count * 3);
    for (let i = 0; i < count; i++) {
      mesh.getVertexPosition(i, v);
      v.applyMatrix4(mesh.matrixWorld);
      out[3 * i] = v.x; out[3 * i + 1] = v.y; out[3 * i + 2] = v.z;
    }
    chunks.push(out);
  }
}
fs.writeFileSync(prefix + '.json', JSON.stringify(info));
fs.writeFileSync(prefix + '.bin', Buffer.concat(chunks.map((c) => Buffer.from(c.buffer))));
