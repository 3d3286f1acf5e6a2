// The shell: navigation between views (#id in the address), save / load,
// and a handle for the browser tests (window.playground).
import './style.css';
import { core, Doc, loadCore } from './core';
import type { View } from './framework';
import { PLANNED, VIEWS } from './views';

const views = new Map<string, View>();
for (const make of VIEWS) {
  const v = make();
  views.set(v.id, v);
}
let current: View | null = null;

function show(id: string): void {
  const v = views.get(id) ?? views.values().next().value!;
  current?.unmount();
  const stage = document.getElementById('stage')!;
  const controls = document.getElementById('controls')!;
  stage.replaceChildren();
  document.getElementById('view-title')!.textContent = v.title;
  document.getElementById('view-note')!.textContent = v.note;
  document.querySelectorAll('#nav a').forEach((a) => a.classList.toggle('active', (a as HTMLElement).dataset.view === v.id));
  current = v;
  v.mount(stage, controls);
}

function nav(): void {
  const el = document.getElementById('nav')!;
  for (const v of views.values()) {
    const a = document.createElement('a');
    a.href = `#${v.id}`;
    a.dataset.view = v.id;
    a.textContent = v.title.replace(/^Figure (\d+): /, 'Fig. $1: ');
    el.append(a);
  }
  for (const p of PLANNED) {
    const s = document.createElement('span');
    s.className = 'planned';
    s.title = `needs ${p.needs} in the core`;
    s.textContent = p.title;
    el.append(s);
  }
}

function save(): void {
  if (!current) return;
  const text = JSON.stringify(current.scene(), null, 2) + '\n';
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = `${current.id}.json`;
  document.body.append(a);
  a.click();
  a.remove();
}

async function load(file: File): Promise<void> {
  const errors = document.getElementById('errors')!;
  try {
    const doc = JSON.parse(await file.text()) as Doc;
    current?.load(doc);
  } catch (e) {
    errors.textContent = String((e as Error).message ?? e);
  }
}

async function start(): Promise<void> {
  await loadCore();
  nav();
  document.getElementById('save')!.addEventListener('click', save);
  const input = document.getElementById('load') as HTMLInputElement;
  input.addEventListener('change', () => {
    if (input.files?.[0]) void load(input.files[0]).then(() => (input.value = ''));
  });
  window.addEventListener('hashchange', () => show(location.hash.slice(1)));
  show(location.hash.slice(1));
  document.body.dataset.ready = 'true';
}

declare global {
  interface Window {
    playground: { view: () => View | null; views: string[]; core: typeof core };
  }
}
window.playground = { view: () => current, views: [...views.keys()], core };

void start();
