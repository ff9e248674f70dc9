#!/usr/bin/env bash
# Copies the tree as a clone of it would be, plus files not yet committed (tracked and unignored
# files, no build directories) into DEST: the packaging tests' "fresh clone".
# Usage: scripts/copy-tree.sh DEST
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p "$1"
git ls-files -z --cached --others --exclude-standard |
  xargs -0 -r sh -c 'for f; do [ -e "$f" ] && printf "%s\0" "$f"; done' sh |
  tar --null -T - -cf - | tar -C "$1" -xf -
