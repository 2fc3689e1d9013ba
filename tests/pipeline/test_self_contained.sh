# The project is self-contained: no tracked file refers to a path outside the repository (the model
# is lib/MODEL.md, the paper is cited by title and authors). Fails on any tracked file that names
# ../shared, shared/design, shared/papers or /work/; this file is the only exception.
source "$(dirname "$0")/lib.sh"
self=tests/pipeline/test_self_contained.sh
patterns=(-e '../shared' -e 'shared/design' -e 'shared/papers' -e '/work/')
if git -C "$ROOT" rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  hits=$(git -C "$ROOT" grep -n -I -F "${patterns[@]}" -- . ":(exclude)$self" || true)
else
  # Not a git checkout (e.g. an unpacked archive): every file but the build products and runs.
  hits=$(grep -rn -I -F "${patterns[@]}" --exclude-dir=.git --exclude-dir=build --exclude-dir=bin \
    --exclude-dir=runs . | grep -v "^\./$self:" || true)
fi
if [ -n "$hits" ]; then
  echo "$hits"
  fail "$(echo "$hits" | wc -l) line(s) refer to files outside the repository (point them at lib/MODEL.md)"
fi
echo "ok: no tracked file refers to a path outside the repository"
