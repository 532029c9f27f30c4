// stochtower dashboard: submit, watch and compare jobs. Plain JS + uPlot (vendored).
"use strict";

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
};

// The API key (auth = "keys"): kept in sessionStorage (this tab only), sent as a header on
// every request, never in a URL.
const KEY = "stochtower-key";
function authHeaders() {
  const k = sessionStorage.getItem(KEY);
  return k ? { Authorization: `Bearer ${k}` } : {};
}

let keyPrompt = null;
// Asks for a key (once at a time); resolves when the dialog closes.
function askKey(why) {
  if (keyPrompt) return keyPrompt;
  const d = $("#key-dialog");
  $("#key-why").textContent = why;
  $("#key-input").value = "";
  keyPrompt = new Promise((resolve) => {
    d.addEventListener("close", () => {
      const v = $("#key-input").value.trim();
      if (d.returnValue === "ok" && v) sessionStorage.setItem(KEY, v);
      keyPrompt = null;
      resolve(!!(d.returnValue === "ok" && v));
    }, { once: true });
  });
  if (typeof d.showModal === "function") d.showModal(); else d.setAttribute("open", "");
  return keyPrompt;
}

// Explains 401, 403 and 429 in the header's notice.
function explain(status, body) {
  const n = $("#auth-notice");
  const detail = body && body.detail ? ` (${body.detail})` : "";
  if (status === 403) n.textContent = `Not allowed with this key: a read key can look but not submit or dismiss${detail}.`;
  else if (status === 429) n.textContent = `Too many requests or a quota reached; wait and retry${detail}.`;
  else if (status === 401) n.textContent = `The server needs a valid API key${detail}.`;
  else { n.hidden = true; return; }
  n.hidden = false;
}

async function api(path, options = {}, retried = false) {
  const headers = Object.assign({ Accept: "application/json" }, authHeaders(), options.headers || {});
  const r = await fetch(path, Object.assign({}, options, { headers }));
  const type = r.headers.get("content-type") || "";
  const body = r.status === 304 ? null : type.includes("json") ? await r.json() : await r.text();
  if (r.status === 401 && !retried) {
    $("#key-button").hidden = false;
    const why = sessionStorage.getItem(KEY) ? "The key was refused (unknown, revoked or expired): enter another." : "This service needs an API key (ask its operator: `stochtower keys create`). It is kept for this browser tab only.";
    if (await askKey(why)) { await whoami(); return api(path, options, true); }
  }
  if ([401, 403, 429].includes(r.status)) explain(r.status, body);
  return { status: r.status, body, etag: r.headers.get("etag") };
}

// Who the key is: tenant and role in the header.
async function whoami() {
  const r = await fetch("/whoami", { headers: Object.assign({ Accept: "application/json" }, authHeaders()) });
  if (r.status !== 200) { $("#who").textContent = ""; return; }
  const w = await r.json();
  $("#who").textContent = w.auth === "keys" ? ` · tenant ${w.tenant} (${w.role}, key ${w.prefix})` : "";
  $("#key-button").hidden = w.auth !== "keys";
  $("#auth-notice").hidden = true;
}

// JSON pointers (RFC 6901) into the inputs object.
function getAt(obj, pointer) {
  return pointer.split("/").slice(1).reduce((o, k) => (o == null ? undefined : o[k]), obj);
}
function setAt(obj, pointer, value) {
  const keys = pointer.split("/").slice(1);
  let o = obj;
  keys.slice(0, -1).forEach((k) => { if (typeof o[k] !== "object" || o[k] === null) o[k] = {}; o = o[k]; });
  if (value === undefined) delete o[keys[keys.length - 1]];
  else o[keys[keys.length - 1]] = value;
}

const SDOF = { sdof: { mass_kg: 1, stiffness_n_per_m: 10, damping_ratio: 0.05 } };
const sdofFields = [
  { pointer: "/structure/sdof/mass_kg", label: "Mass", unit: "kg", range: "> 0" },
  { pointer: "/structure/sdof/stiffness_n_per_m", label: "Stiffness", unit: "N/m", range: "> 0" },
  { pointer: "/structure/sdof/damping_ratio", label: "Damping ratio", unit: "–", range: "0 < ζ < 1", step: 0.01 },
];
const PRESETS = [
  {
    id: "sdof-white", title: "SDOF, white noise (thesis §2.1.3)", processes: ["pde", "analytic", "monte-carlo"],
    inputs: { structure: SDOF, load: { white_noise: { mean_n: 30, std_n: 5 } }, discretisation: { time_step_s: 0.05 } },
    fields: [...sdofFields,
      { pointer: "/load/white_noise/mean_n", label: "Mean force", unit: "N", range: "any" },
      { pointer: "/load/white_noise/std_n", label: "Force std", unit: "N", range: "> 0" },
      { pointer: "/discretisation/time_step_s", label: "Time step", unit: "s", range: "0 < Δt ≤ 10", step: 0.01 }],
  },
  {
    id: "sdof-transient", title: "SDOF, transient from rest (PDE)", processes: ["pde"],
    inputs: { structure: SDOF, load: { white_noise: { mean_n: 30, std_n: 5 } },
      options: { transient: { start: "rest", times_s: [0, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 10, 15, 20, 30] } } },
    fields: [...sdofFields,
      { pointer: "/load/white_noise/mean_n", label: "Mean force", unit: "N", range: "any" },
      { pointer: "/load/white_noise/std_n", label: "Force std", unit: "N", range: "> 0" }],
  },
  {
    id: "sdof-ar1", title: "SDOF, AR(1) force (φ = 0.7)", processes: ["pde", "analytic", "monte-carlo"],
    inputs: { structure: SDOF, load: { ar1: { mean_n: 30, phi: 0.7, noise_variance_n2: 12.75 } } },
    fields: [...sdofFields,
      { pointer: "/load/ar1/mean_n", label: "Mean force", unit: "N", range: "any" },
      { pointer: "/load/ar1/phi", label: "φ", unit: "–", range: "−1 < φ < 1", step: 0.01 },
      { pointer: "/load/ar1/noise_variance_n2", label: "Noise variance", unit: "N²", range: "> 0" }],
  },
  {
    id: "tower-lc", title: "NREL 5-MW tower, IEC class B load case", processes: ["analytic", "pde", "monte-carlo"],
    inputs: { structure: { tower: "nrel5mw-thesis", mode: 1 }, load: { wind: { v_ref_m_per_s: 20, turbulence_class: "B" } } },
    fields: [
      { pointer: "/load/wind/v_ref_m_per_s", label: "Load case (IEC class B)", unit: "m/s", kind: "loadcase" },
      { pointer: "/structure/mode", label: "Mode", unit: "–", range: "1 … 20", step: 1 },
      { pointer: "/load/wind/forcing", label: "Forcing", unit: "", kind: "select", options: ["kaimal", "ar1", "white"] },
      { pointer: "/aerodynamics", label: "Aerodynamics (default: the rotor on analytic and Monte Carlo, the thesis' model on pde)", unit: "", kind: "select", options: ["", "rotor", "thesis"] }],
  },
  {
    id: "tower-drag", title: "Tower drag, load case 2", processes: ["tower-drag", "pde", "monte-carlo"],
    inputs: { structure: { tower: "nrel5mw-thesis", mode: 1 },
      load: { tower_drag: { v_ref_m_per_s: 4, sigma_v_m_per_s: 1.204, drag_coefficient: 0.3, air_density_kg_per_m3: 1.25, shear_exponent: 0.14, z_ref_m: 87.6 } } },
    fields: [
      { pointer: "/load/tower_drag/v_ref_m_per_s", label: "Mean wind", unit: "m/s", range: "0 < V ≤ 100" },
      { pointer: "/load/tower_drag/sigma_v_m_per_s", label: "Turbulence σ_v", unit: "m/s", range: "0 < σ ≤ 50" },
      { pointer: "/load/tower_drag/drag_coefficient", label: "Drag coefficient", unit: "–", range: "0 < C_D ≤ 10", step: 0.05 }],
  },
  {
    id: "lifetime-base", title: "NREL 5-MW, 20-year fatigue at the base (IEC class B, Rayleigh 10 m/s)", processes: ["lifetime"],
    inputs: { structure: { tower: "nrel5mw-thesis" }, wind_distribution: { rayleigh: { mean_m_per_s: 10 } },
      operating_range_m_per_s: [3, 25], design_life_years: 20, availability: 1, method: "analytic",
      fatigue: { sn_curve: "dnv-d", scf: 1, wohler_exponent: 4 }, extremes: { return_period_years: 50 } },
    fields: [
      { pointer: "/wind_distribution/rayleigh/mean_m_per_s", label: "Mean wind at hub (Rayleigh)", unit: "m/s", range: "0 < V_ave ≤ 50 (IEC I 10, II 8.5, III 7.5)" },
      { pointer: "/operating_range_m_per_s", label: "Operating range (cut-in, cut-out)", unit: "m/s", kind: "list", range: "0 ≤ cut-in < cut-out ≤ 100" },
      { pointer: "/design_life_years", label: "Design life", unit: "years", range: "0 < T ≤ 200" },
      { pointer: "/availability", label: "Availability", unit: "–", range: "0 < a ≤ 1", step: 0.01 },
      { pointer: "/method", label: "Route per load case", unit: "", kind: "select", options: ["analytic", "monte-carlo", "pde"] },
      { pointer: "/fatigue/sn_curve", label: "S–N curve (DNV-RP-C203, in air)", unit: "", kind: "select", options: ["dnv-d", "dnv-e"] },
      { pointer: "/fatigue/scf", label: "Stress concentration factor", unit: "–", range: "0 < SCF ≤ 20", step: 0.05 },
      { pointer: "/fatigue/wohler_exponent", label: "DEL Wöhler exponent m", unit: "–", range: "0 < m ≤ 20", step: 1 },
      { pointer: "/extremes/return_period_years", label: "Return period", unit: "years", range: "0 < T_R ≤ 10000" },
      { pointer: "/aerodynamics", label: "Aerodynamics (default: the rotor on the analytic route)", unit: "", kind: "select", options: ["", "rotor", "thesis"] }],
  },
  {
    id: "tower-sections", title: "Tower sections: stress, fatigue and 10-minute extremes (one load case)", processes: ["analytic", "monte-carlo", "pde"],
    inputs: { structure: { tower: "nrel5mw-thesis", mode: 1 }, load: { wind: { v_ref_m_per_s: 12, turbulence_class: "B" } },
      sections: { heights_m: [0, 21.9, 43.8, 65.7] }, fatigue: { sn_curve: "dnv-d", scf: 1 }, extremes: { duration_s: 600, quantiles: [0.5, 0.9, 0.99] } },
    fields: [
      { pointer: "/load/wind/v_ref_m_per_s", label: "Load case (IEC class B)", unit: "m/s", kind: "loadcase" },
      { pointer: "/sections/heights_m", label: "Section heights", unit: "m", kind: "list", range: "0 … 87.6 (the tower's height)" },
      { pointer: "/structure/modes", label: "Superposed modes (analytic, Monte Carlo)", unit: "–", kind: "list", range: "1 … 20, default 1, 2, 3" },
      { pointer: "/fatigue/sn_curve", label: "S–N curve (DNV-RP-C203, in air)", unit: "", kind: "select", options: ["dnv-d", "dnv-e"] },
      { pointer: "/fatigue/scf", label: "Stress concentration factor", unit: "–", range: "0 < SCF ≤ 20", step: 0.05 },
      { pointer: "/extremes/duration_s", label: "Short-term period", unit: "s", range: "0 < T ≤ 1e8 (default 600)" }],
  },
  {
    id: "modal", title: "Modal analysis of the tower", processes: ["modal"],
    inputs: { structure: { tower: "nrel5mw-thesis" }, discretisation: { dofs: 20, stiffness: "beam-fe", elements: 40 } },
    fields: [
      { pointer: "/discretisation/dofs", label: "DOFs", unit: "–", range: "1 … 200", step: 1 },
      { pointer: "/discretisation/elements", label: "Beam elements", unit: "–", range: "multiple of DOFs, ≤ 800", step: 1 },
      { pointer: "/discretisation/stiffness", label: "Stiffness", unit: "", kind: "select", options: ["beam-fe", "flexibility-matrix"] }],
  },
  {
    id: "oc3-waves", title: "OC3 monopile, wind and waves (H_s 6 m, T_p 10 s, 12 m/s)", processes: ["offshore"],
    inputs: { structure: { monopile: { preset: "oc3" }, mode: 1 },
      load: { waves: { significant_wave_height_m: 6, peak_period_s: 10, spectrum: "jonswap", peak_enhancement: 3.3 }, wind: { v_ref_m_per_s: 12, turbulence_class: "B" } },
      options: { route: "analytic" } },
    fields: [
      { pointer: "/load/waves/significant_wave_height_m", label: "Significant wave height H_s", unit: "m", range: "0 < H_s ≤ 30, not steeper than H_s/λ_p = 1/7" },
      { pointer: "/load/waves/peak_period_s", label: "Peak period T_p", unit: "s", range: "0 < T_p ≤ 30" },
      { pointer: "/load/waves/spectrum", label: "Wave spectrum", unit: "", kind: "select", options: ["jonswap", "pierson-moskowitz"] },
      { pointer: "/load/waves/peak_enhancement", label: "JONSWAP γ", unit: "–", range: "1 … 10 (JONSWAP only)", step: 0.1 },
      { pointer: "/load/wind/v_ref_m_per_s", label: "Mean wind at hub (IEC class B)", unit: "m/s", range: "0 < V ≤ 50" },
      { pointer: "/structure/monopile/water_depth_m", label: "Water depth", unit: "m", range: "> 0 (OC3 20)" },
      { pointer: "/structure/monopile/pile_diameter_m", label: "Pile diameter", unit: "m", range: "> 0 (OC3 6)" },
      { pointer: "/options/route", label: "Route", unit: "", kind: "select", options: ["analytic", "monte-carlo", "pde"] },
      { pointer: "/options/drag_coefficient", label: "Morison C_D", unit: "–", range: "0 … 10 (default 1)", step: 0.1 },
      { pointer: "/options/inertia_coefficient", label: "Morison C_M", unit: "–", range: "0 … 10 (default 2)", step: 0.1 },
      { pointer: "/aerodynamics", label: "Aerodynamics (default: the turbine on analytic and Monte Carlo, the thesis' model on pde)", unit: "", kind: "select", options: ["", "rotor", "thesis"] }],
  },
  {
    id: "oc3-climate", title: "OC3 monopile, 20-year fatigue: sea states given the wind (Weibull 2, 10 m/s)", processes: ["offshore"],
    inputs: { structure: { monopile: { preset: "oc3" } },
      climate: { wind_distribution: { weibull: { shape: 2, scale_m_per_s: 10 } }, design_life_years: 20, availability: 1, sn_curve: "dnv-d",
        sea_states: [
          { v_ref_m_per_s: 4, significant_wave_height_m: 1.0, peak_period_s: 6, probability: 0.6 },
          { v_ref_m_per_s: 4, significant_wave_height_m: 1.5, peak_period_s: 7, probability: 0.4 },
          { v_ref_m_per_s: 10, significant_wave_height_m: 1.8, peak_period_s: 7, probability: 0.5 },
          { v_ref_m_per_s: 10, significant_wave_height_m: 2.5, peak_period_s: 8, probability: 0.5 },
          { v_ref_m_per_s: 16, significant_wave_height_m: 3.0, peak_period_s: 8.5, probability: 1 },
          { v_ref_m_per_s: 22, significant_wave_height_m: 4.5, peak_period_s: 10, probability: 1 }] } },
    fields: [
      { pointer: "/climate/wind_distribution/weibull/scale_m_per_s", label: "Weibull scale (hub)", unit: "m/s", range: "0 < c ≤ 50" },
      { pointer: "/climate/wind_distribution/weibull/shape", label: "Weibull shape", unit: "–", range: "0 < k ≤ 20", step: 0.1 },
      { pointer: "/climate/design_life_years", label: "Design life", unit: "years", range: "0 < T ≤ 200" },
      { pointer: "/climate/availability", label: "Availability", unit: "–", range: "0 < a ≤ 1", step: 0.01 },
      { pointer: "/climate/sn_curve", label: "S–N curve (DNV-RP-C203, in air)", unit: "", kind: "select", options: ["dnv-d", "dnv-e"] },
      { pointer: "/aerodynamics", label: "Aerodynamics (default: the turbine)", unit: "", kind: "select", options: ["", "rotor", "thesis"] }],
  },
  {
    id: "oc3-modal", title: "Modal analysis of the OC3 monopile", processes: ["modal"],
    inputs: { structure: { monopile: { preset: "oc3" } } },
    fields: [
      { pointer: "/structure/monopile/water_depth_m", label: "Water depth", unit: "m", range: "> 0 (OC3 20)" },
      { pointer: "/structure/monopile/lateral_spring_n_per_m", label: "Mudline lateral spring", unit: "N/m", range: "> 0 (empty: clamped)" },
      { pointer: "/structure/monopile/rocking_spring_n_m_per_rad", label: "Mudline rocking spring", unit: "N·m/rad", range: "> 0 (with the lateral one)" }],
  },
  {
    id: "rotor", title: "NREL 5-MW rotor and controller: operating curve against OpenFAST, Cp/Ct, spanwise loads", processes: ["rotor"],
    inputs: { structure: { rotor: "nrel5mw" }, wind_speeds_m_per_s: Array.from({ length: 47 }, (_, k) => 2 + 0.5 * k),
      options: { surfaces: {}, spanwise_at_m_per_s: 8 } },
    fields: [
      { pointer: "/wind_speeds_m_per_s", label: "Wind speeds", unit: "m/s", kind: "list", range: "0 … 50, at most 500" },
      { pointer: "/options/spanwise_at_m_per_s", label: "Spanwise loads at", unit: "m/s", range: "0 … 50 (default 8)" },
      { pointer: "/options/shear_exponent", label: "Wind shear exponent", unit: "–", range: "0 … 1 (default 0, as OpenFAST's run)", step: 0.01 },
      { pointer: "/options/airfoil_aerodynamics", label: "Airfoil loads", unit: "", kind: "select", options: ["beddoes_leishman", "static"] }],
  },
  {
    id: "ar1-fit", title: "AR(1) fit to Kaimal (eq. 71)", processes: ["ar1-fit"],
    inputs: { load: { wind: { v_ref_m_per_s: 16, turbulence_class: "B" } }, discretisation: { time_step_s: 0.05 } },
    fields: [
      { pointer: "/load/wind/v_ref_m_per_s", label: "Load case (IEC class B)", unit: "m/s", kind: "loadcase" },
      { pointer: "/discretisation/time_step_s", label: "Time step", unit: "s", range: "0 < Δt ≤ 10", step: 0.01 }],
  },
];

// Fields every preset gets for the selected process (left empty = the solver's default).
const PROCESS_FIELDS = {
  pde: [
    { pointer: "/discretisation/scheme", label: "Scheme", unit: "", kind: "select", options: ["", "moment", "simple"] },
    { pointer: "/discretisation/grid/x/cells", label: "Displacement cells", unit: "–", range: "3 … 4001 (default 101 white, 61 AR(1))", step: 1 },
    { pointer: "/discretisation/grid/v/cells", label: "Velocity cells", unit: "–", range: "3 … 4001", step: 1 },
    { pointer: "/options/solver", label: "Stationary solver", unit: "", kind: "select", options: ["", "auto", "multilevel", "gmres", "aggregation", "power"] },
    { pointer: "/options/tolerance", label: "Tolerance", unit: "–", range: "0 < tol ≤ 1: multilevel's floor on the marginals' change (default 1e-7); L1 change for gmres, power, aggregation" },
    { pointer: "/options/transient/times_s", label: "Transient times (from rest unless the JSON says otherwise)", unit: "s", kind: "list", range: "e.g. 0.5, 1, 2, 5, 10 — empty: stationary" },
  ],
  "monte-carlo": [
    { pointer: "/discretisation/duration_s", label: "Duration", unit: "s", range: "> 0 (default 1800)" },
    { pointer: "/discretisation/transient_s", label: "Transient discarded", unit: "s", range: "≥ 0 (default 60)" },
    { pointer: "/discretisation/realisations", label: "Realisations", unit: "–", range: "1 … 10000 (default 1)", step: 1 },
    { pointer: "/discretisation/seed", label: "Seed", unit: "–", range: "integer ≥ 0 (default 1)", step: 1 },
  ],
  lifetime: [
    { pointer: "/discretisation/duration_s", label: "Monte Carlo record per realisation", unit: "s", range: "> 0 (default 600; monte-carlo route only)" },
    { pointer: "/discretisation/realisations", label: "Monte Carlo realisations per case", unit: "–", range: "1 … 10000 (default 6; monte-carlo route only)", step: 1 },
  ],
  offshore: [
    { pointer: "/discretisation/realisations", label: "Monte Carlo realisations", unit: "–", range: "1 … 64 (default 4; route monte-carlo)", step: 1 },
    { pointer: "/discretisation/duration_s", label: "Monte Carlo duration", unit: "s", range: "0 < T ≤ 21600 (default 3600; route monte-carlo)" },
    { pointer: "/discretisation/seed", label: "Seed", unit: "–", range: "integer ≥ 0 (default 1; route monte-carlo)", step: 1 },
    { pointer: "/discretisation/cells/x", label: "PDE displacement cells", unit: "–", range: "7 … 201 (default 41; route pde)", step: 1 },
    { pointer: "/discretisation/cells/waves", label: "PDE wave-force state cells", unit: "–", range: "7 … 101 (default 21; route pde)", step: 1 },
  ],
  analytic: [
    { pointer: "/options/grid_points", label: "PDF points", unit: "–", range: "2 … 20001 (default 201)", step: 1 },
    { pointer: "/options/std_range", label: "Grid half-width", unit: "σ", range: "0 < r ≤ 40 (default 5)" },
  ],
};

const state = { preset: null, inputs: {}, loadCases: [], openfast: null, selected: null, etags: {}, jobs: [], results: null, compare: null };

function renderPresets() {
  const box = $("#presets");
  box.textContent = "";
  for (const p of PRESETS) {
    box.append(el("button", { type: "button", "data-preset": p.id, "aria-pressed": String(state.preset === p), onclick: () => choosePreset(p) }, p.title));
  }
}

function choosePreset(p) {
  state.preset = p;
  state.inputs = JSON.parse(JSON.stringify(p.inputs));
  const sel = $("#process");
  sel.textContent = "";
  for (const id of p.processes) sel.append(el("option", { value: id }, id));
  renderPresets();
  renderFields();
}

function currentFields() {
  const extra = (PROCESS_FIELDS[$("#process").value] || []).filter((f) => !state.preset.fields.some((g) => g.pointer === f.pointer));
  return [...state.preset.fields, ...extra];
}

function renderFields() {
  const box = $("#fields");
  box.textContent = "";
  for (const f of currentFields()) {
    const id = "in" + f.pointer.replaceAll("/", "-");
    const hintId = id + "-hint";
    const errId = id + "-err";
    let input;
    if (f.kind === "select") {
      input = el("select", { id, "aria-describedby": `${hintId} ${errId}` });
      for (const o of f.options) input.append(el("option", { value: o }, o === "" ? "(default)" : o));
      input.value = getAt(state.inputs, f.pointer) ?? f.options[0];
    } else if (f.kind === "loadcase") {
      input = el("select", { id, "aria-describedby": `${hintId} ${errId}` });
      for (const lc of state.loadCases) input.append(el("option", { value: lc.v_ref_m_per_s }, `LC${lc.load_case}: V = ${lc.v_ref_m_per_s} m/s, σ_v = ${lc.sigma_v_m_per_s} m/s`));
      input.value = String(getAt(state.inputs, f.pointer));
    } else if (f.kind === "list") {
      input = el("input", { id, type: "text", inputmode: "decimal", placeholder: "none", "aria-describedby": `${hintId} ${errId}` });
      input.value = (getAt(state.inputs, f.pointer) || []).join(", ");
    } else {
      input = el("input", { id, type: "number", step: f.step ?? "any", inputmode: "decimal", placeholder: "default", "aria-describedby": `${hintId} ${errId}` });
      input.value = getAt(state.inputs, f.pointer) ?? "";
    }
    input.dataset.pointer = f.pointer;
    input.addEventListener("change", () => {
      const raw = input.value;
      const value = raw.trim() === "" ? undefined
        : f.kind === "select" ? (raw === "" ? undefined : raw)
        : f.kind === "list" ? raw.split(/[\s,;]+/).filter((t) => t !== "").map(Number)
        : Number(raw);
      setAt(state.inputs, f.pointer, value);
      syncJson();
    });
    box.append(el("div", { class: "field" },
      el("label", { for: id }, `${f.label}${f.unit ? " [" + f.unit + "]" : ""}`),
      input,
      el("div", { class: "hint", id: hintId }, f.range ? `valid: ${f.range}` : ""),
      el("div", { class: "err", id: errId, role: "status" })));
  }
  syncJson();
}

function syncJson() { $("#json").value = JSON.stringify(state.inputs, null, 2); }

function clearErrors() {
  document.querySelectorAll(".field .err").forEach((e) => (e.textContent = ""));
  document.querySelectorAll("[aria-invalid]").forEach((e) => e.removeAttribute("aria-invalid"));
  const fe = $("#form-error");
  fe.hidden = true;
  fe.textContent = "";
}

function showProblem(problem) {
  const rest = [];
  for (const e of problem.errors || []) {
    const input = [...document.querySelectorAll("#fields [data-pointer]")].find((i) => "/inputs" + i.dataset.pointer === e.pointer);
    if (input) {
      input.setAttribute("aria-invalid", "true");
      document.getElementById(input.id + "-err").textContent = e.message;
    } else rest.push(`${e.pointer}: ${e.message}`);
  }
  const fe = $("#form-error");
  fe.textContent = `${problem.title} (${problem.status})${problem.detail ? ": " + problem.detail : ""}${rest.length ? "\n" + rest.join("\n") : ""}`;
  fe.hidden = false;
}

async function submit(ev) {
  ev.preventDefault();
  clearErrors();
  let inputs;
  try { inputs = JSON.parse($("#json").value); } catch (e) { showProblem({ title: "Malformed JSON", status: 400, detail: String(e) }); return; }
  state.inputs = inputs;
  const process = $("#process").value;
  const r = await api(`/processes/${process}/execution`, {
    method: "POST", headers: { "Content-Type": "application/json", Prefer: "respond-async" }, body: JSON.stringify({ inputs }),
  });
  if (r.status === 201) { await refreshJobs(true); selectJob(r.body.jobID); }
  else if (r.body && typeof r.body === "object") showProblem(r.body);
  else showProblem({ title: "Request failed", status: r.status, detail: String(r.body) });
}

function badge(status) { return el("span", { class: `badge ${status}` }, status); }
function formatBytes(n) {
  return n >= 1048576 ? `${(n / 1048576).toFixed(1)} MiB` : n >= 1024 ? `${(n / 1024).toFixed(0)} kiB` : `${n} B`;
}

function shortTime(t) { return t ? new Date(t).toLocaleTimeString() : "–"; }

async function refreshJobs(force) {
  const q = new URLSearchParams({ limit: "30" });
  if ($("#f-status").value) q.set("status", $("#f-status").value);
  if ($("#f-process").value) q.set("processID", $("#f-process").value);
  const path = `/jobs?${q}`;
  const headers = !force && state.etags[path] ? { "If-None-Match": state.etags[path] } : {};
  const r = await api(path, { headers });
  if (r.status === 304 || r.status !== 200) return;
  state.etags[path] = r.etag;
  state.jobs = r.body.jobs;
  const tb = $("#job-table tbody");
  tb.textContent = "";
  for (const j of state.jobs) {
    const tr = el("tr", { tabindex: "0", "data-job": j.jobID, class: j.jobID === state.selected ? "selected" : "" },
      el("td", {}, j.jobID.slice(0, 8)), el("td", {}, j.processID), el("td", {}, badge(j.status)),
      el("td", {}, el("progress", { max: "100", value: String(j.progress), "aria-label": `progress ${j.progress} %` })),
      el("td", {}, shortTime(j.created)));
    tr.addEventListener("click", () => selectJob(j.jobID));
    tr.addEventListener("keydown", (e) => { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); selectJob(j.jobID); } });
    tb.append(tr);
  }
  renderCompareOptions();
}

function renderCompareOptions() {
  const sel = $("#compare");
  const keep = sel.value;
  sel.textContent = "";
  sel.append(el("option", { value: "" }, "—"));
  for (const j of state.jobs) {
    if (j.status === "successful" && j.jobID !== state.selected && ["pde", "analytic", "monte-carlo"].includes(j.processID))
      sel.append(el("option", { value: j.jobID }, `${j.processID} ${j.jobID.slice(0, 8)}`));
  }
  sel.value = keep;
}

let detailTimer = null;
let events = null;
async function selectJob(id) {
  state.selected = id;
  state.results = null;
  state.compare = null;
  $("#compare").value = "";
  document.querySelectorAll("#job-table tr").forEach((tr) => tr.classList.toggle("selected", tr.dataset.job === id));
  $("#detail").hidden = false;
  $("#results").textContent = "";
  $("#problem").hidden = true;
  const inputs = await api(`/jobs/${id}/inputs`);
  $("#inputs").textContent = JSON.stringify(inputs.body, null, 2);
  clearTimeout(detailTimer);
  if (events) { events.close(); events = null; }
  const r = await api(`/jobs/${id}`);
  if (r.status !== 200) return;
  await showStatus(r.body);
  if (!["successful", "failed", "dismissed"].includes(r.body.status)) follow(id);
}

// Live status: the job's server-sent events read with fetch (EventSource cannot send the key's
// header), or polling where streams are missing.
function follow(id) {
  if (!(window.ReadableStream && window.TextDecoder && window.AbortController)) { detailTimer = setTimeout(pollDetail, 700); return; }
  const abort = new AbortController();
  events = { close: () => abort.abort() };
  const mine = events;
  (async () => {
    try {
      const r = await fetch(`/jobs/${id}/events`, { headers: Object.assign({ Accept: "text/event-stream" }, authHeaders()), signal: abort.signal });
      if (r.status !== 200 || !r.body) throw new Error(`status ${r.status}`);
      const reader = r.body.getReader();
      const decoder = new TextDecoder();
      let buffer = "";
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buffer += decoder.decode(value, { stream: true });
        let end;
        while ((end = buffer.indexOf("\n\n")) >= 0) {
          const block = buffer.slice(0, end);
          buffer = buffer.slice(end + 2);
          const data = block.split("\n").filter((l) => l.startsWith("data:")).map((l) => l.slice(5).trim()).join("\n");
          if (!data || !block.includes("event: status")) continue;
          const j = JSON.parse(data);
          if (j.jobID !== state.selected) return;
          showStatus(j);
          if (["successful", "failed", "dismissed"].includes(j.status)) { abort.abort(); if (events === mine) events = null; return; }
        }
      }
    } catch (e) {
      if (abort.signal.aborted) return;
      if (events === mine) events = null;
      detailTimer = setTimeout(pollDetail, 700);
    }
  })();
}

async function pollDetail() {
  const id = state.selected;
  const r = await api(`/jobs/${id}`);
  if (r.status !== 200 || id !== state.selected) return;
  await showStatus(r.body);
  if (r.body.status === "accepted" || r.body.status === "running") detailTimer = setTimeout(pollDetail, 700);
}

async function showStatus(j) {
  const id = j.jobID;
  const secs = j.started && j.finished ? ((new Date(j.finished) - new Date(j.started)) / 1000).toFixed(2) + " s" : "";
  $("#detail-h").textContent = `Job ${j.jobID.slice(0, 8)} — ${j.processID}`;
  const head = $("#detail-head");
  head.textContent = "";
  head.append(el("p", {}, badge(j.status), " ", el("progress", { max: "100", value: String(j.progress), "aria-label": "progress" }), ` ${j.progress} % — ${j.message || ""}`),
    el("p", { class: "hint" }, `created ${shortTime(j.created)} · started ${shortTime(j.started)} · finished ${shortTime(j.finished)} ${secs ? "· ran " + secs : ""} · attempts ${j.attempts}` +
      (j.node ? ` · node ${j.node}` : "") + (j.resultBytes != null ? ` · result ${formatBytes(j.resultBytes)}` : "")));
  $("#dismiss").disabled = j.status === "dismissed";
  if (j.status === "successful" && !state.results) {
    const res = await api(`/jobs/${id}/results`);
    if (id !== state.selected) return;
    state.results = res.body;
    renderResults();
  } else if (j.status === "failed") {
    const res = await api(`/jobs/${id}/results`);
    const p = $("#problem");
    p.textContent = JSON.stringify(res.body, null, 2);
    p.hidden = false;
  }
}

// ---- plots ----
const COLORS = ["#0b63c4", "#d1495b", "#1a7f37", "#8b5cf6", "#e6a100"];
function linePlot(title, xLabel, yLabel, x, series, opts = {}) {
  const box = el("div", { class: "plot" }, el("h3", {}, title));
  const width = Math.min(560, ($("#results").clientWidth || 900) - 20);
  const data = [x, ...series.map((s) => s.y)];
  const u = new uPlot({
    width, height: 240, scales: { x: opts.logX ? { time: false, distr: 3 } : { time: false }, y: opts.logY ? { distr: 3 } : {} },
    axes: [{ label: xLabel, values: opts.logX ? (u, vals) => vals.map((v) => (v == null ? "" : String(+v.toPrecision(2)))) : undefined },
      { label: yLabel, size: 70, values: opts.logY ? (u, vals) => vals.map((v) => (v == null ? "" : v.toExponential(0))) : undefined }],
    series: [{ label: xLabel }, ...series.map((s, i) => ({ label: s.label, stroke: COLORS[i % COLORS.length], width: 1.6, dash: s.dash,
      points: opts.bars ? { show: true, size: 7 } : undefined }))],
  }, data, box);
  box.dataset.plot = title;
  return box;
}

function gaussian(x, m, s) { return x.map((v) => Math.exp(-0.5 * ((v - m) / s) ** 2) / (s * Math.sqrt(2 * Math.PI))); }

function viridis(t) {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const p = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(p), stops.length - 2), f = p - i;
  return stops[i].map((c, k) => Math.round(c + f * (stops[i + 1][k] - c)));
}

function ticks(lo, hi, n = 5) {
  const span = hi - lo, raw = span / n, mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((k) => span / k <= n) || raw;
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-12 * span; t += step) out.push(Math.abs(t) < 1e-12 * span ? 0 : t);
  return out;
}

function heatmap(joint) {
  const nx = joint.x_m.length, nv = joint.v_m_per_s.length;
  const box = el("div", { class: "plot" }, el("h3", {}, "Joint PDF f(x, ẋ)"));
  const left = 64, bottom = 40, w = 400, h = 280, bar = 14, right = 90;
  const c = el("canvas", { width: String(left + w + right), height: String(h + bottom + 8), class: "heat", role: "img", "aria-label": "joint probability density of displacement and velocity, with axis ticks and a colour scale" });
  const ctx = c.getContext("2d");
  let max = 0;
  for (const row of joint.density) for (const d of row) max = Math.max(max, d);
  const img = ctx.createImageData(w, h);
  for (let py = 0; py < h; py++) for (let px = 0; px < w; px++) {
    const i = Math.floor(px / w * nx), j = nv - 1 - Math.floor(py / h * nv);
    const [r, g, b] = viridis(max > 0 ? joint.density[i][j] / max : 0);
    const o = 4 * (py * w + px);
    img.data[o] = r; img.data[o + 1] = g; img.data[o + 2] = b; img.data[o + 3] = 255;
  }
  ctx.putImageData(img, left, 4);
  ctx.fillStyle = "#1b1f24"; ctx.strokeStyle = "#1b1f24"; ctx.font = "11px system-ui";
  const [x0, x1] = [joint.x_m[0], joint.x_m[nx - 1]], [v0, v1] = [joint.v_m_per_s[0], joint.v_m_per_s[nv - 1]];
  const fmt = (t) => Math.abs(t) >= 1e4 || (Math.abs(t) < 1e-2 && t !== 0) ? t.toExponential(1) : String(Number(t.toPrecision(3)));
  ctx.textAlign = "center";
  for (const t of ticks(x0, x1)) {
    const px = left + (t - x0) / (x1 - x0) * w;
    ctx.beginPath(); ctx.moveTo(px, h + 4); ctx.lineTo(px, h + 9); ctx.stroke();
    ctx.fillText(fmt(t), px, h + 21);
  }
  ctx.fillText("x [m]", left + w / 2, h + 36);
  ctx.textAlign = "right";
  for (const t of ticks(v0, v1)) {
    const py = 4 + (1 - (t - v0) / (v1 - v0)) * h;
    ctx.beginPath(); ctx.moveTo(left - 5, py); ctx.lineTo(left, py); ctx.stroke();
    ctx.fillText(fmt(t), left - 7, py + 4);
  }
  ctx.save(); ctx.translate(12, 4 + h / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center";
  ctx.fillText("ẋ [m/s]", 0, 0);
  ctx.restore();
  // Colour scale: density from 0 to its maximum, 1/(m²/s).
  const bx = left + w + 12;
  for (let py = 0; py < h; py++) {
    const [r, g, b] = viridis(1 - py / h);
    ctx.fillStyle = `rgb(${r},${g},${b})`; ctx.fillRect(bx, 4 + py, bar, 1);
  }
  ctx.fillStyle = "#1b1f24"; ctx.textAlign = "left";
  for (const t of ticks(0, max, 4)) {
    const py = 4 + (1 - t / max) * h;
    ctx.fillText(fmt(t), bx + bar + 4, py + 4);
  }
  ctx.save(); ctx.translate(bx + bar + 4 + 58, 4 + h / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center";
  ctx.fillText("f [1/(m²/s)]", 0, 0);
  ctx.restore();
  box.append(c);
  return box;
}

const METHODS = [["narrow_band", "narrow-band"], ["dirlik", "Dirlik"], ["tovo_benasciutti", "Tovo–Benasciutti"], ["rainflow", "rainflow"], ["level_crossing", "level crossing"]];
// A log axis has no place for zero (the top section does no damage): a gap, not 1e-300, which
// would stretch the axis over 300 decades.
const positive = (v) => (v > 0 ? v : null);
const present = (obj) => METHODS.filter(([k]) => obj && obj[k] != null);

// Sections of one load case: stress σ and the 10-minute maximum along the tower, each method's
// damage, and the range PDFs and stress PSD of the lowest section.
function sectionsView(r, box, plots) {
  const s = r.sections;
  const z = s.map((q) => q.height_m);
  const base = s[0];
  const methods = present(base.fatigue.damage_per_hour);
  const rows = [["section height [m]", base.height_m], ["mean stress [MPa]", base.stress.mean_mpa], ["stress σ [MPa]", base.stress.std_mpa]];
  if (base.fatigue.irregularity_factor != null) rows.push(["irregularity factor α₂", base.fatigue.irregularity_factor]);
  for (const [k, name] of methods) rows.push([`damage per hour, ${name}`, base.fatigue.damage_per_hour[k].toExponential(3)], [`DEL (1 Hz) ${name} [MPa]`, base.fatigue.del_mpa[k]]);
  rows.push([`median ${base.extremes.duration_s} s maximum [MPa] (${base.extremes.stress_max_mpa.method})`, base.extremes.stress_max_mpa.median]);
  if (r.extremes) rows.push(["median maximum top displacement [m]", r.extremes.displacement_max_m.median]);
  box.append(table(rows));
  if (s.length > 1) {
    plots.append(linePlot("Stress along the tower", "height [m]", "σ [MPa]", z, [
      { label: "mean", y: s.map((q) => q.stress.mean_mpa) }, { label: "std", y: s.map((q) => q.stress.std_mpa) },
      { label: `median ${base.extremes.duration_s} s max`, y: s.map((q) => q.extremes.stress_max_mpa.median) }]));
    plots.append(linePlot("Damage per hour along the tower", "height [m]", "damage / h", z,
      methods.map(([k, name]) => ({ label: name, y: s.map((q) => positive(q.fatigue.damage_per_hour[k])) })), { logY: true }));
  }
  const rp = base.fatigue.range_pdf;
  const withPdf = present(rp.density).filter(([k]) => rp.density[k].length === rp.range_mpa.length);
  if (withPdf.length) plots.append(linePlot(`Range PDF at ${base.height_m} m`, "ΔS [MPa]", "f(ΔS) [1/MPa]", rp.range_mpa, withPdf.map(([k, name]) => ({ label: name, y: rp.density[k] }))));
  if (base.stress.psd) {
    const p = base.stress.psd;
    plots.append(linePlot(`Stress PSD at ${base.height_m} m`, "ω [rad/s]", "S [MPa²·s/rad]", p.omega_rad_per_s, [{ label: "S_σ(ω)", y: p.psd_mpa2_s_per_rad.map((v) => Math.max(v, 1e-300)) }], { logY: true }));
  }
  if (base.stress.pdf.stress_mpa.length) plots.append(linePlot(`Stress PDF at ${base.height_m} m`, "σ [MPa]", "f(σ) [1/MPa]", base.stress.pdf.stress_mpa, [{ label: "f(σ)", y: base.stress.pdf.density }]));
}

// The lifetime: σ and DEL against wind speed, each case's share of the damage, lifetime damage
// and extreme stress along the tower, the long-term PDF.
function lifetimeView(r, box, plots) {
  const cases = r.load_cases.filter((c) => c.operating);
  const v = cases.map((c) => c.v_ref_m_per_s);
  const base = r.sections[0];
  const methods = present(base.lifetime_damage);
  const rows = [["route", r.method], ["operating fraction", r.coverage.operating_fraction], ["not covered fraction", r.coverage.not_covered_fraction],
    [`section height [m]`, base.height_m]];
  for (const [k, name] of methods) rows.push([`lifetime damage, ${name}`, base.lifetime_damage[k]], [`fatigue life, ${name} [years]`, base.fatigue_life_years[k] ?? "∞"], [`lifetime DEL ${name} [MPa]`, base.lifetime_del_mpa[k]]);
  rows.push([`${r.extremes.return_period_years}-year stress [MPa]`, base.extreme_stress_mpa], [`${r.extremes.return_period_years}-year top displacement [m]`, r.extremes.displacement_m]);
  box.append(table(rows));
  if (r.warnings && r.warnings.length) box.append(el("p", { class: "problem", role: "note" }, r.warnings.join("\n")));
  plots.append(linePlot(`Stress σ against wind speed (${base.height_m} m)`, "V [m/s]", "σ [MPa]", v, [{ label: "σ", y: cases.map((c) => c.sections[0].std_mpa) }]));
  // The top's σ, beside a compared lifetime's (e.g. the same climate with "aerodynamics": "thesis").
  const tops = [{ label: `top σ (${r.settings.aerodynamics})`, y: cases.map((c) => c.displacement_std_m) }];
  const other = state.compare && state.compare.process === "lifetime" && state.compare.load_cases;
  if (other) {
    const by = new Map(other.filter((c) => c.operating).map((c) => [c.v_ref_m_per_s, c.displacement_std_m]));
    tops.push({ label: `compare: top σ (${state.compare.settings.aerodynamics})`, y: v.map((x) => by.get(x) ?? null), dash: [6, 4] });
  }
  plots.append(linePlot("Tower-top σ against wind speed", "V [m/s]", "σ_x [m]", v, tops));
  if (cases.some((c) => c.rotor)) {
    plots.append(linePlot("Aerodynamic damping ratio of the mode against wind speed", "V [m/s]", "ζ_aero", v, [
      { label: "with the controller", y: cases.map((c) => c.rotor ? c.rotor.aerodynamic_damping_ratio : null) },
      { label: "speed and pitch held", y: cases.map((c) => c.rotor ? c.rotor.frozen_aerodynamic_damping_ratio : null), dash: [6, 4] }]));
  }
  plots.append(linePlot(`DEL (1 Hz) against wind speed (${base.height_m} m)`, "V [m/s]", "DEL [MPa]", v, methods.map(([k, name]) => ({ label: name, y: cases.map((c) => c.sections[0].del_mpa[k]) }))));
  const shares = r.load_cases.map((c, i) => [c, base.contributions[i]]).filter(([c]) => c.operating);
  plots.append(linePlot(`Damage contribution per load case (${base.height_m} m)`, "V [m/s]", "share of lifetime damage", v,
    methods.map(([k, name]) => ({ label: name, y: shares.map(([, q]) => q[k] ?? 0) })), { bars: true }));
  const z = r.sections.map((q) => q.height_m);
  plots.append(linePlot("Lifetime damage along the tower", "height [m]", "damage", z,
    methods.map(([k, name]) => ({ label: name, y: r.sections.map((q) => positive(q.lifetime_damage[k])) })), { logY: true }));
  plots.append(linePlot(`${r.extremes.return_period_years}-year stress along the tower`, "height [m]", "σ [MPa]", z, [{ label: "return level", y: r.sections.map((q) => q.extreme_stress_mpa) }]));
  plots.append(linePlot("Long-term PDF of the top displacement", "x [m]", "f(x) [1/m]", r.long_term_pdf.x_m, [{ label: "mixture over the load cases", y: r.long_term_pdf.density }]));
}

// With the rotor: the wind the rotor sees against the hub point's (the disk average and its
// blade harmonics), and the tower's transfer from it with the top's PSD, ω_n and 3P marked in
// the titles.
function rotorSpectraView(sp, plots) {
  const w = sp.omega_rad_per_s;
  const marks = `ω_n ${sp.mode_rad_per_s.toFixed(2)}, 3P ${sp.blade_passing_rad_per_s.toFixed(2)} rad/s`;
  plots.append(linePlot(`Wind spectra: hub point and rotor-effective (${marks})`, "ω [rad/s]", "S [(m/s)²·s/rad]", w, [
    { label: "hub point (Kaimal)", y: sp.point_wind_m2_per_s2_s_per_rad },
    { label: "rotor-effective (disk + 3P harmonics)", y: sp.effective_wind_m2_per_s2_s_per_rad },
    { label: "disk average alone", y: sp.disk_average_wind_m2_per_s2_s_per_rad, dash: [6, 4] }], { logX: true, logY: true }));
  plots.append(linePlot(`Tower-top transfer and PSD (${marks})`, "ω [rad/s]", "|x/v|² [m²/(m/s)²], S_x [m²·s/rad]", w, [
    { label: "|x/v|² (rotor-damped mode)", y: sp.tower_transfer_squared_m2_per_m2_per_s2 },
    { label: "top displacement PSD", y: sp.top_displacement_m2_s_per_rad }], { logX: true, logY: true }));
}

// The transient: the x-marginal at the time the slider picks (with the exact Gaussian of that
// time), played as an animation, and the mean ± σ against time beside the exact values.
function transientView(t) {
  const box = el("div", { class: "plot transient" }, el("h3", {}, "Transient"));
  const n = t.times_s.length;
  const label = el("span", { id: "transient-time", "aria-live": "polite" });
  const slider = el("input", { type: "range", min: "0", max: String(n - 1), step: "1", value: "0", "aria-label": "time", id: "transient-slider" });
  const play = el("button", { type: "button", id: "transient-play" }, "Play");
  const x = t.x_m;
  const at = (k) => [x, t.displacement_density[k], gaussian(x, t.exact.mean_m[k], Math.max(t.exact.std_m[k], 1e-12))];
  const width = Math.min(560, ($("#results").clientWidth || 900) - 20);
  const frame = el("div", { "data-plot": "Transient PDF" });
  const u = new uPlot({
    width, height: 240, scales: { x: { time: false } },
    axes: [{ label: "x [m]" }, { label: "f(x, t) [1/m]", size: 70 }],
    series: [{ label: "x [m]" }, { label: "PDE", stroke: COLORS[0], width: 1.6 }, { label: "exact Gaussian", stroke: COLORS[1], width: 1.2, dash: [6, 4] }],
  }, at(0), frame);
  const show = (k) => {
    slider.value = String(k);
    u.setData(at(k));
    label.textContent = ` t = ${t.times_s[k].toFixed(3)} s: mean ${t.moments.mean_m[k].toPrecision(5)} m (exact ${t.exact.mean_m[k].toPrecision(5)}), σ ${t.moments.std_m[k].toPrecision(5)} m (exact ${t.exact.std_m[k].toPrecision(5)})`;
  };
  slider.addEventListener("input", () => show(Number(slider.value)));
  let timer = null;
  play.addEventListener("click", () => {
    if (timer) { clearInterval(timer); timer = null; play.textContent = "Play"; return; }
    play.textContent = "Pause";
    let k = Number(slider.value) >= n - 1 ? 0 : Number(slider.value);
    timer = setInterval(() => { show(k); k += 1; if (k >= n) { clearInterval(timer); timer = null; play.textContent = "Play"; } }, 350);
  });
  box.append(el("div", { class: "controls" }, play, " ", slider, label), frame);
  show(0);
  const up = (m, s) => m.map((v, i) => v + s[i]), down = (m, s) => m.map((v, i) => v - s[i]);
  box.append(linePlot("Transient moments", "t [s]", "x [m]", t.times_s, [
    { label: "mean", y: t.moments.mean_m }, { label: "mean + σ", y: up(t.moments.mean_m, t.moments.std_m) },
    { label: "mean − σ", y: down(t.moments.mean_m, t.moments.std_m) },
    { label: "exact mean", y: t.exact.mean_m, dash: [6, 4] }]));
  return box;
}

// Process `offshore`: one case (the spectra, a synthesised elevation, the wind-only, wave-only and
// combined responses, and the route's density or moments) or a climate's lifetime.
function offshoreView(r, box, plots) {
  const m = r.mode;
  if (r.climate) {
    const cases = r.climate.cases, life = r.climate.lifetime;
    const rows = [["mode 1 frequency [Hz]", m.frequency_hz], ["covered fraction of time", life.covered_fraction], ["S–N curve", life.sn_curve],
      ["aerodynamics", r.settings.aerodynamics === "rotor" ? "rotor: the turbine linearised at each case's speed, the RNA a rigid body with P-Δ" : "thesis: the thrust model, the RNA a point mass"]];
    for (const s of life.sections) rows.push([`${s.section}: lifetime damage`, s.damage], [`${s.section}: fatigue life [years]`, s.fatigue_life_years], [`${s.section}: DEL (10⁷ cycles, m = ${life.wohler_exponent}) [MPa]`, s.del_mpa]);
    box.append(table(rows));
    const labels = cases.map((c, i) => i);
    const caseTable = el("table", { class: "levels" }, el("caption", {}, "Load cases (wind and waves aligned)"),
      el("tr", {}, ...["V [m/s]", "H_s [m]", "T_p [s]", "γ", "share of time", "top σ [m]", "waves σ [m]", "wind σ [m]", ...life.sections.map((s) => `${s.section} damage / year`)].map((h) => el("th", { scope: "col" }, h))));
    for (const c of cases) caseTable.append(el("tr", {}, ...[c.v_ref_m_per_s, c.significant_wave_height_m, c.peak_period_s, c.peak_enhancement.toFixed(2), c.probability.toPrecision(4), c.top_std_m.toPrecision(4), c.top_std_waves_m.toPrecision(4), c.top_std_wind_m.toPrecision(4), ...c.sections.map((s) => s.damage_per_year.toExponential(3))].map((v) => el("td", {}, String(v)))));
    box.append(caseTable);
    plots.append(linePlot("Top displacement σ per case", "case", "σ [m]", labels, [
      { label: "combined", y: cases.map((c) => c.top_std_m) }, { label: "waves only", y: cases.map((c) => c.top_std_waves_m) }, { label: "wind only", y: cases.map((c) => c.top_std_wind_m) }]));
    plots.append(linePlot("Share of the lifetime damage per case", "case", "damage × share of time", labels,
      life.sections.map((s, k) => ({ label: s.section, y: cases.map((c) => c.probability * c.sections[k].damage_per_year) })), { bars: true }));
    return;
  }
  const rows = [["mode frequency [Hz]", m.frequency_hz], ["modal mass [kg]", m.modal_mass_kg], ["H_s / λ_p", r.sea_state.steepness], ["wave σ_η [m]", r.sea_state.elevation_std_m],
    ["top σ, waves only [m]", r.waves.std_m]];
  if (r.wind) rows.push(["top mean, wind [m]", r.wind.mean_m], ["top σ, wind only [m]", r.wind.std_m]);
  rows.push(["top σ, combined [m]", r.combined.std_m], ["wave share of the variance", r.combined.wave_share_of_variance]);
  const rot = r.settings && r.settings.rotor;
  rows.push(["aerodynamics", rot ? `rotor at ${rot.wind_m_per_s} m/s: ${rot.rotor_speed_rpm.toFixed(2)} rpm, pitch ${rot.pitch_deg.toFixed(2)}°, region ${rot.region}` : "thesis: the thrust model, the RNA a point mass"]);
  if (rot) rows.push(["aerodynamic damping ratio (with the controller)", rot.aerodynamic_damping_ratio], ["mode frequency with the RNA a point mass [Hz]", rot.structure.point_mass_frequency_hz]);
  const route = r.pde ? r.pde.combined : r.monte_carlo ? r.monte_carlo.combined : null;
  if (route) {
    const name = r.pde ? "PDE" : "Monte Carlo";
    rows.push([`${name}: mean [m]`, route.mean_m], [`${name}: σ [m]`, route.std_m], [`${name}: skewness`, route.skewness], [`${name}: excess kurtosis`, route.excess_kurtosis],
      [`${name}: 0.001 / 0.999 quantiles [m]`, `${route.quantiles_m["0.001"].toPrecision(5)} / ${route.quantiles_m["0.999"].toPrecision(5)}`]);
  }
  if (r.pde) rows.push(["PDE state cells", r.pde.grid.state_cells], ["PDE iterations", r.pde.convergence.iterations], ["PDE seconds", r.pde.convergence.seconds]);
  box.append(table(rows));
  const warnings = [...(r.warnings || []), ...((r.pde && r.pde.warnings) || []), ...((r.monte_carlo && r.monte_carlo.warnings) || [])];
  if (warnings.length) box.append(el("p", { class: "problem", role: "note" }, warnings.join("\n")));
  const sp = r.spectra;
  plots.append(linePlot("Wave spectrum", "ω [rad/s]", "S_η [m²·s/rad]", sp.omega_rad_per_s, [{ label: `S_η (${r.sea_state.spectrum})`, y: sp.elevation_m2_s_per_rad }]));
  // Twelve decades below the largest value, gaps beneath (a log axis over hundreds of decades
  // overflows uPlot's splits).
  const all = [...sp.top_displacement_waves_m2_s_per_rad, ...(sp.top_displacement_wind_m2_s_per_rad || [])];
  const floor = Math.max(...all) * 1e-12;
  const cut = (v) => (v > floor ? v : null);
  const resp = [{ label: "waves", y: sp.top_displacement_waves_m2_s_per_rad.map(cut) }];
  if (sp.top_displacement_wind_m2_s_per_rad) resp.push({ label: "wind", y: sp.top_displacement_wind_m2_s_per_rad.map(cut) });
  plots.append(linePlot("Top displacement spectra, wind only and waves only", "ω [rad/s]", "S_x [m²·s/rad]", sp.omega_rad_per_s, resp, { logY: true }));
  if (r.elevation_sample) {
    const e = r.elevation_sample;
    plots.append(linePlot(`Synthesised elevation (seed ${e.seed})`, "t [s]", "η [m]", e.elevation_m.map((_, i) => i * e.time_step_s), [{ label: "η(t)", y: e.elevation_m }]));
  }
  const mean = r.combined.mean_m;
  const sds = [["waves only", r.waves.std_m, 0], ["wind only", r.wind ? r.wind.std_m : 0, r.wind ? r.wind.mean_m : 0], ["combined (analytic)", r.combined.std_m, mean]];
  if (r.pde) {
    const pdf = r.pde.pdf;
    plots.append(linePlot("Top displacement PDF (PDE, wind and waves)", "x [m]", "f(x) [1/m]", pdf.top_displacement_m, [
      { label: "PDE (4-D)", y: pdf.density_per_m }, { label: "Gaussian (analytic)", y: gaussian(pdf.top_displacement_m, mean, r.combined.std_m), dash: [6, 4] }]));
  } else {
    const x = Array.from({ length: 201 }, (_, i) => mean - 5 * r.combined.std_m + i * r.combined.std_m / 20);
    plots.append(linePlot("Top displacement PDF: wind only, waves only, combined (Gaussian)", "x [m]", "f(x) [1/m]", x,
      sds.filter(([, s]) => s > 0).map(([label, s, mu]) => ({ label, y: gaussian(x, mu, s) }))));
  }
}

function levelsTable(levels) {
  const t = el("table", { class: "levels" }, el("caption", {}, "Multilevel solve, coarsest first"),
    el("tr", {}, ...["cells", "steps or cycles", "fine-grid applications", "s", "start", "target", "remaining", "discretisation error (L1)"].map((h) => el("th", { scope: "col" }, h))));
  for (const l of levels) {
    t.append(el("tr", {}, ...[l.cells.join(" × "), l.iterations, l.fine_equivalent_applications.toFixed(0), l.seconds.toFixed(2), l.start,
      l.target.toExponential(1), l.remaining_estimate.toExponential(1), l.discretisation_estimate == null ? "–" : l.discretisation_estimate.toExponential(1)].map((v) => el("td", {}, String(v)))));
  }
  return t;
}

function table(rows) {
  const t = el("table", { class: "moments" });
  for (const [k, v] of rows) t.append(el("tr", {}, el("th", { scope: "row" }, k), el("td", {}, typeof v === "number" ? v.toPrecision(6) : String(v))));
  return t;
}

function reference(r) {
  if (r.process === "pde") return r.analytic;
  if (r.process === "monte-carlo") return (r.analytic && (r.analytic.discrete_time || r.analytic.spectral)) || null;
  if (r.process === "analytic") return { mean_m: r.displacement.mean_m, std_m: r.displacement.std_m, std_m_per_s: r.velocity.std_m_per_s };
  return null;
}

// Process `rotor`: the operating curve (with OpenFAST's rigid steady states for the built-in
// rotor), Cp and Ct against the tip-speed ratio at a few pitch angles, the spanwise loads.
function rotorView(r, box, plots) {
  const c = r.operating_curve, v = c.wind_speed_m_per_s;
  const of = r.settings.rotor === "nrel5mw" ? state.openfast : null;
  // OpenFAST's value at x, linear between its speeds, ends included; null outside them.
  const at = (ys, x) => {
    const xs = of.wind_speed_m_per_s, n = xs.length;
    if (!(x >= xs[0] && x <= xs[n - 1])) return null;
    const k = Math.min(Math.max(xs.findIndex((q) => q >= x), 1), n - 1);
    const t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    return ys[k - 1] + t * (ys[k] - ys[k - 1]);
  };
  const rated = c.region.indexOf("3");
  box.append(table([["rotor", r.settings.rotor], ["first speed in region 3 [m/s]", rated >= 0 ? v[rated] : "none"],
    ["max thrust [kN]", Math.max(...c.thrust_n) / 1e3], ["max Cp", Math.max(...c.power_coefficient)],
    ["azimuth sectors", String(r.settings.azimuth_sectors)], ["drag in the inductions", String(r.settings.drag_in_induction)], ["airfoil loads", r.settings.airfoil_aerodynamics]]));
  const curve = (title, y, ys, scale, unit) => {
    const series = [{ label: "stochtower BEM + controller", y: y.map((q) => q * scale) }];
    if (of) series.push({ label: "OpenFAST (rigid)", y: v.map((x) => { const q = at(ys, x); return q == null ? null : q * scale; }), dash: [6, 4] });
    plots.append(linePlot(title, "wind speed [m/s]", unit, v, series));
  };
  curve("Rotor speed against wind speed", c.rotor_speed_rpm, of && of.rotor_speed_rpm, 1, "Ω [rpm]");
  curve("Pitch against wind speed", c.pitch_deg, of && of.pitch_deg, 1, "θ [°]");
  curve("Thrust against wind speed", c.thrust_n, of && of.aerodynamic_thrust_n, 1e-3, "T [kN]");
  curve("Generator power against wind speed", c.generator_power_w, of && of.generator_power_w, 1e-3, "P [kW]");
  if (r.surfaces) {
    const s = r.surfaces, picks = [0, 0.25, 0.5, 0.75].map((f) => Math.round(f * (s.pitch_deg.length - 1)));
    const cut = (m) => picks.map((j) => ({ label: `θ = ${s.pitch_deg[j].toFixed(1)}°`, y: s.tip_speed_ratio.map((_, i) => { const q = m[i][j]; return q == null ? null : Math.max(q, -0.5); }) }));
    plots.append(linePlot("Cp against tip-speed ratio", "λ", "Cp", s.tip_speed_ratio, cut(s.power_coefficient)));
    plots.append(linePlot("Ct against tip-speed ratio", "λ", "Ct", s.tip_speed_ratio, cut(s.thrust_coefficient)));
  }
  const sp = r.spanwise;
  plots.append(linePlot(`Spanwise loads at ${sp.wind_speed_m_per_s} m/s`, "r [m]", "force [N/m]", sp.r_m,
    [{ label: "normal to the rotor plane", y: sp.normal_force_n_per_m }, { label: "in the rotor plane", y: sp.tangential_force_n_per_m }]));
  plots.append(linePlot(`Inductions at ${sp.wind_speed_m_per_s} m/s`, "r [m]", "–", sp.r_m,
    [{ label: "axial a", y: sp.axial_induction }, { label: "tangential a′", y: sp.tangential_induction }, { label: "tip and hub loss F", y: sp.loss_factor }]));
}

function renderResults() {
  const r = state.results;
  const box = $("#results");
  box.textContent = "";
  const plots = el("div", { class: "plots" });
  if (r.displacement && r.joint_pdf) {
    const ref = reference(r);
    const rows = [["mean x [m]", r.displacement.mean_m], ["std x [m]", r.displacement.std_m], ["std ẋ [m/s]", r.velocity.std_m_per_s]];
    if (ref && r.process !== "analytic") rows.push(["Gaussian reference std x [m]", ref.std_m]);
    if (r.convergence) rows.push(["iterations", r.convergence.iterations], ["residual", r.convergence.residual], ["solver", r.convergence.solver]);
    if (r.samples) rows.push(["samples", r.samples]);
    const rot = r.settings && r.settings.rotor;
    if (rot) rows.push(["aerodynamics", `rotor at ${rot.wind_m_per_s} m/s: ${rot.rotor_speed_rpm.toFixed(2)} rpm, pitch ${rot.pitch_deg.toFixed(2)}°, region ${rot.region}`],
      ["aerodynamic damping ratio (speed and pitch held)", `${rot.aerodynamic_damping_ratio.toFixed(4)} (${rot.frozen_aerodynamic_damping_ratio.toFixed(4)})`],
      ["mean thrust [N]", rot.thrust_n],
      ["tower mode with the rigid RNA and P-Δ [Hz] (RNA a point mass)", `${rot.structure.frequency_hz.toFixed(4)} (${rot.structure.point_mass_frequency_hz.toFixed(4)})`]);
    box.append(table(rows));
    const x = r.displacement.pdf.x_m;
    const series = [{ label: `${r.process} f(x)`, y: r.displacement.pdf.density }];
    if (ref && ref.std_m) series.push({ label: "Gaussian (analytic)", y: gaussian(x, ref.mean_m, ref.std_m), dash: [6, 4] });
    if (state.compare && state.compare.displacement) {
      const other = state.compare.displacement.pdf;
      series.push({ label: `compare ${state.compare.process}`, y: x.map((v) => interp(other.x_m, other.density, v)) });
    }
    plots.append(linePlot("Displacement PDF", "x [m]", "f(x) [1/m]", x, series));
    const v = r.velocity.pdf.v_m_per_s;
    const vs = [{ label: "f(ẋ)", y: r.velocity.pdf.density }];
    if (ref && ref.std_m_per_s) vs.push({ label: "Gaussian (analytic)", y: gaussian(v, 0, ref.std_m_per_s), dash: [6, 4] });
    plots.append(linePlot("Velocity PDF", "ẋ [m/s]", "f(ẋ) [s/m]", v, vs));
    plots.append(heatmap(r.joint_pdf));
    if (r.transient) plots.append(transientView(r.transient));
    if (r.convergence && r.convergence.levels) box.append(levelsTable(r.convergence.levels));
    if (r.warnings && r.warnings.length) box.append(el("p", { class: "problem", role: "note" }, r.warnings.join("\n")));
    if (r.convergence && r.convergence.residual_history.length > 1) {
      const h = r.convergence.residual_history;
      plots.append(linePlot("PDE convergence", "iteration", "residual", h.map((p) => p[0]), [{ label: "residual", y: h.map((p) => Math.max(p[1], 1e-300)) }], { logY: true }));
    }
    if (r.rotor_spectra) rotorSpectraView(r.rotor_spectra, plots);
    if (r.sections && r.sections.length) sectionsView(r, box, plots);
  } else if (r.process === "lifetime" && r.climate) {
    offshoreView(r, box, plots);
  } else if (r.process === "lifetime") {
    lifetimeView(r, box, plots);
  } else if (r.process === "offshore") {
    offshoreView(r, box, plots);
  } else if (r.process === "rotor") {
    rotorView(r, box, plots);
  } else if (r.process === "modal") {
    box.append(table(r.modes.slice(0, 6).map((m) => [`mode ${m.mode}`, `${m.frequency_hz.toFixed(4)} Hz${m.point_mass_frequency_hz != null ? ` (RNA a point mass: ${m.point_mass_frequency_hz.toFixed(4)} Hz)` : ""}, M̃ = ${m.modal_mass_kg.toFixed(1)} kg, K̃ = ${m.modal_stiffness_n_per_m.toExponential(5)} N/m`])));
    if (r.settings && r.settings.aerodynamics) box.append(table([["aerodynamics", r.settings.aerodynamics === "rotor" ? "rotor: the RNA a rigid body on the top with P-Δ" : "thesis: the RNA a point mass"]]));
    if (r.warnings.length) box.append(el("p", { class: "problem" }, r.warnings.join("\n")));
    const z = [0, ...r.heights_m];
    plots.append(linePlot("Mode shapes against height", "height [m]", "φ", z, r.modes.slice(0, 3).map((m) => ({ label: `mode ${m.mode} (${m.frequency_hz.toFixed(3)} Hz)`, y: [0, ...m.shape] }))));
  } else if (r.process === "ar1-fit") {
    box.append(table([["φ", r.phi], ["noise σ", r.noise_std], ["variance", r.variance], ["method", r.method]]));
    const w = r.spectra.omega_rad_per_s.slice(1);
    const s = [{ label: "AR(1)", y: r.spectra.ar1.slice(1) }];
    const target = r.unit === "N" ? "rotor thrust" : "Kaimal";
    if (r.spectra.target) s.unshift({ label: target, y: r.spectra.target.slice(1) });
    plots.append(linePlot(`${target} vs AR(1) spectrum`, "ω [rad/s]", "S(ω)", w, s, { logY: true }));
  } else if (r.process === "tower-drag") {
    box.append(table([["Â [N/(m/s)²]", r.a], ["B̂ [N/(m/s)]", r.b], ["Ĉ [N]", r.c], ["r_c [N]", r.r_c_n], ["mean [N]", r.mean_n], ["std [N]", r.std_n]]));
    plots.append(linePlot("PDF of the modal drag force", "R [N]", "f(R) [1/N]", r.pdf.r_n, [{ label: "f(R)", y: r.pdf.density }]));
  }
  box.append(plots);
}

function interp(xs, ys, v) {
  if (v <= xs[0] || v >= xs[xs.length - 1]) return 0;
  let lo = 0, hi = xs.length - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (xs[m] <= v) lo = m; else hi = m; }
  const t = (v - xs[lo]) / (xs[hi] - xs[lo]);
  return ys[lo] * (1 - t) + ys[hi] * t;
}

function download(name, text, type) {
  const a = el("a", { href: URL.createObjectURL(new Blob([text], { type })), download: name });
  document.body.append(a); a.click(); a.remove();
}

function csv(r) {
  if (r.displacement) {
    const lines = ["x_m,displacement_density,v_m_per_s,velocity_density"];
    const n = Math.max(r.displacement.pdf.x_m.length, r.velocity.pdf.v_m_per_s.length);
    for (let i = 0; i < n; i++) lines.push([r.displacement.pdf.x_m[i] ?? "", r.displacement.pdf.density[i] ?? "", r.velocity.pdf.v_m_per_s[i] ?? "", r.velocity.pdf.density[i] ?? ""].join(","));
    return lines.join("\n");
  }
  if (r.process === "rotor") {
    const c = r.operating_curve;
    const cols = ["wind_speed_m_per_s", "rotor_speed_rpm", "pitch_deg", "region", "thrust_n", "aerodynamic_power_w", "generator_power_w", "power_coefficient", "thrust_coefficient", "tip_speed_ratio"];
    return [cols.join(","), ...c.wind_speed_m_per_s.map((_, i) => cols.map((k) => c[k][i]).join(","))].join("\n");
  }
  if (r.modes) return ["height_m," + r.modes.map((m) => `mode${m.mode}`).join(","), ...r.heights_m.map((z, i) => [z, ...r.modes.map((m) => m.shape[i])].join(","))].join("\n");
  if (r.process === "offshore" && r.spectra) {
    const sp = r.spectra;
    return ["omega_rad_per_s,elevation_m2_s_per_rad,modal_wave_force_n2_s_per_rad,top_waves_m2_s_per_rad,top_wind_m2_s_per_rad",
      ...sp.omega_rad_per_s.map((w, i) => [w, sp.elevation_m2_s_per_rad[i], sp.modal_wave_force_n2_s_per_rad[i], sp.top_displacement_waves_m2_s_per_rad[i],
        sp.top_displacement_wind_m2_s_per_rad ? sp.top_displacement_wind_m2_s_per_rad[i] : ""].join(","))].join("\n");
  }
  if (r.climate) {
    return ["v_ref_m_per_s,significant_wave_height_m,peak_period_s,probability,top_std_m,mudline_damage_per_year,tower_base_damage_per_year",
      ...r.climate.cases.map((c) => [c.v_ref_m_per_s, c.significant_wave_height_m, c.peak_period_s, c.probability, c.top_std_m, c.sections[0].damage_per_year, c.sections[1].damage_per_year].join(","))].join("\n");
  }
  if (r.spectra && r.spectra.ar1) return ["omega_rad_per_s,target,ar1", ...r.spectra.omega_rad_per_s.map((w, i) => [w, r.spectra.target ? r.spectra.target[i] : "", r.spectra.ar1[i]].join(","))].join("\n");
  if (r.pdf && r.pdf.r_n) return ["r_n,density", ...r.pdf.r_n.map((x, i) => `${x},${r.pdf.density[i]}`)].join("\n");
  return "";
}

async function init() {
  $("#key-button").addEventListener("click", async () => { if (await askKey("Enter the API key to use in this tab.")) { await whoami(); await refreshJobs(true); } });
  $("#key-forget").addEventListener("click", () => { sessionStorage.removeItem(KEY); $("#key-dialog").close("forget"); whoami(); });
  await whoami();
  const presets = await api("/presets");
  state.loadCases = presets.status === 200 ? presets.body.load_cases_iec_class_b : [];
  state.openfast = presets.status === 200 ? presets.body.openfast_nrel5mw_rigid : null;
  const procs = await api("/processes");
  for (const p of procs.body.processes) $("#f-process").append(el("option", { value: p.id }, p.id));
  choosePreset(PRESETS[0]);
  $("#form").addEventListener("submit", submit);
  $("#process").addEventListener("change", renderFields);
  $("#json").addEventListener("change", () => { try { state.inputs = JSON.parse($("#json").value); renderFieldsValues(); } catch (_) { /* shown on submit */ } });
  $("#f-status").addEventListener("change", () => refreshJobs(true));
  $("#f-process").addEventListener("change", () => refreshJobs(true));
  $("#dismiss").addEventListener("click", async () => { if (state.selected) { const r = await api(`/jobs/${state.selected}`, { method: "DELETE" }); await refreshJobs(true); if (r.status === 200) showStatus(r.body); } });
  $("#dl-json").addEventListener("click", () => state.results && download(`${state.selected}.json`, JSON.stringify(state.results, null, 2), "application/json"));
  $("#dl-csv").addEventListener("click", () => state.results && download(`${state.selected}.csv`, csv(state.results), "text/csv"));
  $("#compare").addEventListener("change", async () => {
    const id = $("#compare").value;
    state.compare = id ? (await api(`/jobs/${id}/results`)).body : null;
    if (state.results) renderResults();
  });
  await refreshJobs(true);
  setInterval(() => refreshJobs(false), 1500);
}

function renderFieldsValues() {
  for (const input of document.querySelectorAll("#fields [data-pointer]")) {
    const v = getAt(state.inputs, input.dataset.pointer);
    if (v !== undefined) input.value = String(v);
  }
}

init();
