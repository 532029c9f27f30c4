// Real-browser test of the dashboard: starts `stochtower serve` on a free port with a
// temporary database, submits a PDE job through the form, waits for it, checks the plots and
// the console, and saves a screenshot. Needs Debian's Chromium at /usr/bin/chromium (or
// CHROMIUM) and the debug binary (`cargo test` builds it, or STOCHTOWER_BIN).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, mkdirSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { createInterface } from "node:readline";
import { chromium } from "playwright-core";

const root = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
const targetDir = process.env.CARGO_TARGET_DIR || join(root, "target");
const binary = process.env.STOCHTOWER_BIN || join(targetDir, "debug", "stochtower");
let server, base, browser, dir;

before(async () => {
  dir = mkdtempSync(join(tmpdir(), "stochtower-browser-"));
  server = spawn(binary, ["serve", "--bind", "127.0.0.1:0", "--database", join(dir, "jobs.db"), "--workers", "2"], {
    env: { ...process.env, RUST_LOG: "warn" }, stdio: ["ignore", "pipe", "inherit"],
  });
  base = await new Promise((resolve, reject) => {
    const lines = createInterface({ input: server.stdout });
    lines.on("line", (l) => { const m = l.match(/(http:\/\/\S+)/); if (m) resolve(m[1]); });
    server.on("exit", (code) => reject(new Error(`stochtower exited with ${code}`)));
  });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
  });
});

after(async () => {
  await browser?.close();
  server?.kill("SIGTERM");
  rmSync(dir, { recursive: true, force: true });
});

test("a PDE job submitted through the form finishes and its plots render", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on("console", (m) => {
    if (m.type() === "error") problems.push({ text: m.text(), url: m.location()?.url || "" });
  });
  page.on("pageerror", (e) => problems.push({ text: String(e), url: "" }));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  assert.equal(await page.title(), "stochtower");
  await page.getByRole("button", { name: "SDOF, white noise (thesis §2.1.3)" }).click();
  await page.getByLabel("Process", { exact: true }).selectOption("pde");

  // Invalid input: the server's problem appears next to the field.
  await page.getByLabel("Mass [kg]").fill("-1");
  await page.getByLabel("Mass [kg]").dispatchEvent("change");
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForFunction(() => document.getElementById("in-structure-sdof-mass_kg-err").textContent.includes("positive"));
  assert.equal(await page.getByLabel("Mass [kg]").getAttribute("aria-invalid"), "true");

  await page.getByLabel("Mass [kg]").fill("1");
  await page.getByLabel("Mass [kg]").dispatchEvent("change");
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  await page.waitForSelector('[data-plot="Displacement PDF"] canvas');
  await page.waitForSelector('[data-plot="PDE convergence"] canvas');
  const heat = await page.$eval("canvas.heat", (c) => {
    const d = c.getContext("2d").getImageData(60, 20, 300, 250).data;
    const values = new Set();
    for (let i = 0; i < d.length; i += 4 * 97) values.add(d[i] * 65536 + d[i + 1] * 256 + d[i + 2]);
    return values.size;
  });
  assert.ok(heat > 5, `the heatmap is blank (${heat} colours)`);
  const std = await page.$eval("table.moments", (t) => t.textContent);
  assert.match(std, /std x \[m\]0\.4441/);
  // The jobs list shows it, live.
  await page.waitForSelector("#job-table tbody .badge.successful");
  mkdirSync(targetDir, { recursive: true });
  await page.screenshot({ path: join(targetDir, "dashboard-pde.png"), fullPage: true });
  // Exactly one console error is expected: the browser's own report of the invalid submission's
  // 422 from the execution endpoint. Anything else fails the test.
  const expected = (p) => p.text.includes("status of 422") && p.url.endsWith("/processes/pde/execution");
  assert.equal(problems.filter(expected).length, 1, `the expected 422 report: ${JSON.stringify(problems)}`);
  assert.deepEqual(problems.filter((p) => !expected(p)), [], "console errors");
  await page.close();
});

test("a PDE transient plays as an animation with a time slider", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on("console", (m) => { if (m.type() === "error") problems.push(m.text()); });
  page.on("pageerror", (e) => problems.push(String(e)));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.getByRole("button", { name: "SDOF, transient from rest (PDE)" }).click();
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  await page.waitForSelector('[data-plot="Transient PDF"] canvas');
  const first = await page.textContent("#transient-time");
  assert.match(first, /t = 0\.000 s/);
  await page.locator("#transient-slider").fill("8");
  const later = await page.textContent("#transient-time");
  assert.match(later, /t = 6\.000 s/);
  assert.notEqual(first, later);
  await page.getByRole("button", { name: "Play" }).click();
  await page.waitForFunction(() => document.getElementById("transient-play").textContent === "Play", null, { timeout: 20000 });
  assert.match(await page.textContent("#transient-time"), /t = 30\.000 s/);
  assert.deepEqual(problems, [], "console errors");
  await page.close();
});

test("the 20-year fatigue preset runs a lifetime job and draws it", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const problems = [];
  page.on("console", (m) => { if (m.type() === "error") problems.push(m.text()); });
  page.on("pageerror", (e) => problems.push(String(e)));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.getByRole("button", { name: "NREL 5-MW, 20-year fatigue at the base (IEC class B, Rayleigh 10 m/s)" }).click();
  assert.equal(await page.getByLabel("Mean wind at hub (Rayleigh) [m/s]").inputValue(), "10");
  assert.equal(await page.getByLabel("Operating range (cut-in, cut-out) [m/s]").inputValue(), "3, 25");
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  // The preset runs the rotor (the default): its damping against wind speed is drawn.
  for (const title of ["Stress σ against wind speed (0 m)", "DEL (1 Hz) against wind speed (0 m)", "Damage contribution per load case (0 m)",
    "Lifetime damage along the tower", "50-year stress along the tower", "Long-term PDF of the top displacement",
    "Tower-top σ against wind speed", "Aerodynamic damping ratio of the mode against wind speed"]) {
    await page.waitForSelector(`[data-plot="${title}"] canvas`);
  }
  const summary = await page.$eval("table.moments", (t) => t.textContent);
  assert.match(summary, /lifetime damage, Dirlik/);
  assert.match(summary, /50-year stress \[MPa\]/);
  await page.screenshot({ path: join(targetDir, "dashboard-lifetime.png"), fullPage: true });
  assert.deepEqual(problems, [], "console errors");
  await page.close();
});

// The analytic route (the debug binary runs the 4-D PDE far too slowly for a browser test; the
// PDE route's document is tested in tests/it/offshore_pde.rs).
test("the offshore presets run a wind-and-wave case and a climate, and draw them", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const problems = [];
  page.on("console", (m) => { if (m.type() === "error") problems.push(m.text()); });
  page.on("pageerror", (e) => problems.push(String(e)));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.getByRole("button", { name: "OC3 monopile, wind and waves (H_s 6 m, T_p 10 s, 12 m/s)" }).click();
  assert.equal(await page.getByLabel("Significant wave height H_s [m]").inputValue(), "6");
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  for (const title of ["Wave spectrum", "Top displacement spectra, wind only and waves only", "Synthesised elevation (seed 1)",
    "Top displacement PDF: wind only, waves only, combined (Gaussian)"]) {
    await page.waitForSelector(`[data-plot="${title}"] canvas`);
  }
  const summary = await page.$eval("table.moments", (t) => t.textContent);
  // The turbine on the monopile by default: the rotor damps the waves' resonance, and at rated
  // the equivalent linearisation holds the slow thrust (the thesis' model gives 0.02557 and
  // 0.19588).
  assert.match(summary, /top σ, waves only \[m\]0\.01238[23]/);
  assert.match(summary, /top σ, combined \[m\]0\.0796[89]/);
  assert.match(summary, /aerodynamicsrotor at 12 m\/s/);
  await page.screenshot({ path: join(targetDir, "dashboard-offshore.png"), fullPage: true });

  await page.getByRole("button", { name: "OC3 monopile, 20-year fatigue: sea states given the wind (Weibull 2, 10 m/s)" }).click();
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForFunction(() => document.querySelector('[data-plot="Share of the lifetime damage per case"] canvas') !== null, null, { timeout: 120000 });
  const life = await page.$eval("table.moments", (t) => t.textContent);
  assert.match(life, /mudline: lifetime damage/);
  assert.match(life, /tower base: fatigue life \[years\]/);
  assert.deepEqual(problems, [], "console errors");
  await page.close();
});

test("the rotor preset draws the operating curve against OpenFAST's, the Cp/Ct cuts and the spanwise loads", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const problems = [];
  page.on("console", (m) => { if (m.type() === "error") problems.push(m.text()); });
  page.on("pageerror", (e) => problems.push(String(e)));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.getByRole("button", { name: "NREL 5-MW rotor and controller: operating curve against OpenFAST, Cp/Ct, spanwise loads" }).click();
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  for (const title of ["Rotor speed against wind speed", "Pitch against wind speed", "Thrust against wind speed", "Generator power against wind speed",
    "Cp against tip-speed ratio", "Ct against tip-speed ratio", "Spanwise loads at 8 m/s", "Inductions at 8 m/s"]) {
    await page.waitForSelector(`[data-plot="${title}"] canvas`);
  }
  const summary = await page.$eval("table.moments", (t) => t.textContent);
  assert.match(summary, /first speed in region 3 \[m\/s\]12/);
  assert.match(summary, /max Cp0\.45/);
  assert.match(summary, /airfoil loadsbeddoes_leishman/);
  const legend = await page.$eval('[data-plot="Thrust against wind speed"]', (d) => d.textContent);
  assert.match(legend, /OpenFAST \(rigid\)/);
  await page.screenshot({ path: join(targetDir, "dashboard-rotor.png"), fullPage: true });
  assert.deepEqual(problems, [], "console errors");
  await page.close();
});

test("the landing page is JSON for API clients and HTML for browsers", async () => {
  const json = await fetch(base + "/", { headers: { Accept: "*/*" } });
  assert.match(json.headers.get("content-type"), /application\/json/);
  const html = await fetch(base + "/", { headers: { Accept: "text/html,application/xhtml+xml" } });
  assert.match(html.headers.get("content-type"), /text\/html/);
  const asset = await fetch(base + "/dashboard/vendor/uPlot.iife.min.js");
  assert.equal(asset.status, 200);
});

test("the tower load case runs the rotor by default on the analytic route and states its damping and frequencies", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on("console", (m) => { if (m.type() === "error") problems.push(m.text()); });
  page.on("pageerror", (e) => problems.push(String(e)));
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.getByRole("button", { name: "NREL 5-MW tower, IEC class B load case" }).click();
  await page.getByLabel("Process", { exact: true }).selectOption("analytic");
  assert.equal(await page.getByLabel(/^Aerodynamics/).inputValue(), "");
  assert.doesNotMatch(await page.$eval("#json", (t) => t.value), /aerodynamics/);
  await page.getByRole("button", { name: "Submit" }).click();
  await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
  await page.waitForSelector('[data-plot="Displacement PDF"] canvas');
  const rows = await page.$eval("table.moments", (t) => t.textContent);
  // 20 m/s, class B, mode 1 of the thesis tower: rated speed, pitched, about 4.7 % from the rotor.
  assert.match(rows, /rotor at 20 m\/s: 12\.10 rpm/);
  assert.match(rows, /aerodynamic damping ratio \(speed and pitch held\)0\.04\d+ \(0\.04\d+\)/);
  assert.match(rows, /RNA a point mass\)0\.3160 \(0\.3361\)/);
  // The spectra behind σ: the wind the rotor sees against the hub point's, the tower's transfer.
  await page.waitForSelector('[data-plot^="Wind spectra: hub point and rotor-effective"] canvas');
  await page.waitForSelector('[data-plot^="Tower-top transfer and PSD"] canvas');
  assert.deepEqual(problems, [], "console errors");
  await page.close();
});

test("with API keys the dashboard asks for one, shows its tenant, follows a job with it and never puts it in a URL", async () => {
  const kdir = mkdtempSync(join(tmpdir(), "stochtower-browser-keys-"));
  const db = join(kdir, "jobs.db");
  const made = spawn(binary, ["keys", "create", "--database", db, "--tenant", "wind-team", "--role", "submit"], { stdio: ["ignore", "pipe", "pipe"] });
  let key = "";
  made.stdout.on("data", (d) => { key += d; });
  await new Promise((resolve) => made.on("exit", resolve));
  key = key.trim();
  assert.match(key, /^stk_[0-9a-f]{12}_[0-9a-f]{64}$/);
  const keyed = spawn(binary, ["serve", "--bind", "127.0.0.1:0", "--database", db, "--workers", "2", "--auth", "keys"], {
    env: { ...process.env, RUST_LOG: "warn" }, stdio: ["ignore", "pipe", "inherit"],
  });
  try {
    const kbase = await new Promise((resolve, reject) => {
      const lines = createInterface({ input: keyed.stdout });
      lines.on("line", (l) => { const m = l.match(/(http:\/\/\S+)/); if (m) resolve(m[1]); });
      keyed.on("exit", (code) => reject(new Error(`stochtower exited with ${code}`)));
    });
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const urls = [];
    page.on("request", (r) => urls.push(r.url()));
    const problems = [];
    page.on("pageerror", (e) => problems.push(String(e)));
    await page.goto(kbase + "/", { waitUntil: "domcontentloaded" });
    await page.waitForSelector("#key-dialog[open]");
    await page.getByLabel("Key", { exact: true }).fill(key);
    await page.getByRole("button", { name: "Use this key" }).click();
    await page.waitForFunction(() => document.getElementById("who").textContent.includes("tenant wind-team"));
    await page.getByRole("button", { name: "SDOF, white noise (thesis §2.1.3)" }).click();
    await page.getByLabel("Process", { exact: true }).selectOption("pde");
    await page.getByRole("button", { name: "Submit" }).click();
    await page.waitForSelector("#detail-head .badge.successful", { timeout: 120000 });
    assert.ok(urls.every((u) => !u.includes(key) && !u.includes(key.slice(17))), "a key in a URL");
    assert.deepEqual(problems, [], "page errors");
    await page.close();
  } finally {
    keyed.kill("SIGTERM");
    rmSync(kdir, { recursive: true, force: true });
  }
});
