// The one door to the bezclip core (Rust compiled to WebAssembly). Every
// number the playground shows comes through here; the page computes nothing
// geometric of its own.
import init, * as wasm from './wasm/bezclip_wasm.js';
import wasmUrl from './wasm/bezclip_wasm_bg.wasm?url';

export type Vec = number[];
// eslint-disable-next-line @typescript-eslint/no-explicit-any
export interface Shape { type: string; [field: string]: any }
export interface Query { id: string; op: string; a: string; b: string }
export interface Doc { version: 1; tolerance?: number; shapes: Record<string, Shape>; queries: Query[]; [extra: string]: unknown }
export interface Place { param?: number[]; param_b?: number[]; point: Vec; tangent?: boolean; kind?: string; param_interval?: number[] }
export interface Stats { subdivisions: number; clips: number; newton_steps?: number; micros: number }
export interface Result {
  id: string; op: string; stats: Stats; error?: string;
  distance?: number; signed_distance?: number; intersects?: boolean; maybe?: boolean;
  closest?: { a: Place; b: Place };
  points?: Place[]; inside?: number[][];
  curves?: { uv: number[][]; xyz: number[][]; closed: boolean }[];
  extrema?: Place[]; min?: Place; max?: Place;
  [field: string]: unknown;
}
export interface Output { version: 1; results: Result[] }

/** `bezclip bounce` output (figure 9). */
export interface Contact { time: number; obstacle: string; center: number[]; at: number[]; param?: number[]; normal: number[]; velocity_in: number[]; velocity_out: number[] }
export interface Bounces { version: 1; flights: { t0: number; t1: number; control_points: number[][]; samples: number[][] }[]; contacts: Contact[]; trajectory: number[][]; stop: string }

export interface TraceStep { t0: number; t1: number; coeffs: number[]; action: 'clip' | 'split' | 'discard' | 'root'; to?: number[]; at?: number; t?: number; root?: number }
export interface TracePiece { t0: number; t1: number; samples: number[][]; steps: TraceStep[]; roots: number[]; truncated: boolean }
export interface Trace { tolerance: number; pieces: TracePiece[] }

let ready: Promise<void> | null = null;

/** Loads the wasm module once (it is bundled with the page). */
export function loadCore(): Promise<void> {
  ready ??= init({ module_or_path: wasmUrl }).then(() => undefined);
  return ready;
}

const text = (doc: Doc) => JSON.stringify(doc);

/** One share's answer from a worker. */
type Share = { rgb: Uint8Array; ms: number; band: number };

/** Workers of the ray-tracing pool, one per core (at most 8), created on first use. */
const workers: Worker[] = [];
let nextId = 0;
const waiting = new Map<number, { ok: (r: Share) => void; fail: (e: Error) => void }>();

function pool(): Worker[] {
  if (workers.length === 0) {
    const n = Math.max(1, Math.min(8, navigator.hardwareConcurrency || 2));
    for (let k = 0; k < n; k++) {
      const w = new Worker(new URL('./render_worker.ts', import.meta.url), { type: 'module' });
      w.onmessage = (e: MessageEvent<{ id: number; rgb?: Uint8Array; ms?: number; band?: number; error?: string }>) => {
        const job = waiting.get(e.data.id);
        waiting.delete(e.data.id);
        if (e.data.error !== undefined) job?.fail(new Error(e.data.error));
        else job?.ok({ rgb: e.data.rgb!, ms: e.data.ms!, band: e.data.band! });
      };
      workers.push(w);
    }
  }
  return workers;
}

/**
 * The core's `render` off the page's thread, shared by the pool's workers
 * (each draws the bands of rows `part` modulo `parts`, `render_share`),
 * put together row by row: the RGB bytes, the wall time from sending to
 * the last share (`ms`), the pool's size.
 */
async function renderInWorkers(doc: Doc): Promise<{ rgb: Uint8Array; ms: number; workers: number }> {
  const ws = pool();
  const body = text(doc);
  const t0 = performance.now();
  const shares = await Promise.all(
    ws.map(
      (w, part) =>
        new Promise<Share>((ok, fail) => {
          const id = nextId++;
          waiting.set(id, { ok, fail });
          w.postMessage({ id, text: body, part, parts: ws.length });
        }),
    ),
  );
  const ms = performance.now() - t0;
  const cam = doc.camera as { width?: number };
  const rowBytes = 3 * (cam.width ?? 640);
  const rgb = shares[0].rgb;
  const rows = rgb.length / rowBytes;
  for (let j = 0; j < rows; j++) {
    const part = Math.floor(j / shares[0].band) % ws.length;
    if (part !== 0) rgb.set(shares[part].rgb.subarray(j * rowBytes, (j + 1) * rowBytes), j * rowBytes);
  }
  return { rgb, ms, workers: ws.length };
}

export const core = {
  version: (): string => wasm.version(),
  /** Problem lines of a document (empty when good). */
  check: (doc: Doc): string[] => wasm.check(text(doc)),
  /** FORMAT.md output, as `bezclip query` prints it. Throws the problem lines. */
  run: (doc: Doc): Output => JSON.parse(wasm.run(text(doc))),
  runText: (docText: string): string => wasm.run(docText),
  runRepeat: (doc: Doc, repeat: number): Output => JSON.parse(wasm.run_repeat(text(doc), repeat)),
  sampleCurve: (doc: Doc, name: string, n: number): Float64Array => wasm.sample_curve(text(doc), name, n),
  sampleCurveBetween: (doc: Doc, name: string, t0: number, t1: number, n: number): Float64Array =>
    wasm.sample_curve_between(text(doc), name, t0, t1, n),
  sampleSurface: (doc: Doc, name: string, n: number): Float64Array => wasm.sample_surface(text(doc), name, n),
  sampleField: (doc: Doc, name: string, x0: number, y0: number, x1: number, y1: number, nx: number, ny: number): Float64Array =>
    wasm.sample_field(text(doc), name, x0, y0, x1, y1, nx, ny),
  /** Grid of the metaball field, (n + 1)³ nodes over [lo, hi], x fastest. */
  sampleFieldGrid: (doc: Doc, name: string, lo: number[], hi: number[], n: number): Float64Array =>
    wasm.sample_field_grid(text(doc), name, new Float64Array(lo), new Float64Array(hi), n),
  /** Figure 9: what `bezclip bounce` prints for the scene. */
  bounce: (doc: Doc): Bounces => JSON.parse(wasm.bounce(text(doc))),
  /** The core's ray-traced picture of a scene with a `camera` (RGB bytes, rows from the top). */
  render: (doc: Doc): Uint8Array => wasm.render(text(doc)),
  /** The same, off the page's thread. */
  renderAsync: renderInWorkers,
  clipTrace: (doc: Doc, curve: string, sphere: string, samples: number): Trace =>
    JSON.parse(wasm.clip_trace(text(doc), curve, sphere, samples)),
};
