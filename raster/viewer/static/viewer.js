// raster view: shows the frames the server renders and sends the user's input back (protocol.py).
//
// One WebSocket per tab, opened with the page's ?token=. Text messages from the server are
// "state" (the controls are built from the first and updated from the rest), "error" and "file";
// binary ones are frames and saved images: a 4-byte big-endian header length, a JSON header,
// then a JPEG or PNG. Each frame is drawn, then acknowledged ("ack"), which lets the server send
// the next: the server renders only the newest state, so the view never queues stale frames.
// Input is coalesced to one message per kind per task and carries the time of the
// input (performance.now()), which the frame showing it echoes: the overlay's latency.
// Every message but "ack" and the saves is numbered ("input": the count sent so far), and each
// "state" says the newest number the server has handled: the view is settled when nothing is
// queued, the state has handled the last number sent and the canvas shows a full-size frame of
// that state's version (rasterView.settled(), which tests wait for instead of waiting for time).
// window.rasterView exposes counters for tests and measurements.

const ORBIT_DEGREES_PER_PIXEL = 0.4;
const ZOOM_PER_WHEEL_PIXEL = 0.0015;
const MIN_SIZE = 16, MAX_SIZE = 4096;
const ERROR_SECONDS = 8;

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const context = canvas.getContext("2d");
const token = new URLSearchParams(location.search).get("token") || "";
const decoder = new TextDecoder();

const view = window.rasterView = {
  framesShown: 0, lastHeader: null, latencies: [], errors: [], downloads: [], state: null, connected: false,
  inputs: 0, send, settled,
};

// ------------------------------------------------------------------ connection

const socket = new WebSocket(`ws://${location.host}/ws?token=${encodeURIComponent(token)}`);
socket.binaryType = "arraybuffer";
socket.addEventListener("open", () => {
  view.connected = true;
  setStatus("waiting for the first frame (a fresh install compiles raster first: about 20 s)");
  sendSize();
});
socket.addEventListener("close", (event) => {
  view.connected = false;
  setStatus(event.code === 1001 ? "the viewer stopped: run raster view again, then reload"
                                : `disconnected (${event.code}${event.reason ? ": " + event.reason : ""}); reload to reconnect`);
});
socket.addEventListener("message", (event) => {
  if (typeof event.data === "string") received(JSON.parse(event.data));
  else receivedBinary(event.data);
});

const UNNUMBERED = ["ack", "save_image", "save_scene"];  // they change nothing shown

function send(message) {
  if (socket.readyState !== WebSocket.OPEN) return;
  if (!UNNUMBERED.includes(message.type)) message = { ...message, input: ++view.inputs };
  socket.send(JSON.stringify(message));
}

// All input sent is handled and the canvas shows the full-size frame of the state that follows it.
function settled() {
  const s = view.state, h = view.lastHeader;
  return pending.size === 0 && !flushScheduled && s !== null && s.input === (view.inputs || null) &&
         h !== null && h.format === "raw" && h.version >= s.version;
}

function received(message) {
  if (message.type === "state") showState(message);
  else if (message.type === "error") showError(message.message);
  else if (message.type === "file") download(new Blob([message.text], { type: message.mime }), message.filename);
}

let drawing = Promise.resolve();

function receivedBinary(buffer) {
  const length = new DataView(buffer).getUint32(0);
  const header = JSON.parse(decoder.decode(new Uint8Array(buffer, 4, length)));
  const payload = new Uint8Array(buffer, 4 + length);
  if (header.kind === "file") {
    download(new Blob([payload], { type: header.mime }), header.filename);
    return;
  }
  // Frames are decoded and drawn in the order they came.
  drawing = drawing.then(() => drawFrame(header, payload)).catch((error) => showError(`frame: ${error}`));
}

async function drawFrame(header, payload) {
  // "raw": the pixels themselves (RGBA8), drawn as they are; "jpeg": an image to decode and scale up
  const raw = header.format === "raw" ?
    new ImageData(new Uint8ClampedArray(payload.buffer, payload.byteOffset, payload.byteLength),
                  header.width, header.height) : null;
  const full = header.width === header.full_width && header.height === header.full_height;
  const bitmap = raw !== null && full ? null :
    await createImageBitmap(raw !== null ? raw : new Blob([payload], { type: `image/${header.format}` }));
  if (canvas.width !== header.full_width || canvas.height !== header.full_height) {
    canvas.width = header.full_width;
    canvas.height = header.full_height;
  }
  if (bitmap === null) {
    context.putImageData(raw, 0, 0);  // replaces every pixel, alpha included: no blending, no smoothing
  } else {
    context.imageSmoothingEnabled = !full;
    context.clearRect(0, 0, canvas.width, canvas.height);  // a frame with alpha replaces the last, not over it
    context.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
    bitmap.close();
  }
  send({ type: "ack", seq: header.seq });
  requestAnimationFrame(() => {
    const now = performance.now();
    view.framesShown += 1;
    view.lastHeader = header;
    if (header.input_t !== null && header.input_t > lastMeasuredInput) {
      lastMeasuredInput = header.input_t;
      latency = now - header.input_t;
      view.latencies.push({ latency, at: now, preview: header.preview, width: header.width });
      if (view.latencies.length > 5000) view.latencies.splice(0, 1000);
    }
    setStatus("");
    showOverlay(header);
  });
}

let latency = null, lastMeasuredInput = -1;

function showOverlay(h) {
  const size = h.width === h.full_width ? `${h.width}×${h.height}` : `${h.width}×${h.height} of ${h.full_width}×${h.full_height}`;
  const lines = [
    `frame ${(h.render_ms + h.encode_ms).toFixed(1)} ms (render ${h.render_ms.toFixed(1)}, ${h.format} ${h.encode_ms.toFixed(1)})`,
    `${h.fps} fps sent · ${Math.round(1000 / (h.render_ms + h.encode_ms))} fps possible`,
    `${h.triangles.toLocaleString("en")} triangles · ${size}${h.preview ? " (moving)" : ""}`,
  ];
  if (latency !== null) lines.push(`input to screen ${latency.toFixed(0)} ms`);
  $("overlay").textContent = lines.join("\n");
}

function setStatus(text) { $("status").textContent = text; }

function showError(text) {
  view.errors.push(text);
  const item = document.createElement("li");
  item.textContent = text;
  $("errors").append(item);
  setTimeout(() => item.remove(), ERROR_SECONDS * 1000);
}

function download(blob, filename) {
  view.downloads.push({ filename, size: blob.size });
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = filename;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 60000);
}

// ------------------------------------------------------------------ input

// Chrome already delivers pointer moves once per animation frame; what arrives in one task is merged and
// sent at once after it (waiting for the next animation frame instead would add up to a frame of latency).
const pending = new Map();  // key -> message, merged until sent
let flushScheduled = false;

function queue(key, message, merge) {
  const queued = pending.get(key);
  pending.set(key, queued && merge ? merge(queued, message) : message);
  if (!flushScheduled) {
    flushScheduled = true;
    setTimeout(flush, 0);
  }
}

function flush() {
  flushScheduled = false;
  for (const message of pending.values()) send(message);
  pending.clear();
}

const addDeltas = (fields) => (a, b) => {
  const merged = { ...b };
  for (const f of fields) merged[f] = (a[f] || 0) + (b[f] || 0);
  return merged;
};

let sizeSent = false;

function sendSize() {
  if (socket.readyState !== WebSocket.OPEN) return;  // sent once the socket opens
  const box = $("stage").getBoundingClientRect();
  const clamp = (v) => Math.max(MIN_SIZE, Math.min(MAX_SIZE, Math.floor(v)));
  // While the window is being resized, quick frames; the first size gets a full one at once.
  queue("resize", { type: "resize", width: clamp(box.width), height: clamp(box.height), preview: sizeSent,
                    t: performance.now() });
  sizeSent = true;
}
new ResizeObserver(sendSize).observe($("stage"));

let drag = null;
canvas.addEventListener("pointerdown", (event) => {
  canvas.focus();
  canvas.setPointerCapture(event.pointerId);
  canvas.classList.add("dragging");
  drag = { x: event.clientX, y: event.clientY, pan: event.button === 2 || event.shiftKey };
});
canvas.addEventListener("pointermove", (event) => {
  if (!drag) return;
  const dx = event.clientX - drag.x, dy = event.clientY - drag.y;
  drag.x = event.clientX;
  drag.y = event.clientY;
  if (!dx && !dy) return;
  const t = event.timeStamp;
  if (drag.pan) {
    const height = canvas.getBoundingClientRect().height;
    queue("pan", { type: "pan", x: dx / height, y: dy / height, preview: true, t }, addDeltas(["x", "y"]));
  } else {
    queue("orbit", { type: "orbit", yaw: -dx * ORBIT_DEGREES_PER_PIXEL, pitch: dy * ORBIT_DEGREES_PER_PIXEL,
                     preview: true, t }, addDeltas(["yaw", "pitch"]));
  }
});
const endDrag = () => { drag = null; canvas.classList.remove("dragging"); };
canvas.addEventListener("pointerup", endDrag);
canvas.addEventListener("pointercancel", endDrag);
canvas.addEventListener("contextmenu", (event) => event.preventDefault());
canvas.addEventListener("wheel", (event) => {
  event.preventDefault();
  const pixels = event.deltaY * (event.deltaMode === 1 ? 16 : event.deltaMode === 2 ? 400 : 1);
  queue("zoom", { type: "zoom", factor: Math.exp(pixels * ZOOM_PER_WHEEL_PIXEL), preview: true, t: event.timeStamp },
        (a, b) => ({ ...b, factor: Math.min(100, Math.max(0.01, a.factor * b.factor)) }));
}, { passive: false });
canvas.addEventListener("dblclick", () => send({ type: "reset", t: performance.now() }));
document.addEventListener("keydown", (event) => {
  const typing = ["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement?.tagName);
  if (!typing && (event.key === "r" || event.key === "R") && !event.ctrlKey && !event.metaKey) {
    send({ type: "reset", t: performance.now() });
  }
});

$("reset").addEventListener("click", () => send({ type: "reset", t: performance.now() }));
$("save-image").addEventListener("click", () => send({ type: "save_image" }));
$("save-scene").addEventListener("click", () => send({ type: "save_scene" }));
$("aov").addEventListener("change", (e) => send({ type: "display", aov: e.target.value, t: performance.now() }));
$("samples").addEventListener("change", (e) => send({ type: "display", samples: Number(e.target.value),
                                                       t: performance.now() }));

// ------------------------------------------------------------------ controls, built from the first state

const updaters = [];  // functions (state) => void, refreshing a control unless the user is using it

function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === "class") node.className = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value);
  }
  node.append(...children);
  return node;
}

const row = (label, ...controls) => element("div", { class: "row" }, element("span", {}, label), ...controls);
const block = (label, ...controls) => element("div", { class: "row block" }, element("span", {}, label), ...controls);
const busy = (node) => document.activeElement === node || node.dataset.dragging === "1";

function toHex(rgb) {
  return "#" + rgb.map((c) => Math.round(255 * Math.min(1, Math.max(0, c))).toString(16).padStart(2, "0")).join("");
}
const fromHex = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255);

function segmented(names, labels, current, choose) {
  const group = element("div", { class: "segmented", role: "group" });
  const buttons = names.map((name, i) => element("button", { "data-value": name, onclick: () => choose(name) },
                                                 labels[i]));
  group.append(...buttons);
  group.update = (value) => buttons.forEach((b) => b.setAttribute("aria-pressed", String(b.dataset.value === value)));
  group.update(current);
  return group;
}

function colourInputs(names, values, change) {
  const box = element("div", { class: "colours" });
  const inputs = names.map((name, i) => {
    const input = element("input", { type: "color", value: toHex(values[i]), "data-field": name,
                                     title: `${name}: [${values[i].map((v) => +v.toFixed(3)).join(", ")}]` });
    input.addEventListener("input", () => change(name, fromHex(input.value), true));
    input.addEventListener("change", () => change(name, fromHex(input.value), false));
    box.append(element("label", {}, input, name));
    return input;
  });
  box.update = (valuesNow) => inputs.forEach((input, i) => {
    if (!busy(input)) {
      input.value = toHex(valuesNow[i]);
      input.title = `${names[i]}: [${valuesNow[i].map((v) => +v.toFixed(3)).join(", ")}]`;
    }
  });
  return box;
}

function buildObject(index, object, state) {
  const material = (fields, preview = false) =>
    queue(`material${index}`, { type: "material", object: index, ...fields, preview, t: performance.now() },
          (a, b) => ({ ...a, ...b }));
  const card = element("div", { class: "card", "data-object": index });
  const title = element("small");
  card.append(element("h3", {}, element("span", {}, object.name), title));

  const shadings = object.shadings || state.shadings;  // "pbr" only for an object with a glTF material
  const shading = segmented(shadings, shadings, object.material.shading, (v) => material({ shading: v }));
  shading.dataset.control = "shading";
  const model = segmented(state.models, state.models, object.material.model, (v) => material({ model: v }));
  model.dataset.control = "model";
  const slider = element("input", { type: "range", min: "0", max: "1000", step: "1", "data-control": "shininess-slider",
                                    title: "shininess, 1 to 1000 (log scale)" });
  const number = element("input", { type: "number", min: "0.01", max: "1000000", step: "any",
                                    "data-control": "shininess" });
  const fromSlider = () => +(10 ** (3 * slider.value / 1000)).toPrecision(3);
  slider.addEventListener("pointerdown", () => { slider.dataset.dragging = "1"; });
  slider.addEventListener("input", () => { number.value = fromSlider(); material({ shininess: fromSlider() }, true); });
  slider.addEventListener("change", () => { slider.dataset.dragging = "0"; material({ shininess: fromSlider() }); });
  number.addEventListener("change", () => {
    const value = Number(number.value);
    if (number.value !== "" && Number.isFinite(value)) material({ shininess: value });
  });
  const colours = colourInputs(["ambient", "diffuse", "specular"],
                               [object.material.ambient, object.material.diffuse, object.material.specular],
                               (name, rgb, preview) => material({ [name]: rgb }, preview));
  const doubleSided = element("input", { type: "checkbox", "data-control": "double_sided" });
  doubleSided.addEventListener("change", () => material({ double_sided: doubleSided.checked }));
  // A PBRMaterial's own controls (shading "pbr"), in place of the lecture's
  const unitSlider = (name) => {
    const control = element("input", { type: "range", min: "0", max: "1000", step: "1", "data-control": name,
                                       title: `${name}, 0 to 1` });
    control.addEventListener("pointerdown", () => { control.dataset.dragging = "1"; });
    control.addEventListener("input", () => material({ [name]: +control.value / 1000 }, true));
    control.addEventListener("change", () => { control.dataset.dragging = "0"; material({ [name]: +control.value / 1000 }); });
    return control;
  };
  const metallic = unitSlider("metallic"), roughness = unitSlider("roughness");
  const pbrColours = colourInputs(["base_color", "emissive"],
                                  [object.material.base_color || [1, 1, 1], object.material.emissive || [0, 0, 0]],
                                  (name, rgb, preview) => material({ [name]: rgb }, preview));
  const lecture = element("div", { "data-group": "lecture" }, row("model", model), row("shininess", slider, number),
                          colours);
  const pbr = element("div", { "data-group": "pbr" }, row("metallic", metallic), row("roughness", roughness),
                      pbrColours);
  card.append(block("shading", shading), lecture, pbr, row("double-sided", doubleSided));

  let level = null, normals = null;
  if (object.subdivisions !== null) {
    level = element("span", { "data-control": "subdivisions" });
    const down = element("button", { "data-control": "decrease-subdivisions",
                                     onclick: () => send({ type: "mesh", object: index, subdivisions: current.subdivisions - 1 }) },
                         "Decrease subdivisions");
    const up = element("button", { "data-control": "increase-subdivisions",
                                   onclick: () => send({ type: "mesh", object: index, subdivisions: current.subdivisions + 1 }) },
                       "Increase subdivisions");
    level.buttons = [down, up];
    card.append(row("subdivisions", level), element("div", { class: "buttons" }, down, up));
  }
  if (object.normal_modes.length) {
    const labels = object.normal_modes.map((m) => `${m[0].toUpperCase()}${m.slice(1)} normals`);
    normals = segmented(object.normal_modes, labels, object.normals,
                        (v) => send({ type: "mesh", object: index, normals: v }));
    normals.dataset.control = "normals";
    card.append(block("normals", normals));
  }
  let current = object;
  updaters.push((s) => {
    current = s.objects[index];
    const m = current.material;
    title.textContent = `${current.triangles.toLocaleString("en")} triangles`;
    shading.update(m.shading);
    lecture.hidden = m.shading === "pbr";
    pbr.hidden = m.shading !== "pbr";
    if (m.shading === "pbr") {
      if (!busy(metallic)) metallic.value = String(Math.round(1000 * m.metallic));
      if (!busy(roughness)) roughness.value = String(Math.round(1000 * m.roughness));
      pbrColours.update([m.base_color, m.emissive]);
    }
    model.update(m.model);
    if (!busy(number)) number.value = +m.shininess.toPrecision(6);
    if (!busy(slider)) slider.value = String(Math.round(1000 * Math.log10(Math.max(1, m.shininess)) / 3));
    colours.update([m.ambient, m.diffuse, m.specular]);
    doubleSided.checked = m.double_sided;
    if (level) {
      level.textContent = String(current.subdivisions);
      level.buttons[0].disabled = current.subdivisions <= 0;
      level.buttons[1].disabled = current.subdivisions >= current.max_subdivisions;
    }
    if (normals) normals.update(current.normals);
  });
  return card;
}

function drawPad(pad, light) {
  const g = pad.getContext("2d"), size = pad.width, r = size / 2 - 4;
  g.clearRect(0, 0, size, size);
  g.strokeStyle = "#9aa4b0";
  g.beginPath();
  g.arc(size / 2, size / 2, r, 0, 2 * Math.PI);
  g.moveTo(size / 2 - r, size / 2); g.lineTo(size / 2 + r, size / 2);
  g.moveTo(size / 2, size / 2 - r); g.lineTo(size / 2, size / 2 + r);
  g.stroke();
  const [x, y, z] = light.position, reach = padReach(light);
  const scale = light.position[3] === 0 ? 1 / (Math.hypot(x, y, z) || 1) : 1 / reach;
  const px = size / 2 + r * Math.max(-1, Math.min(1, x * scale)), py = size / 2 - r * Math.max(-1, Math.min(1, y * scale));
  g.beginPath();
  g.arc(px, py, 6, 0, 2 * Math.PI);
  g.fillStyle = z >= 0 ? "#f2b705" : "#ffffff";  // hollow: the light is behind (z < 0)
  g.strokeStyle = "#6b5200";
  g.fill();
  g.stroke();
}

// A point light's pad spans +-reach in x and y.
const padReach = (light) => Math.max(4, 1.5 * Math.hypot(light.position[0], light.position[1]));

function buildLight(index, light, state) {
  const change = (fields, preview = false) =>
    queue(`light${index}`, { type: "light", light: index, ...fields, preview, t: performance.now() },
          (a, b) => ({ ...a, ...b }));
  let current = light;
  const card = element("div", { class: "card", "data-light": index });
  const enabled = element("input", { type: "checkbox", "data-control": "enabled", title: "on / off" });
  enabled.addEventListener("change", () => change({ enabled: enabled.checked }));
  card.append(element("h3", {}, element("span", {}, `Light ${index + 1}`), element("label", {}, enabled, " on")));

  // the kinds of light_kinds.py; choosing one keeps (x, y, z) and takes its w
  const kinds = state.light_kinds.map((k) => k.name);
  const kind = segmented(kinds, kinds.map((name) => name[0].toUpperCase() + name.slice(1)), light.kind,
                         (v) => change({ kind: v }));
  const space = segmented(["camera", "world"], ["Camera", "World"], light.space, (v) => change({ space: v }));
  space.title = "camera: moves with the view, like a headlight; world: stays put as the view turns";
  space.dataset.control = "space";
  const pad = element("canvas", { class: "pad", width: "96", height: "96", "data-control": "pad",
                                  title: "drag to move the light (a directional light: its direction)" });
  const axes = ["x", "y", "z"].map((name, i) => {
    const input = element("input", { type: "number", step: "0.1", "data-axis": name });
    input.addEventListener("change", () => {
      const position = [...current.position];
      position[i] = Number(input.value);
      if (input.value !== "" && Number.isFinite(position[i])) change({ position });
    });
    return input;
  });
  const padMove = (event, preview) => {
    const box = pad.getBoundingClientRect(), r = box.width / 2 - 4;
    let u = (event.clientX - box.left - box.width / 2) / r, v = -(event.clientY - box.top - box.height / 2) / r;
    const length = Math.hypot(u, v);
    if (length > 1) { u /= length; v /= length; }
    const [, , z, w] = current.position;
    let position;
    if (w === 0) {
      position = [u, v, Math.sqrt(Math.max(0, 1 - u * u - v * v)) * (z < 0 ? -1 : 1), 0];
    } else {
      const reach = pad.reach;
      position = [u * reach, v * reach, z, 1];
    }
    current = { ...current, position };
    drawPad(pad, current);
    change({ position: position.map((c) => +c.toFixed(6)) }, preview);
  };
  pad.addEventListener("pointerdown", (event) => {
    pad.setPointerCapture(event.pointerId);
    pad.dataset.dragging = "1";
    pad.reach = padReach(current);
    padMove(event, true);
  });
  pad.addEventListener("pointermove", (event) => { if (pad.dataset.dragging === "1") padMove(event, true); });
  pad.addEventListener("pointerup", (event) => { pad.dataset.dragging = "0"; padMove(event, false); });
  const attenuation = ["a", "b", "c"].map((name, i) => {
    const input = element("input", { type: "number", step: "0.05", min: i === 0 ? "0.001" : "0",
                                     "data-attenuation": name, title: `attenuation ${name}: f = 1 / (a + b d + c d²)` });
    input.addEventListener("change", () => {
      const values = [...current.attenuation];
      values[i] = Number(input.value);
      if (input.value !== "" && Number.isFinite(values[i])) change({ attenuation: values });
    });
    return input;
  });
  const colours = colourInputs(["ambient", "diffuse", "specular"], [light.ambient, light.diffuse, light.specular],
                               (name, rgb, preview) => change({ [name]: rgb }, preview));
  const shadows = element("input", { type: "checkbox", "data-control": "shadows",
                                     title: "shadow mapping: what this light cannot see gets only its ambient" });
  shadows.addEventListener("change", () => change({ shadows: shadows.checked }));
  const positionLabel = element("span", {}, "direction");
  card.append(row("kind", kind), row("space", space),
              element("div", { class: "pad-row" }, pad,
                      element("div", {}, positionLabel, element("div", { class: "triple" }, ...axes))),
              row("attenuation", element("div", { class: "triple" }, ...attenuation)), row("shadows", shadows),
              colours);
  updaters.push((s) => {
    current = s.lights[index];
    card.classList.toggle("off", !current.enabled);
    enabled.checked = current.enabled;
    shadows.checked = current.shadows;
    const directional = current.position[3] === 0;
    kind.update(current.kind);
    space.update(current.space);
    positionLabel.textContent = directional ? "direction" : "position";
    axes.forEach((input, i) => { if (!busy(input)) input.value = +current.position[i].toFixed(4); });
    attenuation.forEach((input, i) => {
      if (!busy(input)) input.value = +current.attenuation[i].toPrecision(4);
      input.disabled = directional;
    });
    colours.update([current.ambient, current.diffuse, current.specular]);
    if (pad.dataset.dragging !== "1") drawPad(pad, current);
  });
  return card;
}

let built = false;

function showState(state) {
  view.state = state;
  if (!built) {
    built = true;
    $("scene-name").textContent = state.name;
    document.title = `${state.name} · raster view`;
    for (const name of state.aovs) $("aov").append(element("option", { value: name }, name));
    for (const n of state.samples_available) $("samples").append(element("option", { value: String(n) },
                                                                          n === 1 ? "off" : `${n}x`));
    if (state.samples_available.length === 1) {
      $("samples").disabled = true;
      $("samples-row").title = "multisample anti-aliasing is not in raster yet";
    }
    $("save-scene").disabled = !state.savable;
    if (!state.savable) $("save-scene").title = "meshes built in Python cannot be named in a scene file";
    state.objects.forEach((object, i) => $("objects").append(buildObject(i, object, state)));
    state.lights.forEach((light, i) => $("lights").append(buildLight(i, light, state)));
    if (!state.lights.length) $("lights").append(element("p", { class: "hint" }, "The scene has no lights."));
  }
  $("aov").value = state.aov;
  $("samples").value = String(state.samples);
  for (const update of updaters) update(state);
}
