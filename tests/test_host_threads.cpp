// The OpenCL backend's persistent host threads: every task runs exactly once,
// on its own thread when there are threads enough, exceptions come back to
// the caller, and a call from inside a task runs in turn instead of waiting.
#include "core/sim/backend.h"

#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/host_threads.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace dragonfire::core {
namespace {

TEST(HostThreads, RunsEveryTaskOnceCallAfterCall)
{
    HostThreads threads(3);
    ASSERT_EQ(threads.threads(), 3u);
    for (std::size_t tasks = 0; tasks <= 7; ++tasks) {
        for (int call = 0; call < 50; ++call) {
            std::vector<std::atomic<int>> runs(tasks);
            threads.run(tasks, [&](std::size_t b) { runs[b].fetch_add(1); });
            for (std::size_t b = 0; b < tasks; ++b) ASSERT_EQ(runs[b].load(), 1) << tasks << " tasks, task " << b;
        }
    }
}

TEST(HostThreads, SpreadsTasksOverDistinctThreads)
{
    HostThreads threads(2);
    std::vector<std::thread::id> ran(2);
    threads.run(2, [&](std::size_t b) { ran[b] = std::this_thread::get_id(); });
    EXPECT_EQ(ran[0], std::this_thread::get_id());  // task 0 is the caller's
    EXPECT_NE(ran[1], ran[0]);
}

TEST(HostThreads, RethrowsATasksExceptionAndStaysUsable)
{
    HostThreads threads(2);
    EXPECT_THROW(threads.run(2, [](std::size_t b) {
        if (b == 1) throw std::runtime_error("helper failed");
    }),
                 std::runtime_error);
    EXPECT_THROW(threads.run(2, [](std::size_t b) {
        if (b == 0) throw std::runtime_error("caller failed");
    }),
                 std::runtime_error);
    std::atomic<int> runs{0};
    threads.run(2, [&](std::size_t) { runs.fetch_add(1); });
    EXPECT_EQ(runs.load(), 2);
}

TEST(HostThreads, ACallFromATaskRunsInTurn)
{
    HostThreads threads(2);
    std::atomic<int> inner{0};
    threads.run(2, [&](std::size_t) { threads.run(3, [&](std::size_t) { inner.fetch_add(1); }); });
    EXPECT_EQ(inner.load(), 6);
}

TEST(HostThreads, OneThreadRunsEverythingOnTheCaller)
{
    HostThreads threads(1);
    std::set<std::thread::id> ids;
    threads.run(4, [&](std::size_t) { ids.insert(std::this_thread::get_id()); });
    ASSERT_EQ(ids.size(), 1u);
    EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
}

TEST(HostThreads, ASecondThreadsCallRunsOnItsOwnThreadWhileTheFirstRuns)
{
    HostThreads threads(2);
    std::atomic<bool> first_running{false}, second_done{false};
    std::vector<std::thread::id> second_ran(3);
    std::thread::id second_caller;
    std::thread second([&] {
        while (!first_running.load()) std::this_thread::yield();
        second_caller = std::this_thread::get_id();
        threads.run(3, [&](std::size_t b) { second_ran[b] = std::this_thread::get_id(); });
        second_done.store(true);
    });
    // The first call holds the helpers until the second call has finished
    // (or 20 s have passed: a second call that waited for the first fails
    // here instead of hanging).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    threads.run(2, [&](std::size_t b) {
        if (b != 0) return;
        first_running.store(true);
        while (!second_done.load() && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
    });
    EXPECT_TRUE(second_done.load()) << "the second call waited for the first";
    second.join();
    for (const std::thread::id& id : second_ran) EXPECT_EQ(id, second_caller);
}

TEST(HostThreads, ManyCallsFromTwoThreadsAllRun)
{
    HostThreads threads(2);
    std::atomic<int> runs{0};
    auto caller = [&] {
        for (int call = 0; call < 200; ++call) threads.run(2, [&](std::size_t) { runs.fetch_add(1); });
    };
    std::thread other(caller);
    caller();
    other.join();
    EXPECT_EQ(runs.load(), 800);
}

TEST(HostThreads, TheCallersExceptionWinsAndExtraTasksRunOnTheCaller)
{
    HostThreads threads(2);
    try {
        threads.run(2, [](std::size_t b) { throw std::runtime_error(b == 0 ? "caller" : "helper"); });
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "caller");
    }
    std::vector<std::thread::id> ran(5);
    threads.run(5, [&](std::size_t b) { ran[b] = std::this_thread::get_id(); });
    for (std::size_t b = 2; b < 5; ++b) EXPECT_EQ(ran[b], std::this_thread::get_id()) << "task " << b;
    EXPECT_NE(ran[1], std::this_thread::get_id());
}

}  // namespace
}  // namespace dragonfire::core
#endif
