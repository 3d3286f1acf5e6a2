// Figure 8: metaballs against a rational bicubic patch. The intersection is
// computed by the core on the exact field (`intersect` of a surface and
// metaballs); the metaballs are shown twice: left as a marching-cubes mesh
// of the core's field on a grid (three.js's MarchingCubes addon, for the eye
// only), right ray traced by the core itself (`render` through wasm, with
// the answers drawn over it) at 512 × 512 in a Web Worker once the scene
// holds still, and at once at 96 × 96 (scaled up, shapes only) on every
// change.
import * as THREE from 'three';
import { MarchingCubes } from 'three/examples/jsm/objects/MarchingCubes.js';
import { core, Doc, Output } from '../core';
import { fmt, fmtPt, Row } from '../framework';
import { dot, Handle3, netHandles } from '../stage3d';
import { Base3DView } from './base3d';
import scene from '../scenes/fig8_metaballs.json';

type Balls = { balls: { center: number[]; radius: number; strength?: number }[]; threshold?: number };
type Camera = { eye: number[]; look_at: number[]; up?: number[]; fov_deg?: number; width?: number; height?: number };

/** Cells per side of the marching-cubes grid. */
const GRID = 40;
/** Side of the ray-traced picture when still, and while dragging. */
export const FULL = 512;
export const PREVIEW = 96;

export class Fig8MetaballsView extends Base3DView {
  id = 'fig8-metaballs';
  title = 'Figure 8: metaballs against a patch (ray traced and marching cubes)';
  note = 'Left: marching cubes of the field the core samples on a grid; right: the core ray tracing the exact field (512 × 512 when still, 96 × 96 while dragging). Red: the intersection curves on the exact field. Drag the ball centers (orange) or the patch control points; radii and threshold are sliders. Orbiting the left view moves the ray tracer\'s camera when you let go.';
  protected eye = [3.2, -4.2, 3.6];
  protected target = [0, 0, 0.3];
  protected width = 512;
  protected height = 512;
  private canvas!: HTMLCanvasElement;
  private cubes: MarchingCubes | null = null;
  private timer: number | undefined;
  private busy = false;
  private again = false;
  private rt = { side: 0, ms: 0, key: '' };
  private mcMs = 0;

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private balls(): Balls {
    return this.doc.shapes.blobs as unknown as Balls;
  }

  private cam(): Camera {
    return this.doc.camera as Camera;
  }

  protected build(stage: HTMLElement): void {
    const row = document.createElement('div');
    row.className = 'row';
    stage.append(row);
    const cam = this.cam();
    this.eye = cam.eye;
    this.target = cam.look_at;
    super.build(row);
    this.canvas = document.createElement('canvas');
    this.canvas.width = FULL;
    this.canvas.height = FULL;
    this.canvas.className = 'plane';
    this.canvas.id = 'raytraced';
    row.append(this.canvas);
    this.stage3.controls.addEventListener('end', () => {
      // The ray tracer looks from where the left view was left.
      const c = this.stage3.camera.position;
      const t = this.stage3.controls.target;
      const r = (x: number) => Math.round(x * 1e4) / 1e4;
      this.doc.camera = { ...this.cam(), eye: [r(c.x), r(c.y), r(c.z)], look_at: [r(t.x), r(t.y), r(t.z)] };
      this.preview();
      this.requestFull();
    });
  }

  protected handles(): Handle3[] {
    const balls: Handle3[] = this.balls().balls.map((b, i) => ({
      name: `blobs.balls[${i}].center`,
      get: () => this.balls().balls[i].center,
      set: (p) => {
        this.balls().balls[i].center = p;
      },
      size: () => 0.08,
      color: 0xe07000,
      opacity: 1,
    }));
    return [...balls, ...netHandles('patch', () => (this.doc.shapes.patch as unknown as { points: number[][][] }).points)];
  }

  protected buildControls(el: HTMLElement): void {
    this.metaballSliders(el, 'blobs', 2);
  }

  /** The marching-cubes mesh of the core's field samples. */
  private marchingCubes(): void {
    const t0 = performance.now();
    const bs = this.balls().balls;
    const lo = [0, 1, 2].map((k) => Math.min(...bs.map((b) => b.center[k] - b.radius)) - 0.05);
    const hi = [0, 1, 2].map((k) => Math.max(...bs.map((b) => b.center[k] + b.radius)) + 0.05);
    const f = core.sampleFieldGrid(this.doc, 'blobs', lo, hi, GRID);
    const size = GRID + 1;
    if (!this.cubes) {
      this.cubes = new MarchingCubes(size, new THREE.MeshStandardMaterial({ color: 0xe0a050, roughness: 0.6, transparent: true, opacity: 0.75 }), false, false, 120000);
      this.stage3.scene.add(this.cubes);
    }
    const mc = this.cubes;
    mc.isolation = this.balls().threshold ?? 0.5;
    mc.field.set(f);
    // Node i of the addon sits at -1 + 2 i / size in its own frame.
    const s = lo.map((l, k) => ((hi[k] - l) * size) / (2 * GRID));
    mc.position.set(lo[0] + s[0], lo[1] + s[1], lo[2] + s[2]);
    mc.scale.set(s[0], s[1], s[2]);
    mc.update();
    this.mcMs = performance.now() - t0;
  }

  /** Draws the core's side × side RGB picture over the whole canvas. */
  private paint(rgb: Uint8Array, side: number): void {
    const img = new ImageData(side, side);
    for (let i = 0; i < side * side; i++) {
      img.data[4 * i] = rgb[3 * i];
      img.data[4 * i + 1] = rgb[3 * i + 1];
      img.data[4 * i + 2] = rgb[3 * i + 2];
      img.data[4 * i + 3] = 255;
    }
    const small = document.createElement('canvas');
    small.width = side;
    small.height = side;
    small.getContext('2d')!.putImageData(img, 0, 0);
    const ctx = this.canvas.getContext('2d')!;
    ctx.imageSmoothingEnabled = side < FULL;
    ctx.drawImage(small, 0, 0, FULL, FULL);
  }

  /** The scene with the ray tracer's picture size. */
  private sized(side: number, overlays: boolean): Doc {
    return { ...this.doc, queries: overlays ? this.doc.queries : [], camera: { ...this.cam(), width: side, height: side } };
  }

  /** The quick picture, at once on the page's thread: PREVIEW², the shapes only (no answers drawn over it). */
  private preview(): void {
    const t0 = performance.now();
    const rgb = core.render(this.sized(PREVIEW, false));
    this.rt = { side: PREVIEW, ms: performance.now() - t0, key: JSON.stringify(this.doc) };
    this.paint(rgb, PREVIEW);
  }

  /** The full picture with the answers drawn over it, in the worker, once the scene holds still. */
  private requestFull(): void {
    window.clearTimeout(this.timer);
    this.timer = window.setTimeout(() => this.sendFull(), 150);
  }

  private sendFull(): void {
    if (this.busy) {
      this.again = true;
      return;
    }
    this.busy = true;
    const key = JSON.stringify(this.doc);
    core
      .renderAsync(this.sized(FULL, true))
      .then(({ rgb, ms }) => {
        if (key !== JSON.stringify(this.doc) || !this.canvas.isConnected) return;
        this.paint(rgb, FULL);
        this.rt = { side: FULL, ms, key };
        this.showNumbers();
      })
      .catch((e: Error) => {
        const errors = document.getElementById('errors');
        if (errors) errors.textContent = `ray tracing: ${e.message}`;
      })
      .finally(() => {
        this.busy = false;
        if (this.again) {
          this.again = false;
          this.sendFull();
        }
      });
  }

  protected draw(): void {
    const s = this.stage3;
    this.drawSurface('patch');
    this.marchingCubes();
    s.syncHandles();
    s.clearDynamic();
    this.drawCurves('cut');
    const g = this.result('gap');
    if (g?.closest) s.dynamic.add(dot(g.closest.a.point, 0.04, 0x111111));
    s.render();
    // Progressive: a quick picture now, the full one once the scene holds still.
    this.preview();
    this.requestFull();
  }

  protected rows(_out: Output): Row[] {
    const rows: Row[] = [
      ...this.intersectionRows('cut'),
      ['quick test', String(this.result('quick')?.maybe ?? '—')],
    ];
    const g = this.result('gap');
    rows.push(['distance', fmt(g?.distance, 10)]);
    if (g?.closest) rows.push(['closest on patch (u, v)', fmtPt(g.closest.a.param)]);
    rows.push(['ray traced (core, wasm)', this.rt.side ? `${this.rt.side} × ${this.rt.side} in ${this.rt.ms.toFixed(1)} ms${this.rt.side === FULL ? ' (in a worker, answers drawn by the core)' : ' (preview, shapes only)'}` : '—']);
    rows.push(['marching cubes', `${GRID + 1}³ field samples from the core + mesh: ${this.mcMs.toFixed(1)} ms`]);
    return rows;
  }

  state(): Record<string, unknown> {
    return { raytraced: { ...this.rt, current: this.rt.key === JSON.stringify(this.doc) } };
  }
}
