#include "lockstep.hpp"

#include <ucontext.h>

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
namespace {
// The Lockstep whose routine is starting (makecontext passes only ints).
thread_local Lockstep* starting = nullptr;
}  // namespace

struct Lockstep::Context {
  ucontext_t ctx;
};

struct Lockstep::Routine {
  std::function<void()> body;
  std::unique_ptr<char[]> stack;
  ucontext_t ctx;
  bool started = false;
  bool waiting = false;  // in sync()
  bool done = false;
  void* fake_stack = nullptr;  // AddressSanitizer's, while switched away
};

Lockstep::Lockstep(std::size_t stack_bytes)
    : stack_bytes_(stack_bytes), main_(std::make_unique<Context>()) {}

Lockstep::~Lockstep() = default;

void Lockstep::add(std::function<void()> body) {
  auto r = std::make_unique<Routine>();
  r->body = std::move(body);
  routines_.push_back(std::move(r));
}

void Lockstep::entry() {
  Lockstep* self = starting;
  Routine* r = self->current_;
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(nullptr, &self->main_bottom_, &self->main_size_);
#endif
  try {
    r->body();
  } catch (...) {
    if (!self->error_) self->error_ = std::current_exception();
    self->halted_ = true;
  }
  r->done = true;
#ifdef LEVYSIM_ASAN_FIBERS
  // This stack is finished with: nullptr tells AddressSanitizer so.
  __sanitizer_start_switch_fiber(nullptr, self->main_bottom_, self->main_size_);
#endif
  // Returning follows uc_link back to the scheduler.
}

void Lockstep::resume(Routine& r) {
  current_ = &r;
  if (!r.started) {
    r.started = true;
    r.stack = std::make_unique_for_overwrite<char[]>(stack_bytes_);
    if (getcontext(&r.ctx) != 0) throw std::runtime_error("getcontext failed");
    r.ctx.uc_stack.ss_sp = r.stack.get();
    r.ctx.uc_stack.ss_size = stack_bytes_;
    r.ctx.uc_link = &main_->ctx;
    makecontext(&r.ctx, &Lockstep::entry, 0);
    starting = this;
  }
#ifdef LEVYSIM_ASAN_FIBERS
  void* fake = nullptr;
  __sanitizer_start_switch_fiber(&fake, r.stack.get(), stack_bytes_);
#endif
  if (swapcontext(&main_->ctx, &r.ctx) != 0) throw std::runtime_error("swapcontext failed");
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
  swapcontext(&r.ctx, &main_->ctx);
#ifdef LEVYSIM_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(r.fake_stack, &main_bottom_, &main_size_);
#endif
}

bool Lockstep::sync() {
  if (!current_) throw std::logic_error("levysim bug: Lockstep::sync() outside a routine");
  if (halted_) return false;
  current_->waiting = true;
  yield_to_scheduler();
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
