// skelseg view: one run (segment or skeleton folder) in WebGL with three.js (r111, inlined).
// The data is the JSON in #skelseg-data (written by runners/view.cpp): the mesh quantised to
// uint16 per axis and base64-encoded, per-face part labels, the skeleton, cutting points, cut
// boundaries, restricting zones and the G(p) profiles. The page reports itself in #status:
// data-ready once drawn, data-parts, data-errors (JavaScript errors seen).
(function () {
  'use strict';
  const status = document.getElementById('status');
  const started = performance.now();
  const errors = [];
  function reportError(message) {
    errors.push(String(message));
    status.dataset.errors = String(errors.length);
    status.textContent = 'error: ' + errors.join('; ');
  }
  window.addEventListener('error', function (e) { reportError(e.message); });
  window.addEventListener('unhandledrejection', function (e) { reportError(e.reason); });

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }
  function hex(rgb) { return '#' + rgb.map(function (c) { return c.toString(16).padStart(2, '0'); }).join(''); }

  const data = JSON.parse(document.getElementById('skelseg-data').textContent);
  document.title = data.title;
  document.getElementById('title').textContent = data.title;

  // ---- scene
  const canvas = document.getElementById('canvas');
  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  const camera = new THREE.PerspectiveCamera(35, 1, 1e-3, 1e3);
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  const sun = new THREE.DirectionalLight(0xffffff, 0.65);
  camera.add(sun);
  sun.position.set(0.5, 0.8, 1.0);
  scene.add(camera);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.addEventListener('change', requestRender);

  const lo = new THREE.Vector3().fromArray(data.bounds.min), hi = new THREE.Vector3().fromArray(data.bounds.max);
  const centre = lo.clone().add(hi).multiplyScalar(0.5);
  const radius = Math.max(1e-9, hi.clone().sub(lo).length() * 0.5);

  // ---- the mesh, one three.js mesh per part (toggled on its own), flat shaded
  const parts = [];
  if (data.mesh) {
    const q = decode(data.mesh.positions, Uint16Array);
    const faces = decode(data.mesh.faces, Uint32Array);
    const labels = data.mesh.labels ? decode(data.mesh.labels, Uint16Array) : new Uint16Array(faces.length / 3);
    const step = hi.clone().sub(lo).divideScalar(65535);
    const nf = faces.length / 3;
    const counts = new Map();
    for (let f = 0; f < nf; ++f) counts.set(labels[f], (counts.get(labels[f]) || 0) + 1);
    const info = new Map(data.parts.map(function (p) { return [p.label, p]; }));
    const order = Array.from(counts.keys()).sort(function (a, b) { return a - b; });
    const offsets = new Map();
    order.forEach(function (l) { offsets.set(l, { array: new Float32Array(counts.get(l) * 9), at: 0 }); });
    for (let f = 0; f < nf; ++f) {
      const o = offsets.get(labels[f]);
      for (let c = 0; c < 3; ++c) {
        const v = faces[3 * f + c];
        o.array[o.at++] = lo.x + q[3 * v] * step.x;
        o.array[o.at++] = lo.y + q[3 * v + 1] * step.y;
        o.array[o.at++] = lo.z + q[3 * v + 2] * step.z;
      }
    }
    order.forEach(function (l) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(offsets.get(l).array, 3));
      g.computeVertexNormals();  // non-indexed: one normal per face
      const p = info.get(l) || { label: l, color: [160, 160, 160], faces: counts.get(l) };
      const mesh = new THREE.Mesh(g, new THREE.MeshLambertMaterial({
        color: hex(p.color), side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      }));
      scene.add(mesh);
      parts.push({ label: l, faces: p.faces, color: p.color, mesh: mesh, wire: null });
    });
    if (data.mesh.decimated) {
      const note = document.getElementById('decimated');
      note.textContent = 'Shown decimated: ' + data.mesh.decimated.shown + ' of ' + data.mesh.decimated.faces +
        ' faces (each part\'s boundary kept; the part counts are the whole mesh\'s).';
      note.hidden = false;
    }
  }

  // ---- skeleton, nodes, critical points, cuts, boundaries, zones
  function lines(flat, color, opacity) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(flat, 3));
    const m = new THREE.LineBasicMaterial({ color: color, transparent: opacity < 1, opacity: opacity, depthTest: opacity >= 1 });
    const obj = new THREE.LineSegments(g, m);
    scene.add(obj);
    return obj;
  }
  function points(list, size, colorOf) {
    const pos = new Float32Array(list.length * 3), col = new Float32Array(list.length * 3);
    list.forEach(function (p, i) {
      pos.set(p.position, 3 * i);
      col.set(new THREE.Color(colorOf(p)).toArray(), 3 * i);
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    const obj = new THREE.Points(g, new THREE.PointsMaterial({ size: size, sizeAttenuation: false, vertexColors: THREE.VertexColors, depthTest: false }));
    obj.renderOrder = 2;
    scene.add(obj);
    return obj;
  }
  const sk = data.skeleton;
  const skelFlat = [];
  if (sk) sk.edges.forEach(function (e) { skelFlat.push.apply(skelFlat, sk.points.slice(3 * e[0], 3 * e[0] + 3).concat(sk.points.slice(3 * e[1], 3 * e[1] + 3))); });
  const layers = {
    skeleton: sk ? lines(skelFlat, 0x1d3557, 0.9) : null,
    nodes: sk ? points(sk.nodes, 7, function (n) { return n.type === 'terminal' ? '#f4a261' : '#9d4edd'; }) : null,
    critical: sk ? points(sk.critical, 6, function (c) { return { attracting: '#1f77b4', saddle: '#2ca02c', repelling: '#d62728', reversal: '#e9c46a' }[c.type] || '#777'; }) : null,
    cuts: points(data.cuts, 10, function (c) { return c.accepted ? '#2a9d2a' : '#d62828'; }),
    boundaries: lines(data.boundaries, 0x111111, 1),
    zones: lines(data.zones, 0x0077b6, 0.6),
  };
  layers.zones.visible = false;

  // ---- panel: parts and layers
  const partList = document.getElementById('parts');
  parts.forEach(function (p) {
    const li = document.createElement('li');
    li.className = 'part';
    li.dataset.label = String(p.label);
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = true;
    box.addEventListener('change', function () { p.mesh.visible = box.checked; if (p.wire) p.wire.visible = box.checked && wireframe.checked; requestRender(); });
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = hex(p.color);
    li.append(box, sw, ' part ' + p.label + ' (' + p.faces + ' faces)');
    partList.appendChild(li);
  });
  const wireframe = document.getElementById('wireframe');
  wireframe.addEventListener('change', function () {
    parts.forEach(function (p) {
      if (!p.wire && wireframe.checked) {
        p.wire = new THREE.Mesh(p.mesh.geometry, new THREE.MeshBasicMaterial({ color: 0x000000, wireframe: true, transparent: true, opacity: 0.18 }));
        scene.add(p.wire);
      }
      if (p.wire) p.wire.visible = wireframe.checked && p.mesh.visible;
    });
    requestRender();
  });
  Object.keys(layers).forEach(function (name) {
    const box = document.getElementById('show-' + name);
    if (!box || !layers[name]) { if (box) box.disabled = true; return; }
    box.checked = layers[name].visible;
    box.addEventListener('change', function () { layers[name].visible = box.checked; requestRender(); });
  });

  // ---- hover: a cutting point's reason, and the G(p) profile of the branch under the cursor
  const tip = document.getElementById('tip');
  const chart = document.getElementById('profile');
  const chartCaption = document.getElementById('profile-caption');
  const mouse = { x: 0, y: 0, inside: false };
  let hoverPending = false;
  canvas.addEventListener('mousemove', function (e) {
    const r = canvas.getBoundingClientRect();
    mouse.x = e.clientX - r.left; mouse.y = e.clientY - r.top; mouse.inside = true;
    if (!hoverPending) { hoverPending = true; requestAnimationFrame(hover); }
  });
  canvas.addEventListener('mouseleave', function () { mouse.inside = false; tip.style.display = 'none'; });
  const v = new THREE.Vector3();
  function toScreen(x, y, z) {
    v.set(x, y, z).project(camera);
    return [(v.x + 1) * 0.5 * canvas.clientWidth, (1 - v.y) * 0.5 * canvas.clientHeight, v.z];
  }
  function nearest(count, at, limit) {
    let best = -1, bestD = limit * limit;
    for (let i = 0; i < count; ++i) {
      const s = at(i);
      const d = (s[0] - mouse.x) * (s[0] - mouse.x) + (s[1] - mouse.y) * (s[1] - mouse.y);
      if (s[2] < 1 && d < bestD) { best = i; bestD = d; }
    }
    return best;
  }
  function hover() {
    hoverPending = false;
    if (!mouse.inside) return;
    const c = layers.cuts.visible ? nearest(data.cuts.length, function (i) { const p = data.cuts[i].position; return toScreen(p[0], p[1], p[2]); }, 8) : -1;
    if (c >= 0) {
      const cut = data.cuts[c];
      tip.dataset.cut = String(c);
      tip.textContent = cut.kind + ' at level ' + cut.level + ': ' + (cut.accepted ? 'accepted (part ' + cut.label + ')' : 'rejected: ' + cut.reason);
      tip.style.left = (mouse.x + 14) + 'px'; tip.style.top = (mouse.y + 10) + 'px'; tip.style.display = 'block';
      showProfile(data.profiles.findIndex(function (p) { return p.run === cut.run && p.profile === cut.profile; }), cut.sample);
      return;
    }
    tip.style.display = 'none';
    // The profile sample nearest the cursor on screen, within 12 px.
    let best = null, bestD = 144;
    data.profiles.forEach(function (p, pi) {
      for (let s = 0; s < p.g.length; ++s) {
        const q = toScreen(p.samples[3 * s], p.samples[3 * s + 1], p.samples[3 * s + 2]);
        const d = (q[0] - mouse.x) * (q[0] - mouse.x) + (q[1] - mouse.y) * (q[1] - mouse.y);
        if (q[2] < 1 && d < bestD) { bestD = d; best = [pi, s]; }
      }
    });
    if (best) showProfile(best[0], best[1]);
  }
  function showProfile(pi, sample) {
    const ctx = chart.getContext('2d');
    const w = chart.width, h = chart.height;
    ctx.clearRect(0, 0, w, h);
    if (pi < 0) return;
    const p = data.profiles[pi];
    chartCaption.textContent = 'G(p), level ' + p.level + ', branch ' + p.branch + ' (' + p.g.length + ' samples)';
    chart.dataset.profile = String(pi);
    // The range of G, clipped at 3: a section that opens into a body spikes far above the troughs
    // and peaks the cuts are made at.
    let gmin = -0.5, gmax = 0.5;
    p.g.forEach(function (g) { gmin = Math.min(gmin, g); gmax = Math.max(gmax, Math.min(g, 3)); });
    const clip = function (g) { return Math.min(g, gmax); };
    const x = function (s) { return 30 + (w - 40) * s / Math.max(1, p.g.length - 1); };
    const y = function (g) { return 8 + (h - 24) * (gmax - g) / (gmax - gmin); };
    ctx.strokeStyle = '#bbb'; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(30, y(0)); ctx.lineTo(w - 10, y(0)); ctx.stroke();
    ctx.fillStyle = '#555'; ctx.font = '10px sans-serif';
    ctx.fillText(gmax.toFixed(2), 0, y(gmax) + 8); ctx.fillText(gmin.toFixed(2), 0, y(gmin)); ctx.fillText('0', 18, y(0) + 3);
    data.cuts.forEach(function (c) {
      if (c.run !== p.run || c.profile !== p.profile) return;
      ctx.strokeStyle = c.accepted ? '#2a9d2a' : '#d62828';
      ctx.setLineDash(c.accepted ? [] : [3, 3]);
      ctx.beginPath(); ctx.moveTo(x(c.sample), 4); ctx.lineTo(x(c.sample), h - 14); ctx.stroke();
    });
    ctx.setLineDash([]);
    ctx.strokeStyle = '#1d3557'; ctx.lineWidth = 1.5;
    ctx.beginPath();
    p.g.forEach(function (g, s) { if (s === 0) ctx.moveTo(x(s), y(clip(g))); else ctx.lineTo(x(s), y(clip(g))); });
    ctx.stroke();
    if (sample !== undefined && sample < p.g.length) {
      ctx.fillStyle = '#e76f51';
      ctx.beginPath(); ctx.arc(x(sample), y(clip(p.g[sample])), 3.5, 0, 2 * Math.PI); ctx.fill();
    }
  }

  // ---- rendering on demand
  let renderPending = false;
  function requestRender() {
    if (!renderPending) { renderPending = true; requestAnimationFrame(render); }
  }
  function render() {
    renderPending = false;
    renderer.render(scene, camera);
  }
  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    requestRender();
  }
  window.addEventListener('resize', resize);
  const dist = radius / Math.sin(THREE.MathUtils ? THREE.MathUtils.degToRad(17.5) : THREE.Math.degToRad(17.5));
  camera.position.copy(centre).add(new THREE.Vector3(0.35, 0.25, 1).normalize().multiplyScalar(dist));
  camera.near = dist / 100; camera.far = dist * 10;
  controls.target.copy(centre);
  controls.update();
  resize();
  render();
  if (data.profiles.length) showProfile(0);
  status.dataset.parts = String(parts.length);
  status.dataset.loadMs = (performance.now() - started).toFixed(0);
  // view.html#bench: 30 frames of an orbit, drawn and finished one by one (data-frame-ms, the mean).
  if (location.hash === '#bench') {
    const gl = renderer.getContext();
    const t0 = performance.now();
    for (let i = 0; i < 30; ++i) {
      camera.position.sub(centre).applyAxisAngle(camera.up, 0.1).add(centre);
      camera.lookAt(centre);
      renderer.render(scene, camera);
      gl.finish();
    }
    status.dataset.frameMs = ((performance.now() - t0) / 30).toFixed(1);
  }
  // view.html#cut=N: the cursor put on cutting point N (as a hover would), for tests and links.
  const pointed = /#cut=(\d+)/.exec(location.hash);
  if (pointed && data.cuts[Number(pointed[1])]) {
    const p = data.cuts[Number(pointed[1])].position, q = toScreen(p[0], p[1], p[2]);
    mouse.x = q[0]; mouse.y = q[1]; mouse.inside = true;
    hover();
  }
  status.dataset.ready = '1';
  if (!errors.length) status.textContent = parts.length + ' parts, ' + (sk ? sk.points.length / 3 : 0) + ' skeleton points, ' + data.cuts.length + ' cutting points';
})();
