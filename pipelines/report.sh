#!/usr/bin/env bash
# Writes <run folder>/report.md: the experiment figure by figure (paper Figures 2-3 and 5-15), each
# with what the paper reports beside what this run gives, every number read from the run's files.
#   bash pipelines/report.sh EXPERIMENT_DIR RUN_DIR
# Needs the outputs of pipelines/suffusion.mk (suffusion, method-figures) in RUN_DIR; uses those of
# pipelines/triaxial.mk (RUN_DIR/triaxial) and pipelines/loose.mk (RUN_DIR/ls) when present.
set -euo pipefail
EXP=$1
RUN=$2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
A() { "$BIN/analyse" --quiet --force "$@"; }
source "$ROOT/pipelines/csv.sh"  # md_table, col
pct() { awk -v x="$1" 'BEGIN { printf "%.3g %%", 100 * x }'; }
num() { awk -v x="$1" 'BEGIN { printf "%.4g", x }'; }
# the g<i> folder (with final.h5) whose gradient is nearest to $1
nearest_g() {
  ls -d "$RUN"/g*/ 2>/dev/null | while read -r d; do
    [ -f "$d/final.h5" ] && echo "$(basename "$d")"; done |
    awk -v t="$1" '{ g = substr($0, 2) + 0; d = g - t; if (d < 0) d = -d; if (best == "" || d < bd) { best = $0; bd = d } }
                   END { print best }'
}

SUM=$RUN/summary.csv
[ -s "$SUM" ] || { echo "report: $SUM missing (run pipelines/suffusion.mk first)" >&2; exit 1; }
mkdir -p "$RUN/report"
R=$RUN/report
last=$(ls "$RUN"/g*/final.h5 | sort -V | tail -1)
glast=$(basename "$(dirname "$last")")
g5=$(nearest_g 1.2)
g9=$(nearest_g 3.0)
A --in "$RUN/compress.h5" --out "$R/sample_coordination.csv" --set analyse.what=coordination
A --in "$RUN/compress.h5" --out "$R/psd_virgin.csv" --set analyse.what=psd
A --in "$last" --out "$R/psd_eroded.csv" --set analyse.what=psd
first_transport=$(ls "$RUN"/g*/x01_transport.h5 | sort -V | head -1)
last_transport=$(ls "$RUN/$glast"/x*_transport.h5 | sort -V | tail -1)
A --in "$first_transport" --in "$last_transport" --out "$R/csd.csv" --set analyse.what=csd \
  --set "analyse.labels=first_extraction_($(basename "$(dirname "$first_transport")")) last_extraction_($glast)"
A --in "$RUN/$g9/final.h5" --out "$R/slabs.csv" --set analyse.what=slabs
# micro-structure at the isotropic state (Fig. 14): virgin, eroded states, loose sample
states=("$RUN/compress.h5"); labels="NE"
for g in $(ls -d "$RUN"/g*/ | sort -V); do
  g=$(basename "$g")
  case " $(ls "$RUN"/triaxial 2>/dev/null | tr '\n' ' ') " in *" $g "*) states+=("$RUN/$g/final.h5"); labels="$labels i_=_${g#g}";; esac
done
[ "${#states[@]}" -gt 1 ] || { states+=("$last"); labels="$labels i_=_${glast#g}"; }
[ -f "$RUN/ls/compress.h5" ] && { states+=("$RUN/ls/compress.h5"); labels="$labels LS"; }
ins=(); for s in "${states[@]}"; do ins+=(--in "$s"); done
A "${ins[@]}" --out "$R/micro_coordination.csv" --set analyse.what=coordination --set "analyse.labels=$labels"
A "${ins[@]}" --out "$R/micro_force_pdf.csv" --set analyse.what=force_pdf --set "analyse.labels=$labels"

# numbers used in the text
rattlers=$(col "$R/sample_coordination.csv" rattler_fines_mass_share)
n_virgin=$(col "$R/sample_coordination.csv" porosity)
zm_virgin=$(col "$R/sample_coordination.csv" Zm)
me_low=$(awk -F, 'NR > 1 && $2 <= 1.0001 { v = $8 } END { print v + 0 }' "$SUM")
mea_low=$(awk -F, 'NR > 1 && $2 <= 1.0001 { v = $9 } END { print v + 0 }' "$SUM")
me_end=$(col "$SUM" Me_cum_over_M0 last)
mea_end=$(col "$SUM" Mea_cum_over_M0 last)
ev_max=$(awk -F, 'NR > 1 { if ($12 > m || NR == 2) m = $12 } END { print m }' "$SUM")
n_end=$(col "$SUM" porosity last)
i_end=$(col "$SUM" gradient last)
i_first_active=$(awk -F, 'NR > 1 && $9 > 0.002 { print $2; exit }' "$SUM")
reps_max=$(awk -F, 'NR > 1 { c[$2]++ } END { for (g in c) if (c[g] > m) m = c[g]; print m }' "$SUM")
d10_v=$(awk -F, 'NR > 1 && $3 >= 0.1 { print $2; exit }' "$R/psd_virgin.csv")
d10_e=$(awk -F, 'NR > 1 && $3 >= 0.1 { print $2; exit }' "$R/psd_eroded.csv")
dc35_1=$(col "$R/csd.csv" Dc35_m 1)
dc35_2=$(col "$R/csd.csv" Dc35_m 2)
slab_n=$(awk -F, 'NR > 1 { if (mn == "" || $5 < mn) mn = $5; if ($5 > mx) mx = $5 } END { printf "%.4f-%.4f", mn, mx }' "$R/slabs.csv")
slab_d50=$(awk -F, 'NR > 1 { if (mn == "" || $8 < mn) mn = $8; if ($8 > mx) mx = $8 } END { printf "%.3f-%.3f mm", 1e3 * mn, 1e3 * mx }' "$R/slabs.csv")
# detachment margin of the active fines at the last gradient (why they stay, or go)
A --in "$RUN/$glast/x01_flow.h5" --out "$R/detach_margin.csv" --set analyse.what=detach_margin
dm_median=$(col "$R/detach_margin_summary.csv" median_ic_by_mass)
dm_le5=$(col "$R/detach_margin_summary.csv" share_ic_le_5)
d50=$(awk -F, 'NR > 1 && $3 >= 0.5 { print $1; exit }' "$R/psd_virgin.csv")
p0=$("$BIN/analyse" --in "$RUN/compress.h5" --out - --quiet --set analyse.what=value --set analyse.key=pressure_goal)
PI=$(awk -v d="$d50" -v p="$p0" 'BEGIN { printf "%.3g", 9810 * d / p }')
# the contact law's twisting moment (it matters for compaction after erosion, README Status)
cfg=$(h5dump -d /parameters/config "$RUN/compress.h5" 2>/dev/null | grep -o '"dem":{[^}]*}' || true)
tw_k=$(echo "$cfg" | grep -o '"twisting_stiffness":[-0-9.eE+]*' | cut -d: -f2)
tw_f=$(echo "$cfg" | grep -o '"twisting_friction":[-0-9.eE+]*' | cut -d: -f2)
TX=$RUN/triaxial
have_tx=0; [ -s "$TX/strength.csv" ] && have_tx=1

out=$RUN/report.md
{
  echo "# Suffusion experiment \`$(basename "$EXP")\`: the paper's figures, point by point"
  echo
  echo "Made by \`pipelines/report.sh\` on $(date -u +%Y-%m-%d) from commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown);"
  echo "config: \`$EXP/config.json\`; every number below is read from the states and tables in \`$RUN/\`."
  echo "The paper is Aboul Hosn, Sibille, Benahmed & Chareyre, \"A discrete numerical model involving a"
  echo "partially fluid-solid coupling to describe suffusion effects in soils\"; the model is \`lib/MODEL.md\`."
  echo "Figures 2 and 3 (the method) come first, then 5 to 15."
  echo
  echo "## The sample at the isotropic state (p0 = 100 kPa)"
  echo
  md_table "$R/sample_coordination.csv"
  echo
  echo "| quantity | paper | ours |"
  echo "|---|---|---|"
  echo "| rattlers (< 2 contacts), share of the fines' mass | 38 % | $(pct "$rattlers") |"
  echo "| porosity of the virgin dense sample NE | not given (group 1 reaches 0.46 after removing about 25-38 % of the fines) | $(num "$n_virgin") |"
  echo "| mechanical coordination Zm of NE | Fig. 14 | $(num "$zm_virgin") |"
  echo
  echo "## Method: Figures 2 and 3"
  echo
  echo "Paper: at zero gradient the detached mass is negligible for λ ≥ 0.1 (Fig. 2); inactive detached"
  echo "particles are constant up to 1,000 cycles, active ones deviate from 10,000 cycles (Fig. 3)."
  echo
  if [ -s "$RUN/method/fig2_detached_vs_threshold.csv" ]; then
    echo "![Fig. 2](method/fig2_detached_vs_threshold.png)"
    echo "![Fig. 3](method/fig3_detached_vs_cycles.png)"
    echo
    md_table "$RUN/method/fig2_detached_vs_threshold.csv"
    echo
    [ -s "$RUN/method/fig3_detached_vs_cycles.csv" ] && md_table "$RUN/method/fig3_detached_vs_cycles.csv" && echo
  else
    echo "Not in this run (make -f pipelines/suffusion.mk ... method-figures makes them)."
    echo
  fi
  echo "## Figure 5: repetitions at one gradient ($g5; the paper's is i = 1.2)"
  echo
  echo "Paper: M_d and M_e fall with each repetition until nothing more is eroded."
  echo "Ours: at most $reps_max repetitions at any gradient of this run; the rows of $g5:"
  echo
  awk -F, -v g="${g5#g}" 'NR == 1 || ($2 + 0 == g + 0) { print $2 "," $3 "," $4 "," $5 "," $6 "," $10 }' "$SUM" > "$R/fig5.csv"
  md_table "$R/fig5.csv"
  echo
  echo "## Figure 6: eroded mass against the gradient"
  echo
  echo "![eroded mass](summary_eroded_mass.png)"
  echo
  echo "| quantity | paper | ours |"
  echo "|---|---|---|"
  echo "| M_e/M0 for i ≤ 1 | ≥ 25 % (the rattlers) | $(pct "$me_low") |"
  echo "| M_ea/M0 for i ≤ 1 | < 0.2 % | $(pct "$mea_low") |"
  echo "| gradient where M_ea/M0 passes 0.2 % | about 1 | ${i_first_active:-not reached up to i = $i_end} |"
  echo "| M_e/M0, M_ea/M0 at the end (i = $i_end) | rising with i | $(pct "$me_end"), $(pct "$mea_end") |"
  echo
  echo "Why active fines stay or go: for every active fine (≥ 2 contacts) of $glast/x01_flow.h5, the"
  echo "critical gradient i_c = i λ ⟨|Fc|⟩ / |Ff| at which its fluid force alone would pass the detachment"
  echo "threshold, its contact forces frozen (\`analyse.what=detach_margin\`). Median by mass: $(num "$dm_median");"
  echo "share of the active fines' mass with i_c ≤ 5: $(pct "$dm_le5")."
  echo
  md_table "$R/detach_margin_summary.csv"
  echo
  echo "![critical gradients](report/detach_margin.png)"
  echo
  md_table "$SUM"
  echo
  echo "## Figure 7: PSD and CSD after erosion"
  echo
  echo "Paper: the finest particles are gone from the post-erosion PSD; the CSD moves to larger sizes."
  echo "Ours: d10 by mass $(num "$d10_v") mm before, $(num "$d10_e") mm after ($glast); Dc35"
  echo "$(awk -v x="$dc35_1" 'BEGIN { printf "%.4g", 1e3 * x }') mm at the first extraction, $(awk -v x="$dc35_2" 'BEGIN { printf "%.4g", 1e3 * x }') mm at the last."
  echo
  echo "![PSD](report/psd_eroded.png)"
  echo "![CSD](report/csd.png)"
  echo
  echo "## Figure 8: volumetric strain and porosity against M_ea"
  echo
  echo "![strain and porosity](summary_strain_porosity.png)"
  echo
  echo "| quantity | paper | ours |"
  echo "|---|---|---|"
  echo "| volumetric strain for M_ea/M0 < 0.2 % | negligible | see table (max over the run $(num "$ev_max")) |"
  echo "| largest volumetric strain | 14-15 % (M_ea/M0 > 1 %) | $(pct "$ev_max") |"
  echo "| porosity after erosion against NE | always larger | $(num "$n_end") against $(num "$n_virgin") |"
  echo
  echo "## Figures 9 and 10: homogeneity across the flow axis ($g9; the paper's is i = 3)"
  echo
  echo "Paper: porosity and grading are almost identical in the bottom, middle and top slabs."
  echo "Ours: slab porosity $slab_n, slab d50 $slab_d50."
  echo
  md_table "$R/slabs.csv"
  echo
  echo "![slab porosity](report/slabs_porosity.png)"
  echo "![slab PSD](report/slabs_psd.png)"
  echo
  if [ "$have_tx" = 1 ]; then
    # initial secant stiffness q / ea at ea = 0.5 % of every test (Fig. 15)
    echo "label,secant_stiffness_at_0.5pct_MPa" > "$R/fig15_stiffness.csv"
    for d in "$TX"/*/; do
      [ -f "$d/triaxial.csv" ] || continue
      awk -F, -v name="$(basename "$d")" 'NR > 1 && $1 >= 0.005 { printf "%s,%.4g\n", name, $3 / $1 / 1e6; exit }' "$d/triaxial.csv"
    done >> "$R/fig15_stiffness.csv"
    echo "## Figure 11: drained triaxial compression"
    echo
    echo "Paper: NE dilates; group 1 (i ≤ 1, n ≈ 0.46) loses most strength, with a peak near 2-3 %,"
    echo "softening then hardening and a strong contraction from ε_a ≈ 5 %; group 2 (i > 1, n ≈ 0.43)"
    echo "contracts then dilates slightly and recovers part of the strength; q/p ≈ 1.2 at large strain for all."
    echo
    echo "![q/p](triaxial/curves_stress_ratio.png)"
    echo "![ev](triaxial/curves_volumetric_strain.png)"
    echo
    md_table "$TX/strength.csv"
    echo
    echo "## Figures 12 and 13: peak friction angle and critical-state porosity against M_ea"
    echo
    echo "| quantity | paper | ours |"
    echo "|---|---|---|"
    echo "| peak φ of NE | 37.5° | $(num "$(col "$TX/strength.csv" peak_friction_angle_deg 1)")° |"
    echo "| large-strain q/p of NE | ≈ 1.2 | $(num "$(col "$TX/strength.csv" large_strain_q_over_p 1)") |"
    grp() {  # grp 1|2 COLUMN [UNIT]: mean of COLUMN over the eroded rows of group 1 (M_ea/M0 < 0.2 %) or 2
      awk -F, -v g="$1" -v want="$2" -v u="${3:-}" 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == want) c = i; if ($i == "Mea_over_M0") m = i } next }
           $1 ~ /^i = / && ((g == 1 && $m < 0.002) || (g == 2 && $m >= 0.002)) { s += $c; n++ }
           END { if (n) printf "%.4g%s (mean of %d)", s / n, u, n; else printf "none in this run" }' "$TX/strength.csv"
    }
    ls_row() { awk -F, -v want="$1" -v u="${2:-}" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == want) c = i; next }
                   $1 == "LS" { printf "%.4g%s", $c, u; f = 1 } END { if (!f) printf "no LS in this run" }' "$TX/strength.csv"; }
    echo "| peak φ, group 1 (only inactive fines eroded) | about 30.2° | $(grp 1 peak_friction_angle_deg °) |"
    echo "| peak φ, group 2 (active fines eroded) | part of NE's strength recovered | $(grp 2 peak_friction_angle_deg °) |"
    echo "| peak φ of LS | lower than NE (Fig. 15) | $(ls_row peak_friction_angle_deg °) |"
    echo "| n_cs of NE, group 1, group 2 | increases with erosion (Fig. 13) | $(num "$(col "$TX/strength.csv" critical_porosity 1)"), $(grp 1 critical_porosity), $(grp 2 critical_porosity) |"
    echo
    echo "![Fig. 12](triaxial/strength_friction_angle.png)"
    echo "![Fig. 13](triaxial/strength_porosity.png)"
    echo
  fi
  echo "## Figure 14: contact force PDF and Zm at the isotropic state"
  echo
  echo "Paper: group 1 keeps the PDF and Zm of NE although far looser; LS (n = 0.444) and group 2"
  echo "differ from NE, Zm falling as porosity rises."
  echo
  md_table "$R/micro_coordination.csv"
  echo
  md_table "$R/micro_force_pdf.csv"
  echo
  echo "![force PDF](report/micro_force_pdf.png)"
  echo
  if [ "$have_tx" = 1 ]; then
    echo "## Figure 15: the loose sample LS against the eroded ones"
    echo
    echo "Paper: LS has a lower initial stiffness than NE; eroded samples keep NE's initial stiffness."
    echo "Ours, secant q/ε_a at ε_a = 0.5 % (the LS row is present when pipelines/loose.mk ran):"
    echo
    md_table "$R/fig15_stiffness.csv"
    echo
  fi
  echo "## Where we differ from the paper, and why"
  echo
  echo "1. **Active erosion.** The ratio of a fine's fluid force to its contact forces scales as"
  echo "   Π = γw d50 / p0 (the stiffness number E/p0 fixed): here d50 = $(awk -v x="$d50" 'BEGIN { printf "%.3g", 1e3 * x }') mm, p0 = $(num "$p0") Pa, Π = $PI."
  if awk -v m="$mea_end" 'BEGIN { exit !(m < 0.002) }'; then
    echo "   The active fines would need gradients of order $(num "$dm_median") (median) to detach, so up to"
    echo "   i = $i_end only rattlers and a few nearly unloaded fines go (M_ea/M0 = $(pct "$mea_end")) and the"
    echo "   sample does not compact (largest ε_v $(pct "$ev_max")), where the paper erodes active fines from"
    echo "   i ≈ 1 and compacts by 14-15 %."
  else
    echo "   Median critical gradient of the active fines left at the end: $(num "$dm_median"); M_ea/M0 reached"
    echo "   $(pct "$mea_end") by i = $i_end (0.2 % passed at i = ${i_first_active}), largest ε_v $(pct "$ev_max");"
    echo "   the paper: active erosion from i ≈ 1, compaction 14-15 %."
  fi
  echo "   The paper does not give its grain sizes (Fig. 4 has no scale in"
  echo "   the text), its stress level in the erosion stage besides 100 kPa, nor E; with 100 kPa and"
  echo "   sub-millimetre grains eq. 8 cannot detach loaded fines at i ≈ 1. A larger Π (coarser grains or"
  echo "   lower stress) is the lever: \`data/lowstress\` is the default experiment at Π × 1000 (p0 = 100 Pa, E = 100 kPa)."
  if awk -v k="${tw_k:-0}" -v f="${tw_f:--1}" 'BEGIN { exit !(k > 0 && f < 0) }'; then
    echo "   Compaction: this run's law has an elastic, uncapped twisting moment (α_tw = $tw_k); its moments"
    echo "   build up over the erosion history and prop up the eroded skeleton. With the twist off or capped,"
    echo "   the same extraction loop at Π × 1000 compacted by 9-11 % by i = 5 (README, Status item 1)."
  fi
  echo "2. **Rattlers.** $(pct "$rattlers") of the fines' mass against 38 %: the narrow PSD (and the"
  echo "   density needed for a 37.5° peak) leave fewer fines unloaded; the fine-tail PSD already raises"
  echo "   the share from 16-19 % (linear PSD) to about 24 % (data/paper/calibration.md). Fewer rattlers"
  echo "   mean less mass eroded in group 1 (M_e/M0 $(pct "$me_low") against ≥ 25 %), a smaller porosity"
  echo "   rise and so a smaller loss of peak strength than the paper's 37.5° → 30.2°."
  zm_list=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "Zm") z = i; if ($i == "porosity") q = i } next }
                    { printf "%s%s %.3g (n = %.3f)", (NR > 2 ? ", " : ""), $1, $z, $q }' "$R/micro_coordination.csv")
  echo "3. **What to compare beyond the numbers above.** Zm at the isotropic state: $zm_list"
  echo "   (paper: group 1 keeps NE's Zm although looser, Fig. 14). Slab porosity at $g9: $slab_n (paper:"
  echo "   almost identical slabs)."
  if [ "$have_tx" = 1 ]; then
    echo "   Secant stiffness at ε_a = 0.5 % (MPa): $(awk -F, 'NR > 1 { printf "%s%s %s", (NR > 2 ? ", " : ""), $1, $2 }' "$R/fig15_stiffness.csv")"
    echo "   (paper: eroded samples keep NE's initial stiffness, LS is softer)."
  fi
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "report: $out"
