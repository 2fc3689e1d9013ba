# Pipeline settings of the paper's experiment (see pipelines/suffusion.mk and pipelines/seeds.mk):
# the paper's schedule (0.05 steps below 0.2, 0.2 steps to 3, 0.5 steps above) up to i = 5, repeated
# until nothing erodes; three packing seeds; triaxial tests on NE and on the final states of i = 1
# (group 1), 2 and 5 (group 2); the loose sample LS (pipelines/loose.mk) on the first seed.
GRADIENTS := 0.05 0.10 0.15 0.20 0.40 0.60 0.80 1.00 1.20 1.40 1.60 1.80 2.00 2.20 2.40 2.60 2.80 3.00 \
  3.50 4.00 4.50 5.00
MAX_REPETITIONS := 10
# An extraction that erodes at most 0.1 % of M0 also ends its gradient, as in data/default: at
# 10,000 particles some particle nearly always erodes, so "until nothing erodes" alone ran 10
# extractions at nearly every gradient (pipelines/suffusion.mk, STOP_FRACTION; session 15's probe
# to i = 3: a third of the extractions, onsets 0.6 and 0.4 against 0.4 and 0.4).
STOP_FRACTION := 0.001
SEEDS := 1 2 3
TRIAXIAL_GRADIENTS := 1.00 2.00 5.00
FIG3_GRADIENT := 1.2
