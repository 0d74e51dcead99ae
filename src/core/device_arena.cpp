#include "core/device_arena.hpp"

#include <execinfo.h>
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace winnow::device_arena {

namespace {

// Huge pages: mprotect's cost grows with the mapped page-table entries, and
// 2 MiB pages cut them 512-fold (an open/close pair over 64 MiB of touched
// memory: 3.5 ms with 4 KiB pages, 36 us with 2 MiB pages, measured here).
constexpr std::size_t kAlign = std::size_t(2) << 20;
constexpr int kMinClass = 6;  // 64-byte blocks at least, as the other back end aligns
constexpr int kClasses = 48;

struct Arena {
  std::mutex mutex;
  char* base = nullptr;
  std::size_t reserved = 0;
  std::size_t high = 0;      // bytes handed out from the bump pointer
  int key = -1;              // protection key, or -1: mprotect
  int all_depth = 0;         // open_all() nesting (and open_thread() without keys)
  std::size_t open_len = 0;  // bytes open to every thread
  std::vector<char*> free_blocks[kClasses];
  std::unordered_map<const void*, int> live;  // block -> size class
};

thread_local int thread_depth = 0;

Arena& arena();

int size_class(std::size_t bytes) {
  int c = kMinClass;
  while ((std::size_t(1) << c) < bytes) ++c;
  return c;
}

std::size_t round_up(std::size_t v, std::size_t a) { return (v + a - 1) / a * a; }

void write_str(const char* s) {
  const ssize_t unused = write(STDERR_FILENO, s, std::strlen(s));
  (void)unused;
}

void write_hex(std::uintptr_t v) {
  char buf[19];
  buf[0] = '0';
  buf[1] = 'x';
  for (int k = 0; k < 16; ++k) buf[2 + k] = "0123456789abcdef"[(v >> (60 - 4 * k)) & 0xF];
  buf[18] = '\0';
  write_str(buf);
}

struct sigaction previous_segv;

// Async-signal-safe report of a host touch, then the default action (the
// fault repeats when the handler returns and ends the process).
void on_segv(int sig, siginfo_t* info, void* context) {
  Arena& a = arena();
  const char* addr = static_cast<const char*>(info->si_addr);
  if (a.base && addr >= a.base && addr < a.base + a.reserved) {
    write_str("winnow device check: host code touched device memory outside a kernel (address ");
    write_hex(reinterpret_cast<std::uintptr_t>(addr));
    write_str("). On a GPU this read or write crashes or returns garbage: copy the data with "
              "DeviceArray::to_host()/assign() or move the access into a parallel_for kernel.\nbacktrace:\n");
    void* frames[48];
    const int n = backtrace(frames, 48);
    backtrace_symbols_fd(frames, n, STDERR_FILENO);
    signal(SIGSEGV, SIG_DFL);
    return;
  }
  // Not ours: hand it on as if we had never been installed.
  if (previous_segv.sa_flags & SA_SIGINFO) {
    if (previous_segv.sa_sigaction) previous_segv.sa_sigaction(sig, info, context);
    return;
  }
  if (previous_segv.sa_handler == SIG_IGN) return;
  if (previous_segv.sa_handler != SIG_DFL && previous_segv.sa_handler) {
    previous_segv.sa_handler(sig);
    return;
  }
  signal(SIGSEGV, SIG_DFL);
}

std::size_t reservation_bytes() {
  std::size_t gib = 64;
  if (const char* e = std::getenv("WINNOW_DEVICE_ARENA_GIB")) {
    const long v = std::strtol(e, nullptr, 10);
    if (v > 0) gib = std::size_t(v);
  }
  return gib << 30;
}

bool env_set(const char* name) {
  const char* e = std::getenv(name);
  return e && *e && std::strcmp(e, "0") != 0;
}

[[noreturn]] void fail(const char* what) {
  throw std::runtime_error(std::string("device check: ") + what + " failed: " + std::strerror(errno));
}

Arena& arena() {
  static Arena* a = [] {
    auto* made = new Arena;  // never destroyed: blocks may be freed during static destruction
    const std::size_t want = reservation_bytes();
    void* raw = mmap(nullptr, want + kAlign, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (raw == MAP_FAILED)
      throw std::runtime_error("device check: cannot reserve " + std::to_string(want >> 30) +
                               " GiB of address space for the device arena (set WINNOW_DEVICE_ARENA_GIB lower)");
    made->base = reinterpret_cast<char*>(round_up(reinterpret_cast<std::uintptr_t>(raw), kAlign));
    made->reserved = want;
    madvise(made->base, made->reserved, MADV_HUGEPAGE);
    if (!env_set("WINNOW_DEVICE_CHECK_MPROTECT")) {
      // Threads start with a new key's access disabled (Linux's default
      // PKRU denies every key but 0), so OpenMP workers need no setup.
      made->key = pkey_alloc(0, PKEY_DISABLE_ACCESS);
      if (made->key >= 0 && pkey_mprotect(made->base, made->reserved, PROT_READ | PROT_WRITE, made->key) != 0) {
        pkey_free(made->key);
        made->key = -1;
      }
    }
    struct sigaction sa {};
    sa.sa_sigaction = on_segv;
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGSEGV, &sa, &previous_segv);
    return made;
  }();
  return *a;
}

// Opens [open_len, want) to every thread (or closes all of it, want = 0):
// without keys by page protection, with keys by handing the pages the
// default key 0, which every thread may use.
void set_open_to_all(Arena& a, std::size_t want) {
  if (want > a.open_len) {
    const int r = a.key >= 0 ? pkey_mprotect(a.base + a.open_len, want - a.open_len, PROT_READ | PROT_WRITE, 0)
                             : mprotect(a.base + a.open_len, want - a.open_len, PROT_READ | PROT_WRITE);
    if (r != 0) fail("opening the arena");
  } else if (want == 0 && a.open_len) {
    const int r = a.key >= 0 ? pkey_mprotect(a.base, a.open_len, PROT_READ | PROT_WRITE, a.key)
                             : mprotect(a.base, a.open_len, PROT_NONE);
    if (r != 0) fail("closing the arena");
  }
  a.open_len = want;
}

}  // namespace

void* allocate(std::size_t bytes) {
  Arena& a = arena();
  const int c = size_class(bytes);
  if (c >= kClasses) throw std::bad_alloc();
  std::lock_guard<std::mutex> lock(a.mutex);
  char* p = nullptr;
  if (!a.free_blocks[c].empty()) {
    p = a.free_blocks[c].back();
    a.free_blocks[c].pop_back();
  } else {
    const std::size_t size = std::size_t(1) << c;
    const std::size_t start = round_up(a.high, size < kAlign ? size : kAlign);
    if (start + size > a.reserved) throw std::bad_alloc();
    p = a.base + start;
    a.high = start + size;
    // Grown while open to all: the running work may use the new block.
    if (a.all_depth > 0) set_open_to_all(a, round_up(a.high, kAlign));
  }
  a.live.emplace(p, c);
  return p;
}

void release(void* p) noexcept {
  if (!p) return;
  Arena& a = arena();
  std::lock_guard<std::mutex> lock(a.mutex);
  const auto it = a.live.find(p);
  if (it == a.live.end()) return;
  a.free_blocks[it->second].push_back(static_cast<char*>(p));
  a.live.erase(it);
}

void open_all() {
  Arena& a = arena();
  std::lock_guard<std::mutex> lock(a.mutex);
  if (a.all_depth++ == 0) set_open_to_all(a, round_up(a.high, kAlign));
}

void close_all() noexcept {
  Arena& a = arena();
  std::lock_guard<std::mutex> lock(a.mutex);
  if (a.all_depth > 0 && --a.all_depth == 0) {
    try {
      set_open_to_all(a, 0);
    } catch (...) {
      std::abort();  // protection cannot be restored: the check would be void
    }
  }
}

void open_thread() {
  Arena& a = arena();
  if (a.key < 0) return open_all();
  if (thread_depth++ == 0 && pkey_set(a.key, 0) != 0) fail("pkey_set");
}

void close_thread() noexcept {
  Arena& a = arena();
  if (a.key < 0) return close_all();
  if (thread_depth > 0 && --thread_depth == 0) pkey_set(a.key, PKEY_DISABLE_ACCESS);
}

bool contains(const void* p) noexcept {
  Arena& a = arena();
  const char* c = static_cast<const char*>(p);
  return c >= a.base && c < a.base + a.reserved;
}

const char* mechanism() { return arena().key >= 0 ? "protection keys" : "mprotect"; }

}  // namespace winnow::device_arena
