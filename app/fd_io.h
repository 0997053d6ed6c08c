// Whole reads and writes on pipes and files, retried on EINTR and short counts: the worker pool
// (worker_pool.cc) talks to its children through these.
#ifndef BRAKELAB_APP_FD_IO_H_
#define BRAKELAB_APP_FD_IO_H_

#include <cstddef>

namespace brakelab {

// Writes all n bytes; false if the descriptor fails or closes first.
bool WriteAll(int fd, const void* data, std::size_t n);

// Reads exactly n bytes; false on end of file or an error before that.
bool ReadAll(int fd, void* data, std::size_t n);

}  // namespace brakelab

#endif  // BRAKELAB_APP_FD_IO_H_
