/* The examples' clocks, for progress lines and benchmarks. */
#ifndef EXAMPLES_CLOCK_H
#define EXAMPLES_CLOCK_H

/* Wall-clock seconds (monotonic). */
double ex_now(void);

/* CPU seconds of this process: steadier than wall time on a shared machine,
 * so the benchmarks compare variants with it. */
double ex_cpu(void);

#endif
