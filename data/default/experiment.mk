# Pipeline settings of the default experiment (make variables; see pipelines/suffusion.mk and
# pipelines/seeds.mk): a schedule that spans both of the paper's groups (i <= 1 and i > 1), finer
# around i ~ 1; each gradient repeated until an extraction erodes nothing, at most 10 times (the
# paper's rule, with a cap); three packing seeds run in parallel (make -j2);
# triaxial tests on NE and on the final states of i = 1 (group 1) and i = 5 (group 2).
GRADIENTS := 0.40 0.80 1.00 1.20 1.60 2.00 3.00 5.00
MAX_REPETITIONS := 10
SEEDS := 1 2 3
TRIAXIAL_GRADIENTS := 1.00 5.00
FIG3_GRADIENT := 1.0
FIG3_CYCLES := 100 300 1000 3000 10000
