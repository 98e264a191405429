// skelseg serve's page: the mesh from GET /api/mesh, brush strokes of source and sink marks on
// the surface, the min cut from POST /api/cut after every stroke (the two sides, the boundary,
// the cut value), the short-cut segmentation from POST /api/segment with progress from
// GET /api/progress (one overall bar over the canvas, always in view). Every request carries the
// page's token. The page reports itself in #status: data-ready once the mesh is drawn, data-cuts
// (cuts drawn), data-sides (distinct sides of the last cut), data-cut-ms (from asking to drawn,
// the last cut), data-errors (errors shown), data-parts (the last segmentation's), and for the
// progress bar data-progress (the last fraction shown), data-progress-updates, data-progress-falls
// (updates where it fell) and data-progress-hidden (updates where it was out of view). With #test
// in the address it draws a source stroke at 30% and a sink stroke at 70% of the canvas' width,
// on its middle row (the headless test's hook); #strokes=brush:R;source:X,Y;sink:X,Y places them
// at other fractions of the canvas (brush: the radius in percent of the diagonal);
// #segment=LINE;LINE puts those lines in the parameter box and runs the segmentation.
(function () {
  'use strict';
  const status = document.getElementById('status');
  const result = document.getElementById('result');
  let errors = 0;
  function say(text) { status.textContent = text; status.classList.remove('error'); }
  function reportError(message) {
    status.dataset.errors = String(++errors);
    status.textContent = 'error: ' + message;
    status.classList.add('error');
  }
  window.addEventListener('error', function (e) { reportError(e.message); });
  window.addEventListener('unhandledrejection', function (e) { reportError(e.reason && e.reason.message || e.reason); });

  const token = new URLSearchParams(window.location.search).get('token') || '';
  function api(path, body) {
    const init = { headers: { Authorization: 'Bearer ' + token } };
    if (body !== undefined) {
      init.method = 'POST';
      init.headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    return fetch(path, init).then(function (r) {
      return r.json().then(function (j) {
        if (!r.ok) throw new Error(j.error || ('HTTP ' + r.status));
        return j;
      });
    });
  }

  // ---- scene
  const canvas = document.getElementById('canvas');
  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  const camera = new THREE.PerspectiveCamera(35, 1, 1e-3, 1e3);
  scene.add(new THREE.AmbientLight(0xffffff, 0.5));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  camera.add(sun);
  sun.position.set(0.5, 0.8, 1.0);
  scene.add(camera);
  const controls = new THREE.OrbitControls(camera, canvas);
  let pending = false;
  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; renderer.render(scene, camera); });
  }
  controls.addEventListener('change', requestRender);
  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    requestRender();
  }
  window.addEventListener('resize', resize);

  const SIDE = [[232, 120, 110], [110, 160, 222]];  // source side, sink side
  const NEUTRAL = [200, 200, 196];
  let V, F, nv, nf, surface, colours, diag = 1;
  let baseLabels = null, basePalette = null, lastLabels = null;
  const markPoints = {};
  let boundary = null;

  function paintFaces(colourOf) {
    for (let f = 0; f < nf; ++f) {
      const c = colourOf(f);
      for (let k = 0; k < 3; ++k) {
        colours[9 * f + 3 * k] = c[0] / 255;
        colours[9 * f + 3 * k + 1] = c[1] / 255;
        colours[9 * f + 3 * k + 2] = c[2] / 255;
      }
    }
    surface.geometry.attributes.color.needsUpdate = true;
    requestRender();
  }
  function paintLabels(labels, palette) {
    paintFaces(function (f) { return palette[String(labels[f])] || NEUTRAL; });
  }
  function paintBase() {
    if (baseLabels) paintLabels(baseLabels, basePalette);
    else paintFaces(function () { return NEUTRAL; });
  }

  // A mark: a disc in the side's colour, darkened, in a white ring with a dark rim, so that it
  // shows on either side's colour and on the neutral surface.
  function markGlyph(rgb) {
    const n = 32, c = document.createElement('canvas');
    c.width = c.height = n;
    const g = c.getContext('2d');
    g.beginPath(); g.arc(n / 2, n / 2, n / 2 - 1, 0, 2 * Math.PI); g.fillStyle = '#222'; g.fill();
    g.beginPath(); g.arc(n / 2, n / 2, n / 2 - 4, 0, 2 * Math.PI); g.fillStyle = '#fff'; g.fill();
    g.beginPath(); g.arc(n / 2, n / 2, n / 2 - 8, 0, 2 * Math.PI);
    g.fillStyle = 'rgb(' + rgb.map(function (x) { return Math.round(x * 0.7); }).join(',') + ')';
    g.fill();
    return new THREE.CanvasTexture(c);
  }

  function build(mesh) {
    document.getElementById('title').textContent = mesh.name;
    document.title = 'skelseg serve: ' + mesh.name;
    V = Float32Array.from(mesh.vertices);
    F = Uint32Array.from(mesh.faces);
    nv = V.length / 3;
    nf = F.length / 3;
    const pos = new Float32Array(9 * nf);
    for (let f = 0; f < nf; ++f)
      for (let k = 0; k < 3; ++k)
        for (let c = 0; c < 3; ++c) pos[9 * f + 3 * k + c] = V[3 * F[3 * f + k] + c];
    colours = new Float32Array(9 * nf);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    g.computeVertexNormals();
    g.computeBoundingBox();
    surface = new THREE.Mesh(g, new THREE.MeshLambertMaterial({
      vertexColors: THREE.VertexColors, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1,
      polygonOffsetUnits: 1,
    }));
    scene.add(surface);
    const box = g.boundingBox, centre = box.getCenter(new THREE.Vector3());
    diag = Math.max(1e-9, box.getSize(new THREE.Vector3()).length());
    camera.position.copy(centre).add(new THREE.Vector3(0, 0, 1.9 * diag));
    camera.near = diag * 1e-3;
    camera.far = diag * 20;
    controls.target.copy(centre);
    controls.update();
    ['source', 'sink'].forEach(function (kind, i) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(0), 3));
      markPoints[kind] = new THREE.Points(geometry, new THREE.PointsMaterial({
        map: markGlyph(SIDE[i]), size: 11, sizeAttenuation: false, depthTest: true, transparent: true, alphaTest: 0.5,
      }));
      scene.add(markPoints[kind]);
    });
    if (mesh.labels) {
      baseLabels = mesh.labels;
      basePalette = mesh.palette;
      lastLabels = mesh.labels.slice();
    }
    paintBase();
    resize();
  }

  // ---- marks: strokes replayed in order (a later stroke takes a vertex over)
  let strokes = [];
  function marks() {
    const side = new Map();
    strokes.forEach(function (s) { s.vertices.forEach(function (v) { side.set(v, s.kind); }); });
    const out = { source: [], sink: [] };
    side.forEach(function (kind, v) { out[kind].push(v); });
    out.source.sort(function (a, b) { return a - b; });
    out.sink.sort(function (a, b) { return a - b; });
    return out;
  }
  function showMarks() {
    const m = marks();
    ['source', 'sink'].forEach(function (kind) {
      const ids = m[kind], p = new Float32Array(3 * ids.length);
      ids.forEach(function (v, i) { p[3 * i] = V[3 * v]; p[3 * i + 1] = V[3 * v + 1]; p[3 * i + 2] = V[3 * v + 2]; });
      markPoints[kind].geometry.setAttribute('position', new THREE.BufferAttribute(p, 3));
      markPoints[kind].geometry.computeBoundingSphere();
    });
    requestRender();
    return m;
  }

  const brush = new THREE.Mesh(new THREE.RingGeometry(0.9, 1, 48),
                               new THREE.MeshBasicMaterial({ color: 0x333333, side: THREE.DoubleSide, depthTest: false }));
  brush.visible = false;
  scene.add(brush);
  function brushRadius() { return Number(document.getElementById('brush').value) * 0.01 * diag; }
  function mode() { return document.querySelector('input[name=mode]:checked').value; }

  const raycaster = new THREE.Raycaster();
  function hitAt(clientX, clientY) {
    const r = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hits = raycaster.intersectObject(surface);
    return hits.length ? hits[0] : null;
  }
  function showBrush(hit) {
    brush.visible = !!hit;
    if (hit) {
      const radius = brushRadius();
      brush.position.copy(hit.point);
      brush.scale.set(radius, radius, radius);
      brush.lookAt(hit.point.clone().add(hit.face.normal));
    }
    requestRender();
  }
  function addWithin(stroke, point) {
    const r2 = brushRadius() * brushRadius();
    for (let v = 0; v < nv; ++v) {
      const dx = V[3 * v] - point.x, dy = V[3 * v + 1] - point.y, dz = V[3 * v + 2] - point.z;
      if (dx * dx + dy * dy + dz * dz <= r2) stroke.set.add(v);
    }
  }

  let painting = null;
  function beginStroke(kind, clientX, clientY) {
    const hit = hitAt(clientX, clientY);
    if (!hit) return false;
    painting = { kind: kind, set: new Set() };
    addWithin(painting, hit.point);
    return true;
  }
  function continueStroke(clientX, clientY) {
    const hit = hitAt(clientX, clientY);
    showBrush(hit);
    if (painting && hit) addWithin(painting, hit.point);
  }
  function endStroke() {
    if (!painting) return;
    if (painting.set.size) strokes.push({ kind: painting.kind, vertices: Array.from(painting.set) });
    painting = null;
    showMarks();
    cut();
  }
  canvas.addEventListener('pointerdown', function (e) {
    if (e.button !== 0 || e.altKey || mode() === 'orbit') return;
    if (beginStroke(mode(), e.clientX, e.clientY)) {
      controls.enabled = false;
      canvas.setPointerCapture(e.pointerId);
    }
  });
  canvas.addEventListener('pointermove', function (e) { if (surface) continueStroke(e.clientX, e.clientY); });
  canvas.addEventListener('pointerup', function () { controls.enabled = true; endStroke(); });

  // ---- the cut
  let inFlight = false, again = false;
  function cut() {
    const m = marks();
    if (!m.source.length || !m.sink.length) {
      paintBase();
      showBoundary([]);
      result.textContent = 'mark both a source and a sink';
      return Promise.resolve();
    }
    if (inFlight) { again = true; return Promise.resolve(); }
    inFlight = true;
    const asked = performance.now();
    const body = { source: m.source, sink: m.sink, weight: document.getElementById('weight').value,
                   graph: document.getElementById('graph').value };
    return api('/api/cut', body).then(function (r) {
      lastLabels = r.labels;
      paintFaces(function (f) { return SIDE[r.labels[f]]; });
      showBoundary(r.boundary);
      const relative = r.median_edge_weight > 0 ? r.value / r.median_edge_weight : NaN;
      result.innerHTML = 'cut value ' + (isFinite(relative) ? relative.toPrecision(4) + ' median edges' : r.value.toPrecision(4)) +
        ' (' + r.value.toPrecision(4) + '), ' + r.cut_edges + ' edges<br>' +
        '<span class="source">source</span> ' + r.faces[0] + ' faces, <span class="sink">sink</span> ' + r.faces[1] +
        ' faces<br>' + r.weight + ' on the ' + r.graph + ' graph, ' + (1000 * r.seconds).toFixed(0) + ' ms';
      status.dataset.cuts = String(Number(status.dataset.cuts) + 1);
      status.dataset.sides = String(new Set(r.labels).size);
      status.dataset.cutMs = String(Math.round(performance.now() - asked));
      say('ready');
    }).catch(function (e) { result.textContent = ''; reportError(e.message); }).finally(function () {
      inFlight = false;
      if (again) { again = false; cut(); }
    });
  }
  function showBoundary(pairs) {
    if (boundary) scene.remove(boundary);
    boundary = null;
    if (!pairs.length) return requestRender();
    const p = new Float32Array(3 * pairs.length);
    pairs.forEach(function (v, i) { p[3 * i] = V[3 * v]; p[3 * i + 1] = V[3 * v + 1]; p[3 * i + 2] = V[3 * v + 2]; });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(p, 3));
    boundary = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x111111 }));
    scene.add(boundary);
    requestRender();
  }
  document.getElementById('weight').addEventListener('change', cut);
  document.getElementById('graph').addEventListener('change', cut);
  document.getElementById('undo').addEventListener('click', function () { strokes.pop(); showMarks(); cut(); });
  document.getElementById('clear').addEventListener('click', function () { strokes = []; showMarks(); cut(); });

  // ---- save and load
  function download(name, text, type) {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([text], { type: type }));
    a.download = name;
    a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); }, 1000);
  }
  const stem = function () { return document.getElementById('title').textContent.replace(/\.[^.]*$/, ''); };
  document.getElementById('save-marks').addEventListener('click', function () {
    const m = marks();
    download(stem() + '.marks.json', JSON.stringify({
      mesh: document.getElementById('title').textContent, source: m.source, sink: m.sink, strokes: strokes,
      weight: document.getElementById('weight').value, graph: document.getElementById('graph').value,
    }, null, 1), 'application/json');
  });
  document.getElementById('save-labels').addEventListener('click', function () {
    if (lastLabels) download(stem() + '.seg', lastLabels.join('\n') + '\n', 'text/plain');
  });
  document.getElementById('load-marks').addEventListener('change', function (e) {
    const file = e.target.files[0];
    if (!file) return;
    file.text().then(function (text) {
      const j = JSON.parse(text);
      const valid = function (a) { return Array.isArray(a) && a.every(function (v) { return Number.isInteger(v) && v >= 0 && v < nv; }); };
      const loaded = Array.isArray(j.strokes) ? j.strokes : [{ kind: 'source', vertices: j.source }, { kind: 'sink', vertices: j.sink }];
      if (!loaded.every(function (s) { return (s.kind === 'source' || s.kind === 'sink') && valid(s.vertices); }))
        throw new Error('not a marks file of this mesh');
      strokes = loaded;
      if (j.weight) document.getElementById('weight').value = j.weight;
      if (j.graph) document.getElementById('graph').value = j.graph;
      showMarks();
      return cut();
    }).catch(function (err) { reportError(err.message); });
  });

  // ---- the segmentation, with one overall progress bar
  const progress = document.getElementById('progress');
  const progressBar = document.getElementById('progress-bar');
  const progressText = document.getElementById('progress-text');
  function showProgress(fraction, stage) {
    const last = Number(status.dataset.progress || 0);
    const count = function (name) { status.dataset[name] = String(Number(status.dataset[name] || 0) + 1); };
    count('progressUpdates');
    if (fraction < last) count('progressFalls');
    const r = progress.getBoundingClientRect();
    if (progress.hidden || r.height <= 0 || r.top < 0 || r.bottom > window.innerHeight || r.left < 0 ||
        r.right > window.innerWidth) count('progressHidden');
    status.dataset.progress = String(fraction);
    progressBar.style.width = (100 * fraction).toFixed(1) + '%';
    progressText.textContent = 'segmenting: ' + Math.round(100 * fraction) + '%' + (stage ? ' (' + stage + ')' : '');
  }
  // The parameter box: one `key = value` a line (blank lines and # comments skipped).
  function parameters() {
    const set = {};
    document.getElementById('sets').value.split('\n').forEach(function (line, i) {
      const text = line.trim();
      if (!text || text[0] === '#') return;
      const at = text.indexOf('=');
      if (at <= 0) throw new Error('parameter line ' + (i + 1) + ', "' + text + '": write key = value');
      set[text.slice(0, at).trim()] = text.slice(at + 1).trim();
    });
    return set;
  }
  function segment() {
    let set;
    try { set = parameters(); } catch (e) { reportError(e.message); return Promise.resolve(); }
    const button = document.getElementById('segment');
    button.disabled = true;
    let running = true;
    progress.hidden = false;
    status.dataset.progress = '0';
    showProgress(0, '');
    say('segmenting');
    // The server answers a waiting poll after a fifth of a second, so polls chain without timers.
    (function poll() {
      if (!running) return;
      api('/api/progress?wait=1').then(function (p) {
        if (running && p.busy) showProgress(p.fraction, p.stage);
        poll();
      }).catch(function () { if (running) poll(); });
    })();
    return api('/api/segment', { set: set }).then(function (r) {
      running = false;
      showProgress(1, '');
      baseLabels = r.labels;
      basePalette = r.palette;
      lastLabels = r.labels.slice();
      strokes = [];
      showMarks();
      showBoundary([]);
      paintBase();
      status.dataset.parts = String(r.parts);
      result.textContent = r.parts + ' parts in ' + r.report.seconds.total.toFixed(2) + ' s';
      say('ready');
    }).catch(function (e) { running = false; reportError(e.message); }).finally(function () {
      running = false;
      progress.hidden = true;
      button.disabled = false;
    });
  }
  document.getElementById('segment').addEventListener('click', segment);

  // ---- start
  api('/api/mesh').then(function (mesh) {
    build(mesh);
    status.dataset.ready = '1';
    say('ready');
    // The test hook: #test, or #strokes=brush:4;source:0.5,0.3;sink:0.5,0.6 (fractions of the canvas).
    const hash = window.location.hash;
    let marks = hash === '#test' ? 'source:0.3,0.5;sink:0.7,0.5' : '';
    if (hash.indexOf('#strokes=') === 0) marks = decodeURIComponent(hash.slice(9));
    if (hash.indexOf('#segment=') === 0) {
      document.getElementById('sets').value = decodeURIComponent(hash.slice(9)).split(';').join('\n');
      segment();
    }
    if (marks) {
      const r = canvas.getBoundingClientRect();
      marks.split(';').forEach(function (item) {
        const b = /^brush:([0-9.]+)$/.exec(item);
        if (b) document.getElementById('brush').value = b[1];
        const m = /^(source|sink):([0-9.]+),([0-9.]+)$/.exec(item);
        if (m && beginStroke(m[1], r.left + Number(m[2]) * r.width, r.top + Number(m[3]) * r.height)) endStroke();
      });
    }
  }).catch(function (e) { reportError(e.message); });
})();
