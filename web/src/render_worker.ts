// A Web Worker with its own instance of the core (the same bundled wasm
// module): figure 8's full-size ray tracing runs here, so the page stays
// responsive while the core draws the picture (about a second at 512²).
import init, * as wasm from './wasm/bezclip_wasm.js';
import wasmUrl from './wasm/bezclip_wasm_bg.wasm?url';

const ready = init({ module_or_path: wasmUrl });

self.onmessage = async (e: MessageEvent<{ id: number; text: string }>) => {
  await ready;
  const { id, text } = e.data;
  try {
    const t0 = performance.now();
    const rgb = wasm.render(text);
    const ms = performance.now() - t0;
    (self as unknown as Worker).postMessage({ id, rgb, ms }, [rgb.buffer]);
  } catch (err) {
    (self as unknown as Worker).postMessage({ id, error: String((err as Error).message ?? err) });
  }
};
