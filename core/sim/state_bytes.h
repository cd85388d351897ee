// Little-endian byte streams for the simulation's saved state (docs/checkpoints.md):
// every integer and float is written byte by byte in a fixed order, so a state
// file reads back the same on any host. The reader throws StateError on a
// payload that ends early or holds an impossible count.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace dragonfire::core {

struct StateError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class StateWriter {
public:
    explicit StateWriter(std::vector<std::byte>& out) : out_(out) {}

    template <typename T>
    void value(T v)
    {
        static_assert(std::is_arithmetic_v<T> && (sizeof(T) == 1 || sizeof(T) == 4 || sizeof(T) == 8));
        if constexpr (sizeof(T) == 1) {
            out_.push_back(static_cast<std::byte>(v));
        } else if constexpr (sizeof(T) == 4) {
            word(std::bit_cast<std::uint32_t>(v), 4);
        } else {
            word(std::bit_cast<std::uint64_t>(v), 8);
        }
    }

    // A count (u64) then the elements.
    template <typename T>
    void vector(const std::vector<T>& v)
    {
        value(static_cast<std::uint64_t>(v.size()));
        for (const T& x : v) value(x);
    }

private:
    void word(std::uint64_t bits, int bytes)
    {
        for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::byte>((bits >> (8 * i)) & 0xffu));
    }

    std::vector<std::byte>& out_;
};

class StateReader {
public:
    explicit StateReader(std::span<const std::byte> in) : in_(in) {}

    template <typename T>
    T value()
    {
        static_assert(std::is_arithmetic_v<T> && (sizeof(T) == 1 || sizeof(T) == 4 || sizeof(T) == 8));
        if constexpr (sizeof(T) == 1) {
            return static_cast<T>(take(1)[0]);
        } else if constexpr (sizeof(T) == 4) {
            return std::bit_cast<T>(static_cast<std::uint32_t>(word(4)));
        } else {
            return std::bit_cast<T>(word(8));
        }
    }

    // A count no larger than the bytes left could hold, then the elements.
    template <typename T>
    void vector(std::vector<T>& v)
    {
        v.resize(count(sizeof(T)));
        for (T& x : v) x = value<T>();
    }

    // A u64 count of items of at least min_bytes each that the rest can hold.
    std::size_t count(std::size_t min_bytes)
    {
        const std::uint64_t n = value<std::uint64_t>();
        if (n > remaining() / std::max<std::size_t>(min_bytes, 1))
            throw StateError("a count of " + std::to_string(n) + " exceeds the bytes left");
        return static_cast<std::size_t>(n);
    }

    std::size_t remaining() const { return in_.size() - at_; }
    void expect_end() const
    {
        if (remaining() != 0) throw StateError(std::to_string(remaining()) + " bytes after the end of the state");
    }

private:
    std::span<const std::byte> take(std::size_t n)
    {
        if (n > remaining()) throw StateError("the state ends early");
        const std::span<const std::byte> part = in_.subspan(at_, n);
        at_ += n;
        return part;
    }

    std::uint64_t word(int bytes)
    {
        const std::span<const std::byte> part = take(static_cast<std::size_t>(bytes));
        std::uint64_t bits = 0;
        for (int i = 0; i < bytes; ++i) bits |= std::uint64_t(std::to_integer<unsigned>(part[i])) << (8 * i);
        return bits;
    }

    std::span<const std::byte> in_;
    std::size_t at_ = 0;
};

}  // namespace dragonfire::core
