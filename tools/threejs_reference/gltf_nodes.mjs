// three.js's GLTFLoader as an independent glTF reader: every node's world matrix at given times.
//   node gltf_nodes.mjs MODEL.glb OUT_PREFIX CLIP_NAME T0 [T1 ...]
// Writes OUT_PREFIX.json (node count, clip names, times) and OUT_PREFIX.bin: per time, per glTF
// node index, its world matrix (16 float32, three.js's column-major order).
import fs from 'node:fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// Headless: images are not decoded (poses only), no DOM.
globalThis.self = globalThis;
THREE.ImageLoader.prototype.load = function (url, onLoad) { const img = { width: 1, height: 1 }; if (onLoad) setTimeout(() => onLoad(img), 0); return img; };

const [model, prefix, clipName, ...times] = process.argv.slice(2);
const data = fs.readFileSync(model);
new GLTFLoader().parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), '', (gltf) => {
  const root = gltf.scene;
  const clip = gltf.animations.find((c) => c.name === clipName) ?? null;
  const mixer = new THREE.AnimationMixer(root);
  if (clip) mixer.clipAction(clip).play();
  const byNode = [];
  root.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a && a.nodes !== undefined && byNode[a.nodes] === undefined) byNode[a.nodes] = o;
  });
  const count = gltf.parser.json.nodes.length;
  const out = new Float32Array(times.length * count * 16);
  times.map(Number).forEach((t, k) => {
    mixer.setTime(t);
    root.updateMatrixWorld(true);
    for (let n = 0; n < count; n++) {
      const o = byNode[n];
      if (o) out.set(o.matrixWorld.elements, (k * count + n) * 16);
    }
  });
  fs.writeFileSync(prefix + '.json', JSON.stringify({ nodes: count, clips: gltf.animations.map((c) => c.name),
    found: byNode.filter((o) => o).length, times: times.map(Number) }));
  fs.writeFileSync(prefix + '.bin', Buffer.from(out.buffer));
}, (e) => { console.error(String(e)); process.exit(1); });
