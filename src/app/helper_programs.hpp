#pragma once
// Where granseg finds the programs it hands work to: its plotting scripts and the Python
// that runs them.
#include <filesystem>
#include <string>

namespace granseg {

// The folder of granseg's scripts (granseg_plot.py, paper_figures.py, sweep_plot.py):
// $GRANSEG_SCRIPTS when set; else share/granseg/scripts beside the installed library or
// executable (PREFIX/lib/... or PREFIX/bin/...); else the source tree's scripts/ (a build
// tree). InputError when none holds granseg_plot.py.
std::filesystem::path scripts_dir();

// The first folder holding `marker` of: share/granseg/SUB beside the installed library or
// executable (PREFIX/lib/... or PREFIX/bin/...), and the source tree's SOURCE_SUB (a
// build tree); empty when none does.
std::filesystem::path installed_share_dir(const std::string& sub, const std::filesystem::path& source_sub,
                                          const std::string& marker);

// The Python for the plots: $GRANSEG_PYTHON when set; else the first of python3 on PATH
// and /usr/bin/python3 that imports matplotlib. InputError when none does.
std::string plot_python();

}  // namespace granseg
