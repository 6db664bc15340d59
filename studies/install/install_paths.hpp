#pragma once
// Where an installed lotus finds its files. `cmake --install BUILD --prefix P` puts the command
// line in P/bin/lotus, the Python module in P/lib/python3/dist-packages/lotus, the data files in
// P/share/lotus/data and the plot scripts in P/share/lotus/studies (CMakeLists.txt, studies/
// CMakeLists.txt). The prefix is known only at install time, so the running program looks for
// share/lotus beside the file it was loaded from: from the executable (/proc/self/exe) or from the
// shared object that holds this code (the Python module), each parent folder in turn. A build-tree
// program finds none and uses the source tree's folders compiled in (or $LOTUS_DATA_DIR,
// $LOTUS_SCRIPTS_DIR, which override both).
#include <optional>
#include <string>

namespace lotus::studies {

/// P/share/lotus of the installation this program or module was loaded from; nullopt when it runs
/// from a build tree (no share/lotus/data above it).
std::optional<std::string> installed_share_dir();

}  // namespace lotus::studies
