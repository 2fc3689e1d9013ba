# Pipeline settings of the default experiment (make variables; see pipelines/suffusion.mk).
GRADIENTS := 0.40 1.00 1.60
MAX_REPETITIONS := 5
FIG3_GRADIENT := 1.0
FIG3_CYCLES := 100 300 1000 3000 10000
