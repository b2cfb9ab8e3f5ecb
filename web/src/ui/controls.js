// Mouse and keyboard camera controls, ParaView-like:
//   left drag: rotate (orbit the target; in fly mode: look around)   shift+left or middle: pan
//   right drag or wheel: zoom                                          W/A/S/D: fly, Q/E: down/up
//   shift: fly faster   R: reset   X/Y/Z: view along +axis, with shift: along -axis   F: orbit/fly
// Fly speed follows the scene size. Calls onChange() after every camera change, and onClick(x,
// y) (CSS pixels in the canvas) for a left press released where it started (the probe tools).

const CLICK_SLOP_PX = 4;

const ROTATE_PER_PX = 0.005;  // radians per pixel
const ZOOM_PER_PX = 0.005;
const ZOOM_PER_WHEEL = 0.0015;

export function attachControls(canvas, camera, {sceneSize, onChange, onKey, onClick}) {
  let drag = null;
  let flyMode = false;
  const keys = new Set();
  let fast = false;
  let lastT = null;

  const down = (ev) => {
    canvas.focus();
    const button = ev.button === 0 && ev.shiftKey ? 1 : ev.button;
    drag = {button, x: ev.clientX, y: ev.clientY, x0: ev.clientX, y0: ev.clientY, moved: false};
    canvas.setPointerCapture?.(ev.pointerId);
    ev.preventDefault();
  };
  const move = (ev) => {
    if (!drag) return;
    const dx = ev.clientX - drag.x;
    const dy = ev.clientY - drag.y;
    if (!drag.moved && Math.hypot(ev.clientX - drag.x0, ev.clientY - drag.y0) < CLICK_SLOP_PX) return;
    drag.moved = true;
    drag.x = ev.clientX;
    drag.y = ev.clientY;
    const h = canvas.clientHeight || 1;
    if (drag.button === 0) {
      if (flyMode)
        camera.look(dx * ROTATE_PER_PX, -dy * ROTATE_PER_PX);
      else
        camera.orbit(dx * ROTATE_PER_PX, dy * ROTATE_PER_PX);
    } else if (drag.button === 1) {
      camera.pan(dx / h, dy / h);
    } else if (drag.button === 2) {
      camera.dolly(Math.exp(dy * ZOOM_PER_PX));
    }
    onChange();
  };
  const up = (ev) => {
    const click = drag && drag.button === 0 && !drag.moved;
    drag = null;
    canvas.releasePointerCapture?.(ev.pointerId);
    if (click && onClick) {
      const r = canvas.getBoundingClientRect();
      onClick(ev.clientX - r.left, ev.clientY - r.top);
    }
  };
  const wheel = (ev) => {
    camera.dolly(Math.exp(ev.deltaY * ZOOM_PER_WHEEL));
    onChange();
    ev.preventDefault();
  };
  const keydown = (ev) => {
    if (ev.target !== canvas && ev.target !== document.body) return;  // typing in the panel
    const k = ev.key.toLowerCase();
    fast = ev.shiftKey;
    if (k.length === 1 && 'wasdqe'.includes(k)) {
      keys.add(k);
      if (lastT === null) requestAnimationFrame(flyStep);
      return;
    }
    if (k === 'f') flyMode = !flyMode;
    onKey?.(k, ev.shiftKey);
  };
  const keyup = (ev) => {
    fast = ev.shiftKey;
    keys.delete(ev.key.toLowerCase());
  };

  // WASD: continuous motion while held, scaled by frame time so speed is independent of fps.
  function flyStep(t) {
    if (keys.size === 0) {
      lastT = null;
      return;
    }
    const dt = lastT === null ? 1 / 60 : Math.min(0.1, (t - lastT) / 1000);
    lastT = t;
    const speed = sceneSize() * 0.25 * dt * (fast ? 4 : 1);
    const f = (keys.has('w') ? 1 : 0) - (keys.has('s') ? 1 : 0);
    const r = (keys.has('d') ? 1 : 0) - (keys.has('a') ? 1 : 0);
    const u = (keys.has('e') ? 1 : 0) - (keys.has('q') ? 1 : 0);
    camera.fly(f * speed, r * speed, u * speed);
    onChange();
    requestAnimationFrame(flyStep);
  }

  canvas.tabIndex = 0;
  canvas.addEventListener('pointerdown', down);
  canvas.addEventListener('pointermove', move);
  canvas.addEventListener('pointerup', up);
  canvas.addEventListener('pointercancel', up);
  canvas.addEventListener('wheel', wheel, {passive: false});
  canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());
  window.addEventListener('keydown', keydown);
  window.addEventListener('keyup', keyup);
  return {
    get flyMode() {
      return flyMode;
    },
    set flyMode(v) {
      flyMode = !!v;
    },
    dispose() {
      canvas.removeEventListener('pointerdown', down);
      canvas.removeEventListener('pointermove', move);
      canvas.removeEventListener('pointerup', up);
      canvas.removeEventListener('pointercancel', up);
      canvas.removeEventListener('wheel', wheel);
      window.removeEventListener('keydown', keydown);
      window.removeEventListener('keyup', keyup);
    },
  };
}
