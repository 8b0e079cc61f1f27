"""``squeal/viewer.html``: the squeal modes in 3-D, in any browser, offline.

One self-contained page (no network, no library: about 150 lines of WebGL 2 written here, since
pyvista's HTML export needs trame and a server-side toolkit for what is one shaded, deforming
surface). The boundary surfaces of drum and shoes are stored once, each mode's complex
displacement beside them (float32, base64); the vertex shader moves the surface as
Re(v) cos wt - Im(v) sin wt and colours it by |u| / max |u| (viridis), the fragment shader shades
it flat from screen-space derivatives. Drag to turn, wheel to zoom; a mode selector, the
amplitude, play/pause and "cut the drum open" are on the page. Where WebGL 2 is missing the page
says so (``data-webgl="unavailable"``) and stays quiet otherwise.
"""

from __future__ import annotations

import base64
import html
import json
import os
from pathlib import Path
from typing import Collection, Mapping, Sequence

import numpy as np

from brakefe.atomic import atomic_write_text
from brakefe.output.render import boundary_triangles

__all__ = ["write_viewer"]


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode()


def _viridis(n: int = 16) -> list[float]:
    from matplotlib import colormaps

    return np.round(colormaps["viridis"](np.linspace(0, 1, n))[:, :3], 4).ravel().tolist()


def write_viewer(elements: Mapping[str, np.ndarray], modes: Sequence[dict],
                 path: str | os.PathLike[str], rotors: Collection[str], drawn_share: float = 0.04) -> Path:
    """Write the viewer of ``modes`` to ``path`` (atomic).

    Parameters
    ----------
    elements
        Tetra10 connectivity of each part (``drum``, ``shoe1``, ...).
    modes
        One dict per mode: ``label`` (text) and ``fields`` (part -> (nodes (n, 3) [m], complex
        displacement (n, 3)), the same nodes for every mode).
    rotors
        The parts that are rotors (:attr:`brakefe.fom.assembly.Assembly.rotors`): the page cuts
        them open and colours them apart.
    drawn_share
        Largest displacement drawn at amplitude 1, as a share of the brake's size.
    """
    if not modes:
        raise ValueError("write_viewer: no modes to show")
    parts = list(modes[0]["fields"])
    pos, part_id, index, keep = [], [], [], {}
    offset = 0
    for k, name in enumerate(parts):
        tri = boundary_triangles(elements[name])
        points, inverse = np.unique(tri, return_inverse=True)
        keep[name] = points
        pos.append(modes[0]["fields"][name][0][points])
        part_id.append(np.full(points.size, 0.0 if name in rotors else 1.0 + k))
        index.append(inverse.reshape(tri.shape) + offset)
        offset += points.size
    x = np.vstack(pos)
    centre = 0.5 * (x.min(0) + x.max(0))
    size = float(np.ptp(x, axis=0).max())
    data = {"pos": _b64(((x - centre) / size).astype(np.float32)),
            "part": _b64(np.concatenate(part_id).astype(np.float32)),
            "index": _b64(np.vstack(index).astype(np.uint32)), "modes": [], "share": drawn_share,
            "viridis": _viridis()}
    for m in modes:
        u = np.vstack([np.asarray(m["fields"][name][1])[keep[name]] for name in parts])
        peak = max(float(np.sqrt((np.abs(u) ** 2).sum(axis=1)).max()), 1e-300)
        data["modes"].append({"label": m["label"], "re": _b64((u.real / peak).astype(np.float32)),
                              "im": _b64((u.imag / peak).astype(np.float32))})
    options = "".join(f"<option value='{i}'>{html.escape(m['label'])}</option>" for i, m in enumerate(modes))
    page = _PAGE.replace("@OPTIONS@", options).replace("@DATA@", json.dumps(data))
    path = Path(path)
    atomic_write_text(path, page)
    return path


_PAGE = """<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>
<title>brakefe squeal modes in 3-D</title><style>
body{font-family:sans-serif;margin:0;color:#222}#bar{padding:6px 10px;background:#eee}
#bar *{margin-right:10px}canvas{display:block;width:100vw;height:calc(100vh - 44px);cursor:grab}
#msg{padding:2em}</style></head><body>
<div id='bar'><select id='mode'>@OPTIONS@</select><label>amplitude <input id='amp' type='range'
min='0' max='3' step='0.05' value='1'></label><button id='play'>pause</button><label><input
id='cut' type='checkbox' checked> drum cut open</label><span>drag: turn, wheel: zoom; colour:
|u| / max |u|</span></div><canvas id='view'></canvas><div id='msg'></div>
<script>
"use strict";
const D = @DATA@;
const floats = s => new Float32Array(Uint8Array.from(atob(s), c => c.charCodeAt(0)).buffer);
const uints = s => new Uint32Array(Uint8Array.from(atob(s), c => c.charCodeAt(0)).buffer);
const canvas = document.getElementById('view');
const gl = canvas.getContext('webgl2');
if (!gl) {
  document.body.setAttribute('data-webgl', 'unavailable');
  document.getElementById('msg').textContent = 'This browser has no WebGL 2: the pictures and ' +
    'animations in report.html show the same modes.';
} else {
  document.body.setAttribute('data-webgl', 'ok');
  const vs = `#version 300 es
in vec3 pos; in vec3 re; in vec3 im; in float part;
uniform mat4 mvp; uniform float c, s, amp; uniform vec3 lut[16];
out vec3 col; out vec3 world; out float which; out float y0;
uniform vec2 toward;
void main() {
  vec3 u = re * c - im * s;
  float m = clamp(length(u), 0.0, 1.0) * 15.0;
  int i = int(floor(min(m, 14.0)));
  col = mix(lut[i], lut[i + 1], m - float(i));
  world = pos + amp * u; which = part; y0 = dot(pos.xy, toward);
  gl_Position = mvp * vec4(world, 1.0);
}`;
  const fs = `#version 300 es
precision highp float;
in vec3 col; in vec3 world; in float which; in float y0; uniform float cut; out vec4 frag;
void main() {
  if (cut > 0.5 && which < 0.5 && y0 > 0.0) discard;
  vec3 n = normalize(cross(dFdx(world), dFdy(world)));
  float light = 0.35 + 0.65 * abs(dot(n, normalize(vec3(0.3, 0.5, 0.8))));
  frag = vec4(col * light, 1.0);
}`;
  const shader = (type, src) => { const h = gl.createShader(type); gl.shaderSource(h, src);
    gl.compileShader(h); return h; };
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER, vs));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(prog); gl.useProgram(prog);
  const attrib = (name, data, size) => { const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b); gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    const at = gl.getAttribLocation(prog, name); gl.enableVertexAttribArray(at);
    gl.vertexAttribPointer(at, size, gl.FLOAT, false, 0, 0); return b; };
  attrib('pos', floats(D.pos), 3); attrib('part', floats(D.part), 1);
  const reBuf = attrib('re', floats(D.modes[0].re), 3), imBuf = attrib('im', floats(D.modes[0].im), 3);
  const idx = uints(D.index);
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
  gl.uniform3fv(gl.getUniformLocation(prog, 'lut'), new Float32Array(D.viridis));
  const U = n => gl.getUniformLocation(prog, n);
  gl.enable(gl.DEPTH_TEST); gl.clearColor(1, 1, 1, 1);
  let yaw = 0.5, pitch = -0.9, dist = 1.9, t0 = performance.now(), playing = true, phase = 0, frames = 0;
  const mode = document.getElementById('mode');
  mode.onchange = () => { const m = D.modes[+mode.value];
    gl.bindBuffer(gl.ARRAY_BUFFER, reBuf); gl.bufferData(gl.ARRAY_BUFFER, floats(m.re), gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, imBuf); gl.bufferData(gl.ARRAY_BUFFER, floats(m.im), gl.STATIC_DRAW); };
  document.getElementById('play').onclick = e => { playing = !playing;
    e.target.textContent = playing ? 'pause' : 'play'; t0 = performance.now() - phase * 1000 / (2 * Math.PI); };
  let drag = null;
  canvas.onmousedown = e => { drag = [e.clientX, e.clientY]; };
  window.onmouseup = () => { drag = null; };
  window.onmousemove = e => { if (!drag) return; yaw += (e.clientX - drag[0]) * 0.01;
    pitch += (e.clientY - drag[1]) * 0.01; drag = [e.clientX, e.clientY]; };
  canvas.onwheel = e => { e.preventDefault(); dist *= Math.exp(e.deltaY * 0.001); };
  const mul = (a, b) => { const r = new Float32Array(16);
    for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) for (let k = 0; k < 4; k++)
      r[j * 4 + i] += a[k * 4 + i] * b[j * 4 + k]; return r; };
  const draw = now => {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    if (playing) phase = ((now - t0) / 1000) * 2 * Math.PI;
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const rz = [cy, sy, 0, 0, -sy, cy, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    const rx = [1, 0, 0, 0, 0, cp, sp, 0, 0, -sp, cp, 0, 0, 0, 0, 1];
    const f = 1 / Math.tan(0.35), a = w / Math.max(h, 1), n = 0.05, fa = 20;
    const proj = [f / a, 0, 0, 0, 0, f, 0, 0, 0, 0, (fa + n) / (n - fa), -1, 0, 0, 2 * fa * n / (n - fa), 0];
    const move = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -dist, 1];
    const turn = mul(rx, rz);  // the drum's half nearer the eye is cut away
    gl.uniform2f(U('toward'), turn[2], turn[6]);
    gl.uniformMatrix4fv(U('mvp'), false, mul(proj, mul(move, turn)));
    gl.uniform1f(U('c'), Math.cos(phase)); gl.uniform1f(U('s'), Math.sin(phase));
    gl.uniform1f(U('amp'), D.share * document.getElementById('amp').value);
    gl.uniform1f(U('cut'), document.getElementById('cut').checked ? 1 : 0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.drawElements(gl.TRIANGLES, idx.length, gl.UNSIGNED_INT, 0);
    document.body.setAttribute('data-frames', ++frames);
    requestAnimationFrame(draw);
  };
  requestAnimationFrame(draw);
}
</script></body></html>
"""
