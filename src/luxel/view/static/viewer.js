// luxel's viewer front end: one ES module for the `luxel view` page (page.js, over a
// WebSocket) and the notebook widget (anywidget: the default export, over the widget's
// messages). No build step and nothing from a CDN: it is shipped in the package as it is.
//
// The server renders; this module only draws the frames it gets, sends the user's events
// (see luxel/view/protocol.py for the messages) and acknowledges each drawn frame, which
// is the server's flow control.

const CHOICES = {
  renderer: [["raster", "raster"], ["raytrace", "ray tracer"]],
  shading: [["flat", "flat"], ["gouraud", "Gouraud"], ["phong", "Phong"], ["wireframe", "wireframe"]],
  specular: [["phong", "Phong R·V"], ["blinn", "Blinn N·H"]],
};

// Samples per pixel: the rasterizer's multisampling (GL's patterns), the ray tracer's grid.
const SAMPLES = { raster: [1, 2, 4, 8, 16], raytrace: [1, 4, 9, 16] };

export const KEYS = [
  ["1 / 2 / 3", "flat / Gouraud / Phong shading"],
  ["r", "next renderer (raster, ray tracer)"],
  ["b", "Blinn or Phong specular"],
  ["c", "back-face culling on / off"],
  ["t", "next term shown"],
  ["f", "reframe the scene"],
  ["s", "save a PNG of the view"],
  ["drag", "orbit; right or shift drag: pan; wheel: zoom; double-click: reframe"],
];

const TEMPLATE = `
<div class="lx-stage"><canvas data-lx="view" width="640" height="480" tabindex="0"></canvas></div>
<div class="lx-controls">
  <label>renderer <select data-lx="renderer"></select></label>
  <label>shading <select data-lx="shading"></select></label>
  <label>specular <select data-lx="specular"></select></label>
  <label>term <select data-lx="term"><option value="combined">combined</option></select></label>
  <label><input type="checkbox" data-lx="culling" checked> back-face culling</label>
  <label>samples <select data-lx="samples"></select></label>
  <span class="lx-raster"><label><input type="checkbox" data-lx="edges"> edges</label></span>
  <span class="lx-raytrace"><label><input type="checkbox" data-lx="shadows" checked> shadows</label></span>
  <button type="button" data-lx="reframe">reframe</button>
  <button type="button" data-lx="save">save PNG</button>
</div>
<div data-lx="status" class="lx-status">connecting…</div>
<div data-lx="message" class="lx-message"></div>
<details class="lx-more">
  <summary>lights and material</summary>
  <div data-lx="lights" class="lx-lights"></div>
  <div class="lx-material">
    <label>material <select data-lx="material"></select></label>
    <label>ka <input type="color" data-lx="ka"></label>
    <label>kd <input type="color" data-lx="kd"></label>
    <label>ks <input type="color" data-lx="ks"></label>
    <label>n <input type="number" data-lx="n" min="0" max="10000" step="1"></label>
  </div>
</details>
<details class="lx-keys"><summary>keyboard</summary><dl data-lx="keys"></dl></details>
`;

function hex(rgb) {
  const c = (x) => Math.round(255 * Math.min(1, Math.max(0, x))).toString(16).padStart(2, "0");
  return "#" + rgb.map(c).join("");
}

function rgb(hexColour) {
  return [1, 3, 5].map((i) => parseInt(hexColour.slice(i, i + 2), 16) / 255);
}

function fillSelect(select, options) {
  select.replaceChildren(...options.map(([value, text]) => {
    const option = document.createElement("option");
    option.value = String(value);
    option.textContent = text;
    return option;
  }));
}

// The viewer inside `root`, talking through `transport` ({send, listen, close}).
// ids: give the controls their stable element ids (#view, #shading, ...: the page does;
// a notebook may hold several viewers, so the widget does not). keyTarget: where the
// keyboard shortcuts are heard (the page: the document; the widget: its own element).
export function mount(root, transport, { ids = false, keyTarget = root } = {}) {
  root.classList.add("luxel-viewer");
  root.innerHTML = TEMPLATE;
  const ui = {};
  for (const node of root.querySelectorAll("[data-lx]")) {
    ui[node.dataset.lx] = node;
    if (ids) node.id = node.dataset.lx;
  }
  for (const [name, options] of Object.entries(CHOICES)) fillSelect(ui[name], options);
  fillSelect(ui.samples, SAMPLES.raster.map((n) => [n, String(n)]));
  ui.samples.dataset.renderer = "raster";
  ui.keys.replaceChildren(...KEYS.flatMap(([key, what]) => {
    const dt = document.createElement("dt");
    const dd = document.createElement("dd");
    dt.textContent = key;
    dd.textContent = what;
    return [dt, dd];
  }));
  const canvas = ui.view;
  const context = canvas.getContext("2d");
  const viewer = { frames: 0, meta: null, state: null, errors: [], send: (m) => transport.send(m) };
  root.luxel = viewer;
  let drawing = Promise.resolve();
  let recent = [];  // times of the last second's frames, for the status line's fps

  function status() {
    const m = viewer.meta;
    if (!m) return;
    const fps = recent.length > 1 ? (recent.length - 1) / ((recent.at(-1) - recent[0]) / 1000) : 0;
    const what = (m.options.renderer === "raster" ? m.options.shading : "ray traced")
      + (m.options.samples > 1 ? ` ×${m.options.samples}` : "");
    ui.status.textContent = `${m.ms.toFixed(1)} ms · ${m.triangles.toLocaleString("en")} triangles · `
      + `${m.width}×${m.height} · ${what} · ${m.options.term} · ${m.format.toUpperCase()}`
      + (m.preview ? " preview" : "") + (fps ? ` · ${fps.toFixed(0)} fps` : "");
  }

  function showOptions(options) {
    const renderer = options.renderer || ui.renderer.value;
    if (ui.samples.dataset.renderer !== renderer) {
      fillSelect(ui.samples, SAMPLES[renderer].map((n) => [n, String(n)]));
      ui.samples.dataset.renderer = renderer;
    }
    for (const name of ["renderer", "shading", "specular", "term", "samples"]) {
      if (options[name] !== undefined) ui[name].value = String(options[name]);
    }
    for (const [name, box] of [["cull", "culling"], ["shadows", "shadows"], ["edges", "edges"]]) {
      if (options[name] !== undefined) ui[box].checked = options[name];
    }
    root.classList.toggle("lx-raytracing", renderer === "raytrace");
  }

  function showState(state) {
    viewer.state = state;
    fillSelect(ui.term, state.terms.map((t) => [t, t]));
    showOptions(state.options);
    const keep = ui.material.value;
    fillSelect(ui.material, state.materials.map((m) => [m.index, m.name]));
    if (keep && state.materials[Number(keep)]) ui.material.value = keep;
    showMaterial();
    ui.lights.replaceChildren(...state.lights.map(lightControls));
  }

  function lightControls(light) {
    const row = document.createElement("div");
    row.className = "lx-light";
    const toggle = document.createElement("input");
    toggle.type = "checkbox";
    toggle.checked = light.on;
    toggle.dataset.lx = `light-${light.index}`;
    if (ids) toggle.id = toggle.dataset.lx;
    toggle.addEventListener("change", () =>
      transport.send({ type: "light", index: light.index, on: toggle.checked }));
    const label = document.createElement("label");
    label.append(toggle, ` ${light.kind} ${light.index}`);
    row.append(label);
    const field = light.position ? "position" : "direction";
    const inputs = light[field].map((value, axis) => {
      const input = document.createElement("input");
      input.type = "number";
      input.step = "0.5";
      input.value = String(+value.toFixed(3));
      input.title = `${field} ${"xyz"[axis]}`;
      input.addEventListener("change", () => {
        const vector = inputs.map((i) => Number(i.value));
        if (vector.every(Number.isFinite)) {
          transport.send({ type: "light", index: light.index, [field]: vector });
        }
      });
      return input;
    });
    row.append(` ${field} `, ...inputs);
    return row;
  }

  function showMaterial() {
    const m = viewer.state && viewer.state.materials[Number(ui.material.value || 0)];
    for (const name of ["ka", "kd", "ks", "n"]) ui[name].disabled = !m;
    if (!m) return;
    ui.ka.value = hex(m.ka);
    ui.kd.value = hex(m.kd);
    ui.ks.value = hex(m.ks);
    ui.n.value = String(m.n);
  }

  function showFrame(meta, data) {
    drawing = drawing.then(async () => {
      const blob = new Blob([data], { type: `image/${meta.format}` });
      if (meta.save) {
        const link = document.createElement("a");
        link.href = URL.createObjectURL(blob);
        link.download = "luxel-view.png";
        link.click();
        setTimeout(() => URL.revokeObjectURL(link.href), 10000);
        return;
      }
      const bitmap = await createImageBitmap(blob);
      if (canvas.width !== meta.width || canvas.height !== meta.height) {
        canvas.width = meta.width;
        canvas.height = meta.height;
      }
      context.imageSmoothingEnabled = meta.preview;  // a preview is scaled up, a frame is 1:1
      context.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
      bitmap.close();
      viewer.frames += 1;
      viewer.meta = meta;
      const now = performance.now();
      recent.push(now);
      recent = recent.filter((t) => now - t <= 1000);
      showOptions(meta.options);
      status();
      transport.send({ type: "ack", frame: meta.id });
    }).catch((error) => { viewer.errors.push(String(error)); });
  }

  transport.listen((meta, data) => {
    if (meta.type === "frame" && data) showFrame(meta, data);
    else if (meta.type === "state") showState(meta);
    else if (meta.type === "error") {
      viewer.errors.push(meta.message);
      ui.message.textContent = meta.message;
    } else if (meta.type === "closed") {
      ui.status.textContent = "disconnected: the viewer's server has stopped";
    }
  });

  const options = (change) => transport.send({ type: "options", ...change });
  ui.renderer.addEventListener("change", () => options({ renderer: ui.renderer.value }));
  ui.shading.addEventListener("change", () => options({ shading: ui.shading.value }));
  ui.specular.addEventListener("change", () => options({ specular: ui.specular.value }));
  ui.term.addEventListener("change", () => options({ term: ui.term.value }));
  ui.samples.addEventListener("change", () => options({ samples: Number(ui.samples.value) }));
  ui.culling.addEventListener("change", () => options({ cull: ui.culling.checked }));
  ui.shadows.addEventListener("change", () => options({ shadows: ui.shadows.checked }));
  ui.edges.addEventListener("change", () => options({ edges: ui.edges.checked }));
  ui.reframe.addEventListener("click", () => transport.send({ type: "reframe" }));
  ui.save.addEventListener("click", () => transport.send({ type: "save" }));
  ui.material.addEventListener("change", showMaterial);
  for (const name of ["ka", "kd", "ks"]) {
    ui[name].addEventListener("input", () => transport.send(
      { type: "material", index: Number(ui.material.value), [name]: rgb(ui[name].value) }));
  }
  ui.n.addEventListener("change", () => {
    const n = Number(ui.n.value);
    if (Number.isFinite(n) && n >= 0) {
      transport.send({ type: "material", index: Number(ui.material.value), n });
    }
  });

  // The mouse: drags are summed per animation frame (the server sums them too).
  let drag = null;
  let moved = { orbit: [0, 0], pan: [0, 0] };
  let flushing = false;
  function flush() {
    flushing = false;
    for (const mode of ["orbit", "pan"]) {
      const [dx, dy] = moved[mode];
      if (dx || dy) transport.send({ type: mode, dx, dy });
    }
    moved = { orbit: [0, 0], pan: [0, 0] };
  }
  canvas.addEventListener("pointerdown", (event) => {
    drag = { mode: event.button === 2 || event.shiftKey ? "pan" : "orbit",
             x: event.clientX, y: event.clientY };
    canvas.setPointerCapture(event.pointerId);
    canvas.focus();
    event.preventDefault();
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!drag) return;
    const scale = canvas.width / (canvas.clientWidth || canvas.width);  // CSS px → image px
    moved[drag.mode][0] += (event.clientX - drag.x) * scale;
    moved[drag.mode][1] += (event.clientY - drag.y) * scale;
    drag.x = event.clientX;
    drag.y = event.clientY;
    if (!flushing) {
      flushing = true;
      requestAnimationFrame(flush);
    }
  });
  const release = () => {
    if (!drag) return;
    drag = null;
    flush();
    transport.send({ type: "rest" });
  };
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", release);
  canvas.addEventListener("contextmenu", (event) => event.preventDefault());
  canvas.addEventListener("dblclick", () => transport.send({ type: "reframe" }));
  canvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    const lines = event.deltaMode === 1 ? 33 : event.deltaMode === 2 ? 400 : 1;
    transport.send({ type: "zoom", delta: event.deltaY * lines });
  }, { passive: false });

  const next = (list, value) => list[(list.indexOf(value) + 1) % list.length];
  function onKey(event) {
    const tag = event.target && event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return;
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const key = event.key;
    const change = {
      "1": { shading: "flat" }, "2": { shading: "gouraud" }, "3": { shading: "phong" },
      r: { renderer: next(["raster", "raytrace"], ui.renderer.value) },
      b: { specular: ui.specular.value === "blinn" ? "phong" : "blinn" },
      c: { cull: !ui.culling.checked },
      t: { term: next([...ui.term.options].map((o) => o.value), ui.term.value) },
    }[key];
    if (change) {
      options(change);
      showOptions(change);
    } else if (key === "f") transport.send({ type: "reframe" });
    else if (key === "s") transport.send({ type: "save" });
    else return;
    event.preventDefault();
  }
  keyTarget.addEventListener("keydown", onKey);

  transport.send({ type: "hello" });
  viewer.close = () => {
    keyTarget.removeEventListener("keydown", onKey);
    transport.close();
  };
  return viewer;
}

// Messages over a WebSocket: JSON text; a frame's metadata is followed by its image bytes.
export function websocketTransport(url) {
  const socket = new WebSocket(url);
  socket.binaryType = "arraybuffer";
  const waiting = [];
  let handler = () => {};
  let frame = null;
  socket.addEventListener("open", () => {
    for (const text of waiting.splice(0)) socket.send(text);
  });
  socket.addEventListener("message", (event) => {
    if (typeof event.data === "string") {
      const meta = JSON.parse(event.data);
      if (meta.type === "frame") frame = meta;
      else handler(meta, null);
    } else if (frame) {
      const meta = frame;
      frame = null;
      handler(meta, event.data);
    }
  });
  socket.addEventListener("close", () => handler({ type: "closed" }, null));
  return {
    send(message) {
      const text = JSON.stringify(message);
      if (socket.readyState === WebSocket.OPEN) socket.send(text);
      else if (socket.readyState === WebSocket.CONNECTING) waiting.push(text);
    },
    listen(callback) { handler = callback; },
    close() { socket.close(); },
  };
}

// Messages through a Jupyter widget (anywidget's model): the image is the message's buffer.
export function widgetTransport(model) {
  let handler = () => {};
  const receive = (message, buffers) => handler(message, buffers && buffers.length ? buffers[0] : null);
  model.on("msg:custom", receive);
  return {
    send(message) { model.send(message); },
    listen(callback) { handler = callback; },
    close() { model.off("msg:custom", receive); },
  };
}

// anywidget's entry point: lx.show(...) in a notebook.
export default {
  render({ model, el }) {
    const viewer = mount(el, widgetTransport(model), { ids: false, keyTarget: el });
    el.tabIndex = 0;
    return () => viewer.close();
  },
};
