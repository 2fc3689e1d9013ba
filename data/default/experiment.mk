# Pipeline settings of the default experiment (make variables; see pipelines/suffusion.mk and
# pipelines/seeds.mk): the paper's gradient schedule (steps of 0.05 to 0.2, 0.2 to 3, 0.5 to 5),
# which spans both of the paper's groups (i <= 1 and i > 1); each gradient repeated until an
# extraction erodes nothing, at most 10 times (the paper's rule, with a cap); three packing seeds
# run in parallel (make -j2); triaxial tests on NE and on the final states of i = 1 (group 1) and
# i = 5 (group 2). The schedule is the paper's because the active erosion and the collapse grow
# with the number of extractions: the coarser 0.4, 0.8, 1, 1.2, 1.6, 2, 3, 5 collapsed one seed in
# three at this scale (data/paper/calibration.md, session 14).
GRADIENTS := 0.05 0.10 0.15 0.20 0.40 0.60 0.80 1.00 1.20 1.40 1.60 1.80 2.00 2.20 2.40 2.60 2.80 3.00 \
  3.50 4.00 4.50 5.00
MAX_REPETITIONS := 10
# An extraction that erodes at most 0.1 % of M0 (about two average fines of this 2,000-particle
# sample) also ends its gradient: the paper's "until nothing erodes" alone lets the number of
# extractions grow with the sample (pipelines/suffusion.mk, STOP_FRACTION; session 15: onsets 0.6,
# 0.8, 1.0 with it against 0.4, 0.6, 0.8 without, every seed collapsing by i = 5 in both).
STOP_FRACTION := 0.001
SEEDS := 1 2 3
TRIAXIAL_GRADIENTS := 1.00 5.00
FIG3_GRADIENT := 1.0
FIG3_CYCLES := 100 300 1000 3000 10000
