// What the 3D views share (three.js): a canvas with orbit controls, draggable
// handle spheres moved in the view plane, and drawing helpers for what the
// core returns (surface samples, polylines, intersection curves, dots).
// Nothing geometric is computed here beyond placing what the core gave.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { Doc } from './core';

/** A thing dragged in 3D: its position in the document, its look. */
export interface Handle3 {
  name: string;
  get(): number[];
  set(p: number[]): void;
  /** Radius of the handle sphere (model units). */
  size(): number;
  color: number;
  opacity: number;
}

export const v3 = (p: ArrayLike<number>): THREE.Vector3 => new THREE.Vector3(p[0], p[1], p[2]);

/** Rounds a dragged coordinate so saved scenes read well. */
export const round4 = (p: number[]): number[] => p.map((c) => Math.round(c * 1e4) / 1e4);

export class Stage3D {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  /** Redrawn on every update. */
  readonly dynamic = new THREE.Group();
  private cached = new Map<string, { key: string; obj: THREE.Object3D }>();
  private handleMeshes = new Map<string, THREE.Mesh>();
  dragging: string | null = null;
  private dragPlane = new THREE.Plane();

  constructor(
    host: HTMLElement,
    readonly width: number,
    readonly height: number,
    private handles: () => Handle3[],
    private onDrag: () => void,
    view: { eye: number[]; target: number[] },
    private onDragEnd: () => void = () => {},
  ) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(width, height);
    this.renderer.setClearColor(0xfbfbf8);
    this.renderer.domElement.className = 'plane';
    host.append(this.renderer.domElement);
    this.camera = new THREE.PerspectiveCamera(40, width / height, 0.05, 200);
    this.camera.up.set(0, 0, 1);
    this.camera.position.copy(v3(view.eye));
    this.camera.lookAt(v3(view.target));
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(v3(view.target));
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    this.scene.add(this.dynamic);
    const el = this.renderer.domElement;
    const ray = new THREE.Raycaster();
    const ndc = (e: PointerEvent) => {
      const r = el.getBoundingClientRect();
      return new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    };
    el.addEventListener(
      'pointerdown',
      (e) => {
        this.syncHandles();
        ray.setFromCamera(ndc(e), this.camera);
        const hit = ray.intersectObjects([...this.handleMeshes.values()])[0];
        if (!hit) return;
        this.dragging = hit.object.userData.name as string;
        this.controls.enabled = false;
        const n = new THREE.Vector3();
        this.camera.getWorldDirection(n);
        this.dragPlane.setFromNormalAndCoplanarPoint(n, hit.object.position);
        el.setPointerCapture?.(e.pointerId);
        e.stopImmediatePropagation();
      },
      { capture: true },
    );
    el.addEventListener('pointermove', (e) => {
      if (!this.dragging) return;
      ray.setFromCamera(ndc(e), this.camera);
      const p = new THREE.Vector3();
      if (!ray.ray.intersectPlane(this.dragPlane, p)) return;
      this.handles().find((h) => h.name === this.dragging)?.set(round4([p.x, p.y, p.z]));
      this.onDrag();
    });
    el.addEventListener('pointerup', () => {
      const was = this.dragging;
      this.dragging = null;
      this.controls.enabled = true;
      if (was) this.onDragEnd();
    });
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }

  /** One mesh per handle, at its place (made on first use, dropped when gone). */
  syncHandles(): void {
    const live = new Set<string>();
    for (const h of this.handles()) {
      live.add(h.name);
      let m = this.handleMeshes.get(h.name);
      if (!m) {
        m = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 12), new THREE.MeshStandardMaterial({ color: h.color, transparent: h.opacity < 1, opacity: h.opacity, depthWrite: h.opacity >= 1 }));
        m.userData.name = h.name;
        this.handleMeshes.set(h.name, m);
        this.scene.add(m);
      }
      m.position.copy(v3(h.get()));
      m.scale.setScalar(h.size());
    }
    for (const [name, m] of this.handleMeshes) {
      if (live.has(name)) continue;
      this.scene.remove(m);
      m.geometry.dispose();
      this.handleMeshes.delete(name);
    }
  }

  /** Keeps `build()`'s object while `key` is unchanged (surfaces that were not edited). */
  cache(slot: string, key: string, build: () => THREE.Object3D): void {
    const c = this.cached.get(slot);
    if (c && c.key === key) return;
    if (c) {
      this.scene.remove(c.obj);
      dispose(c.obj);
    }
    const obj = build();
    this.scene.add(obj);
    this.cached.set(slot, { key, obj });
  }

  /** Empties the per-update group. */
  clearDynamic(): void {
    dispose(this.dynamic);
    this.dynamic.clear();
  }

  /** Page coordinates of each handle. */
  handleScreen(): { name: string; x: number; y: number }[] {
    return this.handles().map((h) => ({ name: h.name, ...this.toPage(h.get()) }));
  }

  /** Page coordinates of a model point. */
  toPage(p: number[]): { x: number; y: number } {
    const r = this.renderer.domElement.getBoundingClientRect();
    const q = v3(p).project(this.camera);
    return { x: r.left + ((q.x + 1) / 2) * r.width, y: r.top + ((1 - q.y) / 2) * r.height };
  }
}

function dispose(o: THREE.Object3D): void {
  o.traverse((c) => {
    const m = c as THREE.Mesh;
    m.geometry?.dispose();
    const mat = m.material as THREE.Material | THREE.Material[] | undefined;
    if (Array.isArray(mat)) mat.forEach((x) => x.dispose());
    else mat?.dispose?.();
  });
}

/**
 * A shaded surface from the core's samples (`sample_surface`: per patch an
 * (n + 1)² grid, u outer).
 */
export function surfaceMesh(xyz: Float64Array, n: number, color: number, opacity = 1): THREE.Mesh {
  const per = (n + 1) * (n + 1);
  const patches = xyz.length / (3 * per);
  const index: number[] = [];
  for (let p = 0; p < patches; p++) {
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < n; j++) {
        const a = p * per + i * (n + 1) + j;
        index.push(a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2);
      }
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(xyz), 3));
  g.setIndex(index);
  g.computeVertexNormals();
  return new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color, side: THREE.DoubleSide, roughness: 0.7, transparent: opacity < 1, opacity }));
}

/** A triangle mesh as given in a FORMAT.md `triangle_mesh`. */
export function triangleMesh(vertices: number[][], triangles: number[][], color: number, opacity = 1): THREE.Mesh {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(vertices.flat()), 3));
  g.setIndex(triangles.flat());
  g.computeVertexNormals();
  return new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color, side: THREE.DoubleSide, flatShading: true, transparent: opacity < 1, opacity }));
}

/** Flat xyz (the core's samples) as points. */
export function points(xyz: ArrayLike<number>): number[][] {
  const out: number[][] = [];
  for (let i = 0; i + 2 < xyz.length; i += 3) out.push([xyz[i], xyz[i + 1], xyz[i + 2]]);
  return out;
}

export function line(pts: number[][], color: number): THREE.Line {
  const g = new THREE.BufferGeometry().setFromPoints(pts.map(v3));
  return new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
}

/** A thin tube through exact curve points (WebGL draws lines 1 px wide). */
export function tube(pts: number[][], closed: boolean, color: number, radius = 0.018): THREE.Object3D {
  if (pts.length < 2) return new THREE.Group();
  const path = new THREE.CatmullRomCurve3(pts.map(v3), closed);
  const g = new THREE.TubeGeometry(path, Math.min(2000, 4 * pts.length), radius, 6, closed);
  return new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color }));
}

export function dot(p: number[], radius: number, color: number, opacity = 1): THREE.Mesh {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 8), new THREE.MeshBasicMaterial({ color, transparent: opacity < 1, opacity, depthWrite: opacity >= 1 }));
  m.position.copy(v3(p));
  return m;
}

/** A handle for a field of a shape holding a point (`center`, `at`). */
function fieldHandle(doc: () => Doc, name: string, field: string, size: () => number, color: number, opacity: number): Handle3 {
  const shape = () => doc().shapes[name] as unknown as Record<string, number[]>;
  return {
    name: `${name}.${field}`,
    get: () => shape()[field],
    set: (p) => {
      shape()[field] = p;
    },
    size,
    color,
    opacity,
  };
}

/** The center handle of sphere `name`, drawn as the ball itself (see-through). */
export function ballHandle(doc: () => Doc, name: string, color: number, opacity: number): Handle3 {
  return fieldHandle(doc, name, 'center', () => (doc().shapes[name] as unknown as { radius: number }).radius, color, opacity);
}

/** The handle of point `name` (its `at`). */
export function pointHandle3(doc: () => Doc, name: string, size: number, color = 0xe07000): Handle3 {
  return fieldHandle(doc, name, 'at', () => size, color, 1);
}

/** Handles for the control points of a surface's `points` net. */
export function netHandles(name: string, net: () => number[][][], color = 0x334455, size = 0.05): Handle3[] {
  const out: Handle3[] = [];
  net().forEach((row, i) =>
    row.forEach((_, j) =>
      out.push({
        name: `${name}.points[${i}][${j}]`,
        get: () => net()[i][j],
        set: (p) => {
          net()[i][j] = p;
        },
        size: () => size,
        color,
        opacity: 1,
      }),
    ),
  );
  return out;
}

/** Handles for the control points of a curve's `points`. */
export function polygonHandles(name: string, pts: () => number[][], color = 0x1d4e89, size = 0.06): Handle3[] {
  return pts().map((_, i) => ({
    name: `${name}.points[${i}]`,
    get: () => pts()[i],
    set: (p) => {
      pts()[i] = p;
    },
    size: () => size,
    color,
    opacity: 1,
  }));
}
