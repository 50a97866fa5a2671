// hurdle_bench_walking: planning and the control cycle (registered in bench_walking_cycle.cpp).

#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
