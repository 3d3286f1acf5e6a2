// Spheres and a point against a rational bicubic patch (3D, three.js):
// the intersection curves of the patch with a ball (traced on the exact
// surface), the closest points and the signed distances.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { core, Doc, Output } from '../core';
import { BaseView, fmt, fmtPt, Row } from '../framework';

type Ball = { center: number[]; radius: number };

/** A thing dragged in 3D: its position in the document, its look. */
interface Handle3 {
  name: string;
  get(): number[];
  set(p: number[]): void;
  size(): number;
  color: number;
  opacity: number;
}

export class SpheresPatchView extends BaseView {
  id = 'spheres-patch';
  title = 'Figures 6 and 7: spheres against a rational bicubic patch and a space curve';
  note = 'Drag a ball, the point (orange) or a control point of the space curve (dark) in the view plane; drag elsewhere to orbit. Red: the intersection curves of the patch with both balls and the crossings of the curve with the big ball; purple: where the curve pierces the patch; black lines: closest points.';
  private renderer!: THREE.WebGLRenderer;
  private scene3 = new THREE.Scene();
  private camera = new THREE.PerspectiveCamera(40, 760 / 560, 0.1, 100);
  private controls!: OrbitControls;
  private surfaceMesh: THREE.Mesh | null = null;
  private dynamic = new THREE.Group();
  private handlesMeshes: Record<string, THREE.Mesh> = {};
  private surfaceKey = '';
  private dragging: string | null = null;
  private dragPlane = new THREE.Plane();
  private width = 760;
  private height = 560;

  protected initialScene(): Doc {
    const h = [
      [0, 0.3, 0.2, 0],
      [0.4, 1.4, -0.6, 0.3],
      [0.1, -0.8, 1.2, 0.2],
      [0, 0.2, 0.4, 0.1],
    ];
    const points = h.map((row, i) => row.map((z, j) => [-1.5 + i, -1.5 + j, z]));
    const weights = [
      [1, 1, 1, 1],
      [1, 2, 0.7, 1],
      [1, 0.6, 1.5, 1],
      [1, 1, 1, 1],
    ];
    // The intersection curves come back refined to the tolerance (about 1e5
    // points at 1e-9 on this patch, 0.3 s); 1e-4 of a size-3 scene keeps a
    // drag fluid and is still far below a pixel.
    return {
      version: 1,
      tolerance: 1e-4,
      shapes: {
        patch: { type: 'bezier_surface', points, weights },
        ball: { type: 'sphere', center: [0.2, 0.1, 0.4], radius: 0.8 },
        probe: { type: 'sphere', center: [-0.9, 0.8, 1.5], radius: 0.3 },
        q: { type: 'point', at: [0.8, -0.7, 1.2] },
        wire: { type: 'bezier_curve', points: [[-1.4, -1.0, 1.3], [-0.5, 0.3, 1.9], [0.5, -0.4, -1.5], [1.4, 0.9, 1.2]], weights: [1, 1.3, 0.8, 1] },
      },
      queries: [
        { id: 'ball-curves', op: 'intersect', a: 'patch', b: 'ball' },
        { id: 'ball-depth', op: 'distance', a: 'patch', b: 'ball' },
        { id: 'probe-gap', op: 'distance', a: 'patch', b: 'probe' },
        { id: 'point-gap', op: 'distance', a: 'patch', b: 'q' },
        { id: 'wire-crossings', op: 'intersect', a: 'wire', b: 'ball' },
        { id: 'wire-probe', op: 'distance', a: 'wire', b: 'probe' },
        { id: 'probe-curves', op: 'intersect', a: 'patch', b: 'probe' },
        { id: 'wire-pierces', op: 'intersect', a: 'wire', b: 'patch' },
      ],
    };
  }

  protected build(stage: HTMLElement): void {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(this.width, this.height);
    this.renderer.setClearColor(0xfbfbf8);
    this.renderer.domElement.className = 'plane';
    stage.append(this.renderer.domElement);
    this.camera.position.set(3.2, -4.2, 3.6);
    this.camera.up.set(0, 0, 1);
    this.camera.lookAt(0, 0, 0.3);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.3);
    this.controls.addEventListener('change', () => this.render());
    this.scene3.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 5);
    this.scene3.add(sun);
    this.scene3.add(this.dynamic);
    this.syncHandles();
    const el = this.renderer.domElement;
    const ray = new THREE.Raycaster();
    const ndc = (e: PointerEvent) => {
      const r = el.getBoundingClientRect();
      return new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    };
    el.addEventListener(
      'pointerdown',
      (e) => {
        ray.setFromCamera(ndc(e), this.camera);
        const hit = ray.intersectObjects(Object.values(this.handlesMeshes))[0];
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
      const v = [p.x, p.y, p.z].map((c) => Math.round(c * 1e4) / 1e4);
      this.handles().find((h) => h.name === this.dragging)?.set(v);
      this.update();
    });
    const up = () => {
      this.dragging = null;
      this.controls.enabled = true;
    };
    el.addEventListener('pointerup', up);
  }

  protected buildControls(el: HTMLElement): void {
    for (const name of ['ball', 'probe']) {
      this.slider(el, `${name} radius`, 0.05, 2, 0.01, (this.doc.shapes[name] as unknown as Ball).radius, (v) => {
        (this.doc.shapes[name] as unknown as Ball).radius = v;
      });
    }
  }

  private surfaceGeometry(): THREE.BufferGeometry {
    const n = 32;
    const xyz = core.sampleSurface(this.doc, 'patch', n);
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
    return g;
  }

  private line(points: number[][], color: number): THREE.Line {
    const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
    return new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
  }

  protected draw(): void {
    const key = JSON.stringify(this.doc.shapes.patch);
    if (key !== this.surfaceKey) {
      this.surfaceKey = key;
      if (this.surfaceMesh) this.scene3.remove(this.surfaceMesh);
      this.surfaceMesh = new THREE.Mesh(this.surfaceGeometry(), new THREE.MeshStandardMaterial({ color: 0x8fb3d9, side: THREE.DoubleSide, roughness: 0.7 }));
      this.scene3.add(this.surfaceMesh);
    }
    this.syncHandles();
    const wire = core.sampleCurve(this.doc, 'wire', 200);
    const wirePts: number[][] = [];
    for (let i = 0; i < wire.length; i += 3) wirePts.push([wire[i], wire[i + 1], wire[i + 2]]);
    this.dynamic.traverse((o) => {
      const m = o as THREE.Mesh;
      m.geometry?.dispose();
      (m.material as THREE.Material | undefined)?.dispose?.();
    });
    this.dynamic.clear();
    this.dynamic.add(this.line(wirePts, 0x1d4e89));
    this.dynamic.add(this.line((this.doc.shapes.wire as unknown as { points: number[][] }).points, 0x99aaaa));
    for (const pt of this.result('wire-crossings')?.points ?? []) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.05, 12, 8), new THREE.MeshBasicMaterial({ color: 0xcc2222 }));
      dot.position.set(pt.point[0], pt.point[1], pt.point[2]);
      this.dynamic.add(dot);
    }
    for (const pt of this.result('wire-pierces')?.points ?? []) {
      // Drawn over everything, after the transparent balls (a marker).
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.05, 12, 8), new THREE.MeshBasicMaterial({ color: 0x7a1fa2, depthTest: false, transparent: true }));
      dot.renderOrder = 10;
      dot.position.set(pt.point[0], pt.point[1], pt.point[2]);
      this.dynamic.add(dot);
    }
    for (const c of [...(this.result('ball-curves')?.curves ?? []), ...(this.result('probe-curves')?.curves ?? [])]) {
      // A thin tube through the exact curve points (WebGL draws lines 1 px wide).
      if (c.xyz.length < 2) continue;
      const path = new THREE.CatmullRomCurve3(c.xyz.map((p) => new THREE.Vector3(p[0], p[1], p[2])), c.closed);
      const tube = new THREE.TubeGeometry(path, Math.min(2000, 4 * c.xyz.length), 0.018, 6, c.closed);
      this.dynamic.add(new THREE.Mesh(tube, new THREE.MeshBasicMaterial({ color: 0xcc2222 })));
    }
    for (const id of ['ball-depth', 'probe-gap', 'point-gap', 'wire-probe']) {
      const r = this.result(id);
      if (r?.closest) {
        this.dynamic.add(this.line([r.closest.a.point, r.closest.b.point], 0x111111));
        const dot = new THREE.Mesh(new THREE.SphereGeometry(0.03, 12, 8), new THREE.MeshBasicMaterial({ color: 0x111111 }));
        dot.position.set(r.closest.a.point[0], r.closest.a.point[1], r.closest.a.point[2]);
        this.dynamic.add(dot);
      }
    }
    this.render();
  }

  private render(): void {
    this.renderer?.render(this.scene3, this.camera);
  }

  /** Everything draggable: the balls, the point, the space curve's control points. */
  private handles(): Handle3[] {
    const ball = (name: string, color: number): Handle3 => ({
      name: `${name}.center`,
      get: () => (this.doc.shapes[name] as unknown as Ball).center,
      set: (p) => {
        (this.doc.shapes[name] as unknown as Ball).center = p;
      },
      size: () => (this.doc.shapes[name] as unknown as Ball).radius,
      color,
      opacity: 0.45,
    });
    const wire = () => (this.doc.shapes.wire as unknown as { points: number[][] }).points;
    return [
      ball('ball', 0x3a9a6a),
      ball('probe', 0x5577cc),
      {
        name: 'q.at',
        get: () => (this.doc.shapes.q as unknown as { at: number[] }).at,
        set: (p) => {
          (this.doc.shapes.q as unknown as { at: number[] }).at = p;
        },
        size: () => 0.06,
        color: 0xe07000,
        opacity: 1,
      },
      ...wire().map((_, i) => ({
        name: `wire.points[${i}]`,
        get: () => wire()[i],
        set: (p: number[]) => {
          wire()[i] = p;
        },
        size: () => 0.06,
        color: 0x334455,
        opacity: 1,
      })),
    ];
  }

  /** One mesh per handle, at its place (made on first use). */
  private syncHandles(): void {
    for (const h of this.handles()) {
      let m = this.handlesMeshes[h.name];
      if (!m) {
        m = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 16), new THREE.MeshStandardMaterial({ color: h.color, transparent: h.opacity < 1, opacity: h.opacity }));
        m.userData.name = h.name;
        this.handlesMeshes[h.name] = m;
        this.scene3.add(m);
      }
      const c = h.get();
      m.position.set(c[0], c[1], c[2]);
      m.scale.setScalar(h.size());
    }
  }

  /** Page coordinates of a model point (for the tests' pixel checks). */
  toPage(c: number[]): { x: number; y: number } {
    const r = this.renderer.domElement.getBoundingClientRect();
    const p = new THREE.Vector3(c[0], c[1], c[2]).project(this.camera);
    return { x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height };
  }

  handleScreen() {
    const r = this.renderer.domElement.getBoundingClientRect();
    return this.handles().map((h) => {
      const c = h.get();
      const p = new THREE.Vector3(c[0], c[1], c[2]).project(this.camera);
      return { name: h.name, x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height };
    });
  }

  protected rows(_out: Output): Row[] {
    const c = this.result('ball-curves');
    const rows: Row[] = [['ball: intersection curves', String(c?.curves?.length ?? 0) + (c?.curves?.length ? ` (${c.curves.map((k) => `${k.xyz.length} pts${k.closed ? ', closed' : ''}`).join('; ')})` : '')]];
    const d = this.result('ball-depth');
    rows.push(['ball: signed distance', fmt(d?.signed_distance, 10)]);
    const p = this.result('probe-gap');
    rows.push(['probe: distance', fmt(p?.distance, 10)]);
    rows.push(['probe: signed distance', fmt(p?.signed_distance, 10)]);
    if (p?.closest) rows.push(['probe: closest (u, v)', `${fmtPt(p.closest.a.param)} ${fmtPt(p.closest.a.point)}`]);
    const q = this.result('point-gap');
    rows.push(['point: distance', fmt(q?.distance, 10)]);
    if (q?.closest) rows.push(['point: closest (u, v)', `${fmtPt(q.closest.a.param)} ${fmtPt(q.closest.a.point)}`]);
    const w = this.result('wire-crossings');
    rows.push(['curve × ball: crossings', (w?.points ?? []).map((p) => fmt(p.param?.[0], 8)).join(', ') || 'none']);
    rows.push(['curve × ball: inside', (w?.inside ?? []).map((iv) => `[${fmt(iv[0], 6)}, ${fmt(iv[1], 6)}]`).join(' ') || 'none']);
    const pc = this.result('probe-curves');
    rows.push(['probe: intersection curves', String(pc?.curves?.length ?? 0) + (pc?.curves?.length ? ` (${pc.curves.map((k) => `${k.xyz.length} pts${k.closed ? ', closed' : ''}`).join('; ')})` : '')]);
    const wi = this.result('wire-pierces');
    rows.push(['curve × patch: pierces at t', (wi?.points ?? []).map((p) => `${fmt(p.param?.[0], 8)} (u, v) ${fmtPt(p.param_b)}`).join('; ') || 'none']);
    const wp = this.result('wire-probe');
    rows.push(['curve × probe: distance', fmt(wp?.distance, 10)]);
    if (wp?.closest && (wp.distance ?? 0) > 0) rows.push(['curve × probe: closest t', fmt(wp.closest.a.param?.[0], 8)]);
    return rows;
  }
}
