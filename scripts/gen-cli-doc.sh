#!/usr/bin/env bash
# Writes the command-line reference (docs/cli.md) on stdout from a decal binary's own help:
# `decal help`, then `decal help COMMAND` for every command it lists.
#   scripts/gen-cli-doc.sh build/decal > docs/cli.md
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: scripts/gen-cli-doc.sh DECAL_BINARY > docs/cli.md" >&2; exit 2; }
DECAL=$1
overview=$("$DECAL" help)
# The command names: the indented lines after "commands:" up to the first blank line.
commands=$(printf '%s\n' "$overview" | awk '/^commands:/ { on = 1; next } on && /^$/ { exit } on { print $1 }')
[ -n "$commands" ] || { echo "gen-cli-doc.sh: '$DECAL help' lists no commands" >&2; exit 3; }

echo "# decal command-line reference"
echo
echo "Generated from the binary's help by \`scripts/gen-cli-doc.sh build/decal > docs/cli.md\`;"
echo "do not edit by hand (the test \`docs.cli_fresh\` fails when this page and the help differ)."
echo
for c in $commands; do echo "- [\`decal $c\`](#decal-$c)"; done
echo
echo "## decal help"
echo
echo '```text'
printf '%s\n' "$overview"
echo '```'
for c in $commands; do
  echo
  echo "## decal $c"
  echo
  echo '```text'
  "$DECAL" help "$c"
  echo '```'
done
