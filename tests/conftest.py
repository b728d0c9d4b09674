import os

# Keep BLAS single-threaded in tests: the populations are tiny and the machine has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
