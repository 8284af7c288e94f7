// Prints the highest x86-64 level (v2 or v3) that this machine runs, for the build's
// default -march (CMakeLists.txt): a build is for the machine it is made on.
#include <cstdio>

int main() {
  __builtin_cpu_init();
  std::puts(__builtin_cpu_supports("x86-64-v3") ? "x86-64-v3" : "x86-64-v2");
  return 0;
}
