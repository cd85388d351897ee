// The OpenCL backend's host threads: a fixed set of helpers, started once,
// that run the host's share of a frame (lattice rows, frame stats, volume
// shading, smoke) beside the calling thread. Starting fresh std::threads for
// each of those calls cost 20-50 us apiece, a few times a step.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dragonfire::core {

class HostThreads {
public:
    // `threads` counts the caller: threads - 1 helpers are started.
    explicit HostThreads(std::size_t threads);
    HostThreads(const HostThreads&) = delete;
    HostThreads& operator=(const HostThreads&) = delete;
    ~HostThreads();

    std::size_t threads() const { return helpers_.size() + 1; }

    // Runs task(0) .. task(tasks - 1) and returns when all are done: task b on
    // helper b for 0 < b < threads(), the others on the caller. An exception a
    // task threw is rethrown here (the caller's own first). A call made while
    // another is running (from a task, or from a second thread) runs its
    // tasks in turn on its own thread instead of waiting.
    void run(std::size_t tasks, const std::function<void(std::size_t)>& task);

private:
    void serve(std::size_t helper);
    void stop();  // ends and joins the helpers

    std::vector<std::thread> helpers_;
    std::atomic<bool> busy_{false};  // set by the call whose tasks the helpers run
    std::mutex lock_;  // guards everything below
    std::condition_variable start_, done_;
    const std::function<void(std::size_t)>* task_ = nullptr;
    std::size_t tasks_ = 0;
    std::size_t pending_ = 0;       // helpers' tasks not yet finished
    std::uint64_t generation_ = 0;  // one per call, so a helper runs each call once
    bool stopping_ = false;
    std::exception_ptr failure_;
};

}  // namespace dragonfire::core
