// One switch for the number of threads the core uses: Eigen's matrix products and the row loops.
#pragma once

namespace e2dc {

void setThreads(int n);
int threads();

}  // namespace e2dc
