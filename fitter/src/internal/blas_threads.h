// Private: OpenBLAS's own thread count, switched to one while our own
// workers call BLAS (each worker then runs single-threaded kernels, and a
// result does not depend on how many of them run at once). The setting is
// process-wide: the outermost guard sets it and restores it; nested guards
// (saving 1) do nothing.
#pragma once

extern "C" {
int openblas_get_num_threads(void);
void openblas_set_num_threads(int);
}

namespace hshfit::internal {

class SingleThreadedBlas {
 public:
  SingleThreadedBlas() : saved_(openblas_get_num_threads()) {
    if (saved_ != 1) openblas_set_num_threads(1);
  }
  ~SingleThreadedBlas() {
    if (saved_ != 1) openblas_set_num_threads(saved_);
  }
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  int saved_;
};

}  // namespace hshfit::internal
