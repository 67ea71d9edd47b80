// Artimate's browser viewer: plays a bundle written into a site by `artimate web` (data.js
// sets window.ARTIMATE_SITE). Bundled with three.js by esbuild into one classic script, so
// the page works from file:// without any fetch().
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { Clock } from './clock.js';
import { colourOf, drawScalarBar } from './colour.js';
import { MidsagittalPanel, sliceY0 } from './midsagittal.js';
import { Timeline } from './timeline.js';
import { placeCamera } from './views.js';

const $ = (id) => document.getElementById(id);
const PALATE = ['maxilla', 'palate', 'upper_teeth']; // see-through, as `artimate render` draws them
const BACKGROUND = 0x1d2024;
const CONTOUR_PARTS = ['tongue', 'maxilla', 'palate', 'mandible'];
// viz::scene_part()'s colours.
const PART_COLOURS = { tongue: 0xdb8080, maxilla: 0xe6dbc2, mandible: 0xe6dbc2, lower_teeth: 0xfaf7eb,
                       upper_teeth: 0xfaf7eb };
const MARKER_STYLE = { coil: { colour: 0xff8c1a, label: 'coils', on: true },
                       target: { colour: 0x2ecc40, label: 'IK targets', on: false },
                       virtual_coil: { colour: 0x3c8cff, label: 'virtual coils', on: false } };

function bytesOf(base64) {
  const s = atob(base64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
  return out;
}
const floatsOf = (base64) => new Float32Array(bytesOf(base64).buffer);

function fail(message) {
  $('error').textContent = message;
  window.artimate = { ready: false, error: message };
  throw new Error(message);
}

async function main() {
  const site = window.ARTIMATE_SITE;
  if (!site || site.format !== 'artimate-web') fail('data.js is missing or not written by `artimate web`');
  document.title = site.title;
  $('title').textContent = site.title;
  const rate = site.frame_rate_hz, nf = site.num_frames, t0 = site.start_time_s;
  const animEnd = t0 + (nf - 1) / rate;

  // ---- model -------------------------------------------------------------------------------
  const glbBytes = bytesOf(site.glb);
  const gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(glbBytes.buffer, '', resolve, reject));
  const extras = (gltf.asset && gltf.asset.extras && gltf.asset.extras.artimate) || {};
  // glTF (Y up, +Z forward) back to the model frame (x forward, y left, z up), millimetres.
  const root = new THREE.Group();
  if (extras.y_up !== false) {
    root.matrix.set(0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1);
  }
  root.matrix.premultiply(new THREE.Matrix4().makeScale(1000, 1000, 1000));
  root.matrixAutoUpdate = false;
  root.add(gltf.scene);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  scene.add(root);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  scene.add(sun);

  const meshes = {}; // part name → mesh
  gltf.scene.traverse((o) => { if (o.isMesh) meshes[o.name] = o; });
  for (const [name, mesh] of Object.entries(meshes)) {
    const transparent = PALATE.includes(name);
    mesh.material = new THREE.MeshStandardMaterial({
      color: PART_COLOURS[name] ?? 0xcccccc, roughness: 0.6, metalness: 0.0, side: THREE.DoubleSide,
      transparent, opacity: transparent ? 0.3 : 1, depthWrite: !transparent });
    mesh.frustumCulled = false;
  }
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = gltf.animations.length ? mixer.clipAction(gltf.animations[0]) : null;
  if (action) { action.setLoop(THREE.LoopOnce); action.clampWhenFinished = true; action.play(); }
  const poseAt = (t) => {
    if (!action) return;
    action.time = Math.min(Math.max(t - t0, 0), (nf - 1) / rate);
    action.paused = false;
    mixer.update(0);
    root.updateMatrixWorld(true);
  };
  poseAt(t0);
  const box = new THREE.Box3().setFromObject(root, true);

  // ---- renderer, cameras, views ----------------------------------------------------------------
  const host = $('view3d');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.domElement.className = 'gl';
  host.prepend(renderer.domElement);
  const cameras = { ortho: new THREE.OrthographicCamera(-1, 1, 1, -1, 0.1, 1000),
                    persp: new THREE.PerspectiveCamera(30, 1, 0.1, 1000) };
  const controls = new OrbitControls(cameras.persp, renderer.domElement);
  let camera = cameras.persp, viewName = 'oblique';
  const aspect = () => host.clientWidth / Math.max(1, host.clientHeight);
  const setView = (name) => {
    viewName = name;
    camera = placeCamera(THREE, cameras, controls, box, name, aspect());
    sun.position.copy(camera.position);
  };
  controls.addEventListener('change', () => sun.position.copy(camera.position));
  document.querySelectorAll('[data-view]').forEach((b) => b.addEventListener('click', () => setView(b.dataset.view)));

  // ---- markers -----------------------------------------------------------------------------------
  const markers = site.markers.map((m) => ({ ...m, xyz: floatsOf(m.positions) }));
  const markerRadius = box.getSize(new THREE.Vector3()).length() / 150;
  const markerGroups = {};
  for (const [kind, style] of Object.entries(MARKER_STYLE)) {
    const list = markers.filter((m) => m.kind === kind);
    if (!list.length) continue;
    const g = new THREE.Group();
    g.visible = style.on;
    const mat = new THREE.MeshStandardMaterial({ color: style.colour, roughness: 0.4 });
    for (const m of list) { m.sphere = new THREE.Mesh(new THREE.SphereGeometry(markerRadius, 16, 12), mat); g.add(m.sphere); }
    scene.add(g);
    markerGroups[kind] = g;
    const label = document.createElement('label');
    label.innerHTML = `<input type="checkbox" data-marker="${kind}" ${style.on ? 'checked' : ''}> ${style.label} `;
    label.querySelector('input').addEventListener('change', (e) => { g.visible = e.target.checked; });
    $('marker-toggles').append(label);
  }
  const markerAt = (m, t) => {
    const f = Math.round((t - m.start_time_s) * m.rate_hz);
    if (f < 0 || f >= m.frames) return null;
    const p = [m.xyz[3 * f], m.xyz[3 * f + 1], m.xyz[3 * f + 2]];
    return p.every(Number.isFinite) ? p.map((v) => v * 1000) : null;
  };

  // ---- part toggles, wireframe, palate opacity -----------------------------------------------------
  for (const name of Object.keys(meshes)) {
    const label = document.createElement('label');
    label.innerHTML = `<input type="checkbox" data-part="${name}" checked> ${name} `;
    label.querySelector('input').addEventListener('change', (e) => { meshes[name].visible = e.target.checked; });
    $('parts').append(label);
  }
  $('wireframe').addEventListener('change', (e) => {
    for (const m of Object.values(meshes)) m.material.wireframe = e.target.checked;
  });
  $('palate-opacity').addEventListener('input', (e) => {
    for (const n of PALATE) if (meshes[n]) {
      const o = Number(e.target.value);
      meshes[n].material.opacity = o;
      meshes[n].material.transparent = o < 1;
      meshes[n].material.depthWrite = o >= 1;
      meshes[n].visible = o > 0 && document.querySelector(`[data-part="${n}"]`).checked;
    }
  });

  // ---- measures -------------------------------------------------------------------------------------
  // Values as 8-bit steps over the measure's range (see web/site.cpp).
  const measures = site.measures.map((m) => {
    const q = bytesOf(m.values), data = new Float32Array(q.length);
    for (let i = 0; i < q.length; ++i) data[i] = m.range[0] + q[i] / 255 * (m.range[1] - m.range[0]);
    return { ...m, data };
  });
  let measure = null;
  for (const m of measures) {
    const o = document.createElement('option');
    o.value = m.name; o.textContent = `${m.name.replace(/_mm$/, '')} (${m.unit})`;
    $('measure').append(o);
  }
  if (!measures.length) $('measure').disabled = true;
  const colourTongue = (frame) => {
    if (!measure) return;
    const mesh = meshes[measure.part];
    const nv = measure.vertices;
    let attr = mesh.geometry.getAttribute('color');
    if (!attr || attr.count !== nv) {
      attr = new THREE.BufferAttribute(new Float32Array(3 * nv), 3);
      mesh.geometry.setAttribute('color', attr);
    }
    const base = frame * nv;
    for (let i = 0; i < nv; ++i) {
      const c = colourOf(measure, measure.data[base + i]);
      attr.setXYZ(i, c[0], c[1], c[2]);
    }
    attr.needsUpdate = true;
  };
  $('measure').addEventListener('change', (e) => {
    measure = measures.find((m) => m.name === e.target.value) || null;
    const mesh = measure && meshes[measure.part];
    for (const m of Object.values(meshes)) {
      const on = !!measure && m === mesh;
      m.material.vertexColors = on;
      m.material.color.set(on ? 0xffffff : (PART_COLOURS[m.name] ?? 0xcccccc));
      m.material.needsUpdate = true;
    }
    $('scalarbar').hidden = !measure;
    if (measure) drawScalarBar($('scalarbar'), measure);
    lastFrame = -1;
  });

  // ---- audio, clock, timeline -----------------------------------------------------------------------
  let audio = null;
  const segEnd = site.segmentation ? Math.max(...site.segmentation.tiers.flatMap((t) => t.segments.map((s) => s[1])), 0) : 0;
  let range = [Math.min(0, t0), Math.max(animEnd, segEnd, site.audio ? site.audio.duration_s : 0)];
  if (site.audio) {
    const bytes = bytesOf(site.audio.base64);
    audio = new Audio(URL.createObjectURL(new Blob([bytes], { type: site.audio.mime })));
    audio.preload = 'auto';
    audio.preservesPitch = true;
    $('audio-note').textContent = '';
  } else {
    $('audio-note').textContent = 'no audio: the timeline shows the labels only';
  }
  const clock = new Clock(audio, range[0], range[1]);
  let loop = null;
  const timeline = new Timeline($('timeline'), site, range, {
    seek: (t) => { clock.seek(t); },
    loop: (segment) => {
      const same = loop && loop.tier === segment.tier && loop.index === segment.index;
      setLoop(same ? null : segment);
      if (!same) clock.seek(segment.start);
    },
  });
  const setLoop = (segment) => {
    loop = segment;
    clock.loop = segment ? { start: segment.start, end: segment.end } : null;
    timeline.loop = segment;
    $('loop').textContent = segment ? `looping /${segment.label}/ ${segment.start.toFixed(3)}–${segment.end.toFixed(3)} s` : '';
    $('clear-loop').hidden = !segment;
  };
  $('clear-loop').addEventListener('click', () => setLoop(null));
  if (audio) {
    // The waveform: decoded once (no playback through this context).
    try {
      const ctx = new OfflineAudioContext(1, 1, 44100);
      const buf = await ctx.decodeAudioData(bytesOf(site.audio.base64).buffer);
      timeline.setAudio(buf.getChannelData(0), buf.sampleRate);
    } catch (e) {
      $('audio-note').textContent = `the audio could not be decoded for the waveform (${e.message})`;
    }
  }
  const updatePlayButton = () => { $('play').textContent = clock.playing ? 'pause' : 'play'; };
  $('play').addEventListener('click', async () => {
    if (clock.playing) clock.pause();
    else {
      try { await clock.play(); } catch (e) { $('audio-note').textContent = `cannot play the audio: ${e.message}`; }
    }
    updatePlayButton();
  });
  $('speed').addEventListener('change', (e) => clock.setRate(Number(e.target.value)));
  const tier0 = site.segmentation && site.segmentation.tiers[0];
  const labelAt = (t) => {
    if (!tier0) return '';
    const s = tier0.segments.find(([a, b]) => t >= a && t < b);
    return s ? s[2] : '';
  };

  // ---- midsagittal panel ------------------------------------------------------------------------------
  const mb = { xmin: box.min.x, xmax: box.max.x, zmin: box.min.z, zmax: box.max.z };
  const panel = new MidsagittalPanel($('midsagittal'), mb);
  const contourMeshes = CONTOUR_PARTS.filter((n) => meshes[n]).map((n) => meshes[n]);
  const scratch = new THREE.Vector3();
  const posedModel = (mesh) => {
    // Posed vertices as the GPU draws them (morph targets, then skinning), model frame mm.
    const n = mesh.geometry.getAttribute('position').count;
    const out = new Float32Array(3 * n);
    for (let i = 0; i < n; ++i) {
      mesh.getVertexPosition(i, scratch);
      scratch.applyMatrix4(mesh.matrixWorld);
      out[3 * i] = scratch.x; out[3 * i + 1] = scratch.y; out[3 * i + 2] = scratch.z;
    }
    return out;
  };
  const staticContours = {};
  const coilTraces = markers.filter((m) => m.kind === 'coil').map((m) => {
    const points = [];
    for (let f = 0; f < m.frames; ++f) {
      const p = [m.xyz[3 * f], m.xyz[3 * f + 1], m.xyz[3 * f + 2]];
      points.push(p.every(Number.isFinite) ? [p[0] * 1000, p[2] * 1000] : null);
    }
    return { m, points };
  });
  const drawPanel = (t) => {
    const contours = contourMeshes.filter((m) => m.visible).map((mesh) => {
      const isStatic = !mesh.isSkinnedMesh && !mesh.morphTargetInfluences;
      let segments = isStatic && staticContours[mesh.name];
      if (!segments) {
        segments = sliceY0(posedModel(mesh), mesh.geometry.index.array).map(([a, b, c, d]) => [a, b, c, d]);
        if (isStatic) staticContours[mesh.name] = segments;
      }
      return { name: mesh.name, segments };
    });
    const traces = coilTraces.map(({ m, points }) => {
      const now = markerAt(m, t);
      return { name: m.name, kind: 'coil', points, now: now ? [now[0], now[2]] : null };
    });
    panel.draw(contours, traces);
  };

  // ---- layout and the loop -------------------------------------------------------------------------
  const resize = () => {
    renderer.setPixelRatio(1);
    renderer.setSize(host.clientWidth, host.clientHeight, false);
    renderer.domElement.style.width = '100%';
    renderer.domElement.style.height = '100%';
    timeline.resize();
    panel.resize();
    setView(viewName);
    lastFrame = -1;
  };
  let lastFrame = -1, lastTime = NaN, shownTime = NaN;
  const frameAt = (t) => Math.min(nf - 1, Math.max(0, Math.round((t - t0) * rate)));
  const update = () => {
    const t = clock.tick();
    const frame = frameAt(t);
    if (t !== lastTime) {
      poseAt(t);
      for (const m of markers) if (m.sphere) {
        const p = markerAt(m, t);
        m.sphere.visible = !!p;
        if (p) m.sphere.position.set(p[0], p[1], p[2]);
      }
      shownTime = t;
      $('time').textContent = `t = ${t.toFixed(3)} s  frame ${frame} / ${nf - 1}`;
      $('label').textContent = labelAt(t) ? `/${labelAt(t)}/` : '';
      timeline.time = t;
    }
    if (frame !== lastFrame || t !== lastTime) {
      colourTongue(frame);
      drawPanel(t);
      lastFrame = frame;
    }
    lastTime = t;
    timeline.draw();
    renderer.render(scene, camera);
    updatePlayButton();
  };
  window.addEventListener('resize', resize);
  resize();
  setView('oblique');
  const loopFrame = () => { update(); requestAnimationFrame(loopFrame); };
  requestAnimationFrame(loopFrame);
  update();

  // ---- what tests (and curious users, from the console) can ask --------------------------------------
  window.artimate = {
    ready: true,
    background: [(BACKGROUND >> 16) & 255, (BACKGROUND >> 8) & 255, BACKGROUND & 255],
    site: { name: site.name, frame_rate_hz: rate, num_frames: nf, start_time_s: t0, has_audio: !!audio,
            parts: Object.keys(meshes), measures: measures.map((m) => m.name), range },
    state: () => ({ time: shownTime, clock: clock.time, audioTime: audio ? audio.currentTime : null,
                    animTime: action ? action.time + t0 : null,
                    frame: frameAt(shownTime), label: $('label').textContent.replace(/^\/|\/$/g, ''),
                    timeText: $('time').textContent, playing: clock.playing, loop: clock.loop,
                    view: viewName, midsagittal: panel.stats.segments }),
    play: () => clock.play().then(updatePlayButton),
    pause: () => { clock.pause(); updatePlayButton(); },
    seek: (t) => { clock.seek(t); update(); return shownTime; },
    setView: (name) => { setView(name); update(); },
    setMeasure: (name) => { $('measure').value = name; $('measure').dispatchEvent(new Event('change')); update(); },
    setRate: (r) => { $('speed').value = String(r); clock.setRate(r); },
    segmentRect: (tier, index) => timeline.segmentRect(tier, index),
    labelAt,
    render: () => update(),
    showOnly: (names) => { for (const [n, m] of Object.entries(meshes)) m.visible = names.includes(n); update(); },
    // The tongue alone at frame `frame` in a named view as `artimate render --hide <others>`
    // frames it (the bounds of the posed tongue), on white, in a w×h canvas: a PNG data URL.
    silhouette: (frame, name, w, h) => {
      clock.pause();
      clock.seek(t0 + frame / rate);
      update();
      const tongue = Object.values(meshes).find((m) => m.name === (site.parts.find((p) => p.is_tongue) || {}).name);
      const visible = Object.fromEntries(Object.entries(meshes).map(([n, m]) => [n, m.visible]));
      for (const m of Object.values(meshes)) m.visible = m === tongue;
      const mg = Object.values(markerGroups).map((g) => [g, g.visible]);
      for (const [g] of mg) g.visible = false;
      const pts = posedModel(tongue);
      const tb = new THREE.Box3();
      for (let i = 0; i < pts.length; i += 3) tb.expandByPoint(new THREE.Vector3(pts[i], pts[i + 1], pts[i + 2]));
      const bg = scene.background;
      scene.background = new THREE.Color(0xffffff);
      renderer.setSize(w, h, false);
      const cam = placeCamera(THREE, cameras, controls, tb, name, w / h);
      renderer.render(scene, cam);
      const url = renderer.domElement.toDataURL('image/png');
      scene.background = bg;
      for (const [n, m] of Object.entries(meshes)) m.visible = visible[n];
      for (const [g, v] of mg) g.visible = v;
      resize();
      update();
      return url;
    },
  };
}

main().catch((e) => {
  if (!window.artimate) { $('error').textContent = String(e && e.message || e); window.artimate = { ready: false, error: String(e) }; }
  console.error(e);
});
