// gather_rows, the OpenMP fire loops' row fetch: every lane's run lands in its
// column, the floats after a run come along (0 past the end of the source),
// and a run that ends at the source's last float is read without passing it.
// In builds with AVX2 this checks the transposes, in others the plain loop.
#include "backends/openmp/gather_rows.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace dragonfire::core {
namespace {

constexpr int kLd = 40;  // columns of dst: lanes up to 40

template <int kWidth>
void check_gather(const std::vector<float>& src, const std::vector<std::int32_t>& index)
{
    const int n = static_cast<int>(index.size());
    constexpr int kRows = gathered_width(kWidth);
    alignas(32) float dst[kRows * kLd];
    for (float& v : dst) v = -1.0f;
    gather_rows<kWidth>(src.data(), src.size(), index.data(), n, dst, kLd);
    for (int j = 0; j < n; ++j)
        for (int c = 0; c < kRows; ++c) {
            const std::size_t at = static_cast<std::size_t>(static_cast<std::uint32_t>(index[j])) +
                                   static_cast<std::size_t>(c);
            const float want = at < src.size() ? src[at] : 0.0f;
            ASSERT_EQ(dst[c * kLd + j], want) << "width " << kWidth << ", lane " << j << " of " << n << ", float " << c;
        }
}

std::vector<float> numbered(std::size_t size)
{
    std::vector<float> src(size);
    for (std::size_t i = 0; i < size; ++i) src[i] = static_cast<float>(i) + 0.5f;
    return src;
}

TEST(GatherRows, WholeLoadsOfEightAndALastFour)
{
    EXPECT_EQ(gathered_width(1), 4);
    EXPECT_EQ(gathered_width(2), 4);
    EXPECT_EQ(gathered_width(4), 4);
    EXPECT_EQ(gathered_width(5), 8);
    EXPECT_EQ(gathered_width(6), 8);
    EXPECT_EQ(gathered_width(8), 8);
    EXPECT_EQ(gathered_width(12), 12);
    EXPECT_EQ(gathered_width(18), 20);
    EXPECT_EQ(gathered_width(21), 24);
}

TEST(GatherRows, EveryLaneGetsItsRunForEveryLaneCount)
{
    const std::vector<float> src = numbered(1000);
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::int32_t> pick(0, 1000 - 40);
    for (int n = 0; n <= kLd; ++n) {
        std::vector<std::int32_t> index(static_cast<std::size_t>(n));
        for (std::int32_t& i : index) i = pick(rng);
        check_gather<2>(src, index);
        check_gather<6>(src, index);
        check_gather<18>(src, index);
        check_gather<5>(src, index);
        check_gather<8>(src, index);
    }
}

// The source is sized exactly, so a load past its end is out of bounds (and
// the sanitizer build reports it); the floats past the end read as 0.
TEST(GatherRows, RunsAtTheEndOfTheSourceStayInside)
{
    for (std::size_t size : {18u, 19u, 23u, 64u}) {
        const std::vector<float> src = numbered(size);
        for (int n : {1, 7, 8, 9, 17}) {
            std::vector<std::int32_t> index(static_cast<std::size_t>(n));
            for (int j = 0; j < n; ++j)  // mostly early runs, some ending at the last float
                index[static_cast<std::size_t>(j)] = j % 3 == 2 ? static_cast<std::int32_t>(size) - 18 : j % 2;
            check_gather<18>(src, index);
            for (int j = 0; j < n; ++j) index[static_cast<std::size_t>(j)] = static_cast<std::int32_t>(size) - 2;
            check_gather<2>(src, index);
        }
    }
}

// A negative index (a caller's bug) reads as past the end, so as 0, and
// never before the source: the sanitizer build would report such a read.
TEST(GatherRows, ANegativeIndexReadsAsZero)
{
    const std::vector<float> src = numbered(64);
    for (int n : {1, 8, 9}) {
        std::vector<std::int32_t> index(static_cast<std::size_t>(n), 3);
        index[0] = -1;
        check_gather<6>(src, index);
        index[0] = -20;
        check_gather<18>(src, index);
    }
}

}  // namespace
}  // namespace dragonfire::core
