// Strand colours from a texture image dropped next to the mesh: each strand takes the texel under its root UV
// (buffers.rootUV, docs/method.md §8). The sampling is pure (unit-tested on synthetic images); decoding a dropped file
// into pixels is the small DOM part at the bottom.

/** RGBA pixels, row 0 at the top of the image (ImageData's layout). */
export interface TextureImage {
  width: number;
  height: number;
  data: Uint8ClampedArray;
}

export type TextureWrap = 'repeat' | 'clamp';

/** Image files a drop may carry besides the mesh. */
export const TEXTURE_EXTENSIONS = ['png', 'jpg', 'jpeg', 'webp'] as const;

/** Larger images are scaled down on decode: one texel per strand root never needs more, and 4096² RGBA is 64 MB. */
export const MAX_TEXTURE_SIZE = 4096;

function wrapIndex(i: number, n: number, wrap: TextureWrap): number {
  if (wrap === 'clamp') return i < 0 ? 0 : i >= n ? n - 1 : i;
  const k = i % n;
  return k < 0 ? k + n : k;
}

/**
 * Per strand the bilinear sample of `image` at its root UV: S × 3 floats in [0, 1], the image's own (sRGB)
 * values, alpha ignored. Texel centres sit at ((i + ½)/W, (j + ½)/H).
 *
 * `flipV`: UVs with v up (OBJ, PLY: v = 0 is the bottom row of the image) are flipped, since row 0 of the pixel
 * data is the top; glTF UVs already have v down (pass false). `wrap` 'repeat' tiles the image (UVs outside
 * [0, 1], the usual texture address mode), 'clamp' extends its edge texels. Non-finite UVs give black.
 */
export function sampleTextureColors(image: TextureImage, rootUV: Float32Array, wrap: TextureWrap = 'repeat', flipV = true): Float32Array {
  const { width: w, height: h, data } = image;
  const strands = Math.floor(rootUV.length / 2);
  const out = new Float32Array(strands * 3);
  if (w <= 0 || h <= 0 || data.length < w * h * 4) return out;
  for (let s = 0; s < strands; s++) {
    const u = rootUV[2 * s];
    const v = flipV ? 1 - rootUV[2 * s + 1] : rootUV[2 * s + 1];
    if (!Number.isFinite(u) || !Number.isFinite(v)) continue;
    const x = u * w - 0.5;
    const y = v * h - 0.5;
    const x0f = Math.floor(x), y0f = Math.floor(y);
    const fx = x - x0f, fy = y - y0f;
    const x0 = wrapIndex(x0f, w, wrap), x1 = wrapIndex(x0f + 1, w, wrap);
    const y0 = wrapIndex(y0f, h, wrap), y1 = wrapIndex(y0f + 1, h, wrap);
    const i00 = (y0 * w + x0) * 4, i10 = (y0 * w + x1) * 4;
    const i01 = (y1 * w + x0) * 4, i11 = (y1 * w + x1) * 4;
    const w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    for (let c = 0; c < 3; c++) {
      out[3 * s + c] = (data[i00 + c] * w00 + data[i10 + c] * w10 + data[i01 + c] * w01 + data[i11 + c] * w11) / 255;
    }
  }
  return out;
}

export function isTextureName(name: string): boolean {
  const base = name.split(/[\\/]/).pop() ?? name;
  const dot = base.lastIndexOf('.');
  const ext = dot > 0 ? base.slice(dot + 1).toLowerCase() : '';
  return (TEXTURE_EXTENSIONS as readonly string[]).includes(ext);
}

/** The size to decode at: the image's own, or scaled to fit MAX_TEXTURE_SIZE keeping its aspect. */
export function decodeSize(width: number, height: number, max = MAX_TEXTURE_SIZE): { width: number; height: number } {
  const scale = Math.min(1, max / Math.max(width, height, 1));
  return { width: Math.max(1, Math.round(width * scale)), height: Math.max(1, Math.round(height * scale)) };
}

// --- DOM: a dropped image → pixels ---------------------------------------------------------------------------------

/**
 * Decode a PNG/JPEG/WebP into RGBA pixels (createImageBitmap, then an OffscreenCanvas or a canvas element for
 * getImageData). Rejects with an Error whose message can be shown as is.
 */
export async function decodeTextureImage(blob: Blob): Promise<TextureImage> {
  let bitmap: ImageBitmap;
  try {
    // premultiplyAlpha 'none': no darkening of semi-transparent texels before the canvas (strands use RGB only).
    bitmap = await createImageBitmap(blob, { premultiplyAlpha: 'none' });
  } catch (error) {
    throw new Error(`the image could not be decoded (${error instanceof Error ? error.message : String(error)})`);
  }
  try {
    const size = decodeSize(bitmap.width, bitmap.height);
    if (size.width !== bitmap.width || size.height !== bitmap.height) {
      const scaled = await createImageBitmap(bitmap, { resizeWidth: size.width, resizeHeight: size.height, resizeQuality: 'high', premultiplyAlpha: 'none' });
      bitmap.close();
      bitmap = scaled;
    }
    const { width, height } = bitmap;
    let context: OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D | null;
    if (typeof OffscreenCanvas !== 'undefined') {
      context = new OffscreenCanvas(width, height).getContext('2d', { willReadFrequently: true });
    } else {
      const canvas = document.createElement('canvas');
      canvas.width = width;
      canvas.height = height;
      context = canvas.getContext('2d', { willReadFrequently: true });
    }
    if (!context) throw new Error('no 2D canvas to read the image pixels');
    context.drawImage(bitmap, 0, 0);
    const pixels = context.getImageData(0, 0, width, height);
    return { width, height, data: pixels.data };
  } finally {
    bitmap.close();
  }
}
