# Worst-case stack and code size of entry points, from GCC's
# -fcallgraph-info=su graph (.ci, VCG) and `nm -S` of the same object.
# Usage: awk -f callgraph-stack.awk -v entries="e1 e2" NMFILE CIFILE
#   NMFILE: output of `nm -S --defined-only OBJ` (address size type name)
# Prints one line per entry:
#   entry <name> stack <bytes> code <bytes> funcs <n> ext <comma-list or ->  [cycle|dynamic]
# stack = max over call chains of the sum of the frames GCC reports (static or
#         bounded); functions outside the object (libgcc, libm) count 0 and are
#         listed in ext. code = sum of nm sizes of the object's functions
#         reachable from the entry (each counted once).
function strip(t) { sub(/^[^:]*:/, "", t); return t }   # "file.cpp:_Z3foo" -> "_Z3foo"
function walk(n,   i, c, best, s, e) {
  if (n in memo) return memo[n]
  if (n in onstack) { cycle = 1; return 0 }
  onstack[n] = 1
  if (!(n in frame)) { ext[n] = 1; delete onstack[n]; memo[n] = 0; return 0 }
  reach[n] = 1
  best = 0
  for (i = 1; i <= ncallee[n]; i++) {
    c = callee[n, i]
    s = walk(c)
    if (s > best) best = s
  }
  delete onstack[n]
  memo[n] = frame[n] + best
  return memo[n]
}
FNR == 1 { fileno++ }
fileno == 1 {
  if (NF >= 4 && $3 ~ /^[tTwW]$/) size[$4] = strtonum_hex($2)
  next
}
/^node:/ {
  if (match($0, /title: "[^"]*"/)) {
    t = strip(substr($0, RSTART + 8, RLENGTH - 9))
    if (match($0, /[0-9]+ bytes \((static|dynamic|dynamic,bounded)\)/)) {
      b = substr($0, RSTART, RLENGTH); split(b, parts, " ")
      frame[t] = parts[1] + 0
      if (b ~ /dynamic\)/) dyn[t] = 1
    }
  }
  next
}
/^edge:/ {
  if (match($0, /sourcename: "[^"]*"/)) s = strip(substr($0, RSTART + 13, RLENGTH - 14)); else next
  if (match($0, /targetname: "[^"]*"/)) d = strip(substr($0, RSTART + 13, RLENGTH - 14)); else next
  if (!((s, d) in seen)) { seen[s, d] = 1; callee[s, ++ncallee[s]] = d }
  next
}
function strtonum_hex(h,   v, i, c) {
  v = 0; h = tolower(h)
  for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)); v = v * 16 + c - 1 }
  return v
}
END {
  n = split(entries, E, " ")
  for (k = 1; k <= n; k++) {
    split("", memo); split("", onstack); split("", reach); split("", ext); cycle = 0
    if (!(E[k] in frame)) { printf "entry %s missing\n", E[k]; continue }
    st = walk(E[k])
    code = 0; nf = 0; flags = ""
    for (f in reach) { code += size[f]; nf++; if (f in dyn) flags = flags " dynamic" }
    el = ""
    for (f in ext) el = el (el == "" ? "" : ",") f
    if (el == "") el = "-"
    if (cycle) flags = flags " cycle"
    printf "entry %s stack %d code %d funcs %d ext %s%s\n", E[k], st, code, nf, el, flags
  }
}
