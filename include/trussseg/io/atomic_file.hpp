#pragma once
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace trussseg {

/// Writes a file through `fill` into a temporary sibling and renames it onto `path` only when
/// `fill` returned and the stream is good, so readers never see a half-written file and an
/// interrupted run leaves at most a stray temporary (named `.NAME.tmp-*`), never a corrupt output.
/// Throws InputError naming `path` if the directory is not writable.
///
/// An existing `path` that is a symbolic link is written through, as `cp` does: the temporary is a
/// sibling of the link's target and replaces the target, the link stays. An existing `path` that is
/// not a regular file (a device such as /dev/null, a FIFO, a socket) is refused, since the rename
/// would replace the node itself.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& fill);

/// The same for writers that open the file themselves (rosbag): `fill` writes the temporary file it
/// is given (a path that does not exist yet); whatever `fill` throws removes it and propagates.
void write_named_file_atomically(const std::filesystem::path& path,
                                 const std::function<void(const std::filesystem::path& temporary)>& fill);

/// The file write_file_atomically(path) replaces: `path`, or the target of the symbolic link `path`.
/// Throws InputError for a path it would refuse (a directory, a device, FIFO or socket, a link
/// loop), so that a tool can refuse its output before the work that produces it.
std::filesystem::path output_target(const std::filesystem::path& path);

/// Removes the temporaries that write_file_atomically() left in `dir` (killed writers): only files
/// named `.NAME.tmp-PID-*` whose writer PID no longer runs and, if `owns` is given, whose NAME it
/// accepts. A directory of such a name (a killed tool's scratch folder, trussseg_bag's scans) is
/// removed whole; a symbolic link never. Another writer's temporary in flight is never touched.
/// Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir,
                                     const std::function<bool(const std::string&)>& owns = {});

}  // namespace trussseg
