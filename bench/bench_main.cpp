// Entry point of e2dc_bench: Google Benchmark's runner.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
