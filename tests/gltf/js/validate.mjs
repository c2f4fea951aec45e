// Khronos' glTF-Validator (npm gltf-validator, Node API) over GLB files: prints one JSON
// object per file, {file, errors, warnings, infos, hints, messages: [{code, severity,
// message, pointer}]}, on one line each. Exit status 0 when every file was read.
// Usage: node validate.mjs FILE.glb...
import { readFile } from "node:fs/promises";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");
const severities = ["error", "warning", "info", "hint"];

let failed = false;
for (const file of process.argv.slice(2)) {
  try {
    const bytes = new Uint8Array(await readFile(file));
    const report = await validator.validateBytes(bytes, { maxIssues: 0, format: "glb" });
    const issues = report.issues;
    console.log(JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages: issues.messages.map((m) => ({
        code: m.code, severity: severities[m.severity] ?? String(m.severity), message: m.message, pointer: m.pointer ?? "",
      })),
    }));
  } catch (e) {
    console.log(JSON.stringify({ file, error: String(e) }));
    failed = true;
  }
}
process.exit(failed ? 1 : 0);
