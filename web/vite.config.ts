import { defineConfig } from 'vite';

// Everything is bundled into dist/ (the wasm module as an asset): nothing is
// fetched from elsewhere at run time. Served on 127.0.0.1 only.
export default defineConfig({
  base: './',
  build: { target: 'es2022', assetsInlineLimit: 0, chunkSizeWarningLimit: 1024 },
  server: { host: '127.0.0.1' },
  preview: { host: '127.0.0.1' },
});
