import { defineConfig } from 'vite';

// Everything is bundled into dist/ (the wasm module as an asset): nothing is
// fetched from elsewhere at run time. Served on 127.0.0.1 only.
// Cross-origin isolation gives performance.now() 5 µs resolution (query times).
const isolation = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

export default defineConfig({
  base: './',
  build: { target: 'es2022', assetsInlineLimit: 0, chunkSizeWarningLimit: 1024 },
  // The ray-tracing worker imports the wasm module's ES glue.
  worker: { format: 'es' },
  server: { host: '127.0.0.1', headers: isolation },
  preview: { host: '127.0.0.1', headers: isolation },
});
