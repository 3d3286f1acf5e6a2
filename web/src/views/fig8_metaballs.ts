// Figure 8: metaballs against a rational bicubic patch. The intersection is
// computed by the core on the exact field (`intersect` of a surface and
// metaballs); the metaballs are shown twice: left as a marching-cubes mesh
// of the core's field on a grid (three.js's MarchingCubes addon, for the eye
// only), right ray traced by the core itself (`render_share` through wasm
// in a pool of Web Workers, one per core, each drawing bands of rows) at
// 512 × 512: the shapes on every change (the newest scene next whenever a
// picture is in flight), with the answers drawn over them once the scene
// holds still.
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
/** Side of the ray-traced picture. */
export const FULL = 512;

export class Fig8MetaballsView extends Base3DView {
  id = 'fig8-metaballs';
  title = 'Figure 8: metaballs against a patch (ray traced and marching cubes)';
  note = 'Left: marching cubes of the field the core samples on a grid; right: the core ray tracing the exact field at 512 × 512 in one Web Worker per core (the shapes while you drag, the answers drawn over them when the scene holds still). Red: the intersection curves on the exact field. Drag the ball centers (orange) or the patch control points; radii and threshold are sliders. Orbiting the left view moves the ray tracer\'s camera when you let go.';
  protected eye = [3.2, -4.2, 3.6];
  protected target = [0, 0, 0.3];
  protected width = 512;
  protected height = 512;
  private canvas!: HTMLCanvasElement;
  private cubes: MarchingCubes | null = null;
  private timer: number | undefined;
  private busy = false;
  /** The picture to send when the one in flight is back (answers drawn or not). */
  private pending: boolean | null = null;
  private rt = { side: 0, ms: 0, key: '', overlays: false, workers: 0, shapeFrames: 0, answerFrames: 0 };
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
      this.requestPictures();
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

  /** The metaballs the mesh was made for (it is remade only when they change). */
  private meshKey = '';

  /** The marching-cubes mesh of the core's field samples. */
  private marchingCubes(): void {
    const key = JSON.stringify(this.balls());
    if (key === this.meshKey && this.cubes) return;
    this.meshKey = key;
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

  /** Draws the core's FULL × FULL RGB picture on the canvas. */
  private paint(rgb: Uint8Array): void {
    const img = new ImageData(FULL, FULL);
    for (let i = 0; i < FULL * FULL; i++) {
      img.data[4 * i] = rgb[3 * i];
      img.data[4 * i + 1] = rgb[3 * i + 1];
      img.data[4 * i + 2] = rgb[3 * i + 2];
      img.data[4 * i + 3] = 255;
    }
    this.canvas.getContext('2d')!.putImageData(img, 0, 0);
  }

  /** The scene with the ray tracer's picture size, with its queries (answers drawn) or without. */
  private sized(overlays: boolean): Doc {
    return { ...this.doc, queries: overlays ? this.doc.queries : [], camera: { ...this.cam(), width: FULL, height: FULL } };
  }

  /** The shapes now (or as soon as the picture in flight is back), the answers over them once the scene holds still. */
  private requestPictures(): void {
    this.send(false);
    window.clearTimeout(this.timer);
    this.timer = window.setTimeout(() => this.send(true), 150);
  }

  private send(overlays: boolean): void {
    if (this.busy) {
      // The newest scene next; a picture with answers is not downgraded.
      this.pending = (this.pending ?? false) || overlays;
      return;
    }
    this.busy = true;
    const key = JSON.stringify(this.doc);
    core
      .renderAsync(this.sized(overlays))
      .then(({ rgb, ms, workers }) => {
        if (!this.canvas.isConnected) return;
        this.paint(rgb);
        const r = this.rt;
        this.rt = { side: FULL, ms, key, overlays, workers, shapeFrames: r.shapeFrames + (overlays ? 0 : 1), answerFrames: r.answerFrames + (overlays ? 1 : 0) };
        this.showNumbers();
      })
      .catch((e: Error) => {
        const errors = document.getElementById('errors');
        if (errors) errors.textContent = `ray tracing: ${e.message}`;
      })
      .finally(() => {
        this.busy = false;
        const next = this.pending;
        this.pending = null;
        if (next !== null) this.send(next);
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
    this.requestPictures();
  }

  protected rows(_out: Output): Row[] {
    const rows: Row[] = [
      ...this.intersectionRows('cut'),
      ['quick test', String(this.result('quick')?.maybe ?? '—')],
    ];
    const g = this.result('gap');
    rows.push(['distance', fmt(g?.distance, 10)]);
    if (g?.closest) rows.push(['closest on patch (u, v)', fmtPt(g.closest.a.param)]);
    const rt = this.rt;
    rows.push(['ray traced (core, wasm)', rt.side ? `${rt.side} × ${rt.side} in ${rt.ms.toFixed(1)} ms on ${rt.workers} worker${rt.workers === 1 ? '' : 's'} (${rt.overlays ? 'answers drawn by the core' : 'shapes only, while the scene changes'})` : '—']);
    rows.push(['marching cubes', `${GRID + 1}³ field samples from the core + mesh: ${this.mcMs.toFixed(1)} ms`]);
    return rows;
  }

  state(): Record<string, unknown> {
    return { raytraced: { ...this.rt, current: this.rt.key === JSON.stringify(this.doc) } };
  }
}
