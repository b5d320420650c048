#!/usr/bin/env bash
# Replaces the section "## NAME" of a Markdown file (from its heading to the next "## " heading
# or the end) by the contents of SECTION_FILE, or appends it when the file has no such section.
# Usage: scripts/replace-section.sh FILE "NAME" SECTION_FILE
set -euo pipefail
file=$1 name=$2 section=$3
tmp=$(mktemp)
if grep -qx "## $name" "$file"; then
  awk -v head="## $name" -v sec="$section" '
    $0 == head { while ((getline l < sec) > 0) print l; print ""; skip = 1; next }
    skip && /^## / { skip = 0 }
    !skip { print }' "$file" > "$tmp"
else
  { cat "$file"; echo; cat "$section"; } > "$tmp"
fi
mv "$tmp" "$file"
