#!/usr/bin/env node
// `npx hairtubes …`: run the TypeScript CLI on Node 20 through tsx's loader (no build step for the CLI).
import { register } from 'tsx/esm/api';

register();
await import('./main.ts');
