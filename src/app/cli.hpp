#pragma once
// The command line, as a function of the library: the granseg executable
// (src/granseg_main.cpp) is this and nothing more, so that it runs whichever build of
// the library the dynamic loader picks for the CPU.
namespace granseg {

__attribute__((visibility("default"))) int cli_main(int argc, char** argv);

}  // namespace granseg
