// The one ioctl wrapper of the V4L2 code (private to drivers/src): retried when a signal
// interrupts it, as every V4L2 call must be.
#pragma once

#include <sys/ioctl.h>

#include <cerrno>

namespace fs::drivers {

inline int Xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

}  // namespace fs::drivers
