// lincov studio: the page. Plain JavaScript, no library, no network access
// beyond this server. Every edit goes to the server, which applies it to the
// mission file with ruamel.yaml round-trip (comments kept) and checks it with
// lincov's own loader; the page shows what the server answers.
"use strict";

const S = {
  schema: null, state: null, version: null, selected: ["mission"], palette: null,
  run: null, result: null, zoom: null, lastSeries: null, pending: 0, yamlDirty: false,
};
const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (k === "text") e.textContent = v; else if (v !== undefined && v !== null) e.setAttribute(k, v);
  }
  for (const kid of kids) if (kid !== null && kid !== undefined) e.append(kid);
  return e;
};
const svg = (tag, attrs = {}, text, title) => {
  const e = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  if (title) { const t = document.createElementNS("http://www.w3.org/2000/svg", "title"); t.textContent = title; e.append(t); }
  return e;
};

async function api(method, url, data) {
  const opts = { method, headers: {} };
  if (data !== undefined) { opts.body = JSON.stringify(data); opts.headers["Content-Type"] = "application/json"; }
  const r = await fetch(url, opts);
  const body = await r.json().catch(() => ({}));
  return { status: r.status, body };
}

function status(text) { $("status").textContent = text; }

// ------------------------------------------------------------------ state
function setState(st, opts = {}) {
  S.state = st;
  if (Object.keys(st.defaults || {}).length || !(st.diagnostics || []).length) S.defaults = st.defaults || {};  // the last good ones while the text has problems
  if (st.version !== undefined) S.version = st.version;
  $("file").textContent = st.path;
  $("new-mission").hidden = st.exists;
  const ta = $("yaml");
  if (!opts.keepYaml && !S.yamlDirty && ta.value !== st.text) {
    const [a, b, top] = [ta.selectionStart, ta.selectionEnd, ta.scrollTop];
    ta.value = st.text;
    if (document.activeElement === ta) { ta.setSelectionRange(a, b); ta.scrollTop = top; }
  }
  renderTree();
  if (opts.keepForm) placeDiagnostics(); else renderForm();
  renderDiagnostics();
  renderPaletteOwn();
  if (!S.result) {
    // before a run: the nominal trajectories as soon as the mission formulates, else the plain layout
    if ((st.diagnostics || []).length) { renderScenePlain(); $("time").disabled = true; $("time-label").textContent = "the nominal trajectories show once the mission formulates (see Diagnostics)"; }
    else if (st.version !== S.previewed) { S.previewStale = true; if (workspaceShown()) previewNow(); }
  }
}

async function loadState() {
  const r = await api("GET", "/api/state");
  setState(r.body);
}

function get(tree, path) {
  let node = tree;
  for (const k of path) { if (node === null || node === undefined) return undefined; node = node[k]; }
  return node;
}

// -------------------------------------------------------------- the tree
const GROUPS = [
  ["constants", "Constants", "constant"], ["bodies", "Bodies", "body"], ["sensors", "Sensors", "sensor"], ["platforms", "Platforms", "platform"],
  ["measurements", "Measurements", "measurement"], ["frames", "Frames", "frame"], ["outputs", "Outputs", "output"],
];

function pathKey(p) { return p.join("/"); }

function diagPaths() {
  // path of the deepest located value on each diagnostic's line (see placeDiagnostics)
  const out = new Set();
  for (const d of (S.state.diagnostics || [])) { const p = fieldOf(d); if (p) out.add(p); }
  return out;
}

function renderTree() {
  const ul = $("tree"); ul.replaceChildren();
  const tree = S.state.tree || {};
  const bad = diagPaths();
  const isBad = (prefix) => [...bad].some((p) => p === prefix || p.startsWith(prefix + "/"));
  const item = (label, path) => {
    const li = el("li", { class: "item" + (pathKey(S.selected) === pathKey(path) ? " selected" : "") + (isBad(pathKey(path)) ? " bad" : ""),
      "data-path": pathKey(path), text: label, onclick: () => select(path) });
    return li;
  };
  ul.append(item("mission (name, include)", ["mission"]));
  for (const [key, title, kind] of GROUPS) {
    const add = el("button", { class: "add", type: "button", title: `add a ${kind}`, "data-add": key, text: "+", onclick: () => addElement(key, kind) });
    ul.append(el("li", { class: "group" }, el("span", { text: title }), add));
    const v = tree[key];
    if (Array.isArray(v)) v.forEach((x, i) => ul.append(item(label(key, x, i), [key, String(i)])));
    else if (v && typeof v === "object") for (const name of Object.keys(v)) {
      const li = item(name, [key, name]);
      if (key === "platforms") dropTarget(li, name);
      ul.append(li);
    }
  }
  ul.append(el("li", { class: "group" }, el("span", { text: "Simulation" })));
  ul.append(item("simulation", ["simulation"]));
  ul.append(item("initial_covariance", ["initial_covariance"]));
}

function label(key, x, i) {
  if (key === "measurements" && x && x.sensor) return `${i}: ${x.sensor}`;
  if (key === "outputs" && x && typeof x === "object") {
    const kind = Object.keys(x)[0]; const v = x[kind] || {};
    return `${i}: ${kind}${v.title ? " " + v.title : v.y ? " " + v.y : ""}`;
  }
  return String(i);
}

function select(path) {
  S.selected = path;
  renderTree(); renderForm(); showTab("editor");
}

// ------------------------------------------------------------ the forms
function resolve(node) {
  let guard = 0;
  while (node && node.$ref && guard++ < 10) node = S.schema.$defs[node.$ref.split("/").pop()];
  return node || {};
}

function kindOf(node) {
  node = resolve(node);
  if (node.enum) return "enum";
  if (node.type === "object") return "object";
  if (node.type === "boolean") return "bool";
  if (node.type === "array") {
    const it = resolve(node.items || {});
    return it.type === "object" || it.anyOf && it.anyOf.some((a) => resolve(a).type === "object") ? "list" : "flow";
  }
  if (node.anyOf) {
    const arr = node.anyOf.map(resolve).find((a) => a.type === "array");
    if (arr && kindOf(arr) === "list" && node.anyOf.every((a) => { const x = resolve(a); return x === arr || x.type === "null"; })) return "list";
    const obj = node.anyOf.map(resolve).find((a) => a.type === "object");
    if (obj && node.anyOf.length === 2 && node.anyOf.some((a) => resolve(a).type === "null")) return "object";
    if (node.anyOf.some((a) => { const r = resolve(a); return r.type === "array" || r.type === "object"; })) return "flow";
  }
  return "scalar";
}

function schemaAt(path) {
  // the schema of the element at path (mission top level for ["mission"])
  let node = S.schema;
  if (path[0] === "mission") return S.schema;
  for (const k of path) {
    node = resolve(node);
    if (node.anyOf) node = resolve(node.anyOf.map(resolve).find((a) => a.type === "object" || a.type === "array") || node);
    if (node.type === "array") node = node.items || {};
    else if (node.properties && node.properties[k]) node = node.properties[k];
    else if (node.additionalProperties !== undefined) node = node.additionalProperties || {};
    else return {};
  }
  return resolve(node);
}

function renderForm() {
  // re-rendered on every outside change: the field being typed in keeps its focus and caret
  const active = document.activeElement;
  const keep = active && active.closest && active.closest("#form") && active.name ? [active.name, active.selectionStart, active.selectionEnd] : null;
  buildForm();
  if (keep) {
    const again = $("form").querySelector(`[name="${CSS.escape(keep[0])}"]`);
    if (again) { again.focus(); if (keep[1] !== undefined && again.setSelectionRange) try { again.setSelectionRange(keep[1], keep[2]); } catch (e) { /* a select */ } }
  }
}

function buildForm() {
  const form = $("form"); form.replaceChildren();
  const path = S.selected;
  const tree = S.state.tree;
  $("form-title").textContent = path[0] === "mission" ? "Mission" : path.join(" › ");
  if (!tree) { form.append(el("p", { class: "diag", text: "The YAML has a syntax error; fix it in the YAML pane: " + (S.state.syntax_error || "") })); return; }
  if (path[0] === "mission") {
    const props = S.schema.properties;
    for (const k of ["lincov", "name", "description", "include"]) form.append(field([k], props[k], tree[k]));
  } else {
    const node = schemaAt(path);
    const value = get(tree, path);
    form.append(objectFields(path, node, value));
    if (path.length === 2 && path[0] !== "simulation") {
      form.append(el("button", { type: "button", text: `Delete ${path.join(".")}`, onclick: () => edit([{ op: "delete", path }]).then(() => select(["mission"])) }));
    }
  }
  placeDiagnostics();
}

function objectFields(path, node, value) {
  node = resolve(node);
  const box = el("div");
  if (node.oneOf && node.maxProperties === 1) {  // an output: plot, covariance or browse
    const kind = value && typeof value === "object" ? Object.keys(value)[0] : null;
    if (kind && node.properties[kind]) {
      const sub = node.properties[kind];
      box.append(kindOf(sub) === "object" ? nested(path.concat([kind]), sub, value[kind], kind) : field(path.concat([kind]), sub, value[kind]));
    }
    return box;
  }
  const props = node.properties || {};
  const names = Object.keys(props);
  const extra = value && typeof value === "object" ? Object.keys(value).filter((k) => !(k in props)) : [];
  for (const k of names.concat(extra)) {
    const sub = props[k] || node.additionalProperties || {};
    box.append(field(path.concat([k]), sub, value ? value[k] : undefined));
  }
  if (node.additionalProperties && typeof node.additionalProperties === "object") {
    const what = node.additionalProperties.description || "entry";
    box.append(el("button", { type: "button", class: "add-entry", "data-path": pathKey(path) + "/+", text: `+ ${what}`, onclick: () => addEntry(path, what, node.additionalProperties) }));
  }
  return box;
}

function nested(path, sub, value, title) {
  const fs = el("fieldset", { "data-path": pathKey(path) }, el("legend", { text: title }));
  const r = resolve(sub);
  if (r.description) fs.append(el("div", { class: "help", text: r.description }));
  fs.append(objectFields(path, sub, value));
  return fs;
}

function field(path, sub, value) {
  const name = path[path.length - 1];
  const kind = kindOf(sub);
  const r = resolve(sub);
  const doc = r.description || (sub && sub.description) || "";
  const isMap = r.type === "object" && r.additionalProperties && typeof r.additionalProperties === "object" && !r.properties;
  const absent = value === undefined || value === null;
  if (kind === "object" && (absent || typeof value === "object" && !Array.isArray(value))) {
    if (isMap) {
      const fs = el("fieldset", { "data-path": pathKey(path) }, el("legend", { text: name }));
      for (const k of Object.keys(value || {})) {
        const vsub = r.additionalProperties;
        const entry = kindOf(vsub) === "object" ? nested(path.concat([k]), vsub, value[k], k) : field(path.concat([k]), vsub, value[k]);
        if (entry.tagName === "FIELDSET") entry.querySelector("legend").append(" ", el("button", { type: "button", class: "remove", title: `remove ${k}`,
          text: "×", onclick: () => edit([{ op: "delete", path: path.concat([k]) }]).then(renderForm) }));
        fs.append(entry);
      }
      if (doc) fs.insertBefore(el("div", { class: "help", text: doc }), fs.children[1]);
      fs.append(el("button", { type: "button", class: "add-entry", "data-path": pathKey(path) + "/+", text: `+ ${name} entry`, onclick: () => addEntry(path, null, r.additionalProperties) }));
      return fs;
    }
    const objSub = r.anyOf ? r.anyOf.map(resolve).find((a) => a.type === "object") : sub;
    if (absent) {  // not in the file: its fields, folded; filling one writes the mapping
      const det = el("details", { "data-path": pathKey(path) }, el("summary", { text: `${name} (not set)` }));
      det.append(nested(path, objSub, undefined, name));
      return det;
    }
    return nested(path, objSub, value, name);
  }
  if (name === "off" && path[0] === "measurements") return offEditor(path, value, doc);
  if (kind === "list" && (absent || Array.isArray(value))) {
    const r = resolve(sub).anyOf ? resolve(sub).anyOf.map(resolve).find((a) => a.type === "array") : resolve(sub);
    const fs = el("fieldset", { "data-path": pathKey(path) }, el("legend", { text: name }));
    if (doc) fs.append(el("div", { class: "help", text: doc }));
    (value || []).forEach((v, i) => {
      const item = nested(path.concat([String(i)]), r.items, v, `${name}[${i}]`);
      item.querySelector("legend").append(" ", el("button", { type: "button", class: "remove", title: `remove ${name}[${i}]`, text: "×",
        onclick: () => edit([{ op: "delete", path: path.concat([String(i)]) }]).then(renderForm) }));
      fs.append(item);
    });
    fs.append(el("button", { type: "button", class: "add-item", "data-path": pathKey(path) + "/+", text: `+ ${name} item`, onclick: () => addItem(path, r.items) }));
    return fs;
  }
  if (kind !== "enum" && kind !== "bool" && isEquation(path, r, doc)) return equationField(path, r, value, doc);
  const row = el("div", { class: "field", "data-path": pathKey(path) });
  const id = "f-" + pathKey(path).replace(/[^a-z0-9_]/gi, "_");
  row.append(el("label", { for: id, text: name }));
  let input;
  if (kind === "enum") {
    const dflt = (S.defaults || {})[pathKey(path)];
    input = el("select", { id, name: pathKey(path) }, el("option", { value: "", text: value === undefined ? (dflt ? `(${dflt})` : "(not set)") : "(remove)" }));
    for (const c of r.enum) input.append(el("option", { value: c, text: c }));
    input.value = value === undefined || value === null ? "" : String(value);
    input.addEventListener("change", () => fieldChanged(path, input.value, "enum"));
  } else if (kind === "bool") {
    input = el("select", { id, name: pathKey(path) }, el("option", { value: "", text: "(not set)" }),
      el("option", { value: "true", text: "true" }), el("option", { value: "false", text: "false" }));
    input.value = value === undefined || value === null ? "" : String(value);
    input.addEventListener("change", () => fieldChanged(path, input.value, "bool"));
  } else {
    const text = value === undefined || value === null ? "" : typeof value === "object" ? flow(value) : String(value);
    input = el("input", { id, type: "text", name: pathKey(path), value: text, spellcheck: "false",
      placeholder: value === undefined ? ((S.defaults || {})[pathKey(path)] || placeholder(r, doc)) : "" });
    if (value === undefined) input.classList.add("unset");
    input.dataset.kind = kind; input.dataset.was = typeof value;
    if (name === "file" && path[2] === "trajectory") { input.setAttribute("list", "data-files"); loadFiles(); }
    // a list of scalars (names, times, enum values): "a, b" is written [a, b]
    const scalarList = (x) => { x = resolve(x); return x.type === "array" && !["array", "object"].includes(resolve(x.items || {}).type) && !(resolve(x.items || {}).anyOf || []).some((a) => resolve(a).type === "array"); };
    const listy = (scalarList(r) || (r.anyOf || []).some(scalarList) && !(r.anyOf || []).some((a) => resolve(a).type === "array" && !scalarList(a)))
      && !(Array.isArray(value) && value.some((x) => x !== null && typeof x === "object"));
    if (listy && Array.isArray(value)) input.value = value.join(", ");
    if (listy && value === undefined && !(S.defaults || {})[pathKey(path)]) input.placeholder = "a, b, c";
    input.addEventListener("input", () => fieldChanged(path, input.value, listy ? "list" : kind === "flow" || typeof value === "object" ? "flow" : (r.type === "integer" || r.type === "number") ? "number" : "text"));
  }
  row.append(input);
  if (doc) row.append(el("div", { class: "doc", text: doc }));
  return row;
}

function placeholder(r, doc) {
  if (/SI\) or '<number> <unit>'/.test(doc)) return "number or quantity, e.g. 5 Hz";
  if (r.type === "number") return "number";
  return "(not set)";
}

function flow(v) {
  if (Array.isArray(v)) return "[" + v.map(flow).join(", ") + "]";
  if (v && typeof v === "object") return "{" + Object.entries(v).map(([k, x]) => `${k}: ${flow(x)}`).join(", ") + "}";
  return String(v);
}

const typing = new Map();  // a pause in typing per field: leaving one field for another never drops an edit
function fieldChanged(path, raw, how) {
  const key = pathKey(path);
  clearTimeout(typing.get(key));
  typing.set(key, setTimeout(() => {
    typing.delete(key);
    let op;
    if (raw.trim() === "") op = { op: "delete", path };
    else if (how === "bool") op = { op: "set", path, value: raw === "true" };
    else if ((how === "number" || how === "expr") && /^-?\d+(\.\d*)?([eE][-+]?\d+)?$/.test(raw.trim())) op = { op: "set", path, value: Number(raw) };
    else if (how === "expr") op = { op: "set", path, value: raw };
    else if (how === "list") op = { op: "set", path, yaml: /^\s*[\[{]/.test(raw) || !raw.includes(",") && !Array.isArray(get(S.state.tree, path)) ? raw : `[${raw}]` };
    else if (how === "flow" || how === "number") op = { op: "set", path, yaml: raw };
    else op = { op: "set", path, value: raw };
    edit([op], { keepForm: true });
  }, 300));
}

let chain = Promise.resolve();
function edit(ops, opts = {}) {
  // one edit at a time, each based on the version the previous one wrote
  S.pending++;
  const p = chain.then(() => doEdit(ops, opts)).finally(() => { S.pending--; });
  chain = p.catch(() => {});
  return p;
}

async function doEdit(ops, opts) {
  status("saving…");
  const r = await api("POST", "/api/edit", { ops, base: S.version });
  if (r.status === 400) { status(r.body.error); return r; }
  if (r.status === 409) status("the file changed elsewhere; reloaded it");
  else status(`saved ${new Date().toLocaleTimeString()}`);
  setState(r.body, r.status === 409 ? {} : opts);
  return r;
}

// ------------------------------------------------------------ diagnostics
function fieldOf(d) {
  // the located value a diagnostic is about: on its line, the one starting last at or before its column
  if (!d.here) return null;
  const locs = S.state.locations || {};
  let best = null, bestCol = -1, bestDepth = -1;
  for (const [p, [kl, kc, vl, vc]] of Object.entries(locs)) {
    for (const [line, col] of [[vl, vc], [kl, kc]]) {
      if (line === d.line && col <= d.col) {
        const depth = p.split("/").length;
        if (col > bestCol || col === bestCol && depth > bestDepth) { best = p; bestCol = col; bestDepth = depth; }
      }
    }
  }
  return best;
}

function placeDiagnostics() {
  const form = $("form");
  form.querySelectorAll(".diag").forEach((e) => e.remove());
  form.querySelectorAll(".invalid").forEach((e) => e.classList.remove("invalid"));
  for (const d of (S.state.diagnostics || [])) {
    let p = fieldOf(d);
    if (p === null) continue;
    let target = null;
    while (p && !(target = form.querySelector(`[data-path="${CSS.escape(p)}"]`))) p = p.split("/").slice(0, -1).join("/");
    if (!target) continue;
    const msg = el("div", { class: "diag", role: "alert", text: d.text });
    if (target.classList.contains("field")) {
      target.querySelector("input, select, textarea").classList.add("invalid");
      target.append(msg);
    } else target.insertBefore(msg, target.children[1] || null);
  }
}

function renderDiagnostics() {
  const ul = $("diagnostics"); ul.replaceChildren();
  const ds = S.state.diagnostics || [];
  $("diag-count").textContent = ds.length ? `(${ds.length})` : "";
  if (!ds.length) ul.append(el("li", { class: "ok", text: "lincov check: no problems" }));
  for (const d of ds) ul.append(el("li", { text: d.text, onclick: () => gotoLine(d.line) }));
}

function gotoLine(line) {
  const ta = $("yaml");
  const lines = ta.value.split("\n");
  let start = 0;
  for (let i = 0; i < line - 1 && i < lines.length; i++) start += lines[i].length + 1;
  ta.focus(); ta.setSelectionRange(start, start + (lines[line - 1] || "").length);
  ta.scrollTop = Math.max(0, (line - 5) * 17);
}

// ------------------------------------------------------------- YAML pane
let yamlTimer = null;
$("yaml").addEventListener("input", () => {
  S.yamlDirty = true;
  clearTimeout(yamlTimer);
  yamlTimer = setTimeout(() => {
    S.pending++;
    chain = chain.then(async () => {
      const text = $("yaml").value;
      status("saving…");
      const r = await api("POST", "/api/text", { text, base: S.version });
      if (r.status === 409) { status("the file changed elsewhere; reloaded it"); S.yamlDirty = false; setState(r.body); return; }
      status(`saved ${new Date().toLocaleTimeString()}`);
      if ($("yaml").value === text) S.yamlDirty = false;
      setState(r.body, { keepYaml: true });
    }).catch(() => {}).finally(() => { S.pending--; });
  }, 450);
});

// ------------------------------------------------------- adding elements
function dialog(title, rows, onok) {
  const d = $("dialog");
  $("dialog-title").textContent = title;
  $("dialog-body").replaceChildren(...rows);
  d.onclose = () => { if (d.returnValue === "ok") onok(); };
  d.returnValue = "";
  d.showModal();
}

function row(labelText, input) { return el("div", { class: "row" }, el("label", { text: labelText }), input); }

function uniqueName(base, taken) {
  let n = base, i = 2;
  while (taken.includes(n)) n = `${base}_${i++}`;
  return n;
}

function addElement(key, kind) {
  const tree = S.state.tree || {};
  if (key === "measurements") return addMeasurement();
  if (key === "outputs") return addOutput();
  if (key === "constants") return addEntry(["constants"], "constant", S.schema.$defs.constant);
  const taken = Object.keys(tree[key] || {});
  const name = el("input", { type: "text", id: "new-name", value: uniqueName(kind === "body" ? "earth" : kind, taken) });
  const rows = [row("name", name)];
  let type = null;
  if (key === "platforms") {
    type = el("select", { id: "new-type" });
    for (const t of S.schema.$defs.platform.properties.type.enum) type.append(el("option", { value: t, text: t }));
    rows.push(row("type", type));
  }
  dialog(`New ${kind}`, rows, () => {
    const value = key === "bodies" ? { use: name.value } : key === "platforms" ? { type: type.value } : {};
    edit([{ op: "set", path: [key, name.value], value }]).then(() => select([key, name.value]));
  });
}

function manifestations() {
  const out = [];
  for (const [p, v] of Object.entries((S.state.tree || {}).platforms || {}))
    for (const s of Object.keys((v && v.sensors) || {})) out.push(`${p}.${s}`);
  return out;
}

function sensorInfo(name) {
  const all = S.palette ? S.palette.library.concat(S.palette.mission) : [];
  const own = ((S.state.tree || {}).sensors || {})[name];
  if (own) return { associated_bodies: Object.keys(own.associated_bodies || {}) };
  return all.find((s) => s.name === name) || { associated_bodies: [] };
}

function addMeasurement() {
  // a measurement: a manifestation, its frequency, and the actual bodies of its sensor's associated bodies
  const tree = S.state.tree || {};
  const sensor = el("select", { id: "new-sensor" });
  for (const m of manifestations()) sensor.append(el("option", { value: m, text: m }));
  const freq = el("input", { type: "text", id: "new-frequency", value: "1 Hz" });
  const assoc = el("div", { id: "new-assoc" });
  const fill = () => {
    assoc.replaceChildren();
    const [p, s] = sensor.value.split(".");
    const m = (((tree.platforms || {})[p] || {}).sensors || {})[s] || {};
    const same = Object.entries(tree.platforms || {}).filter(([q, v]) => q !== p && Object.values((v && v.sensors) || {}).some((x) => x && x.sensor === m.sensor)).map(([q]) => q);
    for (const a of sensorInfo(m.sensor).associated_bodies)
      assoc.append(row(a, el("input", { type: "text", "data-assoc": a, value: same.join(", "), placeholder: "platform or body names, a, b" })));
  };
  sensor.addEventListener("change", fill); fill();
  dialog("New measurement", [row("sensor", sensor), row("frequency", freq), assoc], () => {
    const n = (tree.measurements || []).length;
    const value = { sensor: sensor.value };
    for (const i of assoc.querySelectorAll("input")) {
      const names = i.value.split(",").map((x) => x.trim()).filter(Boolean);
      if (names.length) value[i.dataset.assoc] = names.length === 1 ? names[0] : names;
    }
    value.frequency = freq.value;
    edit([{ op: "append", path: ["measurements"], value }]).then(() => select(["measurements", String(n)]));
  });
}

function addOutput() {
  // a plot of an expression, a covariance view or a browse of the full matrix (LANGUAGE.md outputs)
  const first = Object.keys((S.state.tree || {}).platforms || {})[0] || "atlantis";
  const kind = el("select", { id: "new-output-kind" });
  for (const k of ["plot", "covariance", "browse"]) kind.append(el("option", { value: k, text: k }));
  const y = el("input", { type: "text", id: "new-y", value: `3 * sigma(${first}.r)` });
  const title = el("input", { type: "text", id: "new-title", value: "" });
  const rowsIn = el("input", { type: "text", id: "new-rows", value: `${first}.r` });
  const at = el("input", { type: "text", id: "new-at", value: "end" });
  const rows = [row("kind", kind), row("y", y), row("title", title), row("rows", rowsIn), row("at", at)];
  const show = () => {
    const k = kind.value;
    rows[1].hidden = rows[2].hidden = k !== "plot"; rows[3].hidden = k !== "covariance"; rows[4].hidden = k === "plot";
  };
  kind.addEventListener("change", show); show();
  dialog("New output", rows, () => {
    const times = at.value.split(",").map((x) => x.trim()).filter(Boolean);
    let value;
    if (kind.value === "plot") { value = { plot: { x: "t / 60", y: y.value } }; if (title.value) value.plot.title = title.value; }
    else if (kind.value === "covariance") value = { covariance: { rows: rowsIn.value, at: times } };
    else value = { browse: { at: times } };
    const n = ((S.state.tree || {}).outputs || []).length;
    edit([{ op: "append", path: ["outputs"], value }]).then(() => select(["outputs", String(n)]));
  });
}

function addEntry(path, what, sub) {
  // a new named entry of a map: an element with its own form (an error term, an implementation) gets
  // only a name, and its form; a value (a sigma, a constant, an equation) gets its value here
  const name = el("input", { type: "text", id: "new-entry" });
  const r = resolve(sub || {});
  const isMap = r.type === "object" && r.additionalProperties && typeof r.additionalProperties === "object" && !r.properties;
  const structured = kindOf(sub || {}) === "object" && !isMap && r.type === "object";
  const value = el("input", { type: "text", id: "new-entry-value", placeholder: "e.g. 100 m, or a, b for a list" });
  const rows = [row("name", name)];
  if (!structured) rows.push(row("value", value));
  dialog(`New ${what || "entry"} in ${path.join(".")}`, rows, () => {
    const op = structured ? { op: "set", path: path.concat([name.value]), value: {} } : { op: "set", path: path.concat([name.value]), yaml: value.value || "{}" };
    edit([op]).then(() => { renderForm(); const fs = $("form").querySelector(`[data-path="${CSS.escape(pathKey(path.concat([name.value])))}"]`); if (fs) fs.scrollIntoView({ block: "nearest" }); });
  });
}

function addItem(path, items) {
  // a new item of a list of elements: an element with one of several forms (a constraint) asks which
  const r = resolve(items || {});
  const n = (get(S.state.tree, path) || []).length;
  const done = () => renderForm();
  if (r.oneOf && r.maxProperties === 1 && r.properties) {
    const kind = el("select", { id: "new-item-kind" });
    for (const k of Object.keys(r.properties)) kind.append(el("option", { value: k, text: k }));
    const value = el("input", { type: "text", id: "new-item-value", placeholder: "a name, an expression, or leave empty for a form" });
    dialog(`New item of ${path.join(".")}`, [row("kind", kind), row("value", value)], () => {
      const sub = r.properties[kind.value];
      const v = kindOf(sub) === "object" ? {} : value.value;
      edit([{ op: "append", path, value: { [kind.value]: v } }]).then(done);
    });
    return;
  }
  edit([{ op: "append", path, value: {} }]).then(done);
}

async function loadFiles() {
  // the trajectory tables beside the mission, offered as the file field's choices
  const r = await api("GET", "/api/files");
  let dl = $("data-files");
  if (!dl) { dl = el("datalist", { id: "data-files" }); document.body.append(dl); }
  dl.replaceChildren(...(r.body.files || []).map((f) => el("option", { value: f })));
}

// ------------------------------------------------------------ off periods
// a measurement's shut-off periods as rows of start and end, each a number and a time unit
const TIME_UNITS = ["s", "min", "h", "d"];
function splitTime(v) {
  const m = /^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*$/.exec(String(v));
  if (m && (m[2] === "" || TIME_UNITS.includes(m[2]))) return [m[1], m[2] || "s"];
  return [String(v === undefined || v === null ? "" : v), ""];  // "end", an expression: kept as typed
}

function offEditor(path, value, doc) {
  const fs = el("fieldset", { class: "off-editor", "data-path": pathKey(path) }, el("legend", { text: "off periods" }));
  fs.append(el("div", { class: "help", text: (doc ? doc + ": " : "") + "no measurement is taken from start to end (both included)" }));
  const rows = Array.isArray(value) ? value : [];
  if (value !== undefined && value !== null && !Array.isArray(value)) fs.append(el("div", { class: "help", text: `the file has ${flow(value)}; the rows below replace it` }));
  const table = el("div", { class: "off-rows" });
  const write = () => {
    const out = [];
    for (const tr of table.querySelectorAll(".off-row")) {
      const ends = [...tr.querySelectorAll(".off-end")].map((cell) => {
        const num = cell.querySelector("input").value.trim(), unit = cell.querySelector("select").value;
        return unit && num !== "" ? `${num} ${unit}` : num;
      });
      out.push(ends);
    }
    const key = pathKey(path);
    clearTimeout(typing.get(key));
    typing.set(key, setTimeout(() => { typing.delete(key); edit([out.length ? { op: "set", path, value: out } : { op: "delete", path }], { keepForm: true }); }, 300));
  };
  rows.forEach((pair, i) => table.append(offRow(path, i, Array.isArray(pair) ? pair : [pair, ""], write)));
  fs.append(table);
  fs.append(el("button", { type: "button", class: "add-off", "data-path": pathKey(path) + "/+", text: "+ off period", onclick: () => {
    const last = rows.length ? splitTime(rows[rows.length - 1][1]) : ["0", "min"];
    const unit = last[1] || "min";
    edit([{ op: rows.length ? "append" : "set", path, value: rows.length ? [`${last[0]} ${unit}`, `${last[0]} ${unit}`] : [["0 min", "1 min"]] }]).then(renderForm);
  } }));
  return fs;
}

function offRow(path, i, pair, write) {
  const tr = el("div", { class: "off-row", "data-index": String(i), "data-path": pathKey(path.concat([String(i)])) });
  ["start", "end"].forEach((what, j) => {
    const [num, unit] = splitTime(pair[j]);
    const p = pathKey(path.concat([String(i), String(j)]));
    const cell = el("span", { class: "field off-end", "data-path": p });
    const input = el("input", { type: "text", name: p, value: num, "aria-label": `${what} of off period ${i + 1}`, spellcheck: "false", "data-end": what });
    const sel = el("select", { name: p + "/unit", "aria-label": `unit of the ${what}` });
    if (unit === "") sel.append(el("option", { value: "", text: "(as typed)" }));
    for (const u of TIME_UNITS) sel.append(el("option", { value: u, text: u }));
    sel.value = unit;
    input.addEventListener("input", write); sel.addEventListener("change", write);
    cell.append(el("label", { text: what }), input, sel);
    tr.append(cell);
  });
  tr.append(el("button", { type: "button", class: "remove", title: `remove off period ${i + 1}`, text: "×",
    onclick: () => edit([{ op: "delete", path: path.concat([String(i)]) }]).then(renderForm) }));
  return tr;
}

// -------------------------------------------------------- equation editor
// the fields that hold expressions of the language: a sensor's equations (measurement, variance,
// support, sensitivity, an error term's rate and noise, a constraint's expr), trajectory equations,
// output expressions; edited with live syntax feedback from lincov's own expression parser
const EQUATION_KEYS = new Set(["measurement", "variance", "rate", "noise", "expr", "velocity_error", "x", "y", "tau", "sigma"]);
function isEquation(path, r, doc) {
  if (/an expression/.test(doc || "")) return true;
  const name = path[path.length - 1];
  if (path[0] === "sensors" && (path.includes("support") || path.includes("sensitivity")) && path.length >= 4) return true;
  if (path[0] === "sensors" && EQUATION_KEYS.has(name) && !path.includes("implementations")) return true;
  if (path[0] === "platforms" && path[2] === "trajectory" && ["r", "v", "a"].includes(name)) return true;
  return false;
}

function equationField(path, r, value, doc) {
  const rowEl = el("div", { class: "field equation", "data-path": pathKey(path) });
  const id = "f-" + pathKey(path).replace(/[^a-z0-9_]/gi, "_");
  const text = value === undefined || value === null ? "" : typeof value === "object" ? flow(value) : String(value);
  const ta = el("textarea", { id, name: pathKey(path), rows: 1, spellcheck: "false", class: "equation-input", placeholder: doc || "an expression" });
  ta.value = text;
  const out = el("div", { class: "syntax", "aria-live": "polite" });
  rowEl.append(el("label", { for: id, text: path[path.length - 1] }), ta);
  rowEl.append(out);
  if (doc) rowEl.append(el("div", { class: "doc", text: doc }));
  const feedback = async () => {
    const t = ta.value;
    if (t.trim() === "") { out.textContent = ""; out.className = "syntax"; return; }
    const res = await api("POST", "/api/expression", { text: t });
    if (ta.value !== t) return;
    if (res.body.ok) { out.className = "syntax ok"; out.textContent = `parses: ${res.body.text}`; }
    else { out.className = "syntax bad"; out.textContent = `${res.body.message}${res.body.hint ? "; " + res.body.hint : ""}\n${t}\n${" ".repeat(res.body.offset)}^`; }
  };
  ta.addEventListener("input", () => { feedback(); fieldChanged(path, ta.value, "expr"); });
  if (text) feedback();
  return rowEl;
}

// ---------------------------------------------------------------- palette
async function loadPalette() {
  const r = await api("GET", "/api/library");
  S.palette = r.body;
  const ul = $("palette"); ul.replaceChildren();
  for (const s of r.body.library) ul.append(paletteItem(s, false));
  renderPaletteOwn();
}

function renderPaletteOwn() {
  if (!S.palette) return;
  const ul = $("palette");
  ul.querySelectorAll("li.own").forEach((e) => e.remove());
  const sensors = (S.state.tree || {}).sensors || {};
  for (const [name, d] of Object.entries(sensors)) {
    const s = { name, label: (d && d.label) || name, description: (d && d.description) || "",
      error_terms: Object.keys((d && d.error_terms) || {}), implementations: Object.keys((d && d.implementations) || {}),
      default_implementation: d && d.default_implementation, include: null };
    ul.append(paletteItem(s, true));
  }
}

function paletteItem(s, own) {
  const li = el("li", { class: own ? "own" : "", draggable: "true", "data-sensor": s.name, "data-include": s.include || "", title: s.description },
    el("span", { class: "label", text: s.label }), el("span", { class: "name", text: s.name + (own ? " (mission)" : "") }),
    el("button", { type: "button", class: "add", text: "+", title: "add to a platform", onclick: () => manifestDialog(s, null) }));
  li.addEventListener("dragstart", (e) => { e.dataTransfer.setData("text/x-lincov-sensor", JSON.stringify(s)); });
  return li;
}

function dropTarget(node, platform) {
  node.addEventListener("dragover", (e) => { if (e.dataTransfer.types.includes("text/x-lincov-sensor")) { e.preventDefault(); node.classList.add("drop"); } });
  node.addEventListener("dragleave", () => node.classList.remove("drop"));
  node.addEventListener("drop", (e) => {
    e.preventDefault(); node.classList.remove("drop");
    manifestDialog(JSON.parse(e.dataTransfer.getData("text/x-lincov-sensor")), platform);
  });
}

function manifestDialog(s, platform) {
  // the manifestation dialog (thesis figure 4-13): platform, name, implementation, modelled and consider terms
  const tree = S.state.tree || {};
  const plats = Object.keys(tree.platforms || {});
  const psel = el("select", { id: "m-platform" });
  for (const p of plats) psel.append(el("option", { value: p, text: p }));
  if (platform) psel.value = platform;
  const name = el("input", { type: "text", id: "m-name" });
  const setName = () => { name.value = uniqueName(s.name, Object.keys(((tree.platforms || {})[psel.value] || {}).sensors || {})); };
  setName(); psel.addEventListener("change", setName);
  const impl = el("select", { id: "m-implementation" }, el("option", { value: "", text: s.default_implementation ? `(default: ${s.default_implementation})` : "(none)" }));
  for (const i of s.implementations) impl.append(el("option", { value: i, text: i }));
  const model = el("div", { class: "checks", id: "m-model" });
  const consider = el("div", { class: "checks", id: "m-consider" });
  for (const t of s.error_terms) {
    model.append(el("label", { "data-term": t }, el("input", { type: "checkbox", value: t, checked: "" }), " " + t));
    consider.append(el("label", { "data-term": t }, el("input", { type: "checkbox", value: t }), " " + t));
  }
  if (!s.error_terms.length) model.append(el("span", { class: "help", text: "this sensor has no error terms" }));
  const rows = [el("p", { class: "help", text: s.description }), row("platform", psel), row("name", name), row("implementation", impl),
    row("modelled terms", model), row("consider terms", consider)];
  dialog(`Add ${s.name} to a platform`, rows, () => {
    const value = { sensor: s.name };
    if (impl.value) value.implementation = impl.value;
    const on = (box) => [...box.querySelectorAll("input:checked")].map((c) => c.value);
    const m = on(model), c = on(consider);
    if (m.length !== s.error_terms.length) value.model = m;
    if (c.length) { value.consider = c; if (!value.model) value.model = m; }
    const ops = [];
    if (s.include) {
      const inc = tree.include;
      const list = inc === undefined || inc === null ? [] : Array.isArray(inc) ? inc : [inc];
      if (!list.includes(s.include)) {
        if (Array.isArray(inc)) ops.push({ op: "append", path: ["include"], value: s.include });
        else ops.push({ op: "set", path: ["include"], value: list.concat([s.include]) });
      }
    }
    ops.push({ op: "set", path: ["platforms", psel.value, "sensors", name.value], value });
    edit(ops).then(() => select(["platforms", psel.value]));
  });
}

// ------------------------------------------------------------------- runs
$("run").addEventListener("click", async () => {
  $("run").disabled = true; $("cancel").disabled = false;
  setProgress(0, "starting");
  const r = await api("POST", "/api/runs", { backend: $("backend").value });
  if (r.status !== 200) { setProgress(0, r.body.error || "cannot run"); $("run").disabled = false; return; }
  S.run = r.body;
  const es = new EventSource(`/api/runs/${r.body.id}/events`);
  es.addEventListener("progress", (e) => { const d = JSON.parse(e.data); setProgress(d.fraction, d.state); });
  es.addEventListener("end", (e) => {
    es.close();
    const d = JSON.parse(e.data);
    $("run").disabled = false; $("cancel").disabled = true;
    setProgress(d.fraction, d.state);
    if (d.state === "done") showResults(d);
    else { $("run-state").title = d.message; status(d.message.split("\n")[0]); }
  });
});
$("cancel").addEventListener("click", () => { if (S.run) api("POST", `/api/runs/${S.run.id}/cancel`, {}); });

function setProgress(f, state) {
  const pct = Math.round(100 * f);
  $("progress-bar").style.width = pct + "%";
  $("progress-bar").setAttribute("aria-valuenow", String(pct));
  $("run-state").textContent = `${state} ${pct}%`;
}

async function showResults(run) {
  S.result = run; S.zoom = null;
  delete $("results").dataset.shown;
  $("budget").replaceChildren(); $("budget-bar").style.width = "0"; $("budget-go").disabled = false;
  $("no-results").hidden = true; $("results").hidden = false;
  const presets = $("plot-presets"); presets.replaceChildren();
  for (const o of run.outputs) presets.append(el("button", { type: "button", text: o.title || o.y.join(", "), onclick: () => {
    $("plot-y").value = o.y.join("\n"); $("plot-x").value = o.x; S.zoom = null; plot(); } }));
  if (!$("plot-y").value.trim()) $("plot-y").value = run.outputs.length ? run.outputs[0].y.join("\n") : `3 * sigma(${run.platforms[0].name}.r)`;
  if (run.outputs.length && $("plot-x").value === "t / 60") $("plot-x").value = run.outputs[0].x;
  for (const [a, kind] of [["dl-nc", "nc"], ["dl-csv", "csv"], ["dl-report", "report"]]) $(a).href = `/api/runs/${run.id}/download/${kind}`;
  const at = $("cov-at"); at.replaceChildren();
  for (const t of run.covariance_times) at.append(el("option", { value: t, text: `${t} s` }));
  const slider = $("time");
  slider.min = run.t0; slider.max = run.t1; slider.value = run.t0; slider.disabled = false;
  showTab("results");
  await plot();
  await Promise.all([timeline(), covariance(), scene()]);
  $("results").dataset.shown = run.id;  // every view of this run is drawn
}

// ------------------------------------------------------------------- plots
const COLORS = ["#1f5fbf", "#d1495b", "#2a9d5b", "#e09f3e", "#7b4fa0", "#00798c", "#6b7384"];

async function plot() {
  if (!S.result) return;
  const ys = $("plot-y").value.split("\n").map((s) => s.trim()).filter(Boolean);
  const r = await api("POST", `/api/runs/${S.result.id}/series`, { y: ys, x: $("plot-x").value, frame: $("plot-frame").value });
  $("plot-error").textContent = r.status === 200 ? "" : r.body.error;
  if (r.status !== 200) return;
  S.lastSeries = r.body;
  drawPlot();
}

function niceTicks(lo, hi, n = 6) {
  if (!(hi > lo)) { hi = lo + 1; }
  const step0 = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= step0);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

function fmt(v) { const a = Math.abs(v); return a !== 0 && (a >= 1e5 || a < 1e-3) ? v.toExponential(1) : String(+v.toPrecision(6)); }

function drawPlot() {
  const data = S.lastSeries; const g = $("plot"); g.replaceChildren();
  const W = 800, H = 360, L = 70, R = 230, T = 14, B = 36;
  const log = $("plot-log").checked;
  let [x0, x1] = S.zoom || [Math.min(...data.x.filter((v) => v !== null)), Math.max(...data.x.filter((v) => v !== null))];
  const vis = (i) => data.x[i] !== null && data.x[i] >= x0 && data.x[i] <= x1;
  let ylo = Infinity, yhi = -Infinity;
  for (const c of data.curves) c.y.forEach((v, i) => { if (v !== null && vis(i) && (!log || v > 0)) { ylo = Math.min(ylo, v); yhi = Math.max(yhi, v); } });
  if (!isFinite(ylo)) { ylo = log ? 1 : 0; yhi = log ? 10 : 1; }
  if (log) { ylo = Math.pow(10, Math.floor(Math.log10(ylo))); yhi = Math.pow(10, Math.ceil(Math.log10(yhi))); if (yhi <= ylo) yhi = ylo * 10; }
  else if (yhi === ylo) { yhi += 1; ylo -= 1; } else { const pad = (yhi - ylo) * 0.05; ylo = ylo >= 0 && ylo - pad < 0 ? 0 : ylo - pad; yhi += pad; }
  const fy = log ? (v) => T + (H - T - B) * (1 - (Math.log10(v) - Math.log10(ylo)) / (Math.log10(yhi) - Math.log10(ylo)))
    : (v) => T + (H - T - B) * (1 - (v - ylo) / (yhi - ylo));
  const fx = (v) => L + (W - L - R) * (v - x0) / ((x1 - x0) || 1);
  const xt = niceTicks(x0, x1);
  for (const v of xt) { g.append(svg("line", { class: "grid", x1: fx(v), x2: fx(v), y1: T, y2: H - B })); g.append(svg("text", { x: fx(v), y: H - B + 14, "text-anchor": "middle" }, fmt(v))); }
  const yt = log ? (() => { const o = []; for (let e = Math.log10(ylo); e <= Math.log10(yhi) + 1e-9; e++) o.push(Math.pow(10, e)); return o; })() : niceTicks(ylo, yhi);
  for (const v of yt) { g.append(svg("line", { class: "grid", x1: L, x2: W - R, y1: fy(v), y2: fy(v) })); g.append(svg("text", { x: L - 4, y: fy(v) + 4, "text-anchor": "end" }, fmt(v))); }
  g.append(svg("rect", { x: L, y: T, width: W - L - R, height: H - T - B, fill: "none", stroke: "#999" }));
  g.append(svg("text", { x: (L + W - R) / 2, y: H - 4, "text-anchor": "middle" }, data.x_label));
  data.curves.forEach((c, k) => {
    let d = "", pen = false;
    c.y.forEach((v, i) => {
      const ok = v !== null && vis(i) && (!log || v > 0);
      if (!ok) { pen = false; return; }
      d += `${pen ? "L" : "M"}${fx(data.x[i]).toFixed(1)},${fy(v).toFixed(1)}`; pen = true;
    });
    g.append(svg("path", { class: "curve", d, fill: "none", stroke: COLORS[k % COLORS.length], "stroke-width": 1.5 }));
    g.append(svg("line", { x1: W - R + 10, x2: W - R + 28, y1: T + 10 + 16 * k, y2: T + 10 + 16 * k, stroke: COLORS[k % COLORS.length], "stroke-width": 2 }));
    const short = c.label.length > 34 ? c.label.slice(0, 33) + "…" : c.label;
    g.append(svg("text", { x: W - R + 32, y: T + 14 + 16 * k }, short, c.label));
  });
  // zoom: drag across the plot
  let start = null; const band = svg("rect", { y: T, height: H - T - B, fill: "rgba(47,111,222,.15)", width: 0 });
  g.append(band);
  const toX = (e) => { const p = g.createSVGPoint(); p.x = e.clientX; p.y = e.clientY; return p.matrixTransform(g.getScreenCTM().inverse()).x; };
  g.onmousedown = (e) => { start = toX(e); band.setAttribute("x", start); band.setAttribute("width", 0); };
  g.onmousemove = (e) => { if (start !== null) { const x = toX(e); band.setAttribute("x", Math.min(start, x)); band.setAttribute("width", Math.abs(x - start)); } };
  g.onmouseup = (e) => {
    if (start === null) return; const x = toX(e); const a = Math.min(start, x), b = Math.max(start, x); start = null;
    if (b - a > 5) { const inv = (px) => x0 + (px - L) / (W - L - R) * (x1 - x0); S.zoom = [inv(Math.max(a, L)), inv(Math.min(b, W - R))]; drawPlot(); }
  };
  g.ondblclick = () => { S.zoom = null; drawPlot(); };
}
$("plot-go").addEventListener("click", () => { S.zoom = null; plot(); });
$("plot-log").addEventListener("change", () => { if (S.lastSeries) drawPlot(); });

async function timeline() {
  const r = await api("GET", `/api/runs/${S.result.id}/timeline`);
  const g = $("timeline"); g.replaceChildren();
  const rows = r.body.rows, W = 800, L = 170, rh = 14;
  g.setAttribute("viewBox", `0 0 ${W} ${rows.length * rh + 24}`);
  const fx = (t) => L + (W - L - 10) * (t - r.body.t0) / ((r.body.t1 - r.body.t0) || 1);
  rows.forEach((row, k) => {
    g.append(svg("text", { x: L - 4, y: k * rh + 11, "text-anchor": "end" }, `${row.sensor} → ${row.target || "-"}`));
    for (const [a, b, taken] of row.spans)
      g.append(svg("rect", { x: fx(a), y: k * rh + 2, width: Math.max(1, fx(b) - fx(a)), height: rh - 4, fill: taken ? "#2a9d5b" : "#d9a3a8", class: taken ? "taken" : "gated" }));
  });
  const y = rows.length * rh + 14;
  for (const v of niceTicks(r.body.t0, r.body.t1)) g.append(svg("text", { x: fx(v), y, "text-anchor": "middle" }, fmt(v)));
  g.append(svg("text", { x: L, y: y + 10 }, "time (s): green taken, pink gated out or off"));
}

async function covariance() {
  const at = $("cov-at").value; if (at === "") return;
  const rows = $("cov-rows").value.trim();
  const frame = $("cov-frame").value.trim();
  const r = await api("GET", `/api/runs/${S.result.id}/covariance?at=${encodeURIComponent(at)}` + (rows ? `&rows=${encodeURIComponent(rows)}` : "")
    + (frame ? `&frame=${encodeURIComponent(frame)}` : ""));
  const box = $("covariance"); box.replaceChildren();
  if (r.status !== 200) { box.append(el("p", { class: "diag", text: r.body.error })); return; }
  const d = r.body, n = d.states.length;
  const t = el("table", { class: "cov" });
  const head = el("tr", {}, el("th", { text: "state" }), el("th", { text: "1-sigma" }));
  if (n <= 24) d.states.forEach((s, j) => head.append(el("th", { text: String(j) })));
  t.append(head);
  d.states.forEach((s, i) => {
    const tr = el("tr", {}, el("th", { text: `${i} ${s}` }), el("td", { text: d.sigma[i] === null ? "-" : d.sigma[i].toPrecision(4) }));
    if (n <= 24) d.correlation[i].forEach((c) => {
      const a = c === null ? 0 : Math.abs(c);
      tr.append(el("td", { text: c === null ? "" : c.toFixed(2), style: `background: rgba(209,73,91,${a.toFixed(2)})` }));
    });
    t.append(tr);
  });
  box.append(el("p", { class: "help", text: n <= 24 ? "1-sigma (SI units) and correlation coefficients" : "1-sigma (SI units); name a block (e.g. atlantis.r) to see its correlations" }), t);
}
$("cov-at").addEventListener("change", covariance);
$("cov-rows").addEventListener("change", covariance);
$("cov-frame").addEventListener("change", covariance);

async function budget(start) {
  const url = `/api/runs/${S.result.id}/budget`;
  const r = start ? await api("POST", url, {}) : await api("GET", url);
  const d = r.body;
  $("budget-bar").style.width = Math.round(100 * (d.fraction || 0)) + "%";
  $("budget-state").textContent = d.state === "done" ? "final variance shares (%), largest sources first" : d.state === "failed" ? d.message : `computing… ${Math.round(100 * d.fraction)}%`;
  if (d.state === "running") { setTimeout(() => budget(false), 400); return; }
  $("budget-go").disabled = false;
  const box = $("budget"); box.replaceChildren();
  if (d.state !== "done") return;
  const t = el("table", { class: "cov budget" });
  t.append(el("tr", {}, ...d.header.map((h) => el("th", { text: h }))));
  for (const row of d.rows) t.append(el("tr", {}, ...row.map((c, i) => i ? el("td", { text: c }) : el("th", { text: c }))));
  box.append(t);
}
$("budget-go").addEventListener("click", () => { $("budget-go").disabled = true; budget(true); });

// --------------------------------------------------------------- workspace
function icon(kind, x, y, name) {
  const g = svg("g", { class: "platform", "data-name": name, transform: `translate(${x},${y})` });
  const col = { vehicle: "#ffd54a", rover: "#ffb74a", orbiter: "#7fc8ff", beacon: "#b0f27a" }[kind] || "#ccc";
  if (kind === "beacon") g.append(svg("path", { d: "M0,-9 L8,0 L0,9 L-8,0 Z", fill: col }));
  else if (kind === "orbiter") { g.append(svg("rect", { x: -5, y: -5, width: 10, height: 10, fill: col })); g.append(svg("rect", { x: -15, y: -2, width: 30, height: 4, fill: col, opacity: .7 })); }
  else g.append(svg("path", { d: "M0,-10 L7,8 L0,4 L-7,8 Z", fill: col }));
  g.append(svg("text", { x: 11, y: -8 }, name));
  g.addEventListener("click", () => select(["platforms", name]));
  g.addEventListener("dragover", (e) => { e.preventDefault(); g.classList.add("drop"); });
  g.addEventListener("dragleave", () => g.classList.remove("drop"));
  g.addEventListener("drop", (e) => { e.preventDefault(); g.classList.remove("drop"); const d = e.dataTransfer.getData("text/x-lincov-sensor"); if (d) manifestDialog(JSON.parse(d), name); });
  return g;
}

function renderScenePlain() {
  // before a run: the mission's bodies and platforms, laid out around their bodies
  const g = $("scene"); g.replaceChildren();
  const tree = S.state.tree || {};
  const bodies = Object.keys(tree.bodies || {});
  const plats = Object.entries(tree.platforms || {});
  bodies.forEach((b, i) => {
    const cx = (i - (bodies.length - 1) / 2) * 300;
    g.append(svg("circle", { cx, cy: 0, r: 90, fill: "#24518f" }));
    g.append(svg("text", { x: cx, y: 5, "text-anchor": "middle" }, b));
  });
  plats.forEach(([name, p], k) => {
    const a = 2 * Math.PI * k / Math.max(1, plats.length);
    const r = (p && p.type === "orbiter") ? 330 : (p && p.type === "beacon") ? 100 : 200;
    g.append(icon(p && p.type, r * Math.cos(a), r * Math.sin(a), name));
  });
  if (!plats.length) g.append(svg("text", { x: 0, y: 200, "text-anchor": "middle" }, "no platforms yet: add one with + beside Platforms"));
}

async function scene() {
  const slider = $("time");
  const t = Number(slider.value);
  const r = await api("GET", S.result ? `/api/runs/${S.result.id}/scene?t=${t}` : `/api/preview/scene?t=${t}`);
  if (r.status !== 200) {
    if (!S.result) { renderScenePlain(); slider.disabled = true; $("time-label").textContent = "the nominal trajectories show once the mission formulates: " + String(r.body.error || "").split("\n")[0]; }
    return;
  }
  const d = r.body, g = $("scene"); g.replaceChildren();
  if (d.preview) {
    slider.min = d.t0; slider.max = d.t1; slider.disabled = false;
    if (t < d.t0 || t > d.t1) slider.value = Math.min(Math.max(t, d.t0), d.t1);
  }
  g.dataset.view = d.preview ? "preview" : "run";
  let m = 1;
  for (const p of Object.values(d.paths)) for (const [x, y] of p.xy) if (x !== null) m = Math.max(m, Math.abs(x), Math.abs(y));
  const k = 460 / m;
  for (const [name, p] of Object.entries(d.paths)) {
    if (d.kinds[name] !== "body") continue;
    const [x, y] = p.at;
    g.append(svg("circle", { cx: x * k, cy: -y * k, r: Math.max(4, ((d.bodies[name] || {}).radius || 0) * k), fill: "#24518f" }));
    g.append(svg("text", { x: x * k, y: -y * k + 4, "text-anchor": "middle" }, name));
  }
  for (const [name, p] of Object.entries(d.paths)) {
    if (d.kinds[name] === "body") continue;
    g.append(svg("polyline", { points: p.xy.filter((q) => q[0] !== null).map(([x, y]) => `${x * k},${-y * k}`).join(" "), fill: "none", stroke: "#5d7bb0", "stroke-width": 1 }));
  }
  for (const l of d.links) {
    const a = d.paths[l.host], b = d.paths[l.target];
    if (!a || !b) continue;
    g.append(svg("line", { class: l.taken ? "link taken" : "link gated", x1: a.at[0] * k, y1: -a.at[1] * k, x2: b.at[0] * k, y2: -b.at[1] * k,
      stroke: l.taken ? "#4be07a" : "#ff6b6b", "stroke-width": 1.5, "stroke-dasharray": l.taken ? "" : "6 4" }));
  }
  for (const [name, p] of Object.entries(d.paths)) if (d.kinds[name] !== "body") g.append(icon(d.kinds[name], p.at[0] * k, -p.at[1] * k, name));
  const taken = d.links.filter((l) => l.taken).length;
  $("time-label").textContent = `t = ${d.t.toFixed(1)} s; measurements at ${d.link_time.toFixed(1)} s: ${taken} of ${d.links.length} taken (green), gated or off (red dashed); inertial x-y plane` + (d.preview ? "; nominal only (not run yet)" : "");
}
$("time").addEventListener("input", () => { clearTimeout(S.sceneTimer); S.sceneTimer = setTimeout(scene, 60); });

// ------------------------------------------------------------------- tabs
function workspaceShown() { return $("tab-workspace").classList.contains("active"); }
function previewNow() {
  // the preview of the file as saved, computed when the workspace is in view (not on every keystroke elsewhere)
  if (S.result || !S.previewStale || (S.state.diagnostics || []).length) return;
  S.previewStale = false; S.previewed = S.state.version;
  clearTimeout(S.sceneTimer); S.sceneTimer = setTimeout(scene, 50);
}

function showTab(name) {
  document.querySelectorAll(".tabs button").forEach((b) => b.classList.toggle("active", b.dataset.tab === name));
  document.querySelectorAll(".tab").forEach((t) => t.classList.toggle("active", t.id === "tab-" + name));
  if (name === "workspace") previewNow();
}
document.querySelectorAll(".tabs button").forEach((b) => b.addEventListener("click", () => showTab(b.dataset.tab)));

// --------------------------------------------------- other tabs, editors
function watch() {
  const es = new EventSource("/api/events");
  es.addEventListener("file", (e) => {
    const v = JSON.parse(e.data).version;
    if (v !== S.version && !S.pending && !S.yamlDirty) {
      status("the file changed on disk; reloaded it"); loadState();
    }
  });
}

async function templates() {
  const r = await api("GET", "/api/templates");
  const box = $("templates"); box.replaceChildren();
  for (const t of r.body.templates) box.append(el("button", { type: "button", "data-template": t, text: t === "empty" ? "an empty mission" : `the ${t} example`,
    onclick: async () => { const x = await api("POST", "/api/new", { template: t }); if (x.status === 200) { setState(x.body); select(["mission"]); } } }), " ");
}

async function main() {
  S.schema = (await api("GET", "/api/schema")).body;
  await loadState();
  if (!S.state.exists) { templates(); showTab("editor"); }
  await loadPalette();
  watch();
  document.body.dataset.ready = "1";
}
main();
