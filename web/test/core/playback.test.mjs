// Playback of a time series: a step every 1/speed seconds, only once the next time is loaded,
// a stall counted per step that had to wait, looping, no burst after a wait.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {DEFAULT_SPEED, Playback} from '../../src/core/playback.js';

test('steps at the speed, loops, and waits for the next time without bursting after', () => {
  const p = new Playback(3);
  assert.equal(p.speed, DEFAULT_SPEED);
  assert.equal(p.ahead, -1, 'nothing ahead while paused');
  assert.equal(p.tick(1000, true), -1);
  p.setSpeed(10);  // a step every 100 ms
  p.play(0);
  assert.equal(p.ahead, 1);
  assert.equal(p.tick(50, true), -1, 'not due yet');
  assert.equal(p.tick(100, true), 1);
  assert.equal(p.ahead, 2);
  assert.equal(p.tick(200, true), 2);
  assert.equal(p.tick(300, true), 0, 'loops to the first time');
  // Not loaded when due: it waits, counts one stall, and steps once the tiles are there.
  assert.equal(p.tick(400, false), -1);
  assert.equal(p.tick(450, false), -1);
  assert.equal(p.stalls, 1);
  assert.equal(p.tick(700, true), 1);
  assert.equal(p.tick(750, true), -1, 'the next step is a full period after the wait');
  assert.equal(p.tick(800, true), 2);
  assert.equal(p.steps, 5);
  p.pause();
  assert.equal(p.tick(2000, true), -1);
  assert.match(p.setSpeed(0), /speed/);
  p.seek(-1);
  assert.equal(p.time, 2);
  const single = new Playback(1);
  single.play(0);
  assert.equal(single.playing, false, 'one time: nothing to play');
});
