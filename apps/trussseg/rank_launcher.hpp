#pragma once
// train --nproc N: starts N ranks of this same command on this machine (loopback, a free port),
// each with --world-size N --rank R --master 127.0.0.1:PORT added (and --threads cores / N unless
// given); waits for all of them. When a
// rank fails, the others are stopped and the launcher exits with that rank's code (its message is
// the rank's own line).
#include <string>

namespace trussseg::cli {

/// Runs the ranks and returns the exit code: 0 when every rank succeeded. `master` empty: a free port.
int launch_local_ranks(int nproc, const std::string& master);

}  // namespace trussseg::cli
