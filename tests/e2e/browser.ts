// What the e2e suites share: the served app's address, the stats record of window.hairtubes and headless Chromium
// with WebGL on SwiftShader.
import { type Browser, chromium } from 'playwright-core';

/** The address scripts/e2e.sh serves the built app on. Without it the suite fails: skipping would read green. */
export function appUrl(): string {
  const url = process.env.HAIRTUBES_E2E_URL;
  if (!url) throw new Error('HAIRTUBES_E2E_URL is not set: run the e2e suite through scripts/e2e.sh, which serves the app');
  return url;
}

/** window.hairtubes.stats (web/app/automation.ts). */
export interface AppStats {
  tubes: number;
  groomedTubes: number;
  strands: number;
  points: number;
  errors: Array<{ tube: number; code: string; message: string }>;
  ms: Record<string, number>;
  checksum: string;
}

/** Debian's chromium, headless, no GPU: WebGL through ANGLE on SwiftShader (the only renderer this machine has). */
export function launchChromium(): Promise<Browser> {
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', '--disable-quic', '--use-gl=angle', '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
    ],
  });
}
