// Runs nginx (Debian nginx-light) as the current user on 127.0.0.1 with one of the example
// configs of docker/nginx/ used as-is: a wrapper nginx.conf in a temp prefix includes the
// example at http level, after the deployment values the example's header lists (listen port,
// paths, upstream) are replaced. Each value must occur exactly once outside comments, so an
// edit of the example that the test no longer matches fails loudly instead of testing a copy.
//
//   const why = missingNginx();   // null, or why the nginx tests must skip
//   const n = await startNginx('static-pack.conf', {'/srv/cfdtiles/web': dir, ...});  // {url, port, log(), close()}
//   (the 'listen 80;' value is filled in by startNginx itself; '@PREFIX@' in a value is nginx's temp prefix)
import {spawn} from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

import {WEB_DIR} from '../browser/launch.mjs';

export const NGINX = process.env.CFDTILES_NGINX || '/usr/sbin/nginx';
export const CONF_DIR = path.resolve(WEB_DIR, '../docker/nginx');

export function missingNginx() {
  if (!fs.existsSync(NGINX)) return `no nginx at ${NGINX} (apt-get install nginx-light, or set CFDTILES_NGINX)`;
  return null;
}

/** Replaces each key of `values` (exactly one occurrence outside comment lines) in conf text. */
export function fillTemplate(text, values, what) {
  const lines = text.split('\n');
  for (const [from, to] of Object.entries(values)) {
    let hits = 0;
    for (let i = 0; i < lines.length; ++i) {
      if (lines[i].trimStart().startsWith('#')) continue;
      const parts = lines[i].split(from);
      hits += parts.length - 1;
      lines[i] = parts.join(to);
    }
    if (hits !== 1) throw new Error(`${what}: '${from}' occurs ${hits} times outside comments, expected once`);
  }
  return lines.join('\n');
}

/** A port that was free a moment ago (nginx cannot report the port it got for 0). */
function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const {port} = s.address();
      s.close(() => resolve(port));
    });
  });
}

function waitListening(port, child, timeoutMs) {
  const t0 = Date.now();
  return new Promise((resolve, reject) => {
    const attempt = () => {
      if (child.exitCode !== null) return reject(new Error(`nginx exited (${child.exitCode})`));
      const c = net.connect(port, '127.0.0.1');
      c.once('connect', () => {
        c.destroy();
        resolve();
      });
      c.once('error', () => {
        c.destroy();
        if (Date.now() - t0 > timeoutMs)
          return reject(new Error(`nginx not listening on ${port} after ${timeoutMs} ms`));
        setTimeout(attempt, 50);
      });
    };
    attempt();
  });
}

/**
 * Starts nginx with docker/nginx/<confName>, values replaced; the listen port is chosen here.
 * @returns {{url, port, prefix, log(): string[] access log lines, close(): Promise}}
 */
export async function startNginx(confName, values, {timeoutMs = 10000} = {}) {
  const example = fs.readFileSync(path.join(CONF_DIR, confName), 'utf8');
  for (let tries = 0;; ++tries) {
    const prefix = fs.mkdtempSync(path.join(os.tmpdir(), 'cfdtiles-nginx-'));
    const port = await freePort();
    const filled = Object.fromEntries(Object.entries(values).map(([k, v]) => [k, v.replaceAll('@PREFIX@', prefix)]));
    const body = fillTemplate(example, {...filled, 'listen 80;': `listen 127.0.0.1:${port};`}, confName);
    fs.writeFileSync(path.join(prefix, 'site.conf'), body);
    for (const d of ['client', 'proxy', 'fastcgi', 'uwsgi', 'scgi']) fs.mkdirSync(path.join(prefix, d));
    // As root, nginx would run its workers as 'nobody', who cannot read the test's 0700 temp dirs.
    const user = process.getuid && process.getuid() === 0 ? 'user root root;' : '';
    fs.writeFileSync(path.join(prefix, 'nginx.conf'), `${user}
worker_processes 1;
error_log ${prefix}/error.log warn;
events { worker_connections 256; }
http {
  access_log ${prefix}/access.log;
  client_body_temp_path ${prefix}/client;
  proxy_temp_path ${prefix}/proxy;
  fastcgi_temp_path ${prefix}/fastcgi;
  uwsgi_temp_path ${prefix}/uwsgi;
  scgi_temp_path ${prefix}/scgi;
  include /etc/nginx/mime.types;
  include ${prefix}/site.conf;
}
`);
    const child = spawn(
        NGINX,
        [
          '-p', prefix, '-e', `${prefix}/error.log`, '-c', `${prefix}/nginx.conf`, '-g',
          `daemon off; pid ${prefix}/nginx.pid;`
        ],
        {stdio: ['ignore', 'ignore', 'pipe']});
    let stderr = '';
    child.stderr.on('data', (d) => {
      stderr += d;
    });
    const exited = new Promise((resolve) => child.once('exit', resolve));
    try {
      await waitListening(port, child, timeoutMs);
    } catch (e) {
      child.kill('SIGKILL');
      await exited;
      const err = fs.existsSync(`${prefix}/error.log`) ? fs.readFileSync(`${prefix}/error.log`, 'utf8') : '';
      fs.rmSync(prefix, {recursive: true, force: true});
      // Someone took the port between freePort() and nginx's bind: try another.
      if (tries < 3 && /Address already in use/.test(stderr + err)) continue;
      throw new Error(`${e.message}: ${(stderr + err).trim().slice(-2000)}`);
    }
    return {
      url: `http://127.0.0.1:${port}/`,
      port,
      prefix,
      log() {
        const p = `${prefix}/access.log`;
        return fs.existsSync(p) ? fs.readFileSync(p, 'utf8').split('\n').filter(Boolean) : [];
      },
      async close() {
        if (child.exitCode === null && child.signalCode === null) {
          child.kill('SIGQUIT');
          const t = setTimeout(() => child.kill('SIGKILL'), 5000);
          await exited;
          clearTimeout(t);
        }
        fs.rmSync(prefix, {recursive: true, force: true});
      },
    };
  }
}
