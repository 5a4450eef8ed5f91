// Preloaded into a CLI child by tests/unit/adversarial.test.ts (node --require): when the process exits, it
// writes its peak resident memory in kilobytes (process.resourceUsage().maxRSS) to $HT_MAXRSS_FILE. The same
// figure as /usr/bin/time's %M, without depending on that package.
'use strict';
const { writeFileSync } = require('node:fs');

process.on('exit', () => {
  const file = process.env.HT_MAXRSS_FILE;
  if (file) writeFileSync(file, String(process.resourceUsage().maxRSS));
});
