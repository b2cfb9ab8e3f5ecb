// Runs every web test: test/**/*.test.mjs (unit tests of web/src/core and web/src/render, and the
// browser tests) with Node's built-in runner. Listing the files here instead of passing a folder
// to `node --test` behaves the same on Node 18, 20 and 22 and skips helper modules (fixtures,
// harnesses, the browser launcher) that live beside the tests.
//   node scripts/run-tests.mjs [folder...]    default: test
import {spawnSync} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dirs = process.argv.length > 2 ? process.argv.slice(2) : ['test'];

function collect(dir, out) {
  if (!fs.existsSync(dir)) return out;
  for (const ent of fs.readdirSync(dir, {withFileTypes: true}).sort((a, b) => a.name.localeCompare(b.name))) {
    const p = path.join(dir, ent.name);
    if (ent.isDirectory())
      collect(p, out);
    else if (ent.name.endsWith('.test.mjs'))
      out.push(p);
  }
  return out;
}

const files = dirs.flatMap((d) => collect(path.resolve(root, d), []));
if (files.length === 0) {
  console.error(`run-tests: no *.test.mjs under ${dirs.join(', ')}`);
  process.exit(1);
}
const r = spawnSync(process.execPath, ['--test', ...files], {stdio: 'inherit', cwd: root});
process.exit(r.status ?? 1);
