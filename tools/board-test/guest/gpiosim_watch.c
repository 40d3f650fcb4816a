// gpiosim_watch: watches gpio-sim lines from the simulator side (sysfs sim_gpioN/value, what
// the consumer drives) and prints every change with its CLOCK_MONOTONIC time, so the board test
// sees what the tactor lines really did, not what fingersight says it did.
//   gpiosim_watch now                 print CLOCK_MONOTONIC in microseconds
//   gpiosim_watch SIMDIR LINE...      poll SIMDIR/sim_gpioLINE/value every 500 us until SIGTERM;
//                                     prints "t_us line value" for the initial state and each edge
//   gpiosim_watch wait-on S SIMDIR LINE...   as soon as any line reads 1 (polled every 500 us)
//                                     print the time, as `now` does, and exit 0; exit 1 after S
//                                     seconds. A shell loop takes tens of ms under emulation, a
//                                     pulse lasts 90
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop = 0;
static void OnSignal(int sig) { (void)sig; stop = 1; }

static long long NowUs(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (long long)t.tv_sec * 1000000 + t.tv_nsec / 1000;
}

int main(int argc, char** argv) {
  if (argc == 2 && strcmp(argv[1], "now") == 0) {
    printf("%lld\n", NowUs());
    return 0;
  }
  long long wait_until = 0;  // wait-on: the deadline; 0 when watching
  if (argc >= 5 && strcmp(argv[1], "wait-on") == 0) {
    wait_until = NowUs() + atoll(argv[2]) * 1000000;
    argv += 2;
    argc -= 2;
  }
  if (argc < 3 || argc > 34) {
    fprintf(stderr, "usage: gpiosim_watch now | SIMDIR LINE... | wait-on S SIMDIR LINE...\n");
    return 2;
  }
  int n = argc - 2;
  int fd[32];
  int line[32];
  int last[32];
  for (int i = 0; i < n; ++i) {
    char path[512];
    line[i] = atoi(argv[i + 2]);
    snprintf(path, sizeof path, "%s/sim_gpio%d/value", argv[1], line[i]);
    fd[i] = open(path, O_RDONLY);
    if (fd[i] < 0) {
      perror(path);
      return 1;
    }
    last[i] = -1;
  }
  signal(SIGTERM, OnSignal);
  signal(SIGINT, OnSignal);
  setvbuf(stdout, NULL, _IOLBF, 0);
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!stop) {
    for (int i = 0; i < n; ++i) {
      char c = '?';
      if (pread(fd[i], &c, 1, 0) != 1) continue;
      const int v = c == '1';
      if (wait_until != 0 && v) {
        printf("%lld\n", NowUs());
        return 0;
      }
      if (wait_until != 0) continue;
      if (v != last[i]) {
        printf("%lld %d %d\n", NowUs(), line[i], v);
        last[i] = v;
      }
    }
    next.tv_nsec += 500000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    if (wait_until != 0 && NowUs() > wait_until) return 1;
  }
  return 0;
}
