// An LD_PRELOAD shim for the fault-injection test: it counts the writes a process makes to
// regular files (write, pwrite, writev, sendfile, copy_file_range: what libstdc++'s streams
// and std::filesystem::copy_file end in; fwrite, which OpenImageIO's writers call and whose
// own writes glibc makes internally), the fsyncs of files and the renames, and makes the
// N-th fail.
//   APLOD_FAIL_WRITE=N     the N-th such write (from 1) returns -1 with errno ENOSPC (or
//                          APLOD_FAIL_ERRNO=EIO); 0 or unset: none fails
//   APLOD_WRITE_COUNT=F    at exit, the number of such writes is written to file F
// Standard output and error are never counted (fds 0-2).
#include <dlfcn.h>
#include <sys/sendfile.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

std::atomic<long> writes{0};
long fail_at = 0;
int fail_errno = ENOSPC;
bool finished = false;

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

// Whether this write to `fd` is the one to fail (and counts it where it is to a file).
bool failNow(int fd) {
  if (finished || fd <= 2) return false;
  struct stat s {};
  if (fstat(fd, &s) != 0 || !S_ISREG(s.st_mode)) return false;
  const long n = ++writes;
  if (fail_at > 0 && n == fail_at) {
    errno = fail_errno;
    return true;
  }
  return false;
}

// The same for an operation on no file descriptor (a rename).
bool failOperation() {
  if (finished) return false;
  const long n = ++writes;
  if (fail_at > 0 && n == fail_at) {
    errno = fail_errno;
    return true;
  }
  return false;
}

__attribute__((constructor)) void start() {
  if (const char* n = std::getenv("APLOD_FAIL_WRITE")) fail_at = std::atol(n);
  if (const char* e = std::getenv("APLOD_FAIL_ERRNO"); e && std::strcmp(e, "EIO") == 0) fail_errno = EIO;
}

__attribute__((destructor)) void finish() {
  finished = true;
  if (const char* path = std::getenv("APLOD_WRITE_COUNT"))
    if (FILE* f = std::fopen(path, "w")) {
      std::fprintf(f, "%ld\n", writes.load());
      std::fclose(f);
    }
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buffer, size_t count) {
  static auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  return failNow(fd) ? -1 : real(fd, buffer, count);
}

ssize_t pwrite64(int fd, const void* buffer, size_t count, off64_t offset) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  return failNow(fd) ? -1 : real(fd, buffer, count, offset);
}

ssize_t pwrite(int fd, const void* buffer, size_t count, off_t offset) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  return failNow(fd) ? -1 : real(fd, buffer, count, offset);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
  static auto real = next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  return failNow(fd) ? -1 : real(fd, iov, count);
}

size_t fwrite(const void* buffer, size_t size, size_t count, FILE* stream) {
  static auto real = next<size_t (*)(const void*, size_t, size_t, FILE*)>("fwrite");
  return stream && failNow(fileno(stream)) ? 0 : real(buffer, size, count, stream);
}

ssize_t sendfile(int out, int in, off_t* offset, size_t count) {
  static auto real = next<ssize_t (*)(int, int, off_t*, size_t)>("sendfile");
  return failNow(out) ? -1 : real(out, in, offset, count);
}

ssize_t sendfile64(int out, int in, off64_t* offset, size_t count) {
  static auto real = next<ssize_t (*)(int, int, off64_t*, size_t)>("sendfile64");
  return failNow(out) ? -1 : real(out, in, offset, count);
}

ssize_t copy_file_range(int in, loff_t* in_offset, int out, loff_t* out_offset, size_t count, unsigned flags) {
  static auto real = next<ssize_t (*)(int, loff_t*, int, loff_t*, size_t, unsigned)>("copy_file_range");
  return failNow(out) ? -1 : real(in, in_offset, out, out_offset, count, flags);
}

int fsync(int fd) {
  static auto real = next<int (*)(int)>("fsync");
  return failNow(fd) ? -1 : real(fd);
}

int fdatasync(int fd) {
  static auto real = next<int (*)(int)>("fdatasync");
  return failNow(fd) ? -1 : real(fd);
}

// A rename counts as a write into its destination's folder.
int rename(const char* from, const char* to) {
  static auto real = next<int (*)(const char*, const char*)>("rename");
  return failOperation() ? -1 : real(from, to);
}

int renameat2(int from_dir, const char* from, int to_dir, const char* to, unsigned flags) {
  static auto real = next<int (*)(int, const char*, int, const char*, unsigned)>("renameat2");
  return failOperation() ? -1 : real(from_dir, from, to_dir, to, flags);
}

}  // extern "C"
