// The text overlays over the canvas: stats (top left), a loading indicator, the list of missing
// tiles, and an error banner. Plain DOM, no framework.

const MB = 1 << 20;
const fmtMB = (b) => (Number.isFinite(b) ? `${(b / MB).toFixed(1)} MB` : '∞');

export function createOverlay(root) {
  const el = (cls) => {
    const d = document.createElement('div');
    d.className = cls;
    root.appendChild(d);
    return d;
  };
  const stats = el('cfd-stats');
  const loading = el('cfd-loading');
  const missing = el('cfd-missing');
  const banner = el('cfd-banner');
  banner.hidden = true;
  loading.hidden = true;
  missing.hidden = true;
  banner.addEventListener('click', () => {
    banner.hidden = true;
  });

  return {
    /** s: window.cfdtiles.stats() */
    update(s) {
      if (!s.dataset) {
        stats.textContent = '';
        return;
      }
      const t = s.tiles.byState;
      stats.textContent = [
        `${s.dataset} · ${s.quantity} · ${s.mode} · ${s.strategy}`,
        `drawn ${s.drawn} regions  lod ${s.drawnByLod.map((n, l) => (n ? `${l}:${n}` : '')).filter(Boolean).join(' ')}`,
        `tiles  gpu ${t.gpu}  decoded ${t.decoded}  fetching ${t.fetching}  queued ${t.queued}  failed ${t.failed}`,
        `GPU ${fmtMB(s.gpuBytes)} / ${fmtMB(s.gpuBudget)}   CPU ${fmtMB(s.cpuBytes)} / ${fmtMB(s.cpuBudget)}`,
        `fetched ${fmtMB(s.bytesFetched)} in ${s.requests} requests, ${s.cancelled} cancelled, ${s.retries} retries`,
        `frame ${s.frameMs.toFixed(1)} ms  scheduler ${s.schedulerMs.toFixed(2)} ms${
            s.refused ? `  refused by budget ${s.refused}` : ''}`,
      ].join('\n');
      const busy = t.queued + t.fetching + t.decoded;
      loading.hidden = busy === 0;
      loading.textContent = busy ? `loading ${busy} tile${busy > 1 ? 's' : ''}…` : '';
      const m = s.missing;
      missing.hidden = m.length === 0;
      if (m.length) {
        const lines = m.slice(0, 5).map((x) => {
          const when = x.permanent ? 'not retried' : `retry in ${Math.ceil(x.retryInMs / 1000)} s`;
          return `${x.key.region}/${x.key.quantity}/lod ${x.key.lod}: ${x.error} (${when})`;
        });
        if (m.length > 5) lines.push(`… and ${m.length - 5} more`);
        missing.textContent = `missing ${m.length} tile${m.length > 1 ? 's' : ''}:\n${lines.join('\n')}`;
      }
    },
    error(message) {
      banner.textContent = message;
      banner.hidden = !message;
    },
  };
}
