// Validates a .gltf (with its external buffers) with the Khronos glTF-Validator and prints
// the report's issue counts and messages as JSON. Exit code 0 when it ran, whatever it found.
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import validator from "gltf-validator";

const file = process.argv[2];
const dir = dirname(file);
const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
  uri: file,
  externalResourceFunction: (uri) =>
    Promise.resolve(new Uint8Array(readFileSync(join(dir, decodeURIComponent(uri))))),
});
console.log(JSON.stringify({
  errors: report.issues.numErrors,
  warnings: report.issues.numWarnings,
  infos: report.issues.numInfos,
  hints: report.issues.numHints,
  messages: report.issues.messages,
}, null, 1));
