#pragma once
/// Server-streaming RPCs whose events come from a computation: the computation runs on the
/// WorkerPool, never on the RPC thread; the handler thread blocks on the EventQueue and
/// writes what arrives. The computation never waits for the writes (event_queue.h: progress
/// coalesced, records kept, payloads beyond kStreamPayloadCapacity shed), so it runs to its
/// end however slowly its client reads, and frees its worker. Every 50 ms without an event it
/// checks context->IsCancelled() (client cancel, deadline, shutdown) and, if so, cancels the
/// computation's token, which core's callbacks poll — so the computation stops within one
/// Newton/Lanczos iteration, and the handler waits for that before returning. Limits
/// (StreamLimits): a computation running longer than max_duration (--max-job-seconds) stops the
/// same way and the call ends DEADLINE_EXCEEDED, after the events it produced so far (an
/// extrapolation's steps: its partial result); a write the client does not read for the watchdog's
/// idle timeout (--stream-idle-timeout) cancels the call.

#include <fmt/format.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/sync_stream.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>
#include <functional>
#include <memory>

#include "server/cancel_token.h"
#include "server/computation_registry.h"
#include "server/event_queue.h"
#include "server/status_mapping.h"
#include "server/stream_watchdog.h"
#include "server/worker_pool.h"

namespace modalfold::server {

/// What the computation sees: emit events, and whether to stop.
template <class Event>
class StreamSink {
 public:
  StreamSink(std::shared_ptr<EventQueue<Event>> queue, CancelTokenPtr token)
      : queue_(std::move(queue)), token_(std::move(token)) {}
  /// False once the stream is gone or cancelled: the computation should stop.
  bool emit(Event event, Delivery delivery = Delivery::kEvery) {
    if (token_->cancelled()) return false;
    if (!queue_->push(std::move(event), delivery)) {
      token_->cancel();
      return false;
    }
    return true;
  }
  bool cancelled() const { return token_->cancelled(); }
  /// For core callbacks: "keep going?"
  bool keep_going() const { return !token_->cancelled(); }

 private:
  std::shared_ptr<EventQueue<Event>> queue_;
  CancelTokenPtr token_;
};

/// Events with a payload (an extrapolation step's positions) that may wait for a slow
/// reader; the memory estimate reserves as many (extrapolation_stream_bytes).
inline constexpr int kStreamPayloadCapacity = 64;
inline constexpr std::chrono::milliseconds kCancelPollInterval{50};

struct StreamLimits {
  std::chrono::milliseconds max_duration{0};  ///< of the computation once started; 0 = none
  StreamWatchdog* watchdog = nullptr;         ///< null = writes are not watched
};

/// Runs `work` on `pool` and streams what it emits; returns the status to finish the RPC with.
/// `shedding` says which events carry a payload a slow reader may lose (see EventQueue).
template <class Event>
grpc::Status run_streaming_call(grpc::ServerContext& context,
                                grpc::ServerWriterInterface<Event>& writer, WorkerPool& pool,
                                ComputationRegistry& registry, const StreamLimits& limits,
                                std::function<Status(StreamSink<Event>&)> work,
                                PayloadShedding<Event> shedding = {}) {
  auto queue = std::make_shared<EventQueue<Event>>(kStreamPayloadCapacity, std::move(shedding));
  auto token = make_cancel_token();
  auto registration = registry.add(token);
  const auto max_duration = limits.max_duration;
  StatusOr<WorkerPool::Ticket> submitted =
      pool.submit_withdrawable([queue, token, registration, max_duration, work = std::move(work)] {
        if (!queue->mark_started()) return;  // the client left while the task was queued
        token->set_time_limit(max_duration);
        Status status;
        try {
          StreamSink<Event> sink(queue, token);
          status = token->cancelled() ? cancelled("cancelled before it started") : work(sink);
        } catch (const std::exception& e) {
          status = internal_error(fmt::format("computation threw: {}", e.what()));
        } catch (...) {
          status = internal_error("computation threw a non-std exception");
        }
        queue->finish(std::move(status));
      });
  registration.reset();  // the task holds it now (or nobody, if it was not queued)
  if (!submitted.ok()) return to_grpc_status(submitted.status());

  const auto stop = [&](grpc::Status why) {
    token->cancel();
    if (queue->abandon()) {
      queue->wait_finished();
    } else {
      // Still queued: its place in the queue and what it holds (the tenant's slot) go now.
      (void)pool.withdraw(*submitted);
    }
    return why;
  };
  std::unique_ptr<StreamWatchdog::Watch> watch;
  if (limits.watchdog != nullptr) watch = limits.watchdog->watch(context);
  for (;;) {
    Event event;
    switch (queue->next(event, kCancelPollInterval)) {
      case EventQueue<Event>::Next::kEvent: {
        if (!(watch ? write_watched(*watch, writer, event) : writer.Write(event))) {
          return stop(watch && watch->timed_out()
                          ? grpc::Status(grpc::StatusCode::CANCELLED,
                                         fmt::format("the client did not read its stream for {} ms "
                                                     "(--stream-idle-timeout)",
                                                     limits.watchdog->idle_timeout().count()))
                          : grpc::Status(grpc::StatusCode::CANCELLED, "the stream was closed"));
        }
        break;
      }
      case EventQueue<Event>::Next::kFinished: {
        if (const std::size_t shed = queue->shed_count(); shed > 0) {
          spdlog::warn(
              "a slow reader was sent {} events without their payload (more than {} waited)", shed,
              kStreamPayloadCapacity);
        }
        const Status status = queue->status();
        if (status.code() == StatusCode::kCancelled && token->deadline_passed()) {
          return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                              fmt::format("the computation ran past the server's limit of {} s "
                                          "(--max-job-seconds); the events sent so far are its "
                                          "partial result",
                                          std::chrono::duration<double>(max_duration).count()));
        }
        return to_grpc_status(status);
      }
      case EventQueue<Event>::Next::kTimeout:
        if (context.IsCancelled()) {
          const bool late = context.deadline() <= std::chrono::system_clock::now();
          return stop(late ? grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "deadline exceeded")
                           : grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client"));
        }
        break;
    }
  }
}

}  // namespace modalfold::server
