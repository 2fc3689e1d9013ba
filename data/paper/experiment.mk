# Pipeline settings of the paper's experiment (see pipelines/suffusion.mk): the paper's schedule
# (0.05 steps below 0.2, 0.2 steps to 3, 0.5 steps above) up to i = 5; repeat until nothing erodes.
I_MAX := 5
MAX_REPETITIONS := 10
FIG3_GRADIENT := 1.2
