// Time-series playback in the real client (headless Chromium, SwiftShader) against the real
// cfdtiles-serve: a generated case of 10 times (cfdtiles-synth --times 10, 164k cells, regions of
// 25 m, LoDs 0-4, build --times all) plays from the default view. The first loop fetches each next
// time ahead while it plays; later loops find the tiles resident (they fit the budget). Prints, per
// speed asked for, the steps per second reached and the stalls (steps that had to wait for tiles)
// of the first loop and of the next ones. Not a test.
//   cd web && node ../bench/web/playback-bench.mjs [--speeds 5,10,20] [--mode iso|volume] [--size 640x480]
// On a software GPU the drawing bounds the step rate; a small --size shows what the client itself
// sustains.
const argv = process.argv.slice(2);
const opt = (k, d) => {
  const i = argv.indexOf(k);
  return i >= 0 ? argv[i + 1] : d;
};
const {launchBrowser, makeDataset, missingPrerequisites, startServer} = await import('../../web/test/browser/launch.mjs');
const why = missingPrerequisites();
if (why) {
  console.log(`skipped: ${why}`);
  process.exit(0);
}
const speeds = opt('--speeds', '5,10,20').split(',').map(Number);
const mode = opt('--mode', 'iso');
const [W, H] = opt('--size', '640x480').split('x').map(Number);
const TIMES = 10;

const ds = await makeDataset({
  name: 'series',
  synth: ['--cells', '80,64,32', '--buildings', '4', '--times', String(TIMES)],
  regionSize: 25,
  maxLod: 4,
  build: ['--times', 'all'],
});
const server = await startServer({datasetDirs: {series: ds.dir}});
const browser = await launchBrowser();
const rows = [];
for (const speed of speeds) {
  const page = await browser.newPage({viewport: {width: W, height: H}});
  await page.goto(`${server.url}?dataset=series&quantity=p&mode=${mode}`);
  await page.waitForFunction(() => window.cfdtiles, null, {timeout: 60000});
  await page.evaluate(() => window.cfdtiles.ready());
  const r = await page.evaluate(async ({speed, times}) => {
    const api = window.cfdtiles;
    const loop = async () => {
      const s0 = api.stats().playback;
      const t0 = performance.now();
      while (api.stats().playback.steps - s0.steps < times) await new Promise((res) => requestAnimationFrame(res));
      const s1 = api.stats().playback;
      return {seconds: (performance.now() - t0) / 1000, steps: s1.steps - s0.steps, stalls: s1.stalls - s0.stalls};
    };
    api.setSpeed(speed);
    api.play();
    const first = await loop();
    const next = await loop();
    const again = await loop();
    api.pause();
    const s = api.stats();
    return {first, next: {seconds: next.seconds + again.seconds, steps: next.steps + again.steps, stalls: next.stalls + again.stalls},
            requests: s.requests, gpuMB: s.gpuBytes / 2 ** 20, drawn: s.drawn};
  }, {speed, times: TIMES});
  rows.push({speed, ...r});
  await page.close();
}
await browser.close();
await server.close();
ds.cleanup();

console.log(`\nPlayback, ${TIMES} times, ${mode} of p, ${W} x ${H}, headless Chromium (SwiftShader):\n`);
console.log('| speed asked (steps/s) | first loop steps/s | stalls | next two loops steps/s | stalls | regions drawn | GPU MB | requests |');
console.log('|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  console.log(`| ${r.speed} | ${(r.first.steps / r.first.seconds).toFixed(1)} | ${r.first.stalls} | ${
      (r.next.steps / r.next.seconds).toFixed(1)} | ${r.next.stalls} | ${r.drawn} | ${r.gpuMB.toFixed(1)} | ${r.requests} |`);
}
