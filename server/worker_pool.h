#pragma once
/// The bounded pool every long computation runs on (never an RPC thread): N worker threads
/// and a queue of at most `max_queued` waiting tasks; a full queue is RESOURCE_EXHAUSTED.
/// Tasks must not throw; if one does, the exception is logged and swallowed here, so that it
/// never takes a worker (or the process) down — callers catch and report their own.
/// A queued task can be withdrawn (a job cancelled, a client gone, before any worker took
/// it): its place in the queue is free at once, and what it captured (quota slots, memory
/// reservations) is released before withdraw() returns.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/status.h"

namespace modalfold::server {

class WorkerPool {
 public:
  WorkerPool(int workers, int max_queued);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Names a queued task for withdraw().
  using Ticket = std::uint64_t;

  /// Queues `task`. RESOURCE_EXHAUSTED when `max_queued` tasks are already waiting,
  /// FAILED_PRECONDITION once stop() has begun.
  Status submit(std::function<void()> task);
  /// As submit(), and returns the task's ticket.
  StatusOr<Ticket> submit_withdrawable(std::function<void()> task);
  /// Takes the task out of the queue unless a worker has taken it already, and destroys it
  /// (outside the pool's lock); true if it was withdrawn, and so will never run.
  bool withdraw(Ticket ticket);

  /// Stops accepting, runs what is still queued (callers cancel their tokens first, so those
  /// tasks return at once), joins the workers. Idempotent.
  void stop();

  int worker_count() const { return static_cast<int>(threads_.size()); }
  int queued() const;
  int running() const;

 private:
  void work();

  const int max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  struct Queued {
    Ticket ticket;
    std::function<void()> task;
  };
  std::deque<Queued> queue_;
  Ticket next_ticket_ = 1;
  int running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace modalfold::server
