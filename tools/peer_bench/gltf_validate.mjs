// The Khronos glTF-Validator (npm gltf-validator) over every file named on the command line, in one
// node process, external resources read from beside each file. Prints one JSON line: files, seconds,
// and how many had errors.
import { createRequire } from "node:module";
import { readFile } from "node:fs/promises";
import path from "node:path";

const require = createRequire(path.join(process.env.PEER_BENCH_DIR || "/tmp/viewer-peer-bench", "gltfv", "x.js"));
const validator = require("gltf-validator");

const files = process.argv.slice(2);
const t0 = performance.now();
let withErrors = 0;
for (const file of files) {
  const data = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(data, {
    uri: file,
    externalResourceFunction: (uri) => readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))
      .then((b) => new Uint8Array(b)),
  });
  if (report.issues.numErrors) withErrors += 1;
}
console.log(JSON.stringify({ files: files.length, seconds: (performance.now() - t0) / 1000, with_errors: withErrors }));
