#pragma once
// What build this is: the version and the commit its sources were at when it was built
// ("-dirty" when tracked files had changes), for run.json and --version.
namespace granseg {

const char* build_version();
const char* build_commit();
// The x86-64 level this code was compiled for ("x86-64-v4 (AVX-512)", ...): in a portable
// build the dynamic loader picks the best of the library's builds for the CPU, so this is
// the level of the kernels that run.
const char* build_kernels();

}  // namespace granseg
