"""The CVT paper's family (IJNME 2007): concurrent design of a pinion-rack CVT, goal attainment and MDE."""
