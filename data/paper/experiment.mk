# Pipeline settings of the paper's experiment (see pipelines/suffusion.mk and pipelines/seeds.mk):
# the paper's schedule (0.05 steps below 0.2, 0.2 steps to 3, 0.5 steps above) up to i = 5, repeated
# until nothing erodes; three packing seeds; triaxial tests on NE and on the final states of i = 1
# (group 1), 2 and 5 (group 2); the loose sample LS (pipelines/loose.mk) on the first seed.
I_MAX := 5
MAX_REPETITIONS := 10
SEEDS := 1 2 3
TRIAXIAL_GRADIENTS := 1.00 2.00 5.00
FIG3_GRADIENT := 1.2
