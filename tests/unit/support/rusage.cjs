// Preloaded into a CLI child by tests/unit/adversarial.test.ts (node --require): when the process exits, it
// writes {"maxRSS": kilobytes, "cpuSeconds": user + system} (process.resourceUsage()) to $HT_RUSAGE_FILE: the
// figures of /usr/bin/time's %M and %U + %S, without depending on that package.
'use strict';
const { writeFileSync } = require('node:fs');

process.on('exit', () => {
  const file = process.env.HT_RUSAGE_FILE;
  if (!file) return;
  const u = process.resourceUsage();
  writeFileSync(file, JSON.stringify({ maxRSS: u.maxRSS, cpuSeconds: (u.userCPUTime + u.systemCPUTime) / 1e6 }));
});
