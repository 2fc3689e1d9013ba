#!/usr/bin/env bash
# One row of the calibration table (pipelines/calibrate.mk) from the analyse outputs of one case:
#   calibrate_row.sh CF ETA coordination.csv strength.csv
#   calibrate_row.sh --header        the table's header line (its one definition)
# Columns are read by name from each CSV's header (pipelines/csv.sh col), so a reordering of
# analyse's columns is harmless; the table's columns are the two lists below, in this order.
set -euo pipefail
source "$(dirname "$0")/csv.sh"  # col
FROM_COORDINATION=(porosity rattler_fines_mass_share Zm)
FROM_STRENGTH=(peak_friction_angle_deg large_strain_q_over_p critical_porosity)
if [ "${1:-}" = --header ]; then
  (IFS=,; echo "compaction_friction_deg,rolling_friction,${FROM_COORDINATION[*]},${FROM_STRENGTH[*]}")
  exit 0
fi
row="$1,$2"
for c in "${FROM_COORDINATION[@]}"; do row="$row,$(col "$3" "$c")"; done
for c in "${FROM_STRENGTH[@]}"; do row="$row,$(col "$4" "$c")"; done
echo "$row"
