#include "backends/opencl/host_threads.h"

#include <algorithm>

namespace dragonfire::core {

HostThreads::HostThreads(std::size_t threads)
{
    const std::size_t helpers = threads > 1 ? threads - 1 : 0;
    helpers_.reserve(helpers);
    try {
        for (std::size_t h = 0; h < helpers; ++h) helpers_.emplace_back([this, h] { serve(h); });
    } catch (...) {
        stop();  // the helpers already started, or std::thread's destructor terminates
        throw;
    }
}

HostThreads::~HostThreads() { stop(); }

void HostThreads::stop()
{
    {
        const std::lock_guard<std::mutex> hold(lock_);
        stopping_ = true;
    }
    start_.notify_all();
    for (std::thread& t : helpers_) t.join();
    helpers_.clear();
}

void HostThreads::run(std::size_t tasks, const std::function<void(std::size_t)>& task)
{
    if (tasks <= 1 || helpers_.empty() || busy_.exchange(true, std::memory_order_acquire)) {
        for (std::size_t b = 0; b < tasks; ++b) task(b);
        return;
    }
    struct Release {
        std::atomic<bool>& busy;
        ~Release() { busy.store(false, std::memory_order_release); }
    } release{busy_};
    const std::size_t shared = std::min(tasks, threads());
    {
        const std::lock_guard<std::mutex> hold(lock_);
        task_ = &task;
        tasks_ = shared;
        pending_ = shared - 1;
        failure_ = nullptr;
        ++generation_;
    }
    start_.notify_all();
    std::exception_ptr own;
    try {
        task(0);
        for (std::size_t b = shared; b < tasks; ++b) task(b);  // more tasks than threads
    } catch (...) {
        own = std::current_exception();
    }
    std::unique_lock<std::mutex> hold(lock_);
    done_.wait(hold, [this] { return pending_ == 0; });
    task_ = nullptr;
    tasks_ = 0;
    const std::exception_ptr failure = own ? own : failure_;
    hold.unlock();
    if (failure) std::rethrow_exception(failure);
}

void HostThreads::serve(std::size_t helper)
{
    const std::size_t b = helper + 1;
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> hold(lock_);
    for (;;) {
        start_.wait(hold, [&] { return stopping_ || generation_ != seen; });
        if (stopping_) return;
        seen = generation_;
        if (b >= tasks_) continue;  // this call has fewer tasks than helpers
        const std::function<void(std::size_t)>& task = *task_;
        hold.unlock();
        std::exception_ptr failure;
        try {
            task(b);
        } catch (...) {
            failure = std::current_exception();
        }
        hold.lock();
        if (failure && !failure_) failure_ = failure;
        if (--pending_ == 0) done_.notify_one();
    }
}

}  // namespace dragonfire::core
