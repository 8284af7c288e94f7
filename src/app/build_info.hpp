#pragma once
// What build this is: the version and the commit its sources were at when it was built
// ("-dirty" when tracked files had changes), for run.json and --version.
namespace granseg {

const char* build_version();
const char* build_commit();

}  // namespace granseg
