#!/bin/bash
# Rewrites the README's parameter table (between the settings markers) from the core's settings
# table, as `e2dc_train --settings-markdown` prints it; settings_test fails until this is run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TRAIN="${1:-$ROOT/.ws/devel/lib/e2dc/e2dc_train}"
TABLE="$(mktemp)"
"$TRAIN" --settings-markdown > "$TABLE"
/usr/bin/python3 - "$ROOT/README.md" "$TABLE" <<'PY'
import sys
readme, table = sys.argv[1], open(sys.argv[2]).read()
text = open(readme).read()
begin, end = "<!-- settings:begin -->\n", "<!-- settings:end -->"
a, b = text.index(begin) + len(begin), text.index(end)
open(readme, "w").write(text[:a] + table + text[b:])
PY
rm -f "$TABLE"
