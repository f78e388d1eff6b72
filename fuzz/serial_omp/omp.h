// The OpenMP functions the core calls, for the fuzz build: clang's own omp.h comes with libomp,
// which install_deps.sh does not install, and GCC's uses attributes clang 14 refuses. The fuzz
// build compiles without -fopenmp (every parallel region runs on one thread) and links these from
// GCC's libgomp, whose C ABI they match.
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

int omp_get_max_threads(void);
int omp_get_num_procs(void);
int omp_get_num_threads(void);
int omp_get_thread_num(void);
int omp_in_parallel(void);
void omp_set_num_threads(int);

#ifdef __cplusplus
}
#endif
