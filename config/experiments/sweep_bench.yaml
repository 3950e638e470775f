# The sweep of the engines' benchmark (test/bench/sweep_overhead.py, docs/benchmarks.md): the smoke
# suite's three trials (SC Only, SC to CA, Hybrid; a launch each) at two speeds of the simulated user.
name: sweep_bench
suite: smoke
sampling: grid
parameters:
  sim_input/speed: [0.1, 0.12]
