// Figure 9: a ball launched against a bicubic bump and a floor, bouncing
// (the core's bounce simulation, `bezclip bounce`: exact parabolas, first
// contacts of the swept ball, reflection). The trajectory is drawn as the
// core's samples (dots), contacts are marked, and Play runs the flight in
// real time along those samples.
import * as THREE from 'three';
import { Bounces, core, Doc, Output } from '../core';
import { fmt, fmtPt, Row } from '../framework';
import { dot, Handle3, netHandles, v3 } from '../stage3d';
import { Base3DView } from './base3d';
import scene from '../scenes/fig9_bounce.json';

type Launch = { radius: number; from: number[]; speed: number; elevation: number; azimuth?: number; restitution?: number; obstacles: string[] };
type Plane = { origin: number[]; normal: number[] };

export class Fig9BounceView extends Base3DView {
  id = 'fig9-bounce';
  title = 'Figure 9: a falling ball against a surface';
  note = 'Set the launch angle, speed and height (sliders) or drag the launch point (orange) and the bump control points. Dots: the trajectory the core simulates; red: contacts. Play runs it.';
  protected eye = [5.5, -7.5, 5.0];
  protected target = [0, 0, 0.2];
  private bounces: Bounces | null = null;
  private bounceError = '';
  private ball: THREE.Mesh | null = null;
  private anim = { playing: false, t: 0, ball: null as number[] | null, frames: 0 };
  private raf = 0;

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private launch(): Launch {
    return this.doc.bounce as Launch;
  }

  protected handles(): Handle3[] {
    return [
      {
        name: 'bounce.from',
        get: () => this.launch().from,
        set: (p) => {
          this.launch().from = p;
        },
        size: () => this.launch().radius,
        color: 0xe07000,
        opacity: 1,
      },
      ...netHandles('bump', () => (this.doc.shapes.bump as unknown as { points: number[][][] }).points),
    ];
  }

  protected buildControls(el: HTMLElement): void {
    const l = this.launch();
    this.slider(el, 'launch angle (°)', -80, 85, 1, l.elevation, (v) => {
      this.launch().elevation = v;
    });
    this.slider(el, 'speed', 0, 6, 0.05, l.speed, (v) => {
      this.launch().speed = v;
    });
    this.slider(el, 'height', 0.2, 4, 0.01, l.from[2], (v) => {
      this.launch().from = [l.from[0], l.from[1], v];
    });
    this.slider(el, 'azimuth (°)', -180, 180, 1, l.azimuth ?? 0, (v) => {
      this.launch().azimuth = v;
    });
    this.slider(el, 'restitution', 0, 1, 0.01, l.restitution ?? 0.8, (v) => {
      this.launch().restitution = v;
    });
    const play = document.createElement('button');
    play.id = 'play';
    play.textContent = 'Play';
    play.addEventListener('click', () => this.play());
    el.append(play);
  }

  queryFrame(): { ms: number; out: Output } {
    const t0 = performance.now();
    const out = core.run(this.doc);
    try {
      this.bounces = core.bounce(this.doc);
      this.bounceError = '';
    } catch (e) {
      this.bounces = null;
      this.bounceError = String((e as Error).message ?? e);
    }
    return { ms: performance.now() - t0, out };
  }

  /** Ball position at time t: between the core's trajectory samples. */
  private at(t: number): number[] | null {
    const tr = this.bounces?.trajectory ?? [];
    if (!tr.length) return null;
    if (t >= tr[tr.length - 1][0]) return tr[tr.length - 1].slice(1);
    let k = 0;
    while (k + 1 < tr.length && tr[k + 1][0] <= t) k++;
    const [a, b] = [tr[k], tr[Math.min(k + 1, tr.length - 1)]];
    const s = b[0] > a[0] ? (t - a[0]) / (b[0] - a[0]) : 0;
    return [1, 2, 3].map((i) => a[i] + s * (b[i] - a[i]));
  }

  private play(): void {
    cancelAnimationFrame(this.raf);
    const tr = this.bounces?.trajectory ?? [];
    if (!tr.length) return;
    const end = tr[tr.length - 1][0];
    const start = performance.now();
    this.anim = { playing: true, t: 0, ball: this.at(0), frames: 0 };
    const step = () => {
      const t = Math.min(end, (performance.now() - start) / 1000);
      this.anim.t = t;
      this.anim.ball = this.at(t);
      this.anim.frames++;
      this.placeBall();
      this.stage3.render();
      if (t < end) this.raf = requestAnimationFrame(step);
      else this.anim.playing = false;
    };
    this.raf = requestAnimationFrame(step);
  }

  private placeBall(): void {
    const p = this.anim.ball ?? this.launch().from;
    if (!this.ball) {
      this.ball = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 12), new THREE.MeshStandardMaterial({ color: 0x2266cc }));
      this.stage3.scene.add(this.ball);
    }
    this.ball.position.copy(v3(p));
    this.ball.scale.setScalar(this.launch().radius);
  }

  protected draw(): void {
    const s = this.stage3;
    cancelAnimationFrame(this.raf);
    this.anim = { playing: false, t: 0, ball: null, frames: 0 };
    this.drawSurface('bump');
    const floor = this.doc.shapes.floor as unknown as Plane;
    s.cache('floor', JSON.stringify(floor), () => {
      const m = new THREE.Mesh(new THREE.PlaneGeometry(16, 16), new THREE.MeshStandardMaterial({ color: 0xc8c8b8, side: THREE.DoubleSide, transparent: true, opacity: 0.6 }));
      m.position.copy(v3(floor.origin));
      m.lookAt(v3(floor.origin).add(v3(floor.normal)));
      return m;
    });
    s.syncHandles();
    s.clearDynamic();
    const tr = this.bounces?.trajectory ?? [];
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(tr.flatMap((r) => r.slice(1))), 3));
    s.dynamic.add(new THREE.Points(g, new THREE.PointsMaterial({ color: 0x1d4e89, size: 5, sizeAttenuation: false })));
    for (const c of this.bounces?.contacts ?? []) {
      s.dynamic.add(dot(c.at, 0.05, 0xcc2222));
      s.dynamic.add(dot(c.center, this.launch().radius, 0xcc2222, 0.3));
    }
    this.placeBall();
    s.render();
  }

  protected rows(_out: Output): Row[] {
    if (!this.bounces) return [['bounce', this.bounceError || '—']];
    const b = this.bounces;
    const rows: Row[] = [
      ['contacts', String(b.contacts.length)],
      ['stop', b.stop],
      ['flight time', fmt(b.trajectory[b.trajectory.length - 1]?.[0], 8)],
    ];
    b.contacts.slice(0, 6).forEach((c, i) => rows.push([`contact ${i + 1}`, `t = ${fmt(c.time, 8)} on ${c.obstacle} at ${fmtPt(c.at)}${c.param ? ` (u, v) ${fmtPt(c.param)}` : ''}`]));
    rows.push(['simulation + queries', `${this.frameMs.toFixed(2)} ms`]);
    return rows;
  }

  state(): Record<string, unknown> {
    return { bounces: this.bounces, ...this.anim };
  }
}
