#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/check.h"

namespace kinsim {
namespace {

std::atomic<unsigned> temp_counter{0};

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what) {
  throw RuntimeError(internal::Concat(path.string(), ": cannot ", what, ": ", std::strerror(errno)));
}

}  // namespace

void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path temp = path.string() + ".tmp." + std::to_string(::getpid()) + "." +
                                     std::to_string(temp_counter.fetch_add(1));
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail(temp, "create");
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      ::unlink(temp.c_str());
      Fail(temp, "write");
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    ::unlink(temp.c_str());
    Fail(temp, "close");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    ::unlink(temp.c_str());
    Fail(path, "rename into place");
  }
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  KINSIM_THROW_UNLESS(in.good(), path.string(), ": cannot read file");
  std::ostringstream os;
  os << in.rdbuf();
  KINSIM_THROW_UNLESS(!in.bad(), path.string(), ": read error");
  return os.str();
}

}  // namespace kinsim
