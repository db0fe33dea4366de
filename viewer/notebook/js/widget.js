// The notebook widget's front end (anywidget's render({model, el})): three.js draws the baked glTF.
//
// Two drivers, chosen by the "driver" trait:
//   "browser": the glTF's clips play in three's AnimationMixer at the display's rate; nothing goes
//              back to the kernel while it plays (the time trait is sent on scrub and pause only);
//   "python":  the kernel streams bone palettes ("palette": float32, column-major 4x4 per skin
//              joint, skin after skin) and morph weights; each bone's world is palette x bind.
// Bundled with three.js by tools/build_notebook_js.mjs (esbuild); no CDN at run time.
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const SPEEDS = [0.1, 0.25, 0.5, 1, 1.5, 2, 4];
const LOOPS = { loop: THREE.LoopRepeat, once: THREE.LoopOnce, pingpong: THREE.LoopPingPong };

function bytesOf(value) {
  if (!value) return new Uint8Array(0);
  if (value instanceof ArrayBuffer) return new Uint8Array(value);
  if (ArrayBuffer.isView(value)) return new Uint8Array(value.buffer, value.byteOffset, value.byteLength);
  return new Uint8Array(0);
}

function floatsOf(value) {
  const bytes = bytesOf(value);
  return new Float32Array(bytes.slice().buffer, 0, bytes.byteLength >> 2);
}

/** Free what an object tree holds on the GPU: geometries, materials, their textures, bone textures. */
function disposeTree(root) {
  if (!root) return;
  root.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    const materials = Array.isArray(o.material) ? o.material : o.material ? [o.material] : [];
    for (const material of materials) {
      for (const value of Object.values(material)) {
        if (!value || !value.isTexture) continue;
        value.dispose();
        if (value.image && typeof value.image.close === "function") value.image.close(); // an ImageBitmap
      }
      material.dispose();
    }
    if (o.isSkinnedMesh && o.skeleton) o.skeleton.dispose();
  });
}

function element(tag, attrs = {}, parent = null) {
  const el = document.createElement(tag);
  Object.assign(el, attrs);
  if (parent) parent.appendChild(el);
  return el;
}

/** The controls under the picture: play / pause, the scrubber, time, clip, speed, skeleton. */
class Controls {
  constructor(root) {
    const bar = element("div", { className: "viewer-bar" }, root);
    bar.style.cssText = "display:flex;gap:6px;align-items:center;font:12px sans-serif;padding:4px 0";
    this.play = element("button", { className: "viewer-play", textContent: "Pause" }, bar);
    this.scrub = element("input", { className: "viewer-scrub", type: "range", min: 0, max: 1, step: "any" }, bar);
    this.scrub.style.flex = "1";
    this.label = element("span", { className: "viewer-time", textContent: "0.00 s" }, bar);
    this.clip = element("select", { className: "viewer-clip", title: "clip" }, bar);
    this.speed = element("select", { className: "viewer-speed", title: "speed" }, bar);
    for (const s of SPEEDS) element("option", { value: String(s), textContent: `${s}x` }, this.speed);
    const box = element("label", { textContent: " skeleton" }, bar);
    this.skeleton = element("input", { className: "viewer-skeleton", type: "checkbox" });
    box.prepend(this.skeleton);
  }

  show(view) {
    const m = view.model;
    this.play.textContent = m.get("playing") ? "Pause" : "Play";
    const clip = view.clipInfo();
    this.scrub.min = clip.start;
    this.scrub.max = Math.max(clip.end, clip.start + 1e-6);
    this.scrub.value = view.time;
    this.label.textContent = `${view.time.toFixed(2)} s`;
    this.speed.value = String(m.get("speed"));
    this.skeleton.checked = m.get("skeleton");
  }

  fillClips(clips, current) {
    this.clip.replaceChildren();
    for (const c of clips) element("option", { value: c.name, textContent: c.name || "(unnamed)" }, this.clip);
    this.clip.value = current;
  }
}

/** One widget's scene: renderer, camera, the loaded glTF, its mixer, and the two drivers. */
class View {
  constructor(model, el) {
    this.model = model;
    this.time = model.get("time");
    this.root = element("div", { className: "viewer-widget" }, el);
    this.canvas = element("canvas", { className: "viewer-canvas" }, this.root);
    this.canvas.style.display = "block";
    this.controls = new Controls(this.root);
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera();
    this.orbit = new OrbitControls(this.camera, this.canvas);
    this.orbit.addEventListener("change", () => { this.dirty = true; });
    this.clock = new THREE.Clock();
    this.lights();
    this.resize();
    this.placeCamera();
    this.dirty = true;
    this.ready = false;
    this.error = null;
  }

  lights() {
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x444450, 2.0));
    const key = new THREE.DirectionalLight(0xffffff, 2.0);
    key.position.set(1, 2, 3);
    this.scene.add(key);
    this.scene.background = new THREE.Color(this.model.get("background"));
  }

  resize() {
    this.renderer.setSize(this.model.get("width"), this.model.get("height"));
    this.root.style.cssText = `display:inline-block;width:${this.model.get("width")}px`;
    this.camera.aspect = this.model.get("width") / this.model.get("height");
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  placeCamera() {
    const c = this.model.get("camera");
    if (!c || !c.eye) return;
    Object.assign(this.camera, { fov: c.fov, near: c.near, far: c.far });
    this.camera.position.fromArray(c.eye);
    this.orbit.target.fromArray(c.target);
    this.camera.lookAt(this.orbit.target);
    this.camera.updateProjectionMatrix();
    this.orbit.update();
    if (this.grid) { this.scene.remove(this.grid); disposeTree(this.grid); }
    const size = Math.max(c.extent || 1, 1e-3) * 3;
    this.grid = new THREE.GridHelper(size, 20, 0x888888, 0x555555);
    this.grid.position.y = c.floor || 0;
    this.grid.visible = this.model.get("ground");
    this.scene.add(this.grid);
    this.dirty = true;
  }

  async load() {
    const bytes = bytesOf(this.model.get("glb"));
    const n = (this.loads = (this.loads || 0) + 1);
    const gltf = await new GLTFLoader().parseAsync(bytes.slice().buffer, "");
    if (this.disposed || n !== this.loads) { disposeTree(gltf.scene); return; } // gone, or a newer glb
    this.dropModel();
    this.gltf = gltf;
    this.scene.add(gltf.scene);
    this.indexNodes(gltf);
    this.helper = new THREE.SkeletonHelper(gltf.scene);
    this.helper.material.depthTest = false;
    this.helper.visible = this.model.get("skeleton");
    this.scene.add(this.helper);
    this.mixer = new THREE.AnimationMixer(gltf.scene);
    this.controls.fillClips(this.model.get("clips"), this.model.get("clip"));
    this.selectClip();
    this.applyDriver();
    this.ready = true;
  }

  /** Take the loaded glTF and its skeleton overlay out of the scene and free them. */
  dropModel() {
    if (this.mixer) { this.mixer.stopAllAction(); this.mixer.uncacheRoot(this.gltf.scene); }
    this.action = null;
    if (this.gltf) { this.scene.remove(this.gltf.scene); disposeTree(this.gltf.scene); }
    if (this.helper) { this.scene.remove(this.helper); disposeTree(this.helper); }
    this.gltf = this.helper = this.mixer = null;
  }

  /** The clip's place on the engine's timeline: start, end (its last key) and length = end - start. */
  clipInfo() {
    const name = this.model.get("clip");
    return this.model.get("clips").find((c) => c.name === name) || { name, start: 0, end: 0, length: 0 };
  }

  selectClip() {
    if (this.action) this.action.stop();
    const name = this.model.get("clip");
    const clip = this.gltf.animations.find((a) => a.name === name) || this.gltf.animations[0];
    this.action = clip ? this.mixer.clipAction(clip) : null;
    if (this.action) {
      this.action.setLoop(LOOPS[this.model.get("loop")] || THREE.LoopRepeat, Infinity);
      this.action.clampWhenFinished = true;
      this.action.play();
    }
    this.seek(this.time);
  }

  /** Show playback time t (the engine's time: the clip's start + the baked clip's time). */
  seek(t) {
    this.time = t;
    if (this.action && this.model.get("driver") === "browser") {
      const clip = this.clipInfo();
      let local = t - clip.start;
      const d = clip.length;
      const mode = this.model.get("loop");
      if (d > 0 && mode === "loop") local = ((local % d) + d) % d;
      else if (d > 0 && mode === "pingpong") { local = ((local % (2 * d)) + 2 * d) % (2 * d); if (local > d) local = 2 * d - local; }
      else local = Math.min(Math.max(local, 0), d);
      this.action.time = local;
      this.action.paused = false;
      this.action.enabled = true;
      this.mixer.update(0);
    }
    this.dirty = true;
  }

  /** glTF node index -> object, and each bone's bind world (the inverse of its inverse bind). */
  indexNodes(gltf) {
    this.nodes = new Map();
    this.bindWorld = new Map();
    gltf.scene.traverse((o) => {
      const ref = gltf.parser.associations.get(o);
      if (ref && ref.nodes !== undefined && !this.nodes.has(ref.nodes)) this.nodes.set(ref.nodes, o);
      if (!o.isSkinnedMesh) return;
      o.skeleton.bones.forEach((bone, i) => {
        if (!this.bindWorld.has(bone)) this.bindWorld.set(bone, o.skeleton.boneInverses[i].clone().invert());
      });
    });
  }

  /** Python drives: each skin joint's world = its palette matrix x its bind world. */
  applyPalette() {
    const pal = floatsOf(this.model.get("palette"));
    if (!this.nodes) return;
    this.applyMorph(); // a mesh with morph targets and no skin has an empty palette: its weights still move
    if (pal.length === 0) return;
    const m = new THREE.Matrix4();
    let k = 0;
    for (const joints of this.model.get("skins")) {
      for (const j of joints) {
        const bone = this.nodes.get(j);
        if (k + 16 > pal.length) break;
        if (bone && this.bindWorld.has(bone)) bone.matrixWorld.multiplyMatrices(m.fromArray(pal, k), this.bindWorld.get(bone));
        k += 16;
      }
    }
    this.dirty = true;
  }

  /** Python drives: the streamed morph weights, mesh after mesh in the glTF's order. */
  applyMorph() {
    if (!this.gltf) return;
    this.dirty = true;
    const w = floatsOf(this.model.get("morph"));
    let k = 0;
    this.gltf.scene.traverse((o) => {
      if (!o.morphTargetInfluences) return;
      for (let i = 0; i < o.morphTargetInfluences.length && k < w.length; i++) o.morphTargetInfluences[i] = w[k++];
    });
  }

  applyDriver() {
    const python = this.model.get("driver") === "python";
    for (const bone of this.bindWorld.keys()) bone.matrixWorldAutoUpdate = !python;
    if (python) this.applyPalette();
    else this.seek(this.time);
  }

  frame() {
    const dt = this.clock.getDelta();
    const m = this.model;
    if (this.ready && m.get("driver") === "browser" && m.get("playing") && this.action) {
      this.mixer.update(dt * m.get("speed"));
      const clip = this.clipInfo();
      this.time = clip.start + this.action.time;
      this.dirty = true;
    }
    if (this.dirty) {
      this.controls.show(this);
      this.renderer.render(this.scene, this.camera);
      this.dirty = false;
    }
  }

  /** Free the GPU side: the model, the grid, the renderer, and the WebGL context itself (a page has
   * only so many; each re-rendered cell would use one up). */
  dispose() {
    this.disposed = true;
    this.dropModel();
    if (this.grid) { this.scene.remove(this.grid); disposeTree(this.grid); this.grid = null; }
    this.orbit.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
  }
}

/** Keep the kernel's traits and the view in step, both ways; returns what unhooks the model's side. */
function connect(view) {
  const m = view.model;
  const send = (key, value) => { m.set(key, value); m.save_changes(); };
  const c = view.controls;
  c.play.onclick = () => { send("playing", !m.get("playing")); if (!m.get("playing")) send("time", view.time); };
  let last = 0;
  c.scrub.oninput = () => {
    view.seek(Number(c.scrub.value));
    const now = performance.now();
    if (now - last > 50) { last = now; send("time", view.time); }
  };
  c.scrub.onchange = () => send("time", view.time);
  c.clip.onchange = () => send("clip", c.clip.value);
  c.speed.onchange = () => send("speed", Number(c.speed.value));
  c.skeleton.onchange = () => send("skeleton", c.skeleton.checked);
  const handlers = [];
  const on = (key, fn) => { handlers.push([`change:${key}`, fn]); m.on(`change:${key}`, fn); };
  on("time", () => { if (Math.abs(m.get("time") - view.time) > 1e-9) view.seek(m.get("time")); });
  on("clip", () => view.selectClip());
  on("loop", () => view.selectClip());
  on("skeleton", () => { view.helper.visible = m.get("skeleton"); view.dirty = true; });
  on("ground", () => { view.grid.visible = m.get("ground"); view.dirty = true; });
  on("palette", () => view.applyPalette());
  on("morph", () => { if (m.get("driver") === "python") view.applyMorph(); }); // unchanged palettes send none
  on("driver", () => view.applyDriver());
  on("camera", () => view.placeCamera());
  on("glb", () => view.load());
  on("playing", () => { view.dirty = true; });
  for (const k of ["width", "height"]) on(k, () => view.resize());
  return () => { for (const [event, fn] of handlers) m.off(event, fn); };
}

async function render({ model, el }) {
  const view = new View(model, el);
  const unhook = connect(view);
  let running = true;
  const loop = () => { if (!running) return; view.frame(); requestAnimationFrame(loop); };
  try {
    await view.load();
  } catch (e) {
    view.error = String(e);
    unhook();
    view.dispose();
    element("pre", { textContent: `viewer: ${e}` }, view.root);
    throw e;
  }
  requestAnimationFrame(loop);
  (globalThis.__viewerViews ||= []).push(view);
  // the kernel's player streams only while some view shows the widget (a re-run cell removes this one)
  const id = Math.random().toString(36).slice(2);
  const tell = (open) => { try { model.send({ event: "view", id, open }); } catch (e) { /* comm gone */ } };
  tell(true);
  return () => {
    running = false;
    tell(false);
    unhook();
    view.dispose();
    globalThis.__viewerViews = globalThis.__viewerViews.filter((v) => v !== view);
  };
}

export default { render };
