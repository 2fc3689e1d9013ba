# Bad input to the tools: a clear message naming what and where, the documented exit code, and no
# output left behind (neither the target nor a temporary file).
source "$(dirname "$0")/lib.sh"
cd "$WORK"
$BIN/pack --out pack.h5 --set count=60 --set solid_fraction=0.2 --quiet
[ -s pack.h5 ] || fail "pack wrote nothing"
no_output() { [ ! -e "$1" ] || fail "output $1 left behind"; ls | grep -q '\.tmp\.' && fail "temporary file left" || true; }

cp pack.h5 keep.h5
# Fixtures of the table (tests/pipeline/bad_inputs.tsv).
$BIN/pack --out few.h5 --set count=10 --set solid_fraction=0.02 --quiet
$BIN/flow --in pack.h5 --out flowed.h5 --set flow.gradient=1 --set flow.max_porosity=1 --quiet
head -c 4096 /dev/urandom > corrupt.h5
echo '{"compress": {"presure": 1e5}}' > typo.json
echo '{"compress": ' > broken.json
echo '{"pack": {"count": 60, "count": 80}}' > dup.json
echo '{"detatch": {"cycles": 10}}' > section.json
printf '# a header only\ndiameter_m,passing\n' > no_rows.csv
printf 'diameter_m,passing\n0.0002,0\nnan,0.5\n0.0006,1\n' > nan_psd.csv
# The table: every case exits with its code and message and leaves nothing behind.
cases=0; tools=""
while IFS=$'\t' read -r tool what code pattern cmd; do
  case "$tool" in ''|'#'*) continue ;; esac
  [ -n "$cmd" ] || fail "bad_inputs.tsv: case '$what' has no command"
  out=$(eval "$cmd" 2>&1) && rc=0 || rc=$?
  [ "$rc" = "$code" ] || fail "$tool, $what: expected exit $code, got $rc from: $cmd -- $out"
  echo "$out" | grep -Eq -- "$pattern" || fail "$tool, $what: the message does not match /$pattern/: $out"
  no_output o.h5; no_output o.csv
  echo "ok (exit $code) $tool: $what"
  cases=$((cases + 1)); tools="$tools $tool"
done < "$ROOT/tests/pipeline/bad_inputs.tsv"
ntools=$(echo $tools | tr ' ' '\n' | sort -u | wc -l)
echo "bad-input table: $cases cases across $ntools tools"
[ "$cases" -ge 40 ] || fail "the bad-input table has $cases cases (at least 40)"
[ "$ntools" = 8 ] || fail "the bad-input table covers $ntools tools, not the 8"
cmp -s pack.h5 keep.h5 || fail "an input was modified by a bad-input case"
# Other tools' sections of a config file are ignored, even when they would be wrong for their tool.
echo '{"flow": {"bogus": 1}, "compress": {"pressure": -5}, "pack": {"count": 60, "solid_fraction": 0.2}}' > others.json
$BIN/pack --out others.h5 --config others.json --quiet || fail "pack refused a config whose other sections are wrong"
rm others.h5
# A tool waits passively at OpenMP barriers and mallocs on transparent huge pages unless the user
# chose otherwise: it sets OMP_WAIT_POLICY=passive (spinning threads collapsed throughput on a loaded
# machine) and the glibc tunables glibc.malloc.hugetlb=1, top_pad and trim_threshold for itself
# (lib/tool.cpp), keeping the user's own tunables.
env_seen() {  # env_seen VAR EXPECTED [ENV=VALUE]...: does a running relax, started with only the
  # given settings of the two, see VAR=EXPECTED (within 4 s: before it starts again it may not)?
  local var=$1 want=$2 k p=""; shift 2
  env -u OMP_WAIT_POLICY -u GLIBC_TUNABLES "$@" $BIN/relax --in pack.h5 --out wait.h5 --force --quiet \
    --set relax.pressure=1e5 --set relax.max_cycles=100000000 &
  local pid=$!
  for k in $(seq 1 200); do
    # glibc's loader parses GLIBC_TUNABLES in place, ending each entry with a NUL: the entries after
    # the first show as lines of their own, joined again here
    p=$(tr '\0' '\n' < /proc/$pid/environ 2>/dev/null | {
      v="" on=0
      while IFS= read -r l; do
        case $l in "$var="*) v=${l#"$var="} on=1 ;; glibc.*) [ $on = 0 ] || v="$v:$l" ;; *) on=0 ;; esac
      done
      echo "$v"
    })
    [ "$p" = "$want" ] && break; sleep 0.02
  done
  kill $pid 2>/dev/null; wait $pid 2>/dev/null || true
  [ "$p" = "$want" ]
}
env_seen OMP_WAIT_POLICY passive || fail "a tool started without OMP_WAIT_POLICY does not wait passively"
env_seen OMP_WAIT_POLICY active OMP_WAIT_POLICY=active || fail "the user's OMP_WAIT_POLICY was not kept"
# the tool's own three: huge pages, a 32 MiB heap padding, no trimming while it runs
pad=glibc.malloc.top_pad=33554432 trim=glibc.malloc.trim_threshold=1073741824
env_seen GLIBC_TUNABLES glibc.malloc.hugetlb=1:$pad:$trim ||
  fail "a tool started without GLIBC_TUNABLES does not malloc on huge pages with its heap padding"
env_seen GLIBC_TUNABLES glibc.malloc.hugetlb=0:$pad:$trim GLIBC_TUNABLES=glibc.malloc.hugetlb=0 ||
  fail "the user's glibc.malloc.hugetlb was not kept"
env_seen GLIBC_TUNABLES glibc.malloc.top_pad=0:glibc.malloc.hugetlb=1:$trim GLIBC_TUNABLES=glibc.malloc.top_pad=0 ||
  fail "the user's glibc.malloc.top_pad was not kept"
env_seen GLIBC_TUNABLES glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1:$pad:$trim GLIBC_TUNABLES=glibc.malloc.arena_max=2 ||
  fail "the user's other glibc tunables were not kept beside the tool's own"
[ ! -e wait.h5 ] || fail "an interrupted relax left its output"
echo "bad input: other tools' sections ignored; passive OpenMP waits and huge pages unless the user set them"
# The optional solvers are a plugin beside the tools (lib/solver_plugin.h): no tool loads CHOLMOD,
# hypre or MPI at start, and a flow tool copied away from its plugin still runs the default solver,
# while asking it for cholmod is a clear error (exit 1) that names the missing file.
for t in flow detach; do
  ldd "$BIN/$t" | grep -Eq 'libcholmod|libHYPRE|libmpi' && fail "$t loads CHOLMOD, hypre or MPI at start: $(ldd "$BIN/$t")"
done
[ -s "$BIN/libsuffusion_solvers.so" ] || fail "the solver plugin is not beside the tools"
mkdir -p alone && cp "$BIN/flow" alone/
alone/flow --in pack.h5 --out alone/amg.h5 --set flow.gradient=1 --set flow.max_porosity=1 --quiet ||
  fail "a flow tool without its plugin failed with the default solver"
expect_exit 1 "flow.solver = cholmod: the solver plugin .*alone/libsuffusion_solvers.so could not be loaded" -- \
  alone/flow --in pack.h5 --out alone/chol.h5 --set flow.gradient=1 --set flow.max_porosity=1 --set flow.solver=cholmod
[ ! -e alone/chol.h5 ] || fail "a failed solve left its output"
$BIN/flow --in pack.h5 --out chol.h5 --set flow.gradient=1 --set flow.max_porosity=1 --set flow.solver=cholmod --quiet ||
  fail "flow.solver = cholmod failed beside its plugin"
rm -r alone chol.h5
echo "bad input: the solver plugin is loaded only when asked for, and its absence is a clear error"
# --out is a regular file or absent: a device or a FIFO is never replaced, even with --force
expect_exit 2 "/dev/null exists and is not a regular file" -- $BIN/relax --in pack.h5 --out /dev/null --force \
  --set relax.pressure=1e5
[ -c /dev/null ] || fail "/dev/null is no longer a character device"
mkfifo fifo
expect_exit 2 "fifo exists and is not a regular file" -- $BIN/relax --in pack.h5 --out fifo --force --set relax.pressure=1e5
[ -p fifo ] || fail "the FIFO was replaced"
rm fifo
# the same file under another name is the same file: ./pack.h5, a symbolic link to it
cp pack.h5 keep2.h5
expect_exit 2 "must differ from the input" -- $BIN/relax --in pack.h5 --out ./pack.h5 --force
ln -s pack.h5 link.h5
expect_exit 2 "must differ from the input" -- $BIN/relax --in link.h5 --out pack.h5 --force
cmp -s pack.h5 keep2.h5 || fail "the input was modified"
rm link.h5 keep2.h5
[ ! -e ./- ] || fail "a file named - was written (bad-input table, pack --out -)"
# The committed reject files are refused with exit 3 and a message naming the HDF5 path; the accept
# files are read.
for f in "$ROOT"/tests/data/reject/*.h5; do
  expect_exit 3 "$(basename "$f")" -- $BIN/relax --in "$f" --out o.h5; no_output o.h5
done
# A damaged file on which HDF5 itself loops for ever (a fuzzed state whose global heap was hit,
# tests/data/hang/): the reader's watchdog ends the tool with exit 3 and a message naming the file.
t0=$(date +%s)
SUFF_READ_TIMEOUT=2 expect_exit 3 "global_heap_loop.h5: /: reading the state took more than 2 s" -- \
  $BIN/relax --in "$ROOT/tests/data/hang/global_heap_loop.h5" --out o.h5
no_output o.h5
[ $(( $(date +%s) - t0 )) -lt 30 ] || fail "the watchdog did not stop the read of a looping file in time"
for f in "$ROOT"/tests/data/accept/*.h5; do
  $BIN/analyse --in "$f" --out - --quiet --set analyse.what=value --set analyse.key=particles > /dev/null \
    || fail "accept file $f was refused"
done
# The input is never modified.
sha=$(sha256sum pack.h5)
$BIN/flow --in pack.h5 --out flow.h5 --set gradient=1 --set flow.max_porosity=1 --quiet
[ "$sha" = "$(sha256sum pack.h5)" ] || fail "flow modified its input"
# The pore-network export: one value per throat and per pore.
$BIN/flow --in pack.h5 --out net.h5 --set gradient=1 --set flow.max_porosity=1 --set flow.export_network=true --quiet
nt=$(value net.h5 throats); np=$(value net.h5 pores)
h5ls net.h5/observables/throat_conductance/value | grep -q "{1, $nt}" || fail "throat export has not $nt rows"
h5ls net.h5/observables/pore_pressure/value | grep -q "{1, $np}" || fail "pore export has not $np rows"
echo "bad input: all refused as documented"
# A full disk: exit 1 naming the file, no crash, nothing written (a 1 MiB tmpfs where the test may mount
# one; skipped, and said so, where it may not).
mkdir -p "$WORK/full"
if mount -t tmpfs -o size=1m tmpfs "$WORK/full" 2>/dev/null; then
  trap 'umount "$WORK/full" 2>/dev/null || true; rm -rf "$WORK"' EXIT
  dd if=/dev/zero of="$WORK/full/fill" bs=1k count=900 2>/dev/null
  expect_exit 1 "full/o.h5: the disk is full" -- $BIN/pack --out "$WORK/full/o.h5" --set count=3000 --quiet
  [ -z "$(ls "$WORK/full" | grep -v '^fill$')" ] || fail "something was left on the full disk: $(ls "$WORK/full")"
  $BIN/pack --out "$WORK/full/small.h5" --set count=50 --quiet || fail "a state that fits was refused"
  umount "$WORK/full"
else
  echo "full disk: skipped (cannot mount a tmpfs here)"
fi
echo "bad input: the full-disk case done"
