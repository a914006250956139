// Loads vibro_wasm.wasm in Node.js and prints the fixed inputs of
// examples/embedded_reference.rs as `name decimal bits` lines.
import { readFileSync } from "node:fs";

const bytes = readFileSync(process.argv[2]);
const { instance } = await WebAssembly.instantiate(bytes, {});
const v = instance.exports;

function bits(x) {
  const view = new DataView(new ArrayBuffer(8));
  view.setFloat64(0, x);
  return view.getBigUint64(0).toString(16).padStart(16, "0");
}
function line(name, x) {
  console.log(`${name} ${x.toExponential()} ${bits(x)}`);
}

if (v.vibro_set_model(1, 1, 1, 1, 0.9, 0.01) !== 0) throw new Error("set_model failed");
line("pdf_energy_0.05", v.vibro_pdf_energy(0.05));
line("pdf_displacement_0.2", v.vibro_pdf_displacement(0.2));
line("pdf_velocity_-0.1", v.vibro_pdf_velocity(-0.1));
["mean_energy", "mean_displacement", "velocity_variance", "impact_rate"].forEach((name, i) => line(name, v.vibro_moment(i)));
line("mc_mean_energy", v.vibro_simulate(0.01, 10, 100, 7, 0));
line("mc_velocity_variance", v.vibro_simulate(0.01, 10, 100, 7, 1));
console.log(`mc_impacts ${v.vibro_simulate(0.01, 10, 100, 7, 2)}`);
console.log(`mc_steps ${v.vibro_simulate(0.01, 10, 100, 7, 3)}`);
// The same path between two stops (vibro_reference::scene_monte_carlo).
if (v.vibro_set_stops(-0.3, 0.4, 0.6) !== -3) throw new Error("two stops: the averaged theory must step aside");
if (v.vibro_pdf_energy(0.05) !== -1) throw new Error("no averaged density for two stops");
line("scene_mc_mean_energy", v.vibro_simulate(0.01, 10, 100, 7, 0));
line("scene_mc_mean_displacement", v.vibro_simulate(0.01, 10, 100, 7, 4));
console.log(`scene_mc_impacts ${v.vibro_simulate(0.01, 10, 100, 7, 2)}`);
if (v.vibro_set_stops(0.5, 0.2, NaN) !== -1) throw new Error("an upper stop below the lower must be refused");
// Bad input answers -1 or a negative code, never NaN.
if (v.vibro_set_theory(5) !== 0 || v.vibro_set_model(1, 1, 1, 1, 0.9, 0.01) !== 0) throw new Error("corrected theory failed");
line("corrected_mean_energy", v.vibro_moment(0));
if (v.vibro_set_theory(6) !== 0 || v.vibro_set_model(1, 1, 1, 1, 0.7, 0.01) !== 0) throw new Error("linear-exact theory failed");
if (v.vibro_set_theory(7) !== 0 || v.vibro_set_model(1, 1, 1, 1, 0.3, 0.3) !== 0) throw new Error("calibrated theory failed");
if (v.vibro_set_theory(8) !== -1 || v.vibro_set_theory(-1) !== -1) throw new Error("theory 8 and -1 must be refused");
v.vibro_set_theory(0);
if (v.vibro_set_model(1, 1, 1, 1, 1.5, 0.01) !== -1) throw new Error("r = 1.5 must be refused");
if (v.vibro_pdf_energy(-1) !== -1) throw new Error("H = -1 must give -1");
console.log(`# wasm module: ${bytes.length} bytes`);
