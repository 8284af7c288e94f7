#include "app/build_info.hpp"

#include "granseg_git.hpp"  // generated at every build by cmake/git_version.cmake

namespace granseg {

const char* build_version() { return GRANSEG_VERSION; }
const char* build_commit() { return GRANSEG_GIT; }

}  // namespace granseg
