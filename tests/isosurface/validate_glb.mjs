// Runs the Khronos glTF validator (npm gltf-validator, installed in web/node_modules by
// scripts/setup.sh) on each GLB named on the command line. Prints one JSON line per file
// (errors, warnings, infos, the messages) and exits 1 when any file has an error or a warning.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../web/package.json'));
const validator = require('gltf-validator');

let bad = 0;
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 50,
    externalResourceFunction: (uri) => Promise.reject(new Error(`no external resource ${uri}`)),
  });
  const { numErrors, numWarnings, numInfos, messages } = report.issues;
  if (numErrors > 0 || numWarnings > 0) bad += 1;
  console.log(JSON.stringify({ file, numErrors, numWarnings, numInfos, messages }));
}
process.exit(bad ? 1 : 0);
