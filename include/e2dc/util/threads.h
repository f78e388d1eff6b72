// One switch for the number of threads the core uses: Eigen's matrix products and the row loops.
#pragma once

namespace e2dc {

// n <= 0 (the `threads: auto` setting) means the machine's cores.
void setThreads(int n);
int threads();
int hardwareThreads();

}  // namespace e2dc
