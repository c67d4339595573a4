#!/usr/bin/env bash
# Fails when docs/cli.md is not what scripts/gen-cli-doc.sh makes from this decal binary's help.
#   scripts/check-cli-doc.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
SRC=$2
fresh=$(mktemp)
trap 'rm -f "$fresh"' EXIT
bash "$SRC/scripts/gen-cli-doc.sh" "$DECAL" > "$fresh"
if ! diff -u "$SRC/docs/cli.md" "$fresh"; then
  echo "docs/cli.md is stale: regenerate it with scripts/gen-cli-doc.sh $DECAL > docs/cli.md" >&2
  exit 1
fi
