// make bench-web: the core benchmarks natively and compiled to WebAssembly (run under node), one
// after the other on the same machine, and the WebAssembly / native ratio of each median.
//   node web/bench-compare.mjs NATIVE_BENCH WASM_BENCH.js [--repetitions N] [--filter REGEX] [--json FILE]
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args.splice(i, 2)[1] : fallback;
};
const repetitions = Number(option('--repetitions', process.env.REPETITIONS || 5));
const filter = option('--filter', process.env.FILTER || '.');
const jsonOut = option('--json', '');
const [native, wasm] = args;
if (!native || !wasm || !fs.existsSync(native) || !fs.existsSync(wasm)) {
  console.error('bench-compare: usage: bench-compare.mjs NATIVE_BENCH WASM_BENCH.js (both must exist: make bench-web builds them)');
  process.exit(2);
}

const flags = [`--benchmark_repetitions=${repetitions}`, '--benchmark_report_aggregates_only=true', '--benchmark_format=json',
  `--benchmark_filter=${filter}`];

// Google Benchmark's JSON report -> {name: median real time in ns}
function run(command, argv) {
  const r = spawnSync(command, argv, { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (r.status !== 0) {
    console.error(`bench-compare: ${command} ${argv.join(' ')} failed (${r.status}):\n${r.stderr.slice(-2000)}`);
    process.exit(1);
  }
  const report = JSON.parse(r.stdout);
  const unit = { ns: 1, us: 1e3, ms: 1e6, s: 1e9 };
  const out = {};
  for (const b of report.benchmarks)
    if (b.aggregate_name === 'median') out[b.run_name] = b.real_time * unit[b.time_unit];
  return { medians: out, context: report.context };
}

const fmt = (ns) => (ns >= 1e6 ? `${(ns / 1e6).toFixed(2)} ms` : ns >= 1e3 ? `${(ns / 1e3).toFixed(1)} us` : `${ns.toFixed(0)} ns`);

console.log(`native: ${native}\nwasm:   node ${wasm} (node ${process.version})\nmachine: ${os.cpus()[0].model}, ${os.cpus().length} CPUs; medians of ${repetitions} repetitions\n`);
const n = run(native, flags);
// Emscripten 3.1.6 fetches its .wasm when fetch exists, which node 18+ has for URLs, not files.
const w = run(process.execPath, ['--no-experimental-fetch', wasm, ...flags]);
const rows = Object.keys(n.medians).filter((k) => k in w.medians).map((k) => ({ name: k, native_ns: n.medians[k], wasm_ns: w.medians[k], ratio: w.medians[k] / n.medians[k] }));
const width = Math.max(...rows.map((r) => r.name.length), 9);
console.log(`${'benchmark'.padEnd(width)}  ${'native'.padStart(10)}  ${'wasm'.padStart(10)}  ratio  goal <= 2`);
for (const r of rows)
  console.log(`${r.name.padEnd(width)}  ${fmt(r.native_ns).padStart(10)}  ${fmt(r.wasm_ns).padStart(10)}  ${r.ratio.toFixed(2).padStart(5)}  ${r.ratio <= 2 ? 'met' : 'MISSED'}`);
const ratios = rows.map((r) => r.ratio).sort((a, b) => a - b);
const median = ratios[Math.floor(ratios.length / 2)];
console.log(`\n${rows.length} benchmarks: median ratio ${median.toFixed(2)}, ${rows.filter((r) => r.ratio <= 2).length} within the goal`);
const wasmSize = fs.statSync(wasm.replace(/\.js$/, '.wasm')).size;
console.log(`phstudio_bench.wasm: ${wasmSize} bytes`);
if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify({ machine: os.cpus()[0].model, repetitions, rows }, null, 2) + '\n');
