#!/bin/bash
# Rewrites docs/parameters.md's table (between the settings markers) from the core's settings
# table, as `e2dc_train --settings-markdown` prints it; settings_test fails until this is run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TRAIN="${1:-$ROOT/build/.ws/devel/lib/e2dc/e2dc_train}"
TABLE="$(mktemp)"
"$TRAIN" --settings-markdown > "$TABLE"
/usr/bin/python3 - "$ROOT/docs/parameters.md" "$TABLE" <<'PY'
import sys
page, table = sys.argv[1], open(sys.argv[2]).read()
text = open(page).read()
begin, end = "<!-- settings:begin -->\n", "<!-- settings:end -->"
if begin not in text or end not in text:
    sys.exit("update_settings_table: %s has no %r ... %r markers" % (page, begin.strip(), end))
a, b = text.index(begin) + len(begin), text.index(end)
open(page, "w").write(text[:a] + table + text[b:])
PY
rm -f "$TABLE"
