#!/usr/bin/env bash
# Fails when a relative link in a tracked markdown file does not resolve to a tracked file or
# directory of this repository, or climbs out of it with ../. Checked forms: [text](target),
# ![alt](target), [id]: target reference definitions, and HTML src="…" / href="…". Links with a
# scheme (https:, mailto:) and pure #anchors are not checked; a #fragment or ?query is dropped
# before the path is resolved. Fenced code blocks and `inline code` are skipped. A leading / is
# the repository root (as on the forges). Targets must be tracked: a clean clone has nothing else.
set -euo pipefail
cd "$(dirname "$0")/.."

mapfile -t docs < <(git ls-files -- '*.md' '*.markdown')
if [ "${#docs[@]}" -eq 0 ]; then
  echo "check-links: no tracked markdown files"
  exit 0
fi

# awk gets the tracked paths first (one per line), then the markdown files.
git ls-files | awk '
function report(what) {
  printf "%s:%d: %s: %s\n", FILENAME, FNR, raw, what
  bad++
}
# Resolve target t against the directory of the current file; "" when it leaves the repository.
function resolve(t,    base, n, parts, out, k, i) {
  if (substr(t, 1, 1) == "/") { base = "" } else { base = dir }
  n = split(base (base == "" ? "" : "/") t, parts, "/")
  k = 0
  for (i = 1; i <= n; i++) {
    if (parts[i] == "" || parts[i] == ".") continue
    if (parts[i] == "..") {
      if (k == 0) return ""
      k--
      continue
    }
    out[++k] = parts[i]
  }
  if (k == 0) return "."
  t = out[1]
  for (i = 2; i <= k; i++) t = t "/" out[i]
  return t
}
function check(target,    t, p) {
  raw = target
  t = target
  if (t ~ /^<.*>$/) t = substr(t, 2, length(t) - 2)
  if (t == "" || t ~ /^#/) return
  if (t ~ /^[A-Za-z][A-Za-z0-9+.-]*:/) return
  sub(/[#?].*$/, "", t)
  gsub(/%20/, " ", t)
  if (t == "") return
  p = resolve(t)
  if (p == "") { report("leaves the repository"); return }
  if (!(p in tracked)) report("no tracked file or directory " p)
}
FNR == NR {
  tracked[$0] = 1
  n = split($0, seg, "/")
  d = seg[1]
  for (i = 2; i <= n; i++) { tracked[d] = 1; d = d "/" seg[i] }
  tracked["."] = 1
  next
}
FNR == 1 {
  fence = ""
  dir = FILENAME
  if (sub(/\/[^\/]*$/, "", dir) == 0) dir = ""
}
{
  line = $0
  # Fenced code blocks: ``` or ~~~ open and close them.
  if (match(line, /^[ ]*(```|~~~)/)) {
    mark = substr(line, RSTART + RLENGTH - 3, 3)
    if (fence == "") { fence = mark } else if (fence == mark) { fence = "" }
    next
  }
  if (fence != "") next
  gsub(/`[^`]*`/, "", line)
  # Reference definitions: [id]: target
  if (match(line, /^[ ]*\[[^]]+\]:[ ]*[^ ]+/)) {
    def = substr(line, RSTART, RLENGTH)
    sub(/^[ ]*\[[^]]+\]:[ ]*/, "", def)
    check(def)
    next
  }
  # Inline links and images: ](target) or ](target "title") or ](<target>)
  rest = line
  while (match(rest, /\]\([^)]*\)/)) {
    inner = substr(rest, RSTART + 2, RLENGTH - 3)
    rest = substr(rest, RSTART + RLENGTH)
    sub(/^[ ]+/, "", inner)
    sub(/[ ]+$/, "", inner)
    # CommonMark: a destination, then nothing or a quoted title; else it is not a link at all.
    if (inner ~ /^</) {
      title = inner
      sub(/^<[^>]*>/, "", title)
      sub(/>.*$/, ">", inner)
    } else {
      title = inner
      sub(/^[^ ]*/, "", title)
      sub(/[ ].*$/, "", inner)
    }
    sub(/^[ ]+/, "", title)
    if (title != "" && title !~ /^"[^"]*"$/ && title !~ /^'\''[^'\'']*'\''$/ && title !~ /^\([^)]*\)$/) continue
    check(inner)
  }
  # HTML attributes
  rest = line
  while (match(rest, /(src|href)="[^"]*"/)) {
    attr = substr(rest, RSTART, RLENGTH)
    rest = substr(rest, RSTART + RLENGTH)
    sub(/^[a-z]+="/, "", attr)
    sub(/"$/, "", attr)
    check(attr)
  }
}
END {
  if (bad > 0) {
    printf "check-links: %d broken relative link(s)\n", bad
    exit 1
  }
  print "check-links: every relative link resolves inside the repository"
}
' - "${docs[@]}"
