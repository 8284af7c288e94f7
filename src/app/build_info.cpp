#include "app/build_info.hpp"

#include "granseg_git.hpp"  // generated at every build by cmake/git_version.cmake

namespace granseg {

const char* build_version() { return GRANSEG_VERSION; }
const char* build_commit() { return GRANSEG_GIT; }

const char* build_kernels() {
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
  return "x86-64-v4 (AVX-512)";
#elif defined(__AVX2__)
  return "x86-64-v3 (AVX2)";
#elif defined(__x86_64__) && defined(__SSE4_2__)
  return "x86-64-v2 (SSE4.2)";
#elif defined(__x86_64__)
  return "x86-64";
#else
  return "generic";
#endif
}

}  // namespace granseg
