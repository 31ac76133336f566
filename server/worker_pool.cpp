#include "server/worker_pool.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>

namespace modalfold::server {

WorkerPool::WorkerPool(int workers, int max_queued) : max_queued_(max_queued) {
  threads_.reserve(static_cast<std::size_t>(workers));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() { stop(); }

Status WorkerPool::submit(std::function<void()> task) {
  return submit_withdrawable(std::move(task)).status();
}

StatusOr<WorkerPool::Ticket> WorkerPool::submit_withdrawable(std::function<void()> task) {
  Ticket ticket = 0;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return failed_precondition("the server is shutting down");
    if (static_cast<int>(queue_.size()) >= max_queued_) {
      return Status(StatusCode::kResourceExhausted,
                    fmt::format("the work queue is full ({} waiting, {} running); retry later",
                                queue_.size(), running_));
    }
    ticket = next_ticket_++;
    queue_.push_back({ticket, std::move(task)});
  }
  wake_.notify_one();
  return ticket;
}

bool WorkerPool::withdraw(Ticket ticket) {
  std::function<void()> withdrawn;  // destroyed after the lock: its captures may take locks
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(queue_.begin(), queue_.end(),
                                 [&](const Queued& queued) { return queued.ticket == ticket; });
    if (it == queue_.end()) return false;
    withdrawn = std::move(it->task);
    queue_.erase(it);
  }
  return true;
}

void WorkerPool::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

int WorkerPool::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size());
}

int WorkerPool::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

void WorkerPool::work() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      task = std::move(queue_.front().task);
      queue_.pop_front();
      ++running_;
    }
    try {
      task();
    } catch (const std::exception& e) {
      spdlog::error("worker: task threw: {}", e.what());
    } catch (...) {
      spdlog::error("worker: task threw a non-std exception");
    }
    std::lock_guard lock(mutex_);
    --running_;
  }
}

}  // namespace modalfold::server
