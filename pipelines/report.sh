#!/usr/bin/env bash
# Writes <run folder>/report.md: the sample, the suffusion summary, the method figures and the
# triaxial results of an experiment, with the paper's reported values beside ours.
#   bash pipelines/report.sh EXPERIMENT_DIR RUN_DIR
set -euo pipefail
EXP=$1
RUN=$2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
A() { "$BIN/analyse" --quiet --force "$@"; }
md_table() {  # CSV -> markdown table, numbers to 4 significant digits
  awk -F, 'NR == 1 { h = "|"; s = "|"; for (i = 1; i <= NF; i++) { h = h " " $i " |"; s = s "---|" } print h; print s; next }
           { r = "|"; for (i = 1; i <= NF; i++) { v = $i; if (v ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/ && v ~ /[.eE]/) v = sprintf("%.4g", v); r = r " " v " |" } print r }' "$1"
}
mkdir -p "$RUN/report"
A --in "$RUN/compress.h5" --out "$RUN/report/sample_coordination.csv" --set analyse.what=coordination
A --in "$RUN/compress.h5" --out "$RUN/report/sample_force_pdf.csv" --set analyse.what=force_pdf
last=$(ls "$RUN"/g*/final.h5 | sort -V | tail -1)
A --in "$last" --out "$RUN/report/eroded_psd.csv" --set analyse.what=psd
A --in "$last" --out "$RUN/report/eroded_slabs.csv" --set analyse.what=slabs
out=$RUN/report.md
{
  echo "# Suffusion experiment \`$(basename "$EXP")\`"
  echo
  echo "Made by \`pipelines/report.sh\` on $(date -u +%Y-%m-%d) from commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown);"
  echo "config: \`$EXP/config.json\`; every number below comes from the states in \`$RUN/\`."
  echo
  echo "## Sample at the isotropic state (p0 = 100 kPa)"
  echo
  md_table "$RUN/report/sample_coordination.csv"
  echo
  echo "Paper: rattlers are 38 % of the fines' mass; model.md §7 (YADE, same model): 22–33 % at n = 0.38–0.40."
  echo
  echo "![force PDF](report/sample_force_pdf.png)"
  echo
  echo "## Suffusion: one row per extraction"
  echo
  md_table "$RUN/summary.csv"
  echo
  echo "![eroded mass](summary_eroded_mass.png)"
  echo "![strain and porosity](summary_strain_porosity.png)"
  echo
  echo "Paper: the rattlers of the fines erode first (M_e >= 25 % for i <= 1, M_ea < 0.2 %, no volume change);"
  echo "active fines erode from about i = 1, with compaction up to 14-15 %."
  echo
  echo "## Homogeneity and grading after the last gradient ($(basename "$(dirname "$last")"))"
  echo
  md_table "$RUN/report/eroded_slabs.csv"
  echo
  echo "![PSD](report/eroded_psd.png)"
  echo
  echo "## Method checks (paper Figures 2 and 3)"
  echo
  echo "![Fig. 2](method/fig2_detached_vs_threshold.png)"
  echo "![Fig. 3](method/fig3_detached_vs_cycles.png)"
  echo
  md_table "$RUN/method/fig2_detached_vs_threshold.csv"
  echo
  if [ -s "$RUN/triaxial/strength.csv" ]; then
    echo "## Drained triaxial compression"
    echo
    md_table "$RUN/triaxial/strength.csv"
    echo
    echo "![q/p](triaxial/curves_stress_ratio.png)"
    echo "![ev](triaxial/curves_volumetric_strain.png)"
    echo
    echo "Paper: virgin dense sample peak 37.5 deg, large-strain q/p about 1.2 for every sample; group 1 (i <= 1) peak about 30.2 deg."
  fi
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "report: $out"
