#include "firmware/configio/params_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "firmware/configio/toml_doc.hpp"

namespace firmware::config {

namespace {
constexpr std::size_t kMaxParamsBytes =
    64u * 1024;  // ~80 lines of a few dozen bytes: far above any real file

std::string cut(const std::string& s) {  // a hostile line stays readable in the message
  return s.size() > 40 ? s.substr(0, 40) + "…" : s;
}

bool write_all(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}
}  // namespace

int load_params_file(const std::string& path, link::ParamStore& store) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 && errno == ENOENT) return 0;
  const std::string text = read_input_file(path, kMaxParamsBytes);
  std::istringstream in(text);
  std::string line;
  std::array<bool, link::kParamCount> seen{};
  int set = 0;
  for (int no = 1; std::getline(in, line); ++no) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    std::string name, value, extra;
    if (!(ls >> name)) continue;  // blank or comment
    const std::string where = path + ":" + std::to_string(no) + ": ";
    if (!(ls >> value) || (ls >> extra))
      throw ConfigError(where + "'" + cut(line) + "': expected NAME VALUE");
    link::Param p{};
    if (!link::find_param(name.c_str(), name.size(), p))
      throw ConfigError(where + cut(name) + " = " + cut(value) + ": unknown parameter");
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0')
      throw ConfigError(where + name + " = " + cut(value) + ": not a number");
    if (errno == ERANGE) throw ConfigError(where + name + " = " + cut(value) + ": beyond a float's range");
    char why[64];
    if (!link::check_param(p, v, why, sizeof why))
      throw ConfigError(where + name + " = " + value + ": " + why);
    if (seen[static_cast<std::size_t>(p)]) throw ConfigError(where + name + " = " + value + ": given twice");
    seen[static_cast<std::size_t>(p)] = true;
    // Start-up, disarmed: a structural value is taken too (it is what the next start was asked to use).
    if (!store.set(p, v, /*armed=*/false, why, sizeof why))
      throw ConfigError(where + name + " = " + value + ": " + why);
    ++set;
  }
  return set;
}

bool save_params_file(const std::string& path, const link::ParamStore& store, std::string& why) {
  std::string text = "# rovctl parameters changed from the configuration (docs/pilot.md); NAME VALUE\n";
  for (std::size_t i = 0; i < link::kParamCount; ++i) {
    const auto p = static_cast<link::Param>(i);
    const float v = store.get(p);
    if (v == store.base(p)) continue;
    char line[64];
    std::snprintf(line, sizeof line, "%s %.9g\n", link::param_info(p).name.data(), static_cast<double>(v));
    text += line;
  }
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    why = "cannot write " + tmp + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = write_all(fd, text) && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    why = "cannot write " + path + ": " + std::strerror(ok ? errno : err);
    ::unlink(tmp.c_str());
    return false;
  }
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    (void)::fsync(dfd);  // the rename itself reaches the disk
    ::close(dfd);
  }
  return true;
}

}  // namespace firmware::config
