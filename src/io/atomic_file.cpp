#include "trussseg/io/atomic_file.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <fstream>
#include <random>
#include <string>
#include <system_error>

#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

constexpr const char* kTmpMark = ".tmp-";

// Unique per process and call, so parallel writers of the same output never share a temporary.
// The pid comes first: remove_stale_temporaries() removes a temporary only once its writer is gone.
std::filesystem::path temporary_sibling(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  static const unsigned salt = std::random_device{}();
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on chained operator+ of strings.
  std::string name = ".";
  name += path.filename().string();
  name += kTmpMark;
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(salt);
  name += '-';
  name += std::to_string(counter++);
  return path.parent_path() / name;
}

void remove_quietly(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

bool process_alive(long pid) {
  if (pid <= 0) return true;  // unknown: keep the file
  return ::kill(pid_t(pid), 0) == 0 || errno != ESRCH;
}

}  // namespace

// Where the bytes go: `path` itself, or, when it is a symbolic link, the file it points to (as
// `cp` does), so that the rename replaces the target and the link stays. An existing output that
// is not a regular file (a device such as /dev/null, a FIFO, a socket) is refused: renaming onto
// it would replace the node itself.
std::filesystem::path output_target(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path target = path;
  const auto link_status = std::filesystem::symlink_status(path, ec);
  if (std::filesystem::is_symlink(link_status)) {
    target = std::filesystem::weakly_canonical(path, ec);
    if (ec) throw InputError(path.string() + ": cannot follow the symbolic link (" + ec.message() + ")");
  }
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) {
    if (errno == ELOOP) throw InputError(path.string() + ": too many levels of symbolic links (a link loop?)");
    return target;  // a new file (or a link to one)
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path.string() + ": is a directory");
  if (!S_ISREG(st.st_mode))
    throw InputError(path.string() + ": exists and is not a regular file (a device, FIFO or socket); not replaced");
  return target;
}

void write_named_file_atomically(const std::filesystem::path& path,
                                 const std::function<void(const std::filesystem::path&)>& fill) {
  if (path.empty() || !path.has_filename()) throw InputError("'" + path.string() + "': not a file name");
  const std::filesystem::path target = output_target(path);
  const std::filesystem::path tmp = temporary_sibling(target);
  try {
    fill(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec) throw InputError(path.string() + ": cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& fill) {
  write_named_file_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot write (directory missing or not writable)");
    fill(out);
    out.flush();
    if (!out.good()) throw InputError(path.string() + ": write failed (disk full?)");
    out.close();
    if (out.fail()) throw InputError(path.string() + ": write failed (disk full?)");
  });
}

std::size_t remove_stale_temporaries(const std::filesystem::path& dir,
                                     const std::function<bool(const std::string&)>& owns) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto mark = name.rfind(kTmpMark);
    if (name.size() < 2 || name[0] != '.' || mark == std::string::npos || mark < 2) continue;
    long pid = 0;
    const char* begin = name.data() + mark + std::char_traits<char>::length(kTmpMark);
    const auto r = std::from_chars(begin, name.data() + name.size(), pid);
    if (r.ec != std::errc() || r.ptr == begin || *r.ptr != '-') continue;  // not .NAME.tmp-PID-SALT-N
    std::error_code type_ec;
    const bool directory = entry.is_directory(type_ec);
    if ((!directory && !entry.is_regular_file(type_ec)) || entry.is_symlink(type_ec)) continue;
    if (owns && !owns(name.substr(1, mark - 1))) continue;
    if (process_alive(pid)) continue;
    std::error_code rm;
    if (directory ? std::filesystem::remove_all(entry.path(), rm) > 0 : std::filesystem::remove(entry.path(), rm)) ++removed;
  }
  return removed;
}

}  // namespace trussseg
