// The granseg executable: the command line of the library (src/app/cli.cpp).
#include "app/cli.hpp"

int main(int argc, char** argv) { return granseg::cli_main(argc, argv); }
