#pragma once
// ::ioctl as a plain function: the Linux bus classes call the kernel through a function pointer (IoctlFn) so
// that a test can stand in for it, and this is their default.
#include <sys/ioctl.h>

namespace platform {

inline int system_ioctl(int fd, unsigned long request, void* arg) {
  return ::ioctl(fd, request, arg);
}

}  // namespace platform
