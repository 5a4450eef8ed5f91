#!/usr/bin/env bash
# npm run docs:params: rewrite the README's parameter table from the core's schema (`hairtubes params --markdown`),
# between the <!-- params:begin --> and <!-- params:end --> markers. tests/unit/params-schema.test.ts fails while
# the README and the schema disagree.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
table="$(mktemp)"
trap 'rm -f "$table"' EXIT
node cli/bin.mjs params --markdown > "$table"
node - "$table" <<'JS'
const fs = require('node:fs');
const table = fs.readFileSync(process.argv[2], 'utf8');
const readme = fs.readFileSync('README.md', 'utf8');
const begin = readme.indexOf('<!-- params:begin -->');
const end = readme.indexOf('<!-- params:end -->');
if (begin < 0 || end < begin) { console.error('docs:params: README.md has no <!-- params:begin --> … <!-- params:end --> block'); process.exit(1); }
const head = readme.slice(0, readme.indexOf('\n', begin) + 1);
fs.writeFileSync('README.md', head + table + readme.slice(end));
console.log('docs:params: README.md parameter table updated');
JS
