# A pipeline killed in the middle of a stage leaves no partial file, and rerunning it redoes only
# what was unfinished: the states finished before the kill are kept as they are.
source "$(dirname "$0")/lib.sh"
cat > "$WORK/config.json" <<JSON
{ "pack": {"count": 300, "seed": 9, "psd": "data/psd_default.csv"},
  "dem": {"rolling_friction": 0.025}, "compress": {"compaction_friction": 18} }
JSON
echo 'GRADIENTS := 1.00
MAX_REPETITIONS := 2' > "$WORK/experiment.mk"
M="make --no-print-directory -f pipelines/suffusion.mk EXP=$WORK OUT=$WORK/out"
# Run in its own process group and interrupt it once pack is done and compress is running.
setsid $M suffusion > "$WORK/first.log" 2>&1 &
pid=$!
for k in $(seq 1 200); do [ -s "$WORK/out/pack.h5" ] && break; sleep 0.05; done
[ -s "$WORK/out/pack.h5" ] || fail "pack did not finish"
sleep 0.3
kill -INT -- -"$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if find "$WORK/out" -name '*.tmp*' | grep -q .; then fail "partial files left after the interruption"; fi
for f in "$WORK"/out/*.h5 "$WORK"/out/g*/*.h5; do
  [ -e "$f" ] || continue
  value "$f" particles > /dev/null || fail "$f is not a complete state"
done
before=$(find "$WORK/out" -name '*.h5' -printf '%p %T@\n' | sort)
log=$($M suffusion 2>&1)
if echo "$log" | grep -q "bin/pack "; then fail "pack was redone after the interruption"; fi
after=$(find "$WORK/out" -name '*.h5' -printf '%p %T@\n' | sort)
# Every state that existed before the rerun is unchanged.
while read -r f t; do
  echo "$after" | grep -qF "$f $t" || fail "$f was redone"
done <<< "$before"
[ -s "$WORK/out/summary.csv" ] || fail "the resumed run did not finish"
echo "interrupted after: $(echo "$before" | wc -l) states kept; resumed to the end"
