// Live plots of p(H) and p_X1 from vibro_wasm.wasm while the sliders move.
// Initial slider values may come from the URL (?r=0.6&f=1.5), which the headless test uses.
"use strict";

const N = 200;
let vibro = null;

function plot(canvas, xs, ys, title, xlabel, colour) {
  const g = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height, left = 62, right = 14, top = 30, bottom = 46;
  g.fillStyle = "#fff";
  g.fillRect(0, 0, w, h);
  const xmax = xs[xs.length - 1];
  const ymax = Math.max(...ys) * 1.08 || 1;
  const px = (x) => left + (w - left - right) * (x / xmax);
  const py = (y) => h - bottom - (h - top - bottom) * (y / ymax);
  g.strokeStyle = "#333";
  g.lineWidth = 1;
  g.beginPath();
  g.moveTo(left, top);
  g.lineTo(left, h - bottom);
  g.lineTo(w - right, h - bottom);
  g.stroke();
  g.fillStyle = "#333";
  g.font = "13px sans-serif";
  for (let i = 0; i <= 4; i++) {
    const x = (xmax * i) / 4, y = (ymax * i) / 4;
    g.fillText(x.toPrecision(2), px(x) - 10, h - bottom + 16);
    g.fillText(y.toPrecision(2), 8, py(y) + 4);
  }
  g.font = "15px sans-serif";
  g.fillText(title, left, 20);
  g.fillText(xlabel, w / 2 - 60, h - 10);
  g.strokeStyle = colour;
  g.lineWidth = 2.5;
  g.beginPath();
  xs.forEach((x, i) => (i ? g.lineTo(px(x), py(ys[i])) : g.moveTo(px(x), py(ys[i]))));
  g.stroke();
}

function grid(kind, xmax) {
  const ptr = vibro.vibro_fill_grid(kind, xmax, N);
  if (!ptr) return null;
  return Array.from(new Float64Array(vibro.memory.buffer, ptr, N));
}

function draw() {
  const r = parseFloat(document.getElementById("r").value);
  const f = parseFloat(document.getElementById("f").value);
  document.getElementById("r-out").textContent = r.toFixed(2);
  document.getElementById("f-out").textContent = f.toFixed(2);
  const status = document.getElementById("status");
  vibro.vibro_set_theory(parseInt(document.getElementById("theory").value, 10));
  if (vibro.vibro_set_model(1, 1, 1, f, r, 0.01) !== 0) {
    status.textContent = "no stationary density for these parameters";
    return;
  }
  const meanH = vibro.vibro_moment(0);
  const hmax = 6 * meanH;
  const xmax = Math.sqrt((4 * hmax) / (1 + Math.sqrt(1 + 4 * 0.01 * hmax)));
  const hs = Array.from({ length: N }, (_, i) => (hmax * i) / (N - 1));
  const xs = Array.from({ length: N }, (_, i) => (xmax * i) / (N - 1));
  plot(document.getElementById("energy"), hs, grid(0, hmax), "energy PDF p(H)", "energy H", "#0072b2");
  plot(document.getElementById("displacement"), xs, grid(1, xmax), "displacement PDF p_X1(x1)", "displacement x1", "#d55e00");
  status.textContent = `E[H] = ${meanH.toPrecision(5)}, impacts per unit time = ${vibro.vibro_moment(3).toPrecision(5)}`;
  document.body.dataset.drawn = `${r},${f}`;
}

async function main() {
  const params = new URLSearchParams(location.search);
  for (const name of ["r", "f", "theory"]) {
    if (params.has(name)) document.getElementById(name).value = params.get(name);
    document.getElementById(name).addEventListener("input", draw);
  }
  const { instance } = await WebAssembly.instantiateStreaming(fetch("vibro_wasm.wasm"), {});
  vibro = instance.exports;
  draw();
}

main().catch((e) => (document.getElementById("status").textContent = `error: ${e}`));
