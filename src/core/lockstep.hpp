#pragma once
// Routines run in lockstep on one thread (the members of a team of flown vehicles, which
// share one physical world): each routine runs on a stack of its own until it calls
// sync(); once every routine still running waits there, the common step runs once, and the
// routines go on, one after another in the order they were added. One thread and a fixed
// order: a run is a function of its inputs alone.
//
// The stacks are Boost.Context fibers: a member's code (the trial's state machine, the
// vehicle's move) runs unchanged, suspended between physics steps. A switch costs tens of
// nanoseconds: POSIX swapcontext makes a system call per switch (it saves the signal
// mask), which cost two thirds of a team's run time, and a thread hand-off costs more.

#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <vector>

namespace levysim::detail {

class Lockstep {
 public:
  /// Each routine's stack: stack_bytes (rounded up to whole pages, at least 16), with a
  /// guard page below it.
  explicit Lockstep(std::size_t stack_bytes = std::size_t{1} << 20);
  ~Lockstep();
  Lockstep(const Lockstep&) = delete;
  Lockstep& operator=(const Lockstep&) = delete;

  /// A routine to run; call before run().
  void add(std::function<void()> body);
  /// Runs every routine to its end: `step` runs each time all those still running wait in
  /// sync(). An exception from a routine or from `step` ends the others (their sync()
  /// throws an exception of its own, which unwinds them) and is rethrown here.
  void run(const std::function<void()>& step);
  /// From inside a routine: waits for the common step. True when it was taken; false
  /// (at once, without waiting) after halt(): no more steps are taken. After another
  /// routine's exception it throws, to unwind this one (run() catches it).
  bool sync();
  /// No more steps: the routines' sync() returns false from now on.
  void halt() { halted_ = true; }
  bool halted() const { return halted_; }

 private:
  struct Routine;
  void enter(Routine& r);  // a routine's body, on its own stack
  void resume(Routine& r);
  void yield_to_scheduler();

  std::size_t stack_bytes_;
  std::vector<std::unique_ptr<Routine>> routines_;
  Routine* current_ = nullptr;
  bool halted_ = false;
  bool stepped_ = false;  // this round's step was taken
  std::exception_ptr error_;
  // The scheduler's stack, for AddressSanitizer's fiber annotations.
  const void* main_bottom_ = nullptr;
  std::size_t main_size_ = 0;
};

}  // namespace levysim::detail
