// Document-level drag and drop (three.js editor) with a visible overlay, plus a file input button. A drop may
// carry a mesh and a texture image for it (or a texture alone, for the mesh already open): partitionDrop sorts them.
import { el } from './dom';
import { Signal } from '../state/signals';
import { isTextureName, TEXTURE_EXTENSIONS } from '../../viewer/textureColors';

/** A drop's files: the mesh to open (the first non-image), the texture (the first image), and the rest. */
export function partitionDrop<T extends { name: string }>(files: readonly T[]): { mesh: T | null; texture: T | null; ignored: T[] } {
  let mesh: T | null = null, texture: T | null = null;
  const ignored: T[] = [];
  for (const file of files) {
    if (isTextureName(file.name)) { if (texture) ignored.push(file); else texture = file; }
    else if (mesh) ignored.push(file);
    else mesh = file;
  }
  return { mesh, texture, ignored };
}

/** The page-wide drop target and the "Open mesh…" button; `files` fires with each drop or pick. */
export function installDropZone(): { overlay: HTMLElement; pickButton: HTMLButtonElement; files: Signal<File[]> } {
  const onFiles = new Signal<File[]>();
  const overlay = el('div', 'drop-overlay');
  overlay.append(el('div', 'drop-overlay-text', 'Drop a hair-tube mesh (.obj, .ply, .glb, .gltf, .stl) and/or its texture (.png, .jpg, .webp)'));
  overlay.hidden = true;
  document.body.append(overlay);

  let depth = 0;
  const hasFiles = (e: DragEvent): boolean => !!e.dataTransfer && [...e.dataTransfer.types].includes('Files');
  document.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    depth++;
    overlay.hidden = false;
  });
  document.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  });
  document.addEventListener('dragleave', (e) => {
    if (!hasFiles(e)) return;
    depth = Math.max(0, depth - 1);
    if (depth === 0) overlay.hidden = true;
  });
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    overlay.hidden = true;
    const files = [...(e.dataTransfer?.files ?? [])];
    if (files.length) onFiles.dispatch(files);
  });

  const input = el('input');
  input.type = 'file';
  input.accept = ['.obj', '.ply', '.glb', '.gltf', '.stl', ...TEXTURE_EXTENSIONS.map((e) => `.${e}`)].join(',');
  input.multiple = true;
  input.hidden = true;
  input.addEventListener('change', () => {
    const files = [...(input.files ?? [])];
    input.value = '';
    if (files.length) onFiles.dispatch(files);
  });
  document.body.append(input);
  const pickButton = el('button', 'open-button', 'Open mesh…');
  pickButton.type = 'button';
  pickButton.title = 'Open a mesh file, and optionally its texture image (or drop them anywhere on the page)';
  pickButton.addEventListener('click', () => input.click());
  return { overlay, pickButton, files: onFiles };
}
