// The building blocks of fire_loops.cl's staged loops on a device, against
// their contracts: df_fetch_rows (runs of floats into columns, 0 past the end
// of the table, a negative index read as 0) and df_compact_flags (accepted
// indices in order, for every pattern of 8 flags at every offset).
#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/compact_table.h"
#include "tests/cl_test_program.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace dragonfire::core {
namespace {

constexpr int kLanes = 64;  // kernels/loops_test.cl's DF_TEST_LANES and DF_TEST_ROWS
constexpr int kRows = 24;

int fetched_width(int width)
{
    const int rest = width % 8;
    return rest == 0 ? width : width - rest + (rest <= 4 ? 4 : 8);
}

TEST(OpenCLLoops, FetchRowsReadsEveryRunAndZeroPastTheEnd)
{
    ClTestProgram device("loops_test.cl");
    if (!device.skip_reason.empty()) GTEST_SKIP() << device.skip_reason;
    const cl_uint size = 1000;
    std::vector<float> src(size);
    for (cl_uint i = 0; i < size; ++i) src[i] = 1.0f + 0.5f * static_cast<float>(i);
    ClMem src_mem = device.input(src.data(), src.size() * sizeof(float));

    // Cases of 64 lanes: random runs, runs that end at or pass the end, negative indices.
    std::mt19937 rng(11);
    const int cases = 40;
    std::vector<cl_int> index(std::size_t(cases) * kLanes);
    for (int c = 0; c < cases; ++c)
        for (int j = 0; j < kLanes; ++j) {
            cl_int& at = index[std::size_t(c) * kLanes + j];
            const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
            at = kind < 6   ? std::uniform_int_distribution<cl_int>(0, cl_int(size) - 30)(rng)
                 : kind < 9 ? std::uniform_int_distribution<cl_int>(cl_int(size) - 25, cl_int(size) - 1)(rng)
                            : -std::uniform_int_distribution<cl_int>(1, 100)(rng);
        }
    // The first case near the end only, so its octets take the slow path
    // whole; the second case clear of it, so they take the fast one.
    for (int j = 0; j < kLanes; ++j) {
        index[j] = cl_int(size) - 1 - j % 8;
        index[kLanes + j] = 7 * j;
    }
    ClMem index_mem = device.input(index.data(), index.size() * sizeof(cl_int));
    ClMem out = device.output(std::size_t(cases) * kRows * kLanes * sizeof(float));

    for (const int width : {2, 5, 6, 8, 16, 18})
        for (const int n : {8, 24, 64}) {
            device.launch("df_loops_test_fetch_rows", cases, [&](cl_kernel k) {
                set_arg(k, 0, src_mem.get());
                set_arg(k, 1, size);
                set_arg(k, 2, index_mem.get());
                set_arg(k, 3, cl_int(n));
                set_arg(k, 4, cl_int(width));
                set_arg(k, 5, out.get());
            });
            const std::vector<float> got = device.read<float>(out, std::size_t(cases) * kRows * kLanes);
            int wrong = 0;
            for (int c = 0; c < cases; ++c)
                for (int j = 0; j < n; ++j)
                    for (int r = 0; r < fetched_width(width); ++r) {
                        // As an offset: a negative index lies past any table.
                        const std::uint64_t at = std::uint32_t(index[std::size_t(c) * kLanes + j]) + std::uint64_t(r);
                        const float expected = at < size ? src[at] : 0.0f;
                        const float value = got[(std::size_t(c) * kRows + r) * kLanes + j];
                        if (value != expected && ++wrong <= 5)
                            ADD_FAILURE() << "width " << width << " n " << n << " case " << c << " lane " << j
                                          << " float " << r << ": " << value << ", expected " << expected;
                    }
            EXPECT_EQ(wrong, 0) << "width " << width << " n " << n;
        }
}

TEST(OpenCLLoops, CompactFlagsKeepsTheAcceptedInOrder)
{
    ClTestProgram device("loops_test.cl");
    if (!device.skip_reason.empty()) GTEST_SKIP() << device.skip_reason;
    // Every pattern of 8 flags at every offset 0..7 within random neighbours,
    // then random blocks of every length 0..256 and every density.
    std::mt19937 rng(3);
    std::vector<cl_uchar> flags;
    std::vector<cl_uint> n;
    auto add_case = [&](const std::vector<cl_uchar>& f) {
        std::vector<cl_uchar> block(256, 0);
        std::copy(f.begin(), f.end(), block.begin());
        flags.insert(flags.end(), block.begin(), block.end());
        n.push_back(cl_uint(f.size()));
    };
    for (int pattern = 0; pattern < 256; ++pattern)
        for (int offset = 0; offset < 8; ++offset) {
            std::vector<cl_uchar> f(std::uniform_int_distribution<int>(offset + 8, 40)(rng));
            for (cl_uchar& x : f) x = cl_uchar(rng() & 1u);
            for (int b = 0; b < 8; ++b) f[offset + b] = cl_uchar((pattern >> b) & 1);
            add_case(f);
        }
    for (int length = 0; length <= 256; ++length) {
        std::vector<cl_uchar> f(length);
        const double density = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
        for (cl_uchar& x : f) x = cl_uchar(std::uniform_real_distribution<double>(0.0, 1.0)(rng) < density);
        add_case(f);
    }
    const std::size_t cases = n.size();
    const std::array<std::uint8_t, 256 * 8> table = compact_table();
    ClMem flags_mem = device.input(flags.data(), flags.size());
    ClMem n_mem = device.input(n.data(), n.size() * sizeof(cl_uint));
    ClMem table_mem = device.input(table.data(), table.size());
    ClMem out = device.output(cases * 257 * sizeof(cl_uint));
    device.launch("df_loops_test_compact", cases, [&](cl_kernel k) {
        set_arg(k, 0, flags_mem.get());
        set_arg(k, 1, n_mem.get());
        set_arg(k, 2, table_mem.get());
        set_arg(k, 3, out.get());
    });
    const std::vector<cl_uint> got = device.read<cl_uint>(out, cases * 257);
    for (std::size_t c = 0; c < cases; ++c) {
        std::vector<cl_uint> expected;
        for (cl_uint i = 0; i < n[c]; ++i)
            if (flags[c * 256 + i]) expected.push_back(i);
        ASSERT_EQ(got[c * 257], expected.size()) << "case " << c << " of " << n[c] << " flags";
        const std::vector<cl_uint> indices(got.begin() + std::ptrdiff_t(c * 257 + 1),
                                           got.begin() + std::ptrdiff_t(c * 257 + 1 + expected.size()));
        ASSERT_EQ(indices, expected) << "case " << c << " of " << n[c] << " flags";
    }
}

}  // namespace
}  // namespace dragonfire::core
#endif
