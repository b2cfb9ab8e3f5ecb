// Small WebGL2 helpers: program compilation with readable errors, uniform
// setters looked up by name, and render-target allocation.

export function compileProgram(gl, vsSource, fsSource, name) {
  const compile = (type, src) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
      const log = gl.getShaderInfoLog(s);
      gl.deleteShader(s);
      throw new Error(`${name}: ${type === gl.VERTEX_SHADER ? 'vertex' : 'fragment'} shader: ${log}`);
    }
    return s;
  };
  const vs = compile(gl.VERTEX_SHADER, vsSource);
  const fs = compile(gl.FRAGMENT_SHADER, fsSource);
  const program = gl.createProgram();
  gl.attachShader(program, vs);
  gl.attachShader(program, fs);
  gl.linkProgram(program);
  gl.deleteShader(vs);
  gl.deleteShader(fs);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    throw new Error(`${name}: link: ${gl.getProgramInfoLog(program)}`);
  }
  const locations = new Map();
  const loc = (u) => {
    if (!locations.has(u)) locations.set(u, gl.getUniformLocation(program, u));
    return locations.get(u);
  };
  // Typed setters; unknown (optimised-out) uniforms are silently skipped by GL.
  return {
    program,
    use() {
      gl.useProgram(program);
    },
    f1: (u, v) => gl.uniform1f(loc(u), v),
    f2: (u, v) => gl.uniform2fv(loc(u), v),
    f3: (u, v) => gl.uniform3fv(loc(u), v),
    f4: (u, v) => gl.uniform4fv(loc(u), v),
    i1: (u, v) => gl.uniform1i(loc(u), v),
    m4: (u, v) => gl.uniformMatrix4fv(loc(u), false, v),
    dispose() {
      gl.deleteProgram(program);
    },
  };
}

/**
 * Colour (RGBA8) + depth (24-bit, sampleable) textures and their framebuffer.
 * With samples > 1 the opaque pass draws into multisampled renderbuffers
 * (`drawFbo`) and resolve() blits colour and depth into the textures, so
 * buildings and barbs are antialiased while the ray pass still reads a plain
 * depth texture.
 */
export function createRenderTarget(gl, width, height, samples = 1) {
  const colour = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, colour);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, width, height);
  setNearest(gl, gl.TEXTURE_2D);
  const depth = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, depth);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.DEPTH_COMPONENT24, width, height);
  setNearest(gl, gl.TEXTURE_2D);
  const fbo = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, colour, 0);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.TEXTURE_2D, depth, 0);
  check(gl, 'opaque render target');
  let drawFbo = fbo;
  const renderbuffers = [];
  const maxSamples = gl.getParameter(gl.MAX_SAMPLES) || 1;
  samples = Math.min(samples, maxSamples);
  if (samples > 1) {
    drawFbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, drawFbo);
    for (const [format, attachment] of [
             [gl.RGBA8, gl.COLOR_ATTACHMENT0], [gl.DEPTH_COMPONENT24, gl.DEPTH_ATTACHMENT]]) {
      const rb = gl.createRenderbuffer();
      gl.bindRenderbuffer(gl.RENDERBUFFER, rb);
      gl.renderbufferStorageMultisample(gl.RENDERBUFFER, samples, format, width, height);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, attachment, gl.RENDERBUFFER, rb);
      renderbuffers.push(rb);
    }
    check(gl, 'multisampled opaque render target');
  }
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return {
    width,
    height,
    colour,
    depth,
    fbo,
    drawFbo,
    samples,
    resolve() {
      if (drawFbo === fbo) return;
      gl.bindFramebuffer(gl.READ_FRAMEBUFFER, drawFbo);
      gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, fbo);
      gl.blitFramebuffer(
          0, 0, width, height, 0, 0, width, height, gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT, gl.NEAREST);
      gl.bindFramebuffer(gl.READ_FRAMEBUFFER, null);
      gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
    },
    dispose() {
      if (drawFbo !== fbo) gl.deleteFramebuffer(drawFbo);
      for (const rb of renderbuffers) gl.deleteRenderbuffer(rb);
      gl.deleteFramebuffer(fbo);
      gl.deleteTexture(colour);
      gl.deleteTexture(depth);
    },
  };
}

function check(gl, what) {
  const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
  if (status !== gl.FRAMEBUFFER_COMPLETE) {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    throw new Error(`${what} incomplete (0x${status.toString(16)})`);
  }
}

export function setNearest(gl, target) {
  gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.texParameteri(target, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(target, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
}
