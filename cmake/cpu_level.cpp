// Prints the highest x86-64 level (v2, v3 or v4) that this machine runs, for the build's
// default -march (CMakeLists.txt): a build is for the machine it is made on.
#include <cstdio>

int main() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) std::puts("x86-64-v4");
  else if (__builtin_cpu_supports("x86-64-v3")) std::puts("x86-64-v3");
  else std::puts("x86-64-v2");
  return 0;
}
