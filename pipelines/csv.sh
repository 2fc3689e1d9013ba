#!/usr/bin/env bash
# CSV helpers of the pipeline scripts: `source` it, or run `bash pipelines/csv.sh FUNCTION ARGS...`.
# Columns are always found by name in the header line, never by number.
#   md_table FILE            CSV -> markdown table, numbers to 4 significant digits (analyse.what=markdown)
#   col FILE NAME [ROW]      column NAME of data row ROW (default 1; "last" = the last row); an error
#                            (exit 1) if FILE has no such column
CSV_SH_BIN=${CSV_SH_BIN:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/bin}
md_table() {
  "$CSV_SH_BIN/analyse" --in "$1" --out - --quiet --set analyse.what=markdown
}
col() {
  awk -F, -v want="$2" -v row="${3:-1}" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == want) c = i
                                                   if (!c) { print "no column " want " in " FILENAME > "/dev/stderr"; bad = 1; exit 1 }
                                                   next }
       { last = $c } (row != "last" && NR - 1 == row) { print $c; exit }
       END { if (!bad && row == "last" && NR > 1) print last }' "$1"
}
if [ "${BASH_SOURCE[0]}" = "$0" ]; then "$@"; fi
