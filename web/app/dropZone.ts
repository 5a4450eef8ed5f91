// Document-level drag and drop (three.js editor) with a visible overlay, plus a file input button.
import { el } from './dom';

export function installDropZone(onFiles: (files: File[]) => void): { overlay: HTMLElement; pickButton: HTMLButtonElement } {
  const overlay = el('div', 'drop-overlay');
  overlay.append(el('div', 'drop-overlay-text', 'Drop a hair-tube mesh (.obj, .ply, .glb, .gltf, .stl)'));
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
    if (files.length) onFiles(files);
  });

  const input = el('input');
  input.type = 'file';
  input.accept = '.obj,.ply,.glb,.gltf,.stl';
  input.hidden = true;
  input.addEventListener('change', () => {
    const files = [...(input.files ?? [])];
    input.value = '';
    if (files.length) onFiles(files);
  });
  document.body.append(input);
  const pickButton = el('button', 'open-button', 'Open mesh…');
  pickButton.type = 'button';
  pickButton.title = 'Open a mesh file (or drop one anywhere on the page)';
  pickButton.addEventListener('click', () => input.click());
  return { overlay, pickButton };
}
