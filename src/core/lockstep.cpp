#include "lockstep.hpp"

#include <boost/context/fiber.hpp>

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <new>
#include <stdexcept>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#define LEVYSIM_ASAN_FIBERS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#include <sanitizer/common_interface_defs.h>
#define LEVYSIM_ASAN_FIBERS 1
#endif
#endif

namespace levysim::detail {

namespace ctx = boost::context;

namespace {
// A stack for boost::context of a fixed size (untouched pages cost nothing), its lowest
// page a guard: an overflow faults instead of writing over the heap. It reports its
// lowest usable address for AddressSanitizer's annotations.
struct GuardedStack {
  std::size_t size;  // usable bytes, a multiple of the page size
  void** bottom;
  static std::size_t page() { return static_cast<std::size_t>(sysconf(_SC_PAGESIZE)); }
  ctx::stack_context allocate() {
    void* p =
        mmap(nullptr, size + page(), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    if (mprotect(p, page(), PROT_NONE) != 0) {
      munmap(p, size + page());
      throw std::bad_alloc();
    }
    *bottom = static_cast<char*>(p) + page();
    ctx::stack_context sc;
    sc.size = size;
    sc.sp = static_cast<char*>(p) + page() + size;  // stacks grow down
    return sc;
  }
  void deallocate(ctx::stack_context& sc) noexcept {
    munmap(static_cast<char*>(sc.sp) - sc.size - page(), sc.size + page());
  }
};

// Thrown from sync() into the routines still running once another has thrown: each unwinds
// at once (its objects destroyed) instead of running on with no steps taken.
struct Unwind {};
}  // namespace

struct Lockstep::Routine {
  std::function<void()> body;
  ctx::fiber fiber;  // the suspended routine; empty once it has ended
  ctx::fiber main;   // inside the routine: the scheduler, to go back to
  void* bottom = nullptr;
  bool started = false;
  bool waiting = false;        // in sync()
  void* fake_stack = nullptr;  // AddressSanitizer's, while switched away
};

Lockstep::Lockstep(std::size_t stack_bytes) {
  const auto page = GuardedStack::page();
  stack_bytes_ = (std::max(stack_bytes, 16 * page) + page - 1) / page * page;
}

Lockstep::~Lockstep() = default;

void Lockstep::add(std::function<void()> body) {
  auto r = std::make_unique<Routine>();
  r->body = std::move(body);
  routines_.push_back(std::move(r));
}

void Lockstep::enter(Routine& r) {
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(nullptr, &main_bottom_, &main_size_);
#endif
  try {
    r.body();
  } catch (const ctx::detail::forced_unwind&) {
    throw;  // boost unwinding a fiber destroyed while suspended: never ours to keep
  } catch (const Unwind&) {
    // Another routine's error ends this one; that error is rethrown by run().
  } catch (...) {
    if (!error_) error_ = std::current_exception();
    halted_ = true;
  }
#ifdef LEVYSIM_ASAN_FIBERS
  // This stack is finished with: nullptr tells AddressSanitizer so.
  __sanitizer_start_switch_fiber(nullptr, main_bottom_, main_size_);
#endif
}

void Lockstep::resume(Routine& r) {
  current_ = &r;
  if (!r.started) {
    r.started = true;
    r.fiber = ctx::fiber(std::allocator_arg, GuardedStack{stack_bytes_, &r.bottom},
                         [this, &r](ctx::fiber&& scheduler) {
                           r.main = std::move(scheduler);
                           enter(r);
                           return std::move(r.main);
                         });
  }
#ifdef LEVYSIM_ASAN_FIBERS
  void* fake = nullptr;
  __sanitizer_start_switch_fiber(&fake, r.bottom, stack_bytes_);
#endif
  r.fiber = std::move(r.fiber).resume();
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(fake, &main_bottom_, &main_size_);
#endif
  current_ = nullptr;
}

void Lockstep::yield_to_scheduler() {
  Routine& r = *current_;
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_start_switch_fiber(&r.fake_stack, main_bottom_, main_size_);
#endif
  r.main = std::move(r.main).resume();
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(r.fake_stack, &main_bottom_, &main_size_);
#endif
}

bool Lockstep::sync() {
  if (!current_) throw std::logic_error("levysim bug: Lockstep::sync() outside a routine");
  if (error_) throw Unwind{};
  if (halted_) return false;
  current_->waiting = true;
  yield_to_scheduler();
  if (error_) throw Unwind{};
  return stepped_;
}

void Lockstep::run(const std::function<void()>& step) {
  // The first round: each routine runs to its first sync() (or its end).
  for (auto& r : routines_) resume(*r);
  for (;;) {
    bool any = false;
    for (auto& r : routines_) any = any || r->waiting;
    if (!any) break;
    stepped_ = false;
    if (!halted_) {
      try {
        step();
        stepped_ = true;
      } catch (...) {
        if (!error_) error_ = std::current_exception();
        halted_ = true;
      }
    }
    for (auto& r : routines_)
      if (r->waiting) {
        r->waiting = false;
        resume(*r);
      }
  }
  if (error_) std::rethrow_exception(error_);
}

}  // namespace levysim::detail
