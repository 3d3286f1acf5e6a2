// A Web Worker with its own instance of the core (the same bundled wasm
// module): it ray traces its share of figure 8's picture (`render_share`:
// bands of rows), so that the page stays responsive and the workers of the
// pool draw one picture together, one per core.
import init, * as wasm from './wasm/bezclip_wasm.js';
import wasmUrl from './wasm/bezclip_wasm_bg.wasm?url';

const ready = init({ module_or_path: wasmUrl });

self.onmessage = async (e: MessageEvent<{ id: number; text: string; part: number; parts: number }>) => {
  await ready;
  const { id, text, part, parts } = e.data;
  try {
    const t0 = performance.now();
    const rgb = wasm.render_share(text, part, parts);
    const ms = performance.now() - t0;
    (self as unknown as Worker).postMessage({ id, rgb, ms, band: wasm.render_band_rows() }, [rgb.buffer]);
  } catch (err) {
    (self as unknown as Worker).postMessage({ id, error: String((err as Error).message ?? err) });
  }
};
